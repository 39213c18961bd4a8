// The sampled, delayed loop (delay.hpp) against closed forms: the scalar loop x' = -k x(t - tau)
// (stable iff k tau < pi/2; sampled and held, the roots of z^{d+1}(z - 1) + k (T - f) z + k f), a
// double integrator under PD (delay margin = phase margin / crossover frequency), and a first-order
// actuator lag in the loop (k / (s (lambda s + 1))).
// GCC 12 at -O3 reports false null dereferences inside Eigen's dynamic storage (as in lqr.cpp).
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include "pendant/control/delay.hpp"

#include <gtest/gtest.h>
#include <unsupported/Eigen/Polynomials>

#include <cmath>
#include <numbers>

namespace pendant::control {
namespace {

Eigen::MatrixXd scalar(double v) {
  return Eigen::MatrixXd::Constant(1, 1, v);
}

// Largest root modulus of z^{d+1}(z - 1) + k (T - f) z + k f (coefficients low to high).
double scalar_root_radius(double k, double T, double tau) {
  const long d = static_cast<long>(std::floor(tau / T + 1e-9));
  const double f = std::max(0.0, tau - static_cast<double>(d) * T);
  Eigen::VectorXd c = Eigen::VectorXd::Zero(d + 3);
  c(0) = k * f;
  c(1) += k * (T - f);
  c(d + 1) += -1.0;
  c(d + 2) += 1.0;
  Eigen::PolynomialSolver<double, Eigen::Dynamic> solver;
  solver.compute(c);
  return solver.roots().cwiseAbs().maxCoeff();
}

TEST(DelayedLoop, ScalarMatchesTheCharacteristicPolynomial) {
  const double T = 0.002;
  SampledLoop loop;
  loop.period_s = T;
  for (const double k : {5.0, 40.0, 120.0}) {
    for (const double tau : {0.0, 0.0005, 0.002, 0.0033, 0.007, 0.0125, 0.02}) {
      const double rho = delayed_spectral_radius(scalar(0.0), scalar(1.0), scalar(k), tau, loop);
      EXPECT_NEAR(rho, scalar_root_radius(k, T, tau), 1e-9) << "k " << k << " tau " << tau;
    }
  }
}

// As T -> 0 the sampled loop tends to x' = -k x(t - tau): stable iff k tau < pi / 2.
TEST(DelayedLoop, ScalarContinuousLimitIsPiOverTwo) {
  SampledLoop loop;
  loop.period_s = 1e-4;
  const double k = 100.0;
  const double limit = std::numbers::pi / 2.0 / k;  // 15.7 ms
  EXPECT_LT(delayed_spectral_radius(scalar(0.0), scalar(1.0), scalar(k), 0.97 * limit, loop), 1.0);
  EXPECT_GT(delayed_spectral_radius(scalar(0.0), scalar(1.0), scalar(k), 1.03 * limit, loop), 1.0);
  // The zero-order hold adds about T / 2 of delay: the sampled margin is limit - T/2 to a step.
  const auto rep = linear_delay_margin(scalar(0.0), scalar(1.0), scalar(k), loop, 0.018, 2e-4);
  EXPECT_NEAR(rep.margin_s, limit - loop.period_s / 2.0, 2e-4);
  EXPECT_GT(rep.worst_spectral_radius, 1.0);
  EXPECT_NEAR(rep.worst_delay_s, 0.018, 1e-12);
}

// x'' = u, u = -kp x - kd x': L(s) = (kd s + kp) / s^2, crossover w^4 = kd^2 w^2 + kp^2, phase
// margin atan(kd w / kp), delay margin PM / w (less T / 2 for the hold).
TEST(DelayedLoop, DoubleIntegratorUnderPdPhaseMargin) {
  const double kp = 10000.0, kd = 80.0;  // crossover 117 rad/s, margin 6.4 ms
  const double w2 = (kd * kd + std::sqrt(std::pow(kd, 4) + 4.0 * kp * kp)) / 2.0;
  const double w = std::sqrt(w2);
  const double pm = std::atan(kd * w / kp);
  const double margin = pm / w;
  Eigen::MatrixXd a(2, 2), b(2, 1), k(1, 2);
  a << 0, 1, 0, 0;
  b << 0, 1;
  k << kp, kd;
  SampledLoop loop;
  loop.period_s = 1e-4;
  const auto rep = linear_delay_margin(a, b, k, loop, 0.008, 1e-4);
  EXPECT_NEAR(rep.margin_s, margin - loop.period_s / 2.0, 1.5e-4) << "closed form " << margin;
  EXPECT_LT(rep.spectral_radius.front(), 1.0);
}

// x' = w, lambda w' = u(t - tau) - w, u = -k x: L(s) = k e^{-s tau} / (s (lambda s + 1)),
// crossover k = w sqrt(1 + lambda^2 w^2), phase margin pi/2 - atan(lambda w).
TEST(DelayedLoop, ActuatorLagPhaseMargin) {
  const double k = 200.0, lambda = 0.003;  // crossover 177 rad/s, margin 6.1 ms
  // w^2 (1 + lambda^2 w^2) = k^2.
  const double w2 =
      (-1.0 + std::sqrt(1.0 + 4.0 * lambda * lambda * k * k)) / (2.0 * lambda * lambda);
  const double w = std::sqrt(w2);
  const double margin = (std::numbers::pi / 2.0 - std::atan(lambda * w)) / w;
  SampledLoop loop;
  loop.period_s = 1e-4;
  loop.actuator_time_constant_s = lambda;
  const auto rep = linear_delay_margin(scalar(0.0), scalar(1.0), scalar(k), loop, 0.008, 1e-4);
  EXPECT_NEAR(rep.margin_s, margin - loop.period_s / 2.0, 1.5e-4) << "closed form " << margin;
}

TEST(DelayedLoop, RejectsBadArguments) {
  SampledLoop loop;
  EXPECT_THROW(delayed_closed_loop(scalar(0.0), scalar(1.0), scalar(1.0), -0.001, loop),
               std::invalid_argument);
  loop.period_s = 0.0;
  EXPECT_THROW(delayed_closed_loop(scalar(0.0), scalar(1.0), scalar(1.0), 0.0, loop),
               std::invalid_argument);
  loop.period_s = 0.002;
  EXPECT_THROW(
      delayed_closed_loop(scalar(0.0), Eigen::MatrixXd::Ones(2, 1), scalar(1.0), 0.0, loop),
      std::invalid_argument);
}

}  // namespace
}  // namespace pendant::control
