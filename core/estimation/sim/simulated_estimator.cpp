#include "pendant/estimation/simulated_estimator.hpp"

#include <cmath>
#include <numbers>

namespace pendant::estimation {

SimulatedEstimator::SimulatedEstimator(const model::PendulumModel& model,
                                       const EkfParams& ekf_params,
                                       const sensors::SensorParams& sensor_params,
                                       std::uint64_t seed)
    : ekf_(model, ekf_params), sensors_(model, sensor_params, seed) {}

void SimulatedEstimator::observe(double t_s, const Vector10d& x_true) noexcept {
  const sensors::SensorOutput out = sensors_.sample(t_s, x_true);
  if (out.orientation) {
    if (!ekf_.initialized()) {
      ekf_.initialize_from_orientation(out.orientation->t_s, out.orientation->q_world_body);
      ekf_.hold_input(u_);
    } else {
      ekf_.update_orientation(out.orientation->t_s, out.orientation->q_world_body);
    }
  }
  if (out.velocity && ekf_.initialized()) {
    ekf_.update_velocity(out.velocity->t_s, out.velocity->v_world_mps);
  }
  if (out.angular_rate && ekf_.initialized()) {
    ekf_.update_angular_rate(out.angular_rate->t_s, out.angular_rate->w_body_radps);
  }
}

const Vector10d& SimulatedEstimator::estimate(double t_s) noexcept {
  if (ekf_.initialized()) {
    ekf_.predict_to(t_s, u_);
    estimate_ = ekf_.state();
  }
  return estimate_;
}

void SimulatedEstimator::apply_wrench(const Vector6d& u_body_wrench) noexcept {
  if (!u_body_wrench.allFinite()) return;  // the EKF would reject it too; keep the last one
  u_ = u_body_wrench;
  if (ekf_.initialized()) ekf_.hold_input(u_);
}

void SimulatedEstimator::record_error(const Vector10d& x_true) noexcept {
  Vector10d e = x_true - estimate_;
  for (int i = 0; i < 5; ++i) e(i) = std::remainder(e(i), 2.0 * std::numbers::pi);
  error_sq_sum_ += e.cwiseProduct(e);
  ++error_count_;
}

Vector10d SimulatedEstimator::rms_error() const noexcept {
  if (error_count_ == 0) return Vector10d::Zero();
  return (error_sq_sum_ / static_cast<double>(error_count_)).cwiseSqrt();
}

}  // namespace pendant::estimation
