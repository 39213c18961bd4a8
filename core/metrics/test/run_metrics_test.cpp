#include "pendant/metrics/run_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "pendant/testing/allocation_guard.hpp"

namespace pendant::metrics {
namespace {

TEST(RunMetrics, DecayingOscillationSettlesWhenTheEnvelopeCrossesTheThreshold) {
  // q1 = 0.1 e^{-t} (monotone): |q1| < 0.01 from t = ln(10) on. Sampled at 500 Hz for 5 s.
  RunMetrics m;
  const double dt = 0.002;
  for (int k = 0; k <= 2500; ++k) {
    const double t = k * dt;
    model::Vector5d q = model::Vector5d::Zero();
    q(0) = 0.1 * std::exp(-t);
    m.add(t, dt, q, Eigen::VectorXd::Zero(6), 9.0, true);
  }
  const auto s = m.summary();
  ASSERT_TRUE(s.settling_time_s.has_value());
  EXPECT_NEAR(*s.settling_time_s, std::log(10.0), dt);
  EXPECT_NEAR(s.max_abs_q_rad(0), 0.1, 1e-12);
  // IAE of 0.1 e^{-t} over [0, 5] = 0.1 (1 - e^-5); the rectangle rule errs by O(dt).
  EXPECT_NEAR(s.iae_q(0), 0.1 * (1.0 - std::exp(-5.0)), 0.1 * dt);
  EXPECT_EQ(s.energy_hat, 0.0);
}

TEST(RunMetrics, NeverSettledWhenTheLastSampleIsOutside) {
  RunMetrics m;
  model::Vector5d q = model::Vector5d::Zero();
  m.add(0.0, 0.002, q, Eigen::VectorXd::Zero(4), 9.0, true);
  q(4) = 0.02;
  m.add(0.002, 0.002, q, Eigen::VectorXd::Zero(4), 9.0, true);
  EXPECT_FALSE(m.summary().settling_time_s.has_value());
}

TEST(RunMetrics, EnergyHatIsThrustTimesThrottleTimesTime) {
  // Two rotors at 9 N (throttle 1) and 2.25 N (throttle 0.5) for 1 s: 9 + 1.125 = 10.125 N s.
  RunMetrics m;
  Eigen::VectorXd f(2);
  f << 9.0, 2.25;
  for (int k = 0; k < 500; ++k)
    m.add(k * 0.002, 0.002, model::Vector5d::Zero(), f, 9.0, k % 2 == 0);
  const auto s = m.summary();
  EXPECT_NEAR(s.energy_hat, 10.125, 1e-9);
  EXPECT_DOUBLE_EQ(s.peak_thrust_n, 9.0);
  EXPECT_DOUBLE_EQ(s.rotor_saturation_fraction, 0.5);
  EXPECT_DOUBLE_EQ(s.unreachable_fraction, 0.5);
}

TEST(RunMetrics, AddDoesNotAllocate) {
  RunMetrics m;
  const Eigen::VectorXd f = Eigen::VectorXd::Constant(8, 1.0);
  pendant::testing::AllocationGuard guard;
  m.add(0.0, 0.002, model::Vector5d::Zero(), f, 9.0, true);
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace pendant::metrics
