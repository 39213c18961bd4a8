#include "pendant/control/delay.hpp"

// See lqr.cpp: GCC 12 at -O3 reports false null dereferences inside Eigen's dynamic storage.
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <unsupported/Eigen/MatrixFunctions>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <stdexcept>
#include <string>

namespace pendant::control {
namespace {

// [e^{A h}, int_0^h e^{A s} ds B] from the exponential of [A, B; 0, 0] h.
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> zoh(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                                double h) {
  const auto n = a.rows();
  const auto m = b.cols();
  if (h <= 0.0) return {Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Zero(n, m)};
  Eigen::MatrixXd big = Eigen::MatrixXd::Zero(n + m, n + m);
  big.topLeftCorner(n, n) = a * h;
  big.topRightCorner(n, m) = b * h;
  const Eigen::MatrixXd e = big.exp();
  return {e.topLeftCorner(n, n), e.topRightCorner(n, m)};
}

}  // namespace

Eigen::MatrixXd delayed_closed_loop(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                    const Eigen::MatrixXd& K, double delay_s,
                                    const SampledLoop& loop) {
  const auto n = A.rows();
  const auto m = B.cols();
  if (A.cols() != n || B.rows() != n || K.rows() != m || K.cols() != n || n == 0 || m == 0)
    throw std::invalid_argument("delayed_closed_loop: sizes of A (n x n), B (n x m), K (m x n)");
  const double T = loop.period_s;
  if (!(T > 0.0) || !std::isfinite(T))
    throw std::invalid_argument("delayed_closed_loop: period_s: " + std::to_string(T) +
                                ": must be > 0");
  if (!(delay_s >= 0.0) || !std::isfinite(delay_s))
    throw std::invalid_argument("delayed_closed_loop: delay_s: " + std::to_string(delay_s) +
                                ": must be finite and >= 0");
  const double lag = loop.actuator_time_constant_s;
  if (!(lag >= 0.0) || !std::isfinite(lag))
    throw std::invalid_argument("delayed_closed_loop: actuator_time_constant_s: " +
                                std::to_string(lag) + ": must be finite and >= 0");

  // The plant seen by the held command: with a lag, xa = [x; w].
  Eigen::MatrixXd aa = A, ba = B;
  if (lag > 0.0) {
    aa = Eigen::MatrixXd::Zero(n + m, n + m);
    aa.topLeftCorner(n, n) = A;
    aa.topRightCorner(n, m) = B;
    aa.bottomRightCorner(m, m) = -Eigen::MatrixXd::Identity(m, m) / lag;
    ba = Eigen::MatrixXd::Zero(n + m, m);
    ba.bottomRows(m) = Eigen::MatrixXd::Identity(m, m) / lag;
  }
  const auto na = aa.rows();
  // tau = d T + f; a delay within 1e-12 s of a whole period counts as that period.
  long d = static_cast<long>(std::floor(delay_s / T + 1e-9));
  double f = delay_s - static_cast<double>(d) * T;
  if (f < 1e-12 * T) f = 0.0;
  const auto [phi_rest, gamma0] = zoh(aa, ba, T - f);
  const auto [phi_f, int_f] = zoh(aa, ba, f);
  const Eigen::MatrixXd phi = phi_rest * phi_f;
  const Eigen::MatrixXd gamma1 = phi_rest * int_f;

  const long slots = d + 1;  // u_{k-1} .. u_{k-d-1}
  const auto nz = na + m * slots;
  Eigen::MatrixXd cl = Eigen::MatrixXd::Zero(nz, nz);
  // u_k = -K x_k = -K C xa_k.
  Eigen::MatrixXd kc = Eigen::MatrixXd::Zero(m, na);
  kc.leftCols(n) = K;
  auto slot = [&](long j) { return na + m * (j - 1); };  // column of u_{k-j}
  cl.topLeftCorner(na, na) = phi;
  if (d == 0) {
    cl.topLeftCorner(na, na) -= gamma0 * kc;
  } else {
    cl.block(0, slot(d), na, m) += gamma0;
  }
  cl.block(0, slot(d + 1), na, m) += gamma1;
  // Shift register: new u_{k} (slot 1) = -K C xa_k, slot j <- slot j-1.
  cl.block(slot(1), 0, m, na) = -kc;
  for (long j = 2; j <= slots; ++j) cl.block(slot(j), slot(j - 1), m, m).setIdentity();
  return cl;
}

double delayed_spectral_radius(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                               const Eigen::MatrixXd& K, double delay_s, const SampledLoop& loop) {
  const Eigen::MatrixXd cl = delayed_closed_loop(A, B, K, delay_s, loop);
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(cl, false);
  return eig.eigenvalues().cwiseAbs().maxCoeff();
}

double decay_rate_per_s(double spectral_radius, double period_s) noexcept {
  if (!(spectral_radius > 0.0)) return std::numeric_limits<double>::infinity();
  return -std::log(spectral_radius) / period_s;
}

DelayMarginReport linear_delay_margin(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                      const Eigen::MatrixXd& K, const SampledLoop& loop,
                                      double max_delay_s, double step_s) {
  if (!(step_s > 0.0) || !(max_delay_s >= 0.0))
    throw std::invalid_argument("linear_delay_margin: step_s must be > 0 and max_delay_s >= 0");
  DelayMarginReport rep;
  const long count = static_cast<long>(std::floor(max_delay_s / step_s + 1e-9));
  bool stable_so_far = true;
  for (long i = 0; i <= count; ++i) {
    const double tau = static_cast<double>(i) * step_s;
    const double rho = delayed_spectral_radius(A, B, K, tau, loop);
    rep.delays_s.push_back(tau);
    rep.spectral_radius.push_back(rho);
    if (rho > rep.worst_spectral_radius) {
      rep.worst_spectral_radius = rho;
      rep.worst_delay_s = tau;
    }
    if (stable_so_far && rho < 1.0) {
      rep.margin_s = tau;
    } else {
      stable_so_far = false;
    }
  }
  return rep;
}

}  // namespace pendant::control
