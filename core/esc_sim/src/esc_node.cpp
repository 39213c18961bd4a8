#include "pendant/esc_sim/esc_node.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace pendant::esc_sim {
namespace {

[[noreturn]] void bad(const char* field, double value, const char* reason) {
  std::ostringstream s;
  s << "esc_sim: " << field << ": " << value << ": " << reason;
  throw std::invalid_argument(s.str());
}

std::uint64_t period_ns(double rate_hz) noexcept {
  return static_cast<std::uint64_t>(std::llround(1e9 / rate_hz));
}

constexpr double kNsToS = 1e-9;

}  // namespace

void validate(const EscConfig& c) {
  if (c.node_id < 1 || c.node_id > dronecan::kMaxNodeId)
    bad("node_id", c.node_id, "must be 1..127");
  if (c.esc_index >= dronecan::kMaxRawCommands) bad("esc_index", c.esc_index, "must be 0..19");
  if (!(c.motor.max_thrust_n > 0.0) || !std::isfinite(c.motor.max_thrust_n)) {
    bad("motor.max_thrust_n", c.motor.max_thrust_n, "must be a positive number of N");
  }
  if (!(c.motor.time_constant_s > 0.0) || !std::isfinite(c.motor.time_constant_s)) {
    bad("motor.time_constant_s", c.motor.time_constant_s, "must be a positive number of s");
  }
  if (!(c.status_rate_hz > 0.0 && c.status_rate_hz <= 1000.0)) {
    bad("status_rate_hz", c.status_rate_hz, "must be in (0, 1000] Hz");
  }
  if (!(c.node_status_rate_hz > 0.0 && c.node_status_rate_hz <= 10.0)) {
    bad("node_status_rate_hz", c.node_status_rate_hz, "must be in (0, 10] Hz");
  }
  if (!(c.watchdog_timeout_s > 0.0) || !std::isfinite(c.watchdog_timeout_s)) {
    bad("watchdog_timeout_s", c.watchdog_timeout_s, "must be a positive number of s");
  }
  if (c.status_priority > dronecan::kPriorityLowest)
    bad("status_priority", c.status_priority, "must be 0..31");
  if (c.node_status_priority > dronecan::kPriorityLowest) {
    bad("node_status_priority", c.node_status_priority, "must be 0..31");
  }
}

EscNode::EscNode(const EscConfig& config)
    : config_((validate(config), config)),
      status_period_ns_(period_ns(config.status_rate_hz)),
      node_status_period_ns_(period_ns(config.node_status_rate_hz)),
      watchdog_ns_(static_cast<std::uint64_t>(std::llround(config.watchdog_timeout_s * 1e9))) {}

void EscNode::advance(std::uint64_t t_ns) noexcept {
  if (!started_) {
    started_ = true;
    start_ns_ = model_ns_ = t_ns;
    next_status_ns_ = next_node_status_ns_ = t_ns;
    return;
  }
  if (t_ns <= model_ns_) return;  // events out of order: keep the later state
  auto integrate = [this](std::uint64_t to_ns) {
    const double dt = static_cast<double>(to_ns - model_ns_) * kNsToS;
    thrust_n_ = target_n_ + (thrust_n_ - target_n_) * std::exp(-dt / config_.motor.time_constant_s);
    model_ns_ = to_ns;
  };
  if (state_ == EscState::kRunning && t_ns - last_command_ns_ > watchdog_ns_) {
    // The watchdog fires exactly timeout after the last command; from then on the target is 0.
    integrate(std::max(model_ns_, last_command_ns_ + watchdog_ns_));
    target_n_ = 0.0;
    state_ = EscState::kWatchdog;
    ++watchdog_trips_;
  }
  integrate(t_ns);
}

void EscNode::on_frame(const CanFrame& frame, std::uint64_t t_ns) noexcept {
  if (decoder_.feed(frame, t_ns, transfer_).outcome != dronecan::FeedResult::kComplete) return;
  if (transfer_.kind != dronecan::MessageKind::kRawCommand) return;
  if (transfer_.raw_command.count <= config_.esc_index) {
    ++short_commands_;
    return;
  }
  advance(t_ns);
  last_command_ = transfer_.raw_command.cmd[config_.esc_index];
  target_n_ = motor::thrust_from_command(last_command_, config_.motor.max_thrust_n);
  last_command_ns_ = t_ns;
  state_ = EscState::kRunning;
  ++commands_;
}

void EscNode::poll(std::uint64_t t_ns, FrameSink& sink) noexcept {
  decoder_.expire(t_ns);  // a transfer whose last frame never came: timed out, counted
  advance(t_ns);
  if (t_ns >= next_status_ns_) {
    send_status(sink);
    next_status_ns_ += status_period_ns_;
    if (next_status_ns_ <= t_ns) next_status_ns_ = t_ns + status_period_ns_;  // late: no burst
  }
  if (t_ns >= next_node_status_ns_) {
    send_node_status(t_ns, sink);
    next_node_status_ns_ += node_status_period_ns_;
    if (next_node_status_ns_ <= t_ns) next_node_status_ns_ = t_ns + node_status_period_ns_;
  }
}

void EscNode::send_status(FrameSink& sink) noexcept {
  const double max = config_.motor.max_thrust_n;
  const double load = std::clamp(thrust_n_ / max, 0.0, 1.0);
  const double throttle = std::sqrt(load);
  dronecan::EscStatus st;
  st.error_count = watchdog_trips_;
  st.voltage_v = static_cast<float>(config_.supply_voltage_v);
  st.current_a = static_cast<float>(config_.max_current_a * load * std::sqrt(load));
  st.temperature_k = static_cast<float>(config_.temperature_k);
  st.rpm = static_cast<std::int32_t>(std::lround(config_.max_rpm * throttle));
  st.power_rating_pct = static_cast<std::uint8_t>(std::lround(100.0 * throttle));
  st.esc_index = config_.esc_index;
  dronecan::FrameBatch batch;
  if (dronecan::encode(st, {config_.status_priority, config_.node_id, status_tid_}, batch)) {
    for (const CanFrame& f : batch.view()) sink.send(f);
  }
  status_tid_ = static_cast<std::uint8_t>((status_tid_ + 1) % dronecan::kTransferIdModulo);
}

void EscNode::send_node_status(std::uint64_t t_ns, FrameSink& sink) noexcept {
  dronecan::NodeStatus ns;
  ns.uptime_sec = static_cast<std::uint32_t>((t_ns - start_ns_) / 1'000'000'000u);
  ns.health =
      state_ == EscState::kWatchdog ? dronecan::NodeStatus::kWarning : dronecan::NodeStatus::kOk;
  ns.mode = dronecan::NodeStatus::kOperational;
  dronecan::FrameBatch batch;
  if (dronecan::encode(ns, {config_.node_status_priority, config_.node_id, node_status_tid_},
                       batch)) {
    for (const CanFrame& f : batch.view()) sink.send(f);
  }
  node_status_tid_ =
      static_cast<std::uint8_t>((node_status_tid_ + 1) % dronecan::kTransferIdModulo);
}

}  // namespace pendant::esc_sim
