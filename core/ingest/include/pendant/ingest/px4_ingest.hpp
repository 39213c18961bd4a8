// PX4's estimator outputs (vehicle_attitude, vehicle_angular_velocity, vehicle_odometry, as the
// Micro XRCE-DDS Agent publishes them: idl/px4) -> the validated samples imu_ingest publishes.
//
// Per sample, in this order:
//   1. the PX4 clock mapper (px4_clock.hpp) learns from the sample's publish time (`timestamp`:
//      only transport delay lies between it and the arrival) and maps its timestamp_sample onto
//      CLOCK_MONOTONIC;
//   2. frames: q (FRD -> NED) and rates (FRD) to the model's W/B (frames.hpp); odometry velocity in
//      NED, or in body FRD rotated to NED with the odometry's own q (pose_frame NED); any other
//      velocity frame (FRD with an arbitrary heading, unknown) is refused and counted;
//   3. the SensorValidator as for the stack's own sensor topics (non-finite, non-unit quaternion,
//      range, duplicate, time going backwards, stale, from the future). Its sequence number is the
//      low 32 bits of PX4's timestamp_sample in us (PX4 messages carry none; a repeated sample
//      repeats it), so a duplicate is found even while the mapped time moves by the estimator's
//      creep. A PX4 clock jump maps the first samples after it with the old estimate: they are
//      refused (backwards, stale or from the future) until the jump is confirmed.
// vehicle_angular_velocity is checked (finite, range) and kept; each attitude sample takes the
// newest rate whose sample time is within the attitude staleness limit of its own (else the
// measurement carries the orientation only: the estimator uses the orientation; the rate is for
// monitoring). Reset counters: a change of quat_reset_counter (PX4 reset its attitude, e.g. a yaw
// reset) or of the odometry's reset_counter is counted and the sample is used as it is: it is the
// flight controller's best estimate after the reset, and the stack's EKF gates a large jump itself.
//
// Pure and allocation-free: times are passed in (ns CLOCK_MONOTONIC).
#pragma once

#include <array>
#include <cstdint>

#include "pendant/ingest/px4_clock.hpp"
#include "pendant/ingest/sensor_validator.hpp"

namespace pendant::ingest {

/// The fields of px4_msgs VehicleAttitude that ingest reads (PX4 frames, PX4 us).
struct Px4Attitude {
  std::uint64_t timestamp_us = 0;
  std::uint64_t timestamp_sample_us = 0;
  std::array<float, 4> q{};  ///< w, x, y, z: FRD -> NED
  std::uint8_t quat_reset_counter = 0;
};

struct Px4AngularVelocity {
  std::uint64_t timestamp_us = 0;
  std::uint64_t timestamp_sample_us = 0;
  std::array<float, 3> xyz{};  ///< rad/s about FRD
};

/// VehicleOdometry frame enumerators (PX4 msg/VehicleOdometry.msg).
inline constexpr std::uint8_t kPx4PoseFrameNed = 1;
inline constexpr std::uint8_t kPx4VelocityFrameNed = 1;
inline constexpr std::uint8_t kPx4VelocityFrameBodyFrd = 3;

struct Px4Odometry {
  std::uint64_t timestamp_us = 0;
  std::uint64_t timestamp_sample_us = 0;
  std::uint8_t pose_frame = 0;
  std::array<float, 4> q{};  ///< w, x, y, z: FRD -> pose_frame
  std::uint8_t velocity_frame = 0;
  std::array<float, 3> velocity{};  ///< m/s in velocity_frame
  std::uint8_t reset_counter = 0;
};

struct Px4IngestCounters {
  std::uint64_t quat_resets = 0;        ///< quat_reset_counter changes seen
  std::uint64_t odometry_resets = 0;    ///< reset_counter changes seen
  std::uint64_t unsupported_frame = 0;  ///< odometry refused: velocity frame not NED / body FRD
  std::uint64_t rate_accepted = 0;
  std::uint64_t rate_rejected = 0;  ///< angular velocity non-finite, out of range or repeated
  std::uint64_t rate_missing = 0;   ///< attitude published without a rate close in time
};

/// What imu_ingest publishes for an accepted sample (model frames, CLOCK_MONOTONIC ns).
struct Px4AttitudeOut {
  Verdict verdict = Verdict::kAccepted;
  AttitudeSample sample;  ///< q_wb, rate_b (zero when !rate_available), t_sample_ns
  bool rate_available = false;
  std::uint64_t rate_t_sample_ns = 0;
  std::uint64_t published_ns = 0;  ///< PX4's publish time, mapped
};

struct Px4VelocityOut {
  Verdict verdict = Verdict::kAccepted;
  bool unsupported_frame = false;  ///< refused before validation (counted in Px4IngestCounters)
  VelocitySample sample;
  std::uint64_t published_ns = 0;
};

class Px4Ingest {
 public:
  /// @throws std::invalid_argument if either parameter set is invalid.
  Px4Ingest(const IngestParams& params, const Px4ClockParams& clock);

  Px4AttitudeOut on_attitude(const Px4Attitude& in, std::uint64_t now_ns) noexcept;
  void on_angular_velocity(const Px4AngularVelocity& in, std::uint64_t now_ns) noexcept;
  Px4VelocityOut on_odometry(const Px4Odometry& in, std::uint64_t now_ns) noexcept;

  const SensorValidator& validator() const noexcept { return validator_; }
  const Px4ClockMapper& clock() const noexcept { return clock_; }
  const Px4IngestCounters& counters() const noexcept { return counters_; }

 private:
  std::uint64_t map(std::uint64_t px4_us) const noexcept { return clock_.to_local_ns(px4_us); }

  SensorValidator validator_;
  Px4ClockMapper clock_;
  Px4IngestCounters counters_{};
  bool have_quat_counter_ = false;
  std::uint8_t quat_counter_ = 0;
  bool have_odom_counter_ = false;
  std::uint8_t odom_counter_ = 0;
  bool have_rate_ = false;
  std::uint64_t rate_px4_us_ = 0;
  std::uint64_t rate_jumps_seen_ = 0;  ///< clock jumps when the rate was kept (a jump re-allows)
  std::uint64_t rate_t_ns_ = 0;
  Eigen::Vector3d rate_b_ = Eigen::Vector3d::Zero();
};

}  // namespace pendant::ingest
