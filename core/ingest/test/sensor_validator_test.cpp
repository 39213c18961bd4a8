#include "pendant/ingest/sensor_validator.hpp"

#include <gtest/gtest.h>

#include <string>

#include <limits>

#include "pendant/ingest/ingest_config.hpp"
#include "pendant/testing/allocation_guard.hpp"

namespace pendant::ingest {
namespace {

constexpr std::uint64_t kMs = 1'000'000;

AttitudeSample attitude(std::uint64_t t_ns, std::uint32_t seq) {
  AttitudeSample s;
  s.t_sample_ns = t_ns;
  s.seq = seq;
  return s;
}

TEST(SensorValidator, AcceptsAFreshStreamAndReportsAvailability) {
  SensorValidator v{IngestParams{}};
  EXPECT_FALSE(v.available(Sensor::kAttitude, 100 * kMs));
  for (std::uint32_t k = 1; k <= 10; ++k) {
    auto s = attitude(100 * kMs + k * 2 * kMs, k);
    EXPECT_EQ(v.check(s, s.t_sample_ns + kMs), Verdict::kAccepted);
  }
  EXPECT_EQ(v.counters(Sensor::kAttitude).accepted(), 10u);
  EXPECT_TRUE(v.available(Sensor::kAttitude, 121 * kMs));
  // 20 ms staleness limit: available until 120 + 20 ms, not after.
  EXPECT_TRUE(v.available(Sensor::kAttitude, 140 * kMs));
  EXPECT_FALSE(v.available(Sensor::kAttitude, 141 * kMs));
  EXPECT_FALSE(v.available(Sensor::kVelocity, 121 * kMs));
}

TEST(SensorValidator, RejectsNonFiniteWithoutTouchingState) {
  SensorValidator v{IngestParams{}};
  auto good = attitude(10 * kMs, 1);
  ASSERT_EQ(v.check(good, 10 * kMs), Verdict::kAccepted);
  auto nan = attitude(12 * kMs, 2);
  nan.rate_b.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(v.check(nan, 12 * kMs), Verdict::kNonFinite);
  auto inf = attitude(12 * kMs, 2);
  inf.q_wb.w() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(v.check(inf, 12 * kMs), Verdict::kNonFinite);
  VelocitySample vel{12 * kMs, 1, {0.0, std::numeric_limits<double>::quiet_NaN(), 0.0}};
  EXPECT_EQ(v.check(vel, 12 * kMs), Verdict::kNonFinite);
  EXPECT_EQ(v.last_sample_ns(Sensor::kAttitude), 10 * kMs);
  EXPECT_EQ(v.counters(Sensor::kAttitude).by_verdict[static_cast<int>(Verdict::kNonFinite)], 2u);
  EXPECT_EQ(v.counters(Sensor::kVelocity).rejected(), 1u);
}

TEST(SensorValidator, RangeAndUnitQuaternion) {
  SensorValidator v{IngestParams{}};
  auto fast = attitude(10 * kMs, 1);
  fast.rate_b = {40.0, 0.0, 0.0};  // above 35 rad/s
  EXPECT_EQ(v.check(fast, 10 * kMs), Verdict::kOutOfRange);
  auto scaled = attitude(10 * kMs, 1);
  scaled.q_wb.coeffs() *= 1.2;
  EXPECT_EQ(v.check(scaled, 10 * kMs), Verdict::kNotUnitQuaternion);
  auto slightly = attitude(10 * kMs, 1);
  slightly.q_wb.coeffs() *= 1.005;  // within tolerance: accepted and normalised
  EXPECT_EQ(v.check(slightly, 10 * kMs), Verdict::kAccepted);
  EXPECT_NEAR(slightly.q_wb.norm(), 1.0, 1e-15);
  VelocitySample vel{10 * kMs, 1, {25.0, 0.0, 0.0}};
  EXPECT_EQ(v.check(vel, 10 * kMs), Verdict::kOutOfRange);
}

TEST(SensorValidator, TimeOrderDuplicatesStaleAndFuture) {
  SensorValidator v{IngestParams{}};
  auto a = attitude(100 * kMs, 5);
  ASSERT_EQ(v.check(a, 100 * kMs), Verdict::kAccepted);
  auto dup = attitude(100 * kMs, 5);
  EXPECT_EQ(v.check(dup, 101 * kMs), Verdict::kDuplicate);
  auto same_seq = attitude(102 * kMs, 5);
  EXPECT_EQ(v.check(same_seq, 102 * kMs), Verdict::kDuplicate);
  auto back = attitude(98 * kMs, 6);
  EXPECT_EQ(v.check(back, 102 * kMs), Verdict::kTimeWentBackwards);
  auto old = attitude(104 * kMs, 7);
  EXPECT_EQ(v.check(old, 130 * kMs), Verdict::kStale);  // 26 ms old on arrival
  auto future = attitude(200 * kMs, 8);
  EXPECT_EQ(v.check(future, 106 * kMs), Verdict::kFromFuture);
  EXPECT_EQ(v.last_sample_ns(Sensor::kAttitude), 100 * kMs);
  auto next = attitude(106 * kMs, 9);
  EXPECT_EQ(v.check(next, 106 * kMs), Verdict::kAccepted);
}

TEST(SensorValidator, CheckDoesNotAllocate) {
  SensorValidator v{IngestParams{}};
  auto s = attitude(10 * kMs, 1);
  pendant::testing::AllocationGuard guard;
  v.check(s, 10 * kMs);
  v.available(Sensor::kAttitude, 11 * kMs);
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(IngestConfig, LoadsAndRejectsBadValues) {
  const auto root = config::ConfigNode::parse("ingest:\n  attitude_stale_ms: 8\n", "ingest.yaml");
  EXPECT_EQ(load_ingest_params(root.child("ingest")).attitude_stale_ns, 8 * kMs);
  const auto bad = config::ConfigNode::parse("ingest:\n  max_speed_mps: -1\n", "ingest.yaml");
  try {
    load_ingest_params(bad.child("ingest"));
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_STREQ(e.what(), "ingest.yaml: ingest.max_speed_mps: -1: must be > 0");
  }
  const auto unknown = config::ConfigNode::parse("ingest:\n  stale: 3\n", "ingest.yaml");
  EXPECT_THROW(load_ingest_params(unknown.child("ingest")), config::ConfigError);
}

TEST(IngestConfig, TimesThatRoundToZeroOrOverflowAreRejected) {
  // Found by fuzz/config_loader: 1e-30 ms is positive but 0 ns; 1e300 ms overflows the ns count.
  for (const char* v : {"1e-30", "1e300", ".inf", "-0.0"}) {
    const auto root = config::ConfigNode::parse(
        std::string("ingest:\n  velocity_stale_ms: ") + v + "\n", "ingest.yaml");
    try {
      (void)load_ingest_params(root.child("ingest"));
      ADD_FAILURE() << v << " accepted";
    } catch (const config::ConfigError& e) {
      EXPECT_EQ(std::string(e.what()), std::string("ingest.yaml: ingest.velocity_stale_ms: ") + v +
                                           ": must be in [0.001, 1e6] ms");
    }
  }
}

}  // namespace
}  // namespace pendant::ingest
