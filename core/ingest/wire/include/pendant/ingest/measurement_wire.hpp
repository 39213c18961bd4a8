// imu_ingest's handling of one of Pendant's own sensor samples (idl/sensors.idl: Attitude,
// Velocity) into a Measurement (idl/measurement.idl): validate (SensorValidator), convert the
// flight controller's frames to the model's (frames.hpp). The one copy services/imu_ingest and
// tools/replay share. Header only; a separate target so that pendant::ingest itself stays free of
// the generated messages.
#pragma once

#include <cstdint>
#include <optional>

#include "pendant/ingest/frames.hpp"
#include "pendant/ingest/sensor_validator.hpp"
#include "pendant/msg/all.hpp"

namespace pendant::ingest {

/// The measurement of an accepted attitude sample checked at now_ns (receive time, ns
/// CLOCK_MONOTONIC), or nothing when the validator rejected it (counted there). Its header is the
/// sample's; seq, timestamp and rejected_count are the publisher's to set.
inline std::optional<msg::Measurement> measure(SensorValidator& validator, const msg::Attitude& in,
                                               std::uint64_t now_ns) noexcept {
  AttitudeSample s;
  s.t_sample_ns = in.header.timestamp_sample;
  s.seq = static_cast<std::uint32_t>(in.header.seq);
  const Eigen::Quaterniond q_fc(in.quaternion_ned_frd[0], in.quaternion_ned_frd[1],
                                in.quaternion_ned_frd[2], in.quaternion_ned_frd[3]);
  s.q_wb = attitude_fc_to_model(q_fc);
  s.rate_b = flip_yz({in.angular_rate_frd[0], in.angular_rate_frd[1], in.angular_rate_frd[2]});
  if (validator.check(s, now_ns) != Verdict::kAccepted) return std::nullopt;
  msg::Measurement m{};
  m.header = in.header;
  m.orientation_available = true;
  m.angular_rate_available = true;
  m.orientation_timestamp_sample = s.t_sample_ns;
  m.angular_rate_timestamp_sample = s.t_sample_ns;
  m.quaternion_wb = {s.q_wb.w(), s.q_wb.x(), s.q_wb.y(), s.q_wb.z()};
  m.angular_rate_b = {s.rate_b.x(), s.rate_b.y(), s.rate_b.z()};
  return m;
}

/// As for attitude: the measurement of an accepted velocity sample.
inline std::optional<msg::Measurement> measure(SensorValidator& validator, const msg::Velocity& in,
                                               std::uint64_t now_ns) noexcept {
  VelocitySample s;
  s.t_sample_ns = in.header.timestamp_sample;
  s.seq = static_cast<std::uint32_t>(in.header.seq);
  s.v_w = flip_yz({in.velocity_ned[0], in.velocity_ned[1], in.velocity_ned[2]});
  if (validator.check(s, now_ns) != Verdict::kAccepted) return std::nullopt;
  msg::Measurement m{};
  m.header = in.header;
  m.velocity_available = true;
  m.velocity_timestamp_sample = s.t_sample_ns;
  m.velocity_w = {s.v_w.x(), s.v_w.y(), s.v_w.z()};
  return m;
}

/// Measurement.rejected_count: samples of both sensors the validator rejected since start.
inline std::uint32_t rejected_count(const SensorValidator& validator) noexcept {
  return static_cast<std::uint32_t>(validator.counters(Sensor::kAttitude).rejected() +
                                    validator.counters(Sensor::kVelocity).rejected());
}

}  // namespace pendant::ingest
