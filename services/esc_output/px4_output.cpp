#include "px4_output.hpp"

#include <time.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "pendant/motor/motor_model.hpp"

namespace pendant::esc_output {

using dds::Px4Direction;

std::uint64_t realtime_us() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000ULL +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000ULL;
}

Px4Output::Px4Output(dds::Participant& participant, const dds::Px4TopicOptions& topics,
                     const Px4OutputParams& params)
    : params_(params) {
  if (!(params.heartbeat_hz >= 2.0 && params.heartbeat_hz <= 1000.0)) {
    throw std::invalid_argument("px4_heartbeat_hz: " + std::to_string(params.heartbeat_hz) +
                                ": must be in [2, 1000] (PX4 needs the offboard heartbeat at "
                                ">= 2 Hz)");
  }
  if (!(params.max_thrust_n > 0.0)) throw std::invalid_argument("max thrust must be > 0");
  heartbeat_period_ns_ = static_cast<std::uint64_t>(1e9 / params.heartbeat_hz);
  motors_ = participant.create_writer<msg::px4::ActuatorMotors>(
      "px4_in", {}, dds::px4_topic(topics, Px4Direction::kIn, "actuator_motors"));
  mode_ = participant.create_writer<msg::px4::OffboardControlMode>(
      "px4_in", {}, dds::px4_topic(topics, Px4Direction::kIn, "offboard_control_mode"));
}

bool Px4Output::send(const actuation::EscOutput& out, const msg::SampleHeader* command,
                     std::uint64_t /*now_ns*/) noexcept {
  msg::px4::ActuatorMotors m{};
  m.timestamp = realtime_us();
  m.timestamp_sample = command != nullptr ? command->source_seq : m.timestamp;
  m.reversible_flags = 0;  // unidirectional propellers (core/motor)
  const bool following = out.zero_reason == actuation::ZeroReason::kNone;
  for (std::size_t i = 0; i < m.control.size(); ++i) {
    const bool rotor = static_cast<int>(i) < out.rotor_count;
    m.control[i] = following && rotor
                       ? static_cast<float>(motor::throttle_from_thrust(
                             out.thrust_n(static_cast<Eigen::Index>(i)), params_.max_thrust_n))
                       : std::numeric_limits<float>::quiet_NaN();
  }
  return motors_.write(m);
}

void Px4Output::poll(std::uint64_t now_ns) noexcept {
  if (last_heartbeat_ns_ != 0 && now_ns - last_heartbeat_ns_ < heartbeat_period_ns_) return;
  last_heartbeat_ns_ = now_ns;
  msg::px4::OffboardControlMode h{};
  h.timestamp = realtime_us();
  h.direct_actuator = true;
  if (mode_.write(h)) ++heartbeats_;
}

}  // namespace pendant::esc_output
