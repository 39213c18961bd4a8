// PX4 input through Px4Ingest: frames against PX4's definitions (q rotates FRD into NED; body
// rates in FRD; odometry velocity in NED or body FRD), and bad input refused or handled with a
// count: NaN quaternion, non-unit quaternion, stale sample, duplicate, PX4's microsecond clock
// jumping back and forward, reset counter changes, unsupported velocity frame.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pendant/ingest/ingest_config.hpp"
#include "pendant/ingest/px4_ingest.hpp"

namespace {

using namespace pendant::ingest;

constexpr std::uint64_t kEpochUs = 1'765'000'000'000'000ULL;
constexpr std::uint64_t kT0 = 10'000'000'000;  // local CLOCK_MONOTONIC at PX4 time kEpochUs
constexpr std::uint64_t kDelayNs = 300'000;    // transport delay of every sample

struct Px4Sim {
  std::uint64_t local_ns = kT0;
  std::int64_t px4_step_us = 0;
  std::uint8_t quat_reset = 0;
  std::uint8_t odom_reset = 0;
  std::uint64_t px4(std::uint64_t local) const {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(kEpochUs + (local - kT0) / 1000) +
                                      px4_step_us);
  }
  Px4Attitude attitude(std::array<float, 4> q = {1, 0, 0, 0}) const {
    Px4Attitude a;
    a.timestamp_sample_us = px4(local_ns);
    a.timestamp_us = a.timestamp_sample_us + 100;
    a.q = q;
    a.quat_reset_counter = quat_reset;
    return a;
  }
  Px4AngularVelocity rate(std::array<float, 3> w) const {
    Px4AngularVelocity r;
    r.timestamp_sample_us = px4(local_ns);
    r.timestamp_us = r.timestamp_sample_us + 50;
    r.xyz = w;
    return r;
  }
  Px4Odometry odometry(std::array<float, 3> v, std::uint8_t frame = kPx4VelocityFrameNed) const {
    Px4Odometry o;
    o.timestamp_sample_us = px4(local_ns);
    o.timestamp_us = o.timestamp_sample_us + 100;
    o.pose_frame = kPx4PoseFrameNed;
    o.q = {1, 0, 0, 0};
    o.velocity_frame = frame;
    o.velocity = v;
    o.reset_counter = odom_reset;
    return o;
  }
  std::uint64_t rx() const { return local_ns + 100'000 + kDelayNs; }  // publish + delay
};

class Px4IngestTest : public ::testing::Test {
 protected:
  Px4Ingest ingest{IngestParams{}, Px4ClockParams{}};
  Px4Sim sim;

  // 500 Hz of good attitude + rate for n samples.
  void good(int n) {
    for (int i = 0; i < n; ++i) {
      sim.local_ns += 2'000'000;
      ingest.on_angular_velocity(sim.rate({0.1F, 0.2F, 0.3F}), sim.rx());
      ASSERT_EQ(ingest.on_attitude(sim.attitude(), sim.rx()).verdict, Verdict::kAccepted) << i;
    }
  }
  std::uint64_t count(Verdict v) const {
    return ingest.validator().counters(Sensor::kAttitude).by_verdict[static_cast<std::size_t>(v)];
  }
};

TEST_F(Px4IngestTest, FramesFollowPx4Definitions) {
  // 90 deg yaw (about NED z, down): q = (cos 45, 0, 0, sin 45). In the model's W (z up) the same
  // rotation is a yaw of -90 deg about W's z: q_wb = (cos 45, 0, 0, -sin 45).
  const float c = static_cast<float>(std::sqrt(0.5));
  sim.local_ns += 2'000'000;
  ingest.on_angular_velocity(sim.rate({0.1F, 0.2F, 0.3F}), sim.rx());
  const auto a = ingest.on_attitude(sim.attitude({c, 0, 0, c}), sim.rx());
  ASSERT_EQ(a.verdict, Verdict::kAccepted);
  EXPECT_NEAR(a.sample.q_wb.w(), c, 1e-6);
  EXPECT_NEAR(a.sample.q_wb.z(), -c, 1e-6);
  ASSERT_TRUE(a.rate_available);
  EXPECT_NEAR(a.sample.rate_b.x(), 0.1, 1e-6);  // FRD -> B: y and z flip
  EXPECT_NEAR(a.sample.rate_b.y(), -0.2, 1e-6);
  EXPECT_NEAR(a.sample.rate_b.z(), -0.3, 1e-6);
  // Mapped sample time: the true local time plus the minimum delay seen (publish->receive here).
  EXPECT_NEAR(static_cast<double>(a.sample.t_sample_ns), static_cast<double>(sim.local_ns),
              100'000.0 + kDelayNs + 1000.0);

  // Velocity in NED: 1 m/s north, 2 east, 3 down -> W (x north, y west, z up).
  const auto v = ingest.on_odometry(sim.odometry({1, 2, 3}), sim.rx());
  ASSERT_EQ(v.verdict, Verdict::kAccepted);
  EXPECT_NEAR(v.sample.v_w.x(), 1.0, 1e-6);
  EXPECT_NEAR(v.sample.v_w.y(), -2.0, 1e-6);
  EXPECT_NEAR(v.sample.v_w.z(), -3.0, 1e-6);

  // Body FRD velocity with the vehicle yawed 90 deg: 1 m/s forward is 1 m/s east in NED.
  sim.local_ns += 10'000'000;
  auto o = sim.odometry({1, 0, 0}, kPx4VelocityFrameBodyFrd);
  o.q = {c, 0, 0, c};
  const auto vb = ingest.on_odometry(o, sim.rx());
  ASSERT_EQ(vb.verdict, Verdict::kAccepted);
  EXPECT_NEAR(vb.sample.v_w.x(), 0.0, 1e-6);
  EXPECT_NEAR(vb.sample.v_w.y(), -1.0, 1e-6);  // east = -y in W
}

TEST_F(Px4IngestTest, NanAndNonUnitQuaternionsAreRefusedAndCounted) {
  good(5);
  sim.local_ns += 2'000'000;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(ingest.on_attitude(sim.attitude({nan, 0, 0, 0}), sim.rx()).verdict,
            Verdict::kNonFinite);
  sim.local_ns += 2'000'000;
  EXPECT_EQ(ingest.on_attitude(sim.attitude({0.9F, 0, 0, 0}), sim.rx()).verdict,
            Verdict::kNotUnitQuaternion);
  EXPECT_EQ(count(Verdict::kNonFinite), 1U);
  EXPECT_EQ(count(Verdict::kNotUnitQuaternion), 1U);
  // A NaN rate is refused; the next attitude sample takes the last good rate (6 ms older, within
  // the 20 ms staleness limit).
  sim.local_ns += 2'000'000;
  ingest.on_angular_velocity(sim.rate({nan, 0, 0}), sim.rx());
  EXPECT_EQ(ingest.counters().rate_rejected, 1U);
  const auto a = ingest.on_attitude(sim.attitude(), sim.rx());
  EXPECT_EQ(a.verdict, Verdict::kAccepted);
  EXPECT_TRUE(a.rate_available);
}

TEST_F(Px4IngestTest, StaleAndDuplicateSamplesAreRefused) {
  good(5);
  // A sample that arrives 30 ms after it was taken (limit 20 ms): stale. The clock mapper keeps
  // its estimate (the delay only raises it by rise_gain x the excess).
  sim.local_ns += 2'000'000;
  const auto late = sim.attitude();
  EXPECT_EQ(ingest.on_attitude(late, sim.local_ns + 30'000'000).verdict, Verdict::kStale);
  // The same PX4 sample twice: a duplicate.
  sim.local_ns += 2'000'000;
  const auto a = sim.attitude();
  EXPECT_EQ(ingest.on_attitude(a, sim.rx()).verdict, Verdict::kAccepted);
  EXPECT_EQ(ingest.on_attitude(a, sim.rx() + 500'000).verdict, Verdict::kDuplicate);
  EXPECT_EQ(count(Verdict::kStale), 1U);
  EXPECT_EQ(count(Verdict::kDuplicate), 1U);
}

TEST_F(Px4IngestTest, MicrosecondClockJumpingBackThenForwardIsRefusedUntilConfirmed) {
  good(50);
  const int confirm = Px4ClockParams{}.jump_confirm;
  // PX4's clock steps back 1 s (e.g. the agent's system clock stepped): the samples are mapped
  // with the old estimate and refused as going backwards until the jump is confirmed.
  sim.px4_step_us = -1'000'000;
  for (int k = 1; k < confirm; ++k) {
    sim.local_ns += 2'000'000;
    EXPECT_EQ(ingest.on_attitude(sim.attitude(), sim.rx()).verdict, Verdict::kTimeWentBackwards)
        << k;
  }
  good(1);  // the confirming sample: mapped afresh, accepted
  EXPECT_EQ(ingest.clock().counters().jumps, 1U);
  good(20);
  // Forward by 2 s: mapped 2 s into the future, refused until confirmed.
  sim.px4_step_us += 2'000'000;
  for (int k = 1; k < confirm; ++k) {
    sim.local_ns += 2'000'000;
    EXPECT_EQ(ingest.on_attitude(sim.attitude(), sim.rx()).verdict, Verdict::kFromFuture) << k;
  }
  good(20);
  EXPECT_EQ(ingest.clock().counters().jumps, 2U);
  EXPECT_EQ(count(Verdict::kTimeWentBackwards), static_cast<std::uint64_t>(confirm - 1));
  EXPECT_EQ(count(Verdict::kFromFuture), static_cast<std::uint64_t>(confirm - 1));
}

TEST_F(Px4IngestTest, ResetCounterChangesAreCountedAndTheSampleUsed) {
  good(3);
  sim.quat_reset = 1;
  good(1);
  EXPECT_EQ(ingest.counters().quat_resets, 1U);
  sim.local_ns += 10'000'000;
  EXPECT_EQ(ingest.on_odometry(sim.odometry({0, 0, 0}), sim.rx()).verdict, Verdict::kAccepted);
  sim.odom_reset = 7;
  sim.local_ns += 10'000'000;
  EXPECT_EQ(ingest.on_odometry(sim.odometry({0.5F, 0, 0}), sim.rx()).verdict, Verdict::kAccepted);
  EXPECT_EQ(ingest.counters().odometry_resets, 1U);
  // A velocity frame with an arbitrary heading cannot be put into W: refused, counted.
  sim.local_ns += 10'000'000;
  const auto v = ingest.on_odometry(sim.odometry({1, 0, 0}, 2), sim.rx());
  EXPECT_TRUE(v.unsupported_frame);
  EXPECT_EQ(ingest.counters().unsupported_frame, 1U);
}

TEST(Px4IngestConfig, ReadsSourceNamespaceVersionsAndClock) {
  const auto root = pendant::config::ConfigNode::parse(
      "ingest:\n  source: px4\n  px4:\n    namespace: uav_1\n    versions: {vehicle_attitude: 1}\n"
      "    clock_jump_confirm: 3\n",
      "test.yaml");
  const auto ingest = root.child("ingest");
  EXPECT_EQ(load_ingest_source(ingest), IngestSource::kPx4);
  load_ingest_params(ingest);  // source and px4 are known keys
  const auto c = load_px4_ingest_config(ingest);
  EXPECT_EQ(c.ns, "uav_1");
  EXPECT_EQ(c.versions.at("vehicle_attitude"), 1U);
  EXPECT_EQ(c.clock.jump_confirm, 3);
  const auto bad = pendant::config::ConfigNode::parse("ingest:\n  source: ardupilot\n", "b.yaml");
  EXPECT_THROW(load_ingest_source(bad.child("ingest")), pendant::config::ConfigError);
}

}  // namespace
