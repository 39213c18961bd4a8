// Validation of the flight controller's sensor samples before they reach the estimator.
//
// Each sample is checked in this order, and the first failure decides its verdict (and counter):
//   1. every number finite                                   -> kNonFinite
//   2. quaternion norm within tolerance of 1 (then normalised) -> kNotUnitQuaternion
//   3. values in range (angular rate, speed)                  -> kOutOfRange
//   4. sample time strictly after the last accepted one of that sensor
//      (equal time or sequence number: kDuplicate; earlier: kTimeWentBackwards)
//   5. not older than the sensor's staleness limit when it arrives, and not from the future
//                                                              -> kStale / kFromFuture
// A rejected sample changes nothing but its counter. Availability (the paper's lambda_i) is true
// for a sensor whose last accepted sample is younger than its staleness limit.
//
// Pure and allocation-free: times are passed in (ns, CLOCK_MONOTONIC).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <string_view>

namespace pendant::ingest {

enum class Sensor : std::uint8_t { kAttitude = 0, kVelocity = 1 };
inline constexpr int kNumSensors = 2;

enum class Verdict : std::uint8_t {
  kAccepted = 0,
  kNonFinite,
  kNotUnitQuaternion,
  kOutOfRange,
  kDuplicate,
  kTimeWentBackwards,
  kStale,
  kFromFuture,
};
inline constexpr int kNumVerdicts = 8;
std::string_view to_string(Verdict v) noexcept;

/// Attitude sample in the model's frames (see frames.hpp for the conversion from the FC's).
struct AttitudeSample {
  std::uint64_t t_sample_ns = 0;
  std::uint32_t seq = 0;
  Eigen::Quaterniond q_wb = Eigen::Quaterniond::Identity();  ///< body -> world
  Eigen::Vector3d rate_b = Eigen::Vector3d::Zero();          ///< angular rate in B, rad/s
};

/// Translational velocity of the platform centre of mass, in W, m/s.
struct VelocitySample {
  std::uint64_t t_sample_ns = 0;
  std::uint32_t seq = 0;
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
};

struct IngestParams {
  double max_rate_radps = 35.0;  ///< |w| above this is a sensor fault (a gyro's range ~2000 deg/s)
  double max_speed_mps = 20.0;   ///< |v| above this is a fault (the platform hangs on cables)
  double quaternion_norm_tolerance = 0.01;        ///< accepted | |q| - 1 |
  std::uint64_t attitude_stale_ns = 20'000'000;   ///< 10 periods at 500 Hz
  std::uint64_t velocity_stale_ns = 100'000'000;  ///< 10 periods at 100 Hz
  std::uint64_t max_future_ns = 5'000'000;  ///< clock skew tolerated, sample time ahead of now
};

/// Returns "" when valid, else "field: value: reason".
std::string validate(const IngestParams& p);

struct SensorCounters {
  std::array<std::uint64_t, kNumVerdicts> by_verdict{};  ///< indexed by Verdict
  std::uint64_t accepted() const noexcept { return by_verdict[0]; }
  std::uint64_t rejected() const noexcept;
};

class SensorValidator {
 public:
  explicit SensorValidator(const IngestParams& params) noexcept : params_(params) {}

  /// Checks and (on acceptance) normalises the quaternion in place.
  Verdict check(AttitudeSample& sample, std::uint64_t now_ns) noexcept;
  Verdict check(const VelocitySample& sample, std::uint64_t now_ns) noexcept;

  /// lambda_i: the sensor's last accepted sample is younger than its staleness limit at now_ns.
  bool available(Sensor s, std::uint64_t now_ns) const noexcept;
  /// Sample time of the last accepted sample (0 before the first).
  std::uint64_t last_sample_ns(Sensor s) const noexcept { return last_[index(s)].t_sample_ns; }
  const SensorCounters& counters(Sensor s) const noexcept { return counters_[index(s)]; }
  const IngestParams& params() const noexcept { return params_; }

 private:
  struct Last {
    bool valid = false;
    std::uint64_t t_sample_ns = 0;
    std::uint32_t seq = 0;
  };
  static constexpr std::size_t index(Sensor s) noexcept { return static_cast<std::size_t>(s); }
  Verdict check_timing(Sensor s, std::uint64_t t_sample_ns, std::uint32_t seq,
                       std::uint64_t now_ns) const noexcept;
  Verdict record(Sensor s, Verdict v, std::uint64_t t_sample_ns, std::uint32_t seq) noexcept;
  std::uint64_t stale_limit(Sensor s) const noexcept;

  IngestParams params_;
  std::array<Last, kNumSensors> last_{};
  std::array<SensorCounters, kNumSensors> counters_{};
};

}  // namespace pendant::ingest
