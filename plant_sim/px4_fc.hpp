// plant_sim --fc px4: the simulated flight controller speaks PX4's uXRCE-DDS wire format, as the
// Micro XRCE-DDS Agent puts PX4's uORB topics on DDS (idl/px4; PX4's uxrce_dds_client):
//
//   publishes  rt/[<ns>/]fmu/out/vehicle_attitude          orientation rate (sensors:)
//              rt/[<ns>/]fmu/out/vehicle_angular_velocity  with every attitude sample
//              rt/[<ns>/]fmu/out/vehicle_odometry          velocity rate (sensors:), NED
//              QoS px4_out: best effort, transient local, keep last 1 (the agent's writers)
//   subscribes rt/[<ns>/]fmu/in/offboard_control_mode, rt/[<ns>/]fmu/in/actuator_motors
//              QoS px4_in: best effort, volatile (PX4's readers)
//
// On its own participant, Fast DDS by default as the agent is (--fc-dds). Times are microseconds of
// a simulated PX4 clock: CLOCK_REALTIME (what UXRCE_DDS_SYNCT=1 gives PX4's timestamps) plus a
// configurable offset, running at 1 + drift_ppm x 1e-6 of CLOCK_MONOTONIC, with optional steps
// (clock jumps) at given run times.
//
// Offboard as PX4 does it in direct-actuator mode: ActuatorMotors act only while an
// OffboardControlMode with direct_actuator arrived within offboard_timeout (PX4's COM_OF_LOSS_T);
// otherwise, and for NaN or negative controls (unidirectional motors), the motors stop. A control
// u in [0, 1] commands thrust F_max u^2 (core/motor), reached with the ESCs' first-order lag.
//
// Latency: each attitude sample's PX4 timestamp_sample and local publish time are kept; an
// ActuatorMotors whose timestamp_sample names one of them gives publish -> receive here.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "pendant/allocation/geometry.hpp"
#include "pendant/dds/dds.hpp"
#include "pendant/dds/px4_topic.hpp"
#include "pendant/msg/px4_msgs.hpp"

namespace pendant::plant_sim {

struct Px4FcOptions {
  dds::Vendor vendor = dds::Vendor::kFastDds;
  dds::Px4TopicOptions topics;
  double clock_offset_s = 0.0;   ///< added to CLOCK_REALTIME
  double clock_drift_ppm = 0.0;  ///< PX4 clock rate - 1 relative to CLOCK_MONOTONIC, ppm
  std::vector<std::pair<double, double>> clock_steps;  ///< (run time s, step s)
  double offboard_timeout_s = 1.0;                     ///< PX4's COM_OF_LOSS_T
};

struct Px4FcCounters {
  std::uint64_t attitude_published = 0;
  std::uint64_t odometry_published = 0;
  std::uint64_t motors_rx = 0;
  std::uint64_t motors_applied = 0;  ///< while offboard
  std::uint64_t motors_nan = 0;      ///< every control NaN (stop)
  std::uint64_t heartbeats_rx = 0;
  std::uint64_t offboard_entries = 0;
  std::uint64_t offboard_losses = 0;
};

class Px4FlightController {
 public:
  /// `base`: the participant options of plant_sim (domain, transport); the vendor is options'.
  Px4FlightController(const dds::ParticipantOptions& base, const Px4FcOptions& options, int rotors,
                      double max_thrust_n, double time_constant_s, std::size_t trace_capacity);

  /// The simulated PX4 clock at CLOCK_MONOTONIC `mono_ns`, run time `t_run_s`, us.
  std::uint64_t px4_us(std::uint64_t mono_ns, double t_run_s) const noexcept;

  /// vehicle_attitude and vehicle_angular_velocity of one sample taken at `sample_ns`.
  void publish_attitude(std::uint64_t sample_ns, double t_run_s,
                        const Eigen::Quaterniond& q_ned_frd, const Eigen::Vector3d& w_frd) noexcept;
  void publish_odometry(std::uint64_t sample_ns, double t_run_s, const Eigen::Vector3d& v_ned,
                        const Eigen::Quaterniond& q_ned_frd, const Eigen::Vector3d& w_frd) noexcept;
  /// Takes the inbound topics and advances the motors by dt_s.
  void step(std::uint64_t now_ns, double dt_s) noexcept;

  double thrust_n(std::size_t rotor) const noexcept { return thrust_n_[rotor]; }
  bool offboard() const noexcept { return offboard_; }
  const Px4FcCounters& counters() const noexcept { return counters_; }
  /// (PX4 timestamp_sample us, attitude publish -> ActuatorMotors receive, us), at exit.
  std::vector<std::pair<std::uint64_t, double>> latency() const;
  bool trace_full() const noexcept;
  /// summary.json's "px4" object: latency percentiles, the options, the counters (at exit).
  nlohmann::json report() const;

 private:
  Px4FcOptions options_;
  int rotors_;
  double max_thrust_n_;
  double time_constant_s_;
  std::uint64_t mono0_ns_;
  std::uint64_t realtime0_us_;
  dds::Participant participant_;
  dds::Writer<msg::px4::VehicleAttitude> attitude_;
  dds::Writer<msg::px4::VehicleAngularVelocity> rate_;
  dds::Writer<msg::px4::VehicleOdometry> odometry_;
  dds::Reader<msg::px4::ActuatorMotors> motors_;
  dds::Reader<msg::px4::OffboardControlMode> mode_;

  std::array<double, allocation::kMaxRotors> command_n_{};
  std::array<double, allocation::kMaxRotors> thrust_n_{};
  bool offboard_ = false;
  std::uint64_t last_heartbeat_ns_ = 0;
  std::uint8_t quat_reset_counter_ = 0;
  Px4FcCounters counters_{};

  struct Published {
    std::uint64_t sample_us;
    std::uint64_t published_ns;
  };
  struct Received {
    std::uint64_t sample_us;
    std::uint64_t received_ns;
  };
  std::vector<Published> trace_published_;  ///< reserved; stops recording when full
  std::vector<Received> trace_received_;
};

}  // namespace pendant::plant_sim
