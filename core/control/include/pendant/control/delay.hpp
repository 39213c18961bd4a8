// The sampled, delayed loop in discrete time: exact analysis of a static state feedback
// u_k = -K x_k computed every T, held (zero-order hold), reaching the plant tau later and,
// optionally, through a first-order actuator lag w' = (u_held(t - tau) - w) / lambda.
//
// With tau = d T + f (d whole periods, 0 <= f < T) the plant sees u_{k-d-1} on [t_k, t_k + f) and
// u_{k-d} on [t_k + f, t_{k+1}), so with xa = [x; w] (xa = x without a lag):
//   xa_{k+1} = Phi xa_k + Gamma_0 u_{k-d} + Gamma_1 u_{k-d-1},
//   Phi = e^{Aa T},  Gamma_0 = int_0^{T-f} e^{Aa s} ds Ba,  Gamma_1 = e^{Aa (T-f)} int_0^f e^{Aa s}
//   ds Ba,
// exactly (matrix exponentials of [Aa, Ba; 0, 0]). The closed loop acts on
// z_k = [xa_k; u_{k-1}; ...; u_{k-d-1}]; it is asymptotically stable iff its spectral radius is
// < 1. For x' = u, u = -k x this is z^{d+1} (z - 1) + k (T - f) z + k f = 0, whose stability limit
// tends to k tau = pi / 2 as T -> 0 (tested).
//
// Configuration-time code: allocates, may throw.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace pendant::control {

struct SampledLoop {
  double period_s = 0.002;                ///< T, the controller's period (500 Hz)
  double actuator_time_constant_s = 0.0;  ///< lambda, first-order actuator lag (0: none)
};

/// Phi_cl of the delayed closed loop on z = [x; w; u_{k-1}; ...; u_{k-d-1}] (A n x n, B n x m, K m
/// x n).
/// @throws std::invalid_argument on inconsistent sizes, a non-positive period, a negative delay or
///         lag.
Eigen::MatrixXd delayed_closed_loop(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                    const Eigen::MatrixXd& K, double delay_s,
                                    const SampledLoop& loop);

/// max |eig(delayed_closed_loop(...))|; < 1 iff the delayed loop is asymptotically stable.
double delayed_spectral_radius(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                               const Eigen::MatrixXd& K, double delay_s, const SampledLoop& loop);

/// Decay rate of the slowest mode, 1/s: -ln(spectral radius) / T (negative when unstable).
double decay_rate_per_s(double spectral_radius, double period_s) noexcept;

struct DelayMarginReport {
  std::vector<double> delays_s;         ///< the grid 0, step, 2 step, ... <= max_delay_s
  std::vector<double> spectral_radius;  ///< at each delay of the grid
  /// Largest grid delay up to which every grid delay is stable; -1 if unstable without delay.
  double margin_s = -1.0;
  double worst_spectral_radius = 0.0;  ///< max over the grid
  double worst_delay_s = 0.0;          ///< where it is reached
};

/// The linear delay margin on a grid (stable for every grid delay up to margin_s).
/// @throws std::invalid_argument as delayed_closed_loop, or for a non-positive step.
DelayMarginReport linear_delay_margin(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                      const Eigen::MatrixXd& K, const SampledLoop& loop,
                                      double max_delay_s, double step_s);

}  // namespace pendant::control
