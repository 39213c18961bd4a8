// Simulated DroneCAN ESC node (what plant_sim hosts, and the CAN tests drive).
//
// Listens for uavcan.equipment.esc.RawCommand, takes the value at its own ESC index and turns it
// into thrust with the shared motor model (pendant::motor):
//     target_N = max_thrust_N * (clamp(cmd, 0, 8191) / 8191)^2          (0..9 N by default)
//     dT/dt    = (target_N - T) / time_constant_s                       (first-order rotor lag)
// integrated exactly between events: T(t+dt) = target + (T - target) * exp(-dt / tau).
// Sends esc.Status at status_rate_hz (default 50 Hz) and protocol.NodeStatus at 1 Hz.
// Watchdog, like a real ESC: no command for longer than watchdog_timeout_s -> target 0 (thrust
// decays with the rotor lag), Status.error_count counts watchdog trips and NodeStatus reports
// health WARNING until commands resume.
// Status fields beyond thrust are a plausible model, not a measured motor: rpm = max_rpm *
// throttle, power_rating_pct = 100 * throttle, current = max_current_a * (T / max)^1.5 (ideal
// momentum-theory power ~ T^1.5), voltage = supply_voltage_v, temperature = temperature_k.
#pragma once

#include <cstdint>

#include "pendant/dronecan/can_frame.hpp"
#include "pendant/dronecan/decoder.hpp"
#include "pendant/motor/motor_model.hpp"

namespace pendant::esc_sim {

using dronecan::CanFrame;

/// Where the node's outgoing frames go (the SocketCAN adapter, a test vector, plant_sim's bus).
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void send(const CanFrame& frame) noexcept = 0;
};

struct EscConfig {
  std::uint8_t node_id = 20;   ///< 1..127
  std::uint8_t esc_index = 0;  ///< index into RawCommand.cmd, 0..19
  motor::MotorParams motor;
  double status_rate_hz = 50.0;
  double node_status_rate_hz = 1.0;
  double watchdog_timeout_s = 0.1;
  std::uint8_t status_priority = 24;  ///< lower number = more urgent; commands use 16
  std::uint8_t node_status_priority = 30;
  double supply_voltage_v = 16.0;
  double max_current_a = 20.0;
  double max_rpm = 12000.0;
  double temperature_k = 300.0;
};

/// Throws std::invalid_argument "esc_sim: <field>: <value>: <reason>" on a bad configuration.
void validate(const EscConfig& config);

enum class EscState : std::uint8_t {
  kIdle,      ///< no command received yet (thrust 0)
  kRunning,   ///< commands arriving
  kWatchdog,  ///< commands stopped for longer than the timeout: thrust decaying to 0
};

class EscNode {
 public:
  explicit EscNode(const EscConfig& config);  // validates (throws)

  /// A frame from the bus, received at t_ns (monotonic, same clock as poll()).
  void on_frame(const CanFrame& frame, std::uint64_t t_ns) noexcept;
  /// Advances the motor model and watchdog to t_ns and sends the Status/NodeStatus now due.
  void poll(std::uint64_t t_ns, FrameSink& sink) noexcept;

  double thrust_n() const noexcept { return thrust_n_; }
  double target_thrust_n() const noexcept { return target_n_; }
  std::int16_t last_command() const noexcept { return last_command_; }
  EscState state() const noexcept { return state_; }
  bool watchdog_tripped() const noexcept { return state_ == EscState::kWatchdog; }
  std::uint32_t watchdog_trips() const noexcept { return watchdog_trips_; }
  std::uint64_t commands_received() const noexcept { return commands_; }
  /// RawCommands too short to hold this node's index (ignored; they do not feed the watchdog).
  std::uint64_t commands_without_index() const noexcept { return short_commands_; }
  const dronecan::DecoderCounters& decoder_counters() const noexcept { return decoder_.counters(); }
  const EscConfig& config() const noexcept { return config_; }

 private:
  void advance(std::uint64_t t_ns) noexcept;
  void send_status(FrameSink& sink) noexcept;
  void send_node_status(std::uint64_t t_ns, FrameSink& sink) noexcept;

  EscConfig config_;
  dronecan::Decoder decoder_;
  dronecan::Transfer transfer_;
  std::uint64_t status_period_ns_;
  std::uint64_t node_status_period_ns_;
  std::uint64_t watchdog_ns_;
  bool started_ = false;
  std::uint64_t start_ns_ = 0;
  std::uint64_t model_ns_ = 0;  ///< time the motor state refers to
  std::uint64_t last_command_ns_ = 0;
  std::uint64_t next_status_ns_ = 0;
  std::uint64_t next_node_status_ns_ = 0;
  double thrust_n_ = 0.0;
  double target_n_ = 0.0;
  std::int16_t last_command_ = 0;
  EscState state_ = EscState::kIdle;
  std::uint32_t watchdog_trips_ = 0;
  std::uint64_t commands_ = 0;
  std::uint64_t short_commands_ = 0;
  std::uint8_t status_tid_ = 0;
  std::uint8_t node_status_tid_ = 0;
};

}  // namespace pendant::esc_sim
