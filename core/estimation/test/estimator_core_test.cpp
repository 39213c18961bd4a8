// EstimatorCore: the estimator service's rules (estimator_core.hpp) checked one by one against the
// EKF driven by hand, on synthetic samples at the sensors' rates (500 Hz orientation, 100 Hz
// velocity) starting at a realistic uptime.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "pendant/estimation/estimator_core.hpp"
#include "pendant/testing/allocation_guard.hpp"

namespace pendant::estimation {
namespace {

constexpr std::uint64_t kUptimeNs = 12'345'678'901'234;  // 3.4 h of CLOCK_MONOTONIC
constexpr std::uint64_t kAttitudePeriodNs = 2'000'000;
constexpr std::uint64_t kVelocityPeriodNs = 10'000'000;

const model::PendulumModel& test_model() {
  static const model::PendulumModel m(model::PendulumParams{});
  return m;
}

MeasurementSample attitude(std::uint64_t t_ns, double angle = 0.01) {
  MeasurementSample m;
  m.orientation_available = true;
  m.orientation_t_ns = t_ns;
  m.q_wb = Eigen::Quaterniond(Eigen::AngleAxisd(angle, Vector3d::UnitX()));
  return m;
}

MeasurementSample velocity(std::uint64_t t_ns) {
  MeasurementSample m;
  m.velocity_available = true;
  m.velocity_t_ns = t_ns;
  m.v_w = Vector3d(0.01, -0.02, 0.0);
  return m;
}

Vector6d wrench(double fx) {
  Vector6d u = Vector6d::Zero();
  u(0) = fx;
  return u;
}

TEST(EstimatorCore, OneEstimatePerOrientationSampleNoneForVelocityAlone) {
  EstimatorCore core(test_model(), EkfParams{});
  EXPECT_FALSE(core.on_measurement(velocity(kUptimeNs), kUptimeNs));  // before initialisation
  EXPECT_EQ(core.health(kUptimeNs), EstimatorHealth::kNotInitialised);
  int estimates = 0;
  int velocity_samples = 0;
  for (std::uint64_t t = kUptimeNs; t < kUptimeNs + 200'000'000; t += kAttitudePeriodNs) {
    if (core.on_measurement(attitude(t), t)) ++estimates;
    if ((t - kUptimeNs) % kVelocityPeriodNs == kAttitudePeriodNs) {
      EXPECT_FALSE(core.on_measurement(velocity(t), t));
      ++velocity_samples;
    }
  }
  EXPECT_EQ(estimates, 100);
  EXPECT_EQ(velocity_samples, 20);
  // Every attitude and velocity sample reached the filter (the initialising one included).
  EXPECT_EQ(core.estimate().updates, 120u);
  EXPECT_EQ(core.counters().measurements, 121u);
  MeasurementSample empty;
  EXPECT_FALSE(core.on_measurement(empty, kUptimeNs + 200'000'000));
  EXPECT_EQ(core.counters().missed_updates, 1u);
}

TEST(EstimatorCore, GatedOrientationStillYieldsTheEstimateAtItsSampleTime) {
  EstimatorCore core(test_model(), EkfParams{});
  ASSERT_TRUE(core.on_measurement(attitude(kUptimeNs), kUptimeNs));
  const std::uint64_t t1 = kUptimeNs + kAttitudePeriodNs;
  ASSERT_TRUE(core.on_measurement(attitude(t1, 3.0), t1));  // 3 rad off: far outside the gate
  EXPECT_EQ(core.counters().gated, 1u);
  EXPECT_EQ(core.ekf().time_s(), filter_time_s(t1));
  EXPECT_GT(core.estimate().nis, EkfParams{}.nis_gate);
}

TEST(EstimatorCore, MatchesTheEkfDrivenByHandWithFilterTimeFromTheClocksZero) {
  EstimatorCore core(test_model(), EkfParams{});
  Ekf ekf(test_model(), EkfParams{});
  const std::uint64_t t0 = kUptimeNs;
  ASSERT_TRUE(core.on_measurement(attitude(t0), t0));
  ekf.initialize_from_orientation(static_cast<double>(t0) * 1e-9, attitude(t0).q_wb);
  // Orientation and velocity in one measurement: orientation first, then velocity.
  MeasurementSample both = attitude(t0 + kAttitudePeriodNs, 0.02);
  both.velocity_available = true;
  both.velocity_t_ns = t0 + kAttitudePeriodNs + 500'000;
  both.v_w = Vector3d(0.05, 0.0, 0.0);
  core.on_input(t0 + 100, wrench(1.5));
  ekf.hold_input(wrench(1.5));
  ASSERT_TRUE(core.on_measurement(both, t0 + 3'000'000));
  ekf.update_orientation(static_cast<double>(both.orientation_t_ns) * 1e-9, both.q_wb);
  ekf.update_velocity(static_cast<double>(both.velocity_t_ns) * 1e-9, both.v_w);
  EXPECT_EQ(core.estimate().x, ekf.state());
  EXPECT_EQ(core.estimate().p, ekf.covariance());
  EXPECT_EQ(core.estimate().nis, ekf.last_orientation_innovation().nis);
}

TEST(EstimatorCore, TheFilterAcceptsLargeTimesFromTheClocksZero) {
  // The same samples 3.4 h of uptime apart: the filter times differ in their rounding only.
  auto run = [](std::uint64_t t0) {
    EstimatorCore core(test_model(), EkfParams{});
    for (int k = 0; k < 500; ++k) {
      const std::uint64_t t = t0 + static_cast<std::uint64_t>(k) * kAttitudePeriodNs;
      core.on_input(t, wrench(0.5));
      core.on_measurement(attitude(t, 0.01 * k / 500.0), t);
      if (k % 5 == 1) core.on_measurement(velocity(t + 1'000'000), t + 1'000'000);
    }
    return core.estimate().x;
  };
  const Vector10d near_zero = run(1'000'000);
  const Vector10d late = run(kUptimeNs);
  // dt is rounded to 2^-52 of the time (~2e-12 s at 3.4 h) per step: relative to dt (2 ms), 1e-9.
  EXPECT_LT((near_zero - late).cwiseAbs().maxCoeff(),
            1e-9 * (1.0 + near_zero.cwiseAbs().maxCoeff()));
  EXPECT_GT(late.norm(), 0.0);
}

TEST(EstimatorCore, EstimateNamesTheInputsItConsumed) {
  EstimatorCore core(test_model(), EkfParams{});
  const std::uint64_t t0 = kUptimeNs;
  core.on_input(t0 - 5, wrench(3.0));
  ASSERT_TRUE(core.on_measurement(attitude(t0), t0));
  EXPECT_EQ(core.estimate().input_ns, 0u);  // initialisation holds a zero wrench
  EXPECT_EQ(core.estimate().velocity_count, 0u);
  // Three velocity samples between two attitude samples, under two inputs.
  core.on_input(t0 + 10, wrench(1.0));
  core.on_measurement(velocity(t0 + 500'000), t0 + 600'000);
  core.on_measurement(velocity(t0 + 1'000'000), t0 + 1'100'000);
  core.on_input(t0 + 20, wrench(2.0));
  core.on_measurement(velocity(t0 + 1'500'000), t0 + 1'600'000);
  core.on_input(t0 + 30, wrench(std::numeric_limits<double>::quiet_NaN()));  // not held
  ASSERT_TRUE(core.on_measurement(attitude(t0 + kAttitudePeriodNs), t0 + 2'100'000));
  const EstimateOutput e = core.estimate();
  EXPECT_EQ(e.input_ns, t0 + 20);
  ASSERT_EQ(e.velocity_count, 3u);
  EXPECT_EQ(e.velocity_t_ns[0], t0 + 500'000);
  EXPECT_EQ(e.velocity_input_ns[0], t0 + 10);
  EXPECT_EQ(e.velocity_t_ns[1], t0 + 1'000'000);
  EXPECT_EQ(e.velocity_input_ns[1], t0 + 10);
  EXPECT_EQ(e.velocity_t_ns[2], t0 + 1'500'000);
  EXPECT_EQ(e.velocity_input_ns[2], t0 + 20);
  EXPECT_EQ(e.velocity_t_ns[3], 0u);
  EXPECT_EQ(e.updates, 5u);  // the initialising sample, three velocities, this orientation
  EXPECT_EQ(core.counters().non_finite_inputs, 1u);
  // The next estimate names only what came after this one.
  ASSERT_TRUE(core.on_measurement(attitude(t0 + 2 * kAttitudePeriodNs), t0 + 4'100'000));
  EXPECT_EQ(core.estimate().velocity_count, 0u);
  EXPECT_EQ(core.estimate().velocity_t_ns[0], 0u);
  EXPECT_EQ(core.estimate().updates, 6u);
}

TEST(EstimatorCore, NamesTheLastVelocitySamplesOfALongGap) {
  EstimatorCore core(test_model(), EkfParams{});
  const std::uint64_t t0 = kUptimeNs;
  ASSERT_TRUE(core.on_measurement(attitude(t0), t0));
  const std::size_t n = kNamedVelocities + 3;  // an attitude stall longer than the names
  for (std::size_t k = 1; k <= n; ++k) {
    const std::uint64_t t = t0 + k * kVelocityPeriodNs;
    core.on_input(t, wrench(0.1 * static_cast<double>(k)));
    core.on_measurement(velocity(t), t);
  }
  const std::uint64_t t1 = t0 + (n + 1) * kVelocityPeriodNs;
  ASSERT_TRUE(core.on_measurement(attitude(t1), t1));
  const EstimateOutput& e = core.estimate();
  EXPECT_EQ(e.velocity_count, n);
  for (std::size_t i = 0; i < kNamedVelocities; ++i) {
    const std::uint64_t t = t0 + (n - kNamedVelocities + 1 + i) * kVelocityPeriodNs;
    EXPECT_EQ(e.velocity_t_ns[i], t);
    EXPECT_EQ(e.velocity_input_ns[i], t);
  }
}

TEST(EstimatorCore, TimeJumpResetsAndTheNextOrientationStartsAgain) {
  EkfParams p;
  EstimatorCore core(test_model(), p);
  const std::uint64_t t0 = kUptimeNs;
  ASSERT_TRUE(core.on_measurement(attitude(t0), t0));
  core.on_measurement(velocity(t0 + 1'000'000), t0 + 1'000'000);
  const auto gap = static_cast<std::uint64_t>(p.max_prediction_s * 1e9) + kAttitudePeriodNs;
  EXPECT_FALSE(core.on_measurement(attitude(t0 + gap), t0 + gap));  // refused: reset
  EXPECT_EQ(core.counters().resets, 1u);
  EXPECT_EQ(core.health(t0 + gap), EstimatorHealth::kNotInitialised);
  const std::uint64_t t2 = t0 + gap + kAttitudePeriodNs;
  ASSERT_TRUE(core.on_measurement(attitude(t2), t2));
  EXPECT_EQ(core.ekf().time_s(), filter_time_s(t2));
  EXPECT_EQ(core.estimate().velocity_count, 0u);             // none since the restart
  EXPECT_EQ(core.estimate().x.tail<5>(), Vector5d::Zero());  // qdot = 0 at initialisation
}

TEST(EstimatorCore, HealthFollowsTheSensorsAge) {
  EstimatorCore core(test_model(), EkfParams{});
  const std::uint64_t t0 = kUptimeNs;
  core.on_measurement(attitude(t0), t0);
  core.on_measurement(velocity(t0 + 1'000'000), t0 + 1'000'000);
  EXPECT_EQ(core.health(t0 + 2'000'000), EstimatorHealth::kOk);
  EXPECT_EQ(core.health(t0 + 1'000'000 + EstimatorCore::kMeasurementMissingNs + 1),
            EstimatorHealth::kNoMeasurement);
  for (std::uint64_t t = t0; t < t0 + 300'000'000; t += kAttitudePeriodNs) {
    core.on_measurement(attitude(t + kAttitudePeriodNs), t + kAttitudePeriodNs);
  }
  EXPECT_EQ(core.health(t0 + 300'000'000), EstimatorHealth::kVelocityMissing);
  EXPECT_FALSE(core.estimate().healthy);
}

TEST(EstimatorCore, SeedStartsFromAGivenEstimate) {
  EstimatorCore live(test_model(), EkfParams{});
  const std::uint64_t t0 = kUptimeNs;
  live.on_measurement(attitude(t0), t0);
  live.on_measurement(attitude(t0 + kAttitudePeriodNs, 0.02), t0 + kAttitudePeriodNs);
  EstimatorCore replay(test_model(), EkfParams{});
  ASSERT_EQ(replay.seed(t0 + kAttitudePeriodNs, live.estimate()), EkfStatus::kOk);
  EXPECT_EQ(replay.ekf().state(), live.estimate().x);
  EXPECT_EQ(replay.ekf().covariance(), live.estimate().p);
  EXPECT_EQ(replay.estimate().updates, live.estimate().updates);
}

TEST(EstimatorCore, ASampleDoesNotAllocate) {
  EstimatorCore core(test_model(), EkfParams{});
  core.on_measurement(attitude(kUptimeNs), kUptimeNs);
  testing::AllocationGuard guard;
  for (int k = 1; k < 50; ++k) {
    const std::uint64_t t = kUptimeNs + static_cast<std::uint64_t>(k) * kAttitudePeriodNs;
    core.on_input(t, wrench(1.0));
    core.on_measurement(attitude(t), t);
    core.on_measurement(velocity(t + 500'000), t + 500'000);
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace pendant::estimation
