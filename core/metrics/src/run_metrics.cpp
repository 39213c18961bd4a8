#include "pendant/metrics/run_metrics.hpp"

#include <algorithm>

#include "pendant/motor/motor_model.hpp"

namespace pendant::metrics {

void RunMetrics::add(double t_s, double dt_s, const model::Vector5d& q,
                     const Eigen::Ref<const Eigen::VectorXd>& thrust_n, double max_thrust_n,
                     bool reachable) noexcept {
  if (s_.samples == 0) first_t_ = t_s;
  ++s_.samples;
  s_.duration_s = t_s - first_t_;
  const model::Vector5d a = q.cwiseAbs();
  s_.max_abs_q_rad = s_.max_abs_q_rad.cwiseMax(a);
  s_.iae_q += a * dt_s;
  const bool inside = (a.array() < threshold_).all();
  if (!inside) {
    settled_ = false;
  } else if (!settled_) {
    settled_ = true;
    settle_time_ = t_s;
  }
  double power_like = 0.0;
  for (Eigen::Index i = 0; i < thrust_n.size(); ++i) {
    const double f = thrust_n(i);
    power_like += f * motor::throttle_from_thrust(f, max_thrust_n);
    s_.peak_thrust_n = std::max(s_.peak_thrust_n, f);
    if (f >= max_thrust_n * (1.0 - 1e-9)) ++saturated_rotor_samples_;
    ++rotor_samples_;
  }
  s_.energy_hat += power_like * dt_s;
  if (!reachable) ++unreachable_;
}

RunSummary RunMetrics::summary() const noexcept {
  RunSummary out = s_;
  if (settled_) {
    out.settling_time_s = settle_time_ - first_t_;
  }
  if (s_.samples > 0)
    out.unreachable_fraction = static_cast<double>(unreachable_) / static_cast<double>(s_.samples);
  if (rotor_samples_ > 0) {
    out.rotor_saturation_fraction =
        static_cast<double>(saturated_rotor_samples_) / static_cast<double>(rotor_samples_);
  }
  return out;
}

}  // namespace pendant::metrics
