// The estimator service's per-measurement logic around the EKF (pure: no I/O, no clock; `now` is
// passed in). services/estimator wires it to topics; tools/replay runs the same object on a
// recording, so the two cannot drift apart.
//
// - Filter time: a sample time in CLOCK_MONOTONIC ns, counted from the clock's zero
//   (filter_time_s), never from the first sample a process saw: a replay that starts elsewhere
//   computes every step's dt bit for bit as the live filter did.
// - Initialisation: the first orientation sample starts the filter (initialize_from_orientation);
//   a measurement before it is counted and dropped. A time jump (a gap longer than the EKF's
//   max_prediction_s) resets the filter and the next orientation sample starts it again.
// - Update order within one measurement: orientation, then velocity, each at its own sample time,
//   after predicting with the wrench held (on_input: the last finite achieved wrench taken). The
//   EKF's (re)initialisation holds a zero wrench until the next input, also one taken before it.
// - Triggering rule (one command per control period): the attitude sample is the control clock.
//   on_measurement returns true for every measurement carrying an orientation sample the filter
//   reached (applied, or gated by the NIS test: the state is then the prediction to that sample
//   time, or the initialising sample), and for no other: a measurement of a slower sensor alone
//   (velocity, 100 Hz) is fused at its own sample time and yields nothing; its information reaches
//   the controller with the next attitude sample's estimate. A non-finite state is never output.
// - What an estimate names (for a replay to re-run exactly these): the input held when the
//   orientation sample was reached, the velocity samples reached since the previous estimate (the
//   last kNamedVelocities) with the input held at each, and the count of updates reached since
//   start, so a consumer sees any update the estimates do not name.
#pragma once

#include <Eigen/Geometry>

#include <array>
#include <cstddef>
#include <cstdint>

#include "pendant/estimation/ekf.hpp"

namespace pendant::estimation {

/// The filter's time for a sample time (CLOCK_MONOTONIC ns), s from the clock's zero. A double
/// keeps sub-microsecond resolution for decades of uptime (2^-52 of the value), far inside the
/// EKF's 1 us out-of-order tolerance.
inline double filter_time_s(std::uint64_t t_ns) noexcept {
  return static_cast<double>(t_ns) * 1e-9;
}

/// Velocity samples an estimate names (JointStateEstimate.velocity_timestamp_sample's size).
inline constexpr std::size_t kNamedVelocities = 8;

/// One validated measurement (the Measurement topic's content the filter uses; lambda_i flags).
struct MeasurementSample {
  bool orientation_available = false;
  bool velocity_available = false;
  std::uint64_t orientation_t_ns = 0;                        ///< sample time, ns CLOCK_MONOTONIC
  std::uint64_t velocity_t_ns = 0;                           ///< sample time, ns CLOCK_MONOTONIC
  Eigen::Quaterniond q_wb = Eigen::Quaterniond::Identity();  ///< R_WB (either sign)
  Vector3d v_w = Vector3d::Zero();                           ///< centre-of-mass velocity in W, m/s
};

/// An estimate (the JointStateEstimate topic's content).
struct EstimateOutput {
  Vector10d x = Vector10d::Zero();  ///< [q; qdot], rad, rad/s
  Matrix10d p = Matrix10d::Zero();  ///< covariance of x
  bool healthy = false;             ///< state finite and a velocity sample taken recently
  bool diverged = false;
  std::uint32_t missed_updates = 0;  ///< measurements without any sensor since start
  double nis = 0.0;            ///< of the last orientation update attempted (applied or gated)
  std::uint64_t input_ns = 0;  ///< publish time of the input held at it; 0: none since (re)start
  // The velocity samples reached since the previous estimate: how many, and the last
  // kNamedVelocities of them, oldest first (sample time; publish time of the input held then).
  std::uint32_t velocity_count = 0;
  std::array<std::uint64_t, kNamedVelocities> velocity_t_ns{};
  std::array<std::uint64_t, kNamedVelocities> velocity_input_ns{};
  std::uint64_t updates = 0;  ///< updates reached since start (see the file comment)
};

enum class EstimatorHealth : std::uint8_t {
  kOk,
  kNotInitialised,   ///< waiting for an orientation sample
  kNoMeasurement,    ///< none for kMeasurementMissingNs: the estimate is not updated
  kVelocityMissing,  ///< none for kVelocityMissingNs: q4, q5 and rates from orientation only
};

struct EstimatorCounters {
  std::uint64_t measurements = 0;
  std::uint64_t estimates = 0;  ///< on_measurement calls that returned true
  std::uint64_t gated = 0;      ///< updates refused by the NIS gate
  std::uint64_t rejected = 0;   ///< refused otherwise (non-finite, out of order, numerical)
  std::uint64_t resets = 0;     ///< time jumps that reset the filter
  std::uint64_t missed_updates = 0;
  std::uint64_t non_finite_inputs = 0;  ///< on_input with a non-finite wrench (not held)
};

class EstimatorCore {
 public:
  static constexpr std::uint64_t kVelocityMissingNs = 200'000'000;    // 20 periods at 100 Hz
  static constexpr std::uint64_t kMeasurementMissingNs = 50'000'000;  // 25 periods at 500 Hz

  /// Copies the model. @throws std::invalid_argument if the EKF parameters are invalid.
  EstimatorCore(const model::PendulumModel& model, const EkfParams& params) : ekf_(model, params) {}

  /// Holds the achieved body wrench [F; M] (N, N m) of the motor thrusts sample published at
  /// published_ns for the following updates. A non-finite wrench is counted and not held.
  void on_input(std::uint64_t published_ns, const Vector6d& wrench_b) noexcept;

  /// Applies one measurement taken at now_ns (receive time, ns CLOCK_MONOTONIC). Returns true when
  /// an estimate is due (the triggering rule above); it is then estimate().
  bool on_measurement(const MeasurementSample& m, std::uint64_t now_ns) noexcept;

  /// Starts the filter from a known estimate taken at t_ns (a replay of a recording that began
  /// after the estimator did); hold its input (on_input) after this call. Returns the EKF's verdict
  /// (P0 must be symmetric positive definite).
  EkfStatus seed(std::uint64_t t_ns, const EstimateOutput& e) noexcept;

  /// The last estimate due (valid after on_measurement returned true).
  const EstimateOutput& estimate() const noexcept { return out_; }
  EstimatorHealth health(std::uint64_t now_ns) const noexcept;
  const EstimatorCounters& counters() const noexcept { return counters_; }
  const Ekf& ekf() const noexcept { return ekf_; }

 private:
  void account(EkfStatus s) noexcept;
  void clear_velocities() noexcept;
  bool emit(std::uint64_t now_ns) noexcept;

  Ekf ekf_;
  EstimateOutput out_;
  EstimatorCounters counters_;
  std::uint64_t held_input_ns_ = 0;
  std::uint32_t velocity_count_ = 0;  ///< since the last estimate; named: the last ones
  std::array<std::uint64_t, kNamedVelocities> velocity_t_ns_{};
  std::array<std::uint64_t, kNamedVelocities> velocity_input_ns_{};
  std::uint64_t updates_ = 0;
  std::uint64_t last_measurement_ns_ = 0;
  std::uint64_t last_velocity_ns_ = 0;
};

}  // namespace pendant::estimation
