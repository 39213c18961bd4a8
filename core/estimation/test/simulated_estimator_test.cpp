// The EKF fed by simulated sensors inside a closed loop: the estimate tracks the truth and a
// damping law acting on the estimate (instead of the truth) still removes the oscillation energy.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include "pendant/estimation/simulated_estimator.hpp"
#include "pendant/testing/allocation_guard.hpp"

namespace pendant::estimation {
namespace {

constexpr double kControl = 0.002, kPhysics = 0.001;

Vector10d paper_initial_state() {
  Vector10d x = Vector10d::Zero();
  x.head<5>() << 0.15, 0.2, 0.2, 0.0, 0.0;  // paper, section V-A
  return x;
}

/// Joint damping tau = -d qdot realised by a 6D body wrench: u = J (J^T J)^-1 tau, so J^T u = tau.
Vector6d damping_wrench(const model::PendulumModel& m, const Vector10d& x, double d) {
  const Eigen::Matrix<double, 6, 5> j = m.body_jacobian<double>(Vector5d(x.head<5>()));
  const Vector5d tau = -d * x.tail<5>();
  return j * (j.transpose() * j).ldlt().solve(tau);
}

struct LoopResult {
  double final_energy_j;
  double initial_energy_j;
  Vector10d rms;
};

LoopResult run_loop(double duration_s, double damping) {
  const model::PendulumModel m(model::PendulumParams{});
  SimulatedEstimator est(m, EkfParams{}, sensors::SensorParams{}, 3);
  Vector10d x = paper_initial_state();
  const double rest = m.potential_energy(Vector5d::Zero());
  const double e0 = m.energy(x) - rest;
  double t = 0.0;
  const long steps = std::lround(duration_s / kControl);
  for (long k = 0; k < steps; ++k) {
    const Vector10d& x_hat = est.estimate(t);
    if (t >= 0.5) est.record_error(x);  // after the initial transient
    const Vector6d u = damping > 0.0 ? damping_wrench(m, x_hat, damping) : Vector6d::Zero();
    est.apply_wrench(u);
    for (int j = 0; j < 2; ++j) {
      x = m.rk4_step(x, u, kPhysics);
      t += kPhysics;
      est.observe(t, x);
    }
  }
  return {m.energy(x) - rest, e0, est.rms_error()};
}

TEST(SimulatedEstimator, TracksTheFreeOscillation) {
#ifdef __OPTIMIZE__
  const LoopResult r = run_loop(3.0, 0.0);
#else
  const LoopResult r = run_loop(1.5, 0.0);    // unoptimised build: shorter
#endif
  // Requirement: joint angles within 5 mrad RMS, rates within 0.05 rad/s RMS after 0.5 s.
  EXPECT_LT(r.rms.head<5>().maxCoeff(), 0.005) << r.rms.transpose();
  EXPECT_LT(r.rms.tail<5>().maxCoeff(), 0.05) << r.rms.transpose();
  // Free oscillation: energy conserved by the plant (the estimator does not act).
  EXPECT_NEAR(r.final_energy_j, r.initial_energy_j, 1e-3 * r.initial_energy_j);
}

TEST(SimulatedEstimator, DampingOnTheEstimateRemovesTheOscillation) {
  // d = 6 N m s/rad: the slow mode (M11 ~ m (L1 + L2)^2 = 9.1 kg m^2) loses energy as
  // exp(-d t / M11), ~1e-3 after 10 s with the true state; allow 2 % with the estimate.
#ifdef __OPTIMIZE__
  const double duration = 10.0, bound = 0.02;
#else
  const double duration = 4.0, bound = 0.15;  // unoptimised build: shorter (exp(-2.6) = 7 %)
#endif
  const LoopResult r = run_loop(duration, 6.0);
  EXPECT_LT(r.final_energy_j, bound * r.initial_energy_j)
      << r.final_energy_j << " of " << r.initial_energy_j;
}

TEST(SimulatedEstimator, StepsDoNotAllocate) {
  const model::PendulumModel m(model::PendulumParams{});
  SimulatedEstimator est(m, EkfParams{}, sensors::SensorParams{}, 3);
  Vector10d x = paper_initial_state();
  est.observe(0.001, x);
  est.observe(0.002, x);
  testing::AllocationGuard guard;
  for (int k = 3; k < 20; ++k) {
    est.observe(0.001 * k, x);
    est.estimate(0.001 * k);
    est.apply_wrench(Vector6d::Zero());
    est.record_error(x);
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_TRUE(est.ekf().initialized());
}

}  // namespace
}  // namespace pendant::estimation
