// The EKF fed by the seeded sensor simulator: what a simulated closed loop (pendant-offline
// --estimator ekf, tests) needs to make its controller act on an estimate instead of the truth.
// Pure, no allocation per step.
//
//   estimation::SimulatedEstimator est(model, ekf_params, sensor_params, /*seed=*/1);
//   for each control instant t_k:
//     const Vector10d& x_hat = est.estimate(t_k);          // predicts to t_k
//     est.record_error(x_true);                            // for estimation_rms
//     u = controller.step(x_hat, t_k);  u_applied = allocate(u);
//     est.apply_wrench(u_applied);                         // the wrench the plant receives from
//     t_k for each physics step to t_{k+1}: x_true = rk4(x_true, u_applied, dt); est.observe(t,
//     x_true);
//   est.rms_error()                                        // per-state RMS of x_true - x_hat
//
// The sensors sample the true state at the instants observe() is called (so a 1 ms plant gives
// samples on a 1 ms grid; jitter moves them between grid points). The filter initialises itself
// from the first orientation sample; until then estimate() is the hanging rest state x = 0.
#pragma once

#include <cstdint>

#include "pendant/estimation/ekf.hpp"
#include "pendant/sensors/sensor_simulator.hpp"

namespace pendant::estimation {

class SimulatedEstimator {
 public:
  /// @throws std::invalid_argument for invalid EKF or sensor parameters.
  SimulatedEstimator(const model::PendulumModel& model, const EkfParams& ekf_params,
                     const sensors::SensorParams& sensor_params, std::uint64_t seed);

  /// The true state at t_s (non-decreasing): samples the sensors and applies what they publish.
  void observe(double t_s, const Vector10d& x_true) noexcept;
  /// The estimate at the control instant t_s (predicted to t_s with the held wrench).
  const Vector10d& estimate(double t_s) noexcept;
  /// The body wrench acting on the plant from the current instant on.
  void apply_wrench(const Vector6d& u_body_wrench) noexcept;
  /// Accumulates x_true - estimate() (angles wrapped) for rms_error().
  void record_error(const Vector10d& x_true) noexcept;
  /// Root mean square of the recorded errors, per state (rad, rad/s); zero before any record.
  Vector10d rms_error() const noexcept;

  const Ekf& ekf() const noexcept { return ekf_; }
  sensors::SensorSimulator& sensors() noexcept { return sensors_; }

 private:
  Ekf ekf_;
  sensors::SensorSimulator sensors_;
  Vector10d estimate_ = Vector10d::Zero();
  Vector6d u_ = Vector6d::Zero();
  Vector10d error_sq_sum_ = Vector10d::Zero();
  std::uint64_t error_count_ = 0;
};

}  // namespace pendant::estimation
