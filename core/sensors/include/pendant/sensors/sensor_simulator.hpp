// Seeded, noisy, multi-rate simulator of the platform's onboard sensors (pure: time is passed in,
// no clock, no I/O). Used by the EKF tests, by `pendant-offline --estimator ekf` and by plant_sim.
//
// Timing model: sample k of a sensor with rate r is taken at t_k = k / r + j_k, with the jitter
// j_k ~ U[0, jitter_s) (a sensor publishes late, never early). `sample(t, x)` emits a sample when
// t >= t_k, stamped t: the true state x passed in is the state at that instant, so the stamp is
// the real sampling time. Step the truth to `next_sample_time_s()` for exact jittered instants; a
// caller stepping on a coarse grid gets its samples on that grid (and a sample overtaken by the
// next one before the caller looked is counted as missed, like a lost message).
// Dropouts: each sample is independently lost with `dropout_probability`; `set_enabled` stops a
// sensor altogether (as when a topic stops arriving).
//
//   sensors::SensorSimulator sim(model, sensors::SensorParams{}, /*seed=*/42);
//   const sensors::SensorOutput out = sim.sample(t, x_true);
//   if (out.orientation) ekf.update_orientation(out.orientation->t_s,
//   out.orientation->q_world_body); if (out.velocity) ekf.update_velocity(out.velocity->t_s,
//   out.velocity->v_world_mps);
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <string>

#include "pendant/model/pendulum.hpp"
#include "pendant/sensors/measurement_models.hpp"

namespace pendant::sensors {

enum class Sensor : std::uint8_t { kOrientation = 0, kVelocity = 1, kAngularRate = 2 };
inline constexpr int kNumSensors = 3;

struct SensorParams {
  double orientation_rate_hz = 500.0;      ///< attitude estimate of the FCU
  double velocity_rate_hz = 100.0;         ///< velocity estimate of the FCU
  double angular_rate_rate_hz = 0.0;       ///< gyro; 0 = not published (the paper uses two sensors)
  double orientation_noise_rad = 0.005;    ///< 1 sigma per axis of the body-frame rotation vector
  double velocity_noise_mps = 0.02;        ///< 1 sigma per axis, world frame
  double angular_rate_noise_radps = 0.01;  ///< 1 sigma per axis, body frame
  double jitter_s = 0.0002;          ///< each sample late by U[0, jitter_s); < smallest period
  double dropout_probability = 0.0;  ///< each sample independently lost, in [0, 1)
};

/// Empty when valid, else "field: value: reason" for the first problem.
std::string validate(const SensorParams& params);

struct OrientationSample {
  double t_s;
  Eigen::Quaterniond q_world_body;  ///< R_WB, unit, w >= 0
};
struct VelocitySample {
  double t_s;
  Vector3d v_world_mps;  ///< centre of mass velocity in W
};
struct AngularRateSample {
  double t_s;
  Vector3d w_body_radps;  ///< angular velocity in B
};
/// The samples that fell due at one call; absent = the sensor did not publish (lambda_i = 0).
struct SensorOutput {
  std::optional<OrientationSample> orientation;
  std::optional<VelocitySample> velocity;
  std::optional<AngularRateSample> angular_rate;
};

struct SensorCounters {
  std::array<std::uint64_t, kNumSensors> published{};  ///< per Sensor
  std::array<std::uint64_t, kNumSensors> dropped{};    ///< lost to dropout_probability
  std::array<std::uint64_t, kNumSensors> missed{};     ///< overtaken before the caller looked
};

class SensorSimulator {
 public:
  /// @throws std::invalid_argument if validate(params) reports a problem.
  SensorSimulator(const model::PendulumModel& model, const SensorParams& params,
                  std::uint64_t seed);

  /// Samples due at t_s (>= the previous call's t_s), from the true state at t_s. No allocation.
  SensorOutput sample(double t_s, const Vector10d& x_true) noexcept;
  /// Earliest instant a pending sample of an enabled sensor falls due (+inf if none is enabled).
  double next_sample_time_s() const noexcept;
  /// Stops (false) or restarts (true) a sensor; a restarted sensor resumes on its grid.
  void set_enabled(Sensor sensor, bool enabled) noexcept;
  bool enabled(Sensor sensor) const noexcept { return enabled_[index(sensor)]; }

  const SensorParams& params() const noexcept { return params_; }
  const SensorCounters& counters() const noexcept { return counters_; }

 private:
  static constexpr std::size_t index(Sensor s) noexcept { return static_cast<std::size_t>(s); }
  /// Advances sensor s past t_s; true if a sample (not dropped) is due at t_s.
  bool due(std::size_t s, double t_s) noexcept;
  double draw_jitter() noexcept;

  model::PendulumModel model_;
  SensorParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::array<double, kNumSensors> period_s_{};
  std::array<std::int64_t, kNumSensors> next_index_{};  ///< k of the pending sample
  std::array<double, kNumSensors> next_time_s_{};       ///< its jittered instant t_k
  std::array<bool, kNumSensors> enabled_{};
  double last_call_s_ = 0.0;  ///< t_s of the latest sample() call
  SensorCounters counters_;
};

}  // namespace pendant::sensors
