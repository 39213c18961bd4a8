// plant_sim: the simulated platform that closes the loop (the stand-in for the real platform, its
// flight controller and its ESCs).
//
// Every tick of CLOCK_MONOTONIC (a fixed-rate loop with clock_nanosleep; 1 ms, or 1 ms / n when the
// orientation rate in sensors: is above 1 kHz, so --rate 2000 gets 0.5 ms ticks) it
//   1. reads the CAN bus: RawCommand frames go to the simulated DroneCAN ESC nodes (core/esc_sim,
//      one per rotor, node ids 20.., ESC index = rotor index), which send Status/NodeStatus back;
//   2. applies the thrusts the ESCs' motors produce (first-order lag) through the platform's 6xN
//      body allocation matrix, plus any disturbance wrench;
//   3. advances the nonlinear model one RK4 step of one tick (pendulum.hpp);
//   4. publishes the sensor samples due (core/sensors: orientation 500 Hz, velocity 100 Hz by
//      default, with noise, jitter and dropouts from a seeded generator) in the flight
//      controller's NED/FRD conventions.
// With --start-on-arm the model is held at the initial state (sensors still publish) until the
// first arm command, so a run's time 0 is when the operator arms. Late ticks are caught up (the
// simulated time never runs ahead of the wall clock); a tick more than 50 ms late slips the
// schedule and is counted as an overrun. The noise is deterministic for a seed; the closed loop is
// as deterministic as the processes' timing.
//
// At shutdown it writes into --out: plant.json (core/metrics figures of the true state, the
// controller swaps it saw, its counters), timeseries.csv (500 Hz), and the raw latency trace that
// the launcher's analysis joins (launch/pendant_launch/analysis.py; trace_*.csv): every attitude
// sample (seq, sample and publish time), every RawCommand transfer seen on the bus (transfer id,
// kernel receive time of its first and last frame) and every MotorThrusts report with its header's
// upstream hop trace (the publish time of the sensor sample, measurement, estimate and command it
// answers: idl/header.idl), which gives the per-hop breakdown without a reader of the intermediate
// topics.
//
// --can none: no bus (DDS-only latency runs on a kernel without CAN); the ESC nodes are not
// simulated and the thrusts esc_output reports on MotorThrusts act on the model directly.
//
// --fc px4: the flight controller is a simulated PX4 on uXRCE-DDS (px4_fc.hpp) instead: PX4's
// topics replace the sensor topics, ActuatorMotors (offboard, direct actuator) replace the CAN bus.
// --can none --remote-escs: the ESC nodes run on a bus elsewhere (tools/esc_nodes, beside
// esc_output on a bus plant_sim does not see) and the thrusts they decoded from the frames act
// (remote_escs.hpp), so the loop still closes through DroneCAN frames.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pendant/allocation/geometry.hpp"
#include "pendant/dronecan/decoder.hpp"
#include "pendant/esc_sim/esc_node.hpp"
#include "pendant/metrics/run_metrics.hpp"
#include "pendant/model/pendulum.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/sensors/sensor_simulator.hpp"
#include "pendant/service/service_node.hpp"
#include "pendant/socketcan/socketcan.hpp"
#include "px4_fc.hpp"
#include "remote_escs.hpp"

namespace pendant::plant_sim {

/// A body wrench applied over [start_s, start_s + duration_s) of simulated time.
struct Disturbance {
  double start_s = 0.0;
  double duration_s = 0.0;
  model::Vector6d wrench_b = model::Vector6d::Zero();
};

/// One 500 Hz row of timeseries.csv.
struct Row {
  double t_s;
  model::Vector10d x;
  std::array<double, allocation::kMaxRotors> thrust_n;
  model::Vector6d wrench_b;
};

class PlantSimNode final : public service::ServiceNode, private esc_sim::FrameSink {
 public:
  using ServiceNode::ServiceNode;
  void add_options(CLI::App& app) override;
  void spin_once(dds::WaitSet& waitset) override;

 protected:
  void configure_node(const config::ConfigNode& root) override;
  std::vector<std::string> extra_service_keys() const override { return {"can_interface", "seed"}; }
  void on_shutdown() override;

 private:
  void send(const dronecan::CanFrame& frame) noexcept override;  // FrameSink: ESC replies
  void tick(std::uint64_t now_ns) noexcept;
  void read_bus(std::uint64_t now_ns) noexcept;
  void read_topics(std::uint64_t now_ns) noexcept;
  void publish_sensors(std::uint64_t now_ns) noexcept;
  model::Vector6d disturbance_at(double t_s) const noexcept;
  void write_report() const;
  void write_trace() const;
  void publish_px4(std::uint64_t now_ns, const sensors::SensorOutput& out) noexcept;

  // options
  std::string platform_cli_;
  std::string can_cli_;
  std::string initial_cli_;
  std::vector<std::string> disturbance_cli_;
  std::string out_dir_;
  std::uint64_t seed_ = 1;
  bool start_on_arm_ = false;
  std::string fc_cli_ = "stack";  ///< --fc stack|px4
  std::string fc_dds_cli_ = "fastdds";
  std::vector<std::string> px4_clock_step_cli_;
  Px4FcOptions px4_options_;
  std::optional<Px4FlightController> px4_;                              ///< --fc px4
  Eigen::Quaterniond last_q_ned_frd_ = Eigen::Quaterniond::Identity();  ///< for odometry's q
  bool remote_escs_cli_ = false;

  // simulation
  model::PlatformKind platform_ = model::PlatformKind::kPlanarThrust;
  std::optional<model::PendulumModel> model_;
  std::optional<allocation::PlatformGeometry> geometry_;
  std::optional<sensors::SensorSimulator> sensors_;
  std::vector<std::unique_ptr<esc_sim::EscNode>> escs_;
  std::optional<socketcan::SocketCan> can_;
  dronecan::Decoder observer_;  ///< plant_sim's own view of the RawCommand transfers (latency)
  model::Vector10d x_ = model::Vector10d::Zero();
  model::Vector6d applied_wrench_ = model::Vector6d::Zero();
  std::vector<Disturbance>
      disturbances_;  ///< fixed after configure except for topic requests (bounded)
  std::uint64_t tick_ns_ = 1'000'000;  ///< 1 ms / n, n = ceil(orientation rate / 1 kHz)
  double tick_s_ = 1e-3;
  std::uint64_t record_every_ = 2;  ///< ticks per 500 Hz record (2 ms)
  std::uint64_t next_tick_ns_ = 0;
  bool started_ = false;
  std::uint64_t ticks_since_start_ = 0;
  std::uint64_t ticks_total_ = 0;  ///< since the first tick (the sensors' clock)
  double t_s_ = 0.0;               ///< simulated time since the start

  // topics
  dds::Writer<msg::Attitude> attitude_;
  dds::Writer<msg::Velocity> velocity_;
  dds::Reader<msg::ArmCommand> arm_;
  dds::Reader<msg::DisturbanceCommand> disturbance_;
  dds::Reader<msg::ActiveController> active_;
  dds::Reader<msg::MotorThrusts> thrust_report_;
  std::uint64_t attitude_seq_ = 0;
  std::uint64_t velocity_seq_ = 0;
  std::uint64_t last_arm_request_ = 0;
  std::uint64_t last_disturbance_request_ = 0;
  bool last_reachable_ = true;
  std::array<double, allocation::kMaxRotors> reported_thrust_n_{};  ///< --can none: what acts
  std::optional<RemoteEscModel> remote_escs_;  ///< --remote-escs: what acts instead
  dds::Reader<msg::EscNodeThrusts> remote_reader_;
  std::uint64_t remote_reports_ = 0;
  std::uint64_t remote_silences_ = 0;
  std::uint64_t remote_long_gaps_ = 0;   ///< report intervals > 20 ms (RemoteEscModel)
  std::uint64_t remote_max_gap_us_ = 0;  ///< the longest report interval, us

  // raw latency trace (launch/pendant_launch/analysis.py): preallocated for max_duration_s, stops
  // recording when full
  struct TraceRecord {
    std::uint64_t seq;
    std::uint64_t source_seq;
    std::uint64_t source_ts;  ///< source sensor sample's timestamp_sample, ns CLOCK_MONOTONIC
    std::uint64_t published;  ///< header.timestamp: publish time, ns CLOCK_MONOTONIC
  };
  struct ThrustRecord {  ///< a MotorThrusts report
    TraceRecord header;
    std::uint32_t zero_reason;     ///< msg::ZeroReason's wire value, as the trace CSV holds it
    std::uint32_t upstream_count;  ///< entries of upstream in use (header.upstream_count)
    std::array<std::uint64_t, 4> upstream;  ///< header.upstream_published, ns CLOCK_MONOTONIC
  };
  struct CanRecord {
    std::uint64_t first_rx_ns;  ///< kernel receive time of the first frame, CLOCK_MONOTONIC
    std::uint64_t last_rx_ns;   ///< ... of the last frame
    std::uint8_t transfer_id;
    bool nonzero;  ///< some ESC commanded above zero (not a keepalive / disarmed zero)
  };
  template <class T>
  static void record(std::vector<T>& v, const T& r) noexcept {
    if (v.size() < v.capacity()) v.push_back(r);  // never reallocates on the loop
  }
  std::vector<TraceRecord> trace_attitude_;
  std::vector<ThrustRecord> trace_thrusts_;
  std::vector<CanRecord> trace_can_;

  // report
  metrics::RunMetrics metrics_;
  std::vector<Row> rows_;  ///< reserved for the expected duration; stops recording when full
  struct Swap {
    double t_s;
    std::string from, to;
  };
  std::vector<Swap> swaps_;
  std::string active_controller_;
  std::string initial_controller_;

  // health counters
  std::uint64_t overruns_ = 0;
  std::uint64_t commands_rx_ = 0;
  std::uint64_t frames_rx_ = 0;
  std::uint64_t malformed_rx_ = 0;
  std::uint64_t status_tx_ = 0;
  std::uint64_t tx_dropped_ = 0;
  std::uint64_t attitude_published_ = 0;
  std::uint64_t velocity_published_ = 0;
  std::uint64_t esc_watchdog_trips_ = 0;
  std::uint64_t non_finite_state_ = 0;
};

}  // namespace pendant::plant_sim
