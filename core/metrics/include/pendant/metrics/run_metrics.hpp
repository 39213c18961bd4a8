// The figures of merit of one closed-loop run, as the paper and summary.json define them,
// accumulated sample by sample (pure; used by plant_sim and pendant-offline alike):
//   settling_time_s  time of the first sample after which every |q_i| stays below the threshold
//                    (0.01 rad) to the end of the run; none if the last sample is unsettled
//   max_abs_q_rad    max over the run of |q_i|, per joint
//   iae_q            integral of |q_i| dt (rad s), rectangle rule with each sample's dt
//   energy_hat       the paper's E-hat = sum over samples of sum_i F_i * pwm_i * dt, with
//                    pwm_i the normalised throttle sqrt(F_i / F_max) (core/motor)
//   unreachable_fraction       samples whose commanded wrench the thrust box could not produce
//   rotor_saturation_fraction  rotor-samples at F_max
//   peak_thrust_n    largest single-rotor thrust
// add() is noexcept and does not allocate.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <optional>

#include "pendant/model/pendulum.hpp"

namespace pendant::metrics {

struct RunSummary {
  std::optional<double> settling_time_s;
  model::Vector5d max_abs_q_rad = model::Vector5d::Zero();
  model::Vector5d iae_q = model::Vector5d::Zero();
  double energy_hat = 0.0;
  double unreachable_fraction = 0.0;
  double rotor_saturation_fraction = 0.0;
  double peak_thrust_n = 0.0;
  std::uint64_t samples = 0;
  double duration_s = 0.0;
};

class RunMetrics {
 public:
  explicit RunMetrics(double settle_threshold_rad = 0.01) noexcept
      : threshold_(settle_threshold_rad) {}

  /// One sample at t_s held for dt_s: joint angles q, rotor thrusts (N, first `rotors` entries),
  /// the per-rotor bound, and whether the commanded wrench was reachable.
  void add(double t_s, double dt_s, const model::Vector5d& q,
           const Eigen::Ref<const Eigen::VectorXd>& thrust_n, double max_thrust_n,
           bool reachable) noexcept;

  RunSummary summary() const noexcept;

  /// E-hat accumulated so far (the running value of summary().energy_hat).
  double energy_hat() const noexcept { return s_.energy_hat; }

 private:
  double threshold_;
  RunSummary s_{};
  std::uint64_t unreachable_ = 0;
  std::uint64_t saturated_rotor_samples_ = 0;
  std::uint64_t rotor_samples_ = 0;
  bool settled_ = false;  ///< every |q_i| below the threshold since settle_time_
  double settle_time_ = 0.0;
  double first_t_ = 0.0;
};

}  // namespace pendant::metrics
