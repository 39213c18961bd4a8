// The PX4 clock mapper against a simulated link whose truth is known: PX4's clock = CLOCK_MONOTONIC
// + offset (+ drift, + a step), samples arriving after a delay drawn from [d_min, d_max]. The
// mapped sample time must land on the true local time plus at most the delay's spread (the
// documented behaviour: the lower envelope of receive - send), jumps must be confirmed after
// jump_confirm samples and single outliers must not move the mapping.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include "pendant/ingest/px4_clock.hpp"
#include "pendant/testing/allocation_guard.hpp"

namespace {

using pendant::ingest::Px4ClockMapper;
using Status = Px4ClockMapper::Status;

constexpr std::uint64_t kPeriodNs = 2'000'000;  // 500 Hz
constexpr std::uint64_t kStartNs = 5'000'000'000;
constexpr std::uint64_t kEpochUs = 1'765'000'000'000'000ULL;  // agent clock: us since 1970 (2025)

struct Link {
  double drift_ppm = 0.0;    // PX4 clock rate - 1, ppm
  std::int64_t step_us = 0;  // added to PX4's clock from sample step_at on
  std::size_t step_at = SIZE_MAX;
  std::uint64_t d_min_ns = 100'000;
  std::uint64_t d_max_ns = 400'000;
  std::mt19937_64 rng{5};

  std::uint64_t px4_us(std::uint64_t local_ns, std::size_t i) const {
    const double elapsed = static_cast<double>(local_ns - kStartNs);
    const double px4_ns = elapsed * (1.0 + drift_ppm * 1e-6);
    std::int64_t us =
        static_cast<std::int64_t>(kEpochUs) + static_cast<std::int64_t>(px4_ns / 1000.0);
    if (i >= step_at) us += step_us;
    return static_cast<std::uint64_t>(us);
  }
  std::uint64_t delay() {
    return std::uniform_int_distribution<std::uint64_t>(d_min_ns, d_max_ns)(rng);
  }
};

// Runs n samples; returns the worst |mapped - true local sample time| over the last `tail` ones
// (true local time of sample i = kStartNs + i * period, what the mapping should give back).
std::int64_t run(Px4ClockMapper& m, Link& link, std::size_t n, std::size_t tail,
                 std::int64_t* min_err = nullptr) {
  std::int64_t worst = 0;
  std::int64_t lo = INT64_MAX;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t t_local = kStartNs + i * kPeriodNs;
    const std::uint64_t px4 = link.px4_us(t_local, i);
    m.update(px4, t_local + link.delay());
    if (i + tail >= n) {
      const std::int64_t err =
          static_cast<std::int64_t>(m.to_local_ns(px4)) - static_cast<std::int64_t>(t_local);
      worst = std::max<std::int64_t>(worst, std::llabs(err));
      lo = std::min(lo, err);
    }
  }
  if (min_err) *min_err = lo;
  return worst;
}

TEST(Px4Clock, ConstantOffsetMapsToTheTrueTimePlusTheMinimumDelay) {
  Px4ClockMapper m;
  Link link;
  std::int64_t lo = 0;
  const std::int64_t worst = run(m, link, 5000, 1000, &lo);
  // Error = estimate - true offset, within [d_min - 1 us (truncation of us), d_max].
  EXPECT_GE(lo, static_cast<std::int64_t>(link.d_min_ns) - 1000);
  EXPECT_LE(worst, static_cast<std::int64_t>(link.d_max_ns));
  EXPECT_EQ(m.counters().jumps, 0U);
  EXPECT_EQ(m.counters().outliers, 0U);
  // The inverse mapping gives PX4's time back (to the microsecond).
  const std::uint64_t px4 = link.px4_us(kStartNs + 4999 * kPeriodNs, 4999);
  EXPECT_NEAR(static_cast<double>(m.to_px4_us(m.to_local_ns(px4))), static_cast<double>(px4), 1.0);
}

TEST(Px4Clock, FollowsADriftOf500ppmEitherWay) {
  for (const double ppm : {500.0, -500.0}) {
    Px4ClockMapper m;
    Link link;
    link.drift_ppm = ppm;
    // 20 s: the clocks part by 10 ms, 25x the delay spread; the estimate must stay on the envelope.
    // Documented lag for a rising offset (PX4 slower): drift x period / rise_gain = 100 us here.
    std::int64_t lo = 0;
    const std::int64_t worst = run(m, link, 10'000, 2000, &lo);
    EXPECT_LE(worst, static_cast<std::int64_t>(link.d_max_ns) + 100'000) << ppm;
    EXPECT_GE(lo, -2000) << ppm;  // never maps a sample before it was taken (us truncation)
    EXPECT_EQ(m.counters().jumps, 0U);
  }
}

TEST(Px4Clock, AJumpBackOrForwardIsConfirmedAfterJumpConfirmSamples) {
  for (const std::int64_t step_us : {-2'000'000LL, 3'000'000LL}) {
    pendant::ingest::Px4ClockParams p;
    Px4ClockMapper m(p);
    Link link;
    link.step_us = step_us;
    link.step_at = 1000;
    std::size_t i = 0;
    for (; i < 1000; ++i) {
      const std::uint64_t t = kStartNs + i * kPeriodNs;
      m.update(link.px4_us(t, i), t + link.delay());
    }
    const std::int64_t before = m.offset_ns();
    for (int k = 1; k <= p.jump_confirm; ++k, ++i) {
      const std::uint64_t t = kStartNs + i * kPeriodNs;
      const Status s = m.update(link.px4_us(t, i), t + link.delay());
      if (k < p.jump_confirm) {
        EXPECT_EQ(s, Status::kOutlier) << step_us << " sample " << k;
        EXPECT_EQ(m.offset_ns(), before);  // the mapping does not move until confirmed
      } else {
        EXPECT_EQ(s, Status::kJump) << step_us;
      }
    }
    EXPECT_EQ(m.counters().jumps, 1U);
    EXPECT_EQ(m.counters().outliers, static_cast<std::uint64_t>(p.jump_confirm - 1));
    // Re-locked: the offset moved by the step, and mapping is back within the delay spread.
    EXPECT_NEAR(static_cast<double>(before - m.offset_ns()), static_cast<double>(step_us) * 1e3,
                static_cast<double>(link.d_max_ns));
    link.step_at = 0;  // from now on every sample carries the step
    EXPECT_LE(run(m, link, 1000, 500), static_cast<std::int64_t>(link.d_max_ns) + 1000);
  }
}

TEST(Px4Clock, SingleOutliersAndStallsDoNotMoveTheMapping) {
  Px4ClockMapper m;
  Link link;
  run(m, link, 1000, 1);
  const std::int64_t before = m.offset_ns();
  // One corrupt timestamp far in the future, then a 200 ms stall delivering 3 samples late.
  const std::uint64_t t = kStartNs + 1000 * kPeriodNs;
  EXPECT_EQ(m.update(link.px4_us(t, 0) + 10'000'000, t + 200'000), Status::kOutlier);
  for (int k = 0; k < 3; ++k) {
    const std::uint64_t ts = t + static_cast<std::uint64_t>(k + 1) * kPeriodNs;
    EXPECT_EQ(m.update(link.px4_us(ts, 0), ts + 200'000'000), Status::kOutlier);
  }
  const std::uint64_t t2 = t + 5 * kPeriodNs;
  EXPECT_EQ(m.update(link.px4_us(t2, 0), t2 + 200'000), Status::kTracked);
  EXPECT_NEAR(static_cast<double>(m.offset_ns()), static_cast<double>(before), 5000.0);
  EXPECT_EQ(m.counters().jumps, 0U);
}

TEST(Px4Clock, TheBacklogOfAStallIsNotAJump) {
  // This process not scheduled for 120 ms: 60 samples arrive together, the oldest 120 ms late.
  Px4ClockMapper m;
  Link link;
  run(m, link, 1000, 1);
  const std::int64_t before = m.offset_ns();
  const std::uint64_t t = kStartNs + 1000 * kPeriodNs;
  const std::uint64_t rx = t + 120'000'000;
  for (std::uint64_t k = 0; k < 60; ++k) {
    const std::uint64_t ts = t + k * kPeriodNs;
    m.update(link.px4_us(ts, 0), rx + k * 1000);  // 1 us apart: received at once
  }
  EXPECT_EQ(m.counters().jumps, 0U);
  // The late samples within the threshold crept the estimate up (rise_gain); the next sample on
  // time brings it back to the envelope.
  const std::uint64_t t2 = t + 61 * kPeriodNs;
  EXPECT_EQ(m.update(link.px4_us(t2, 0), t2 + link.d_min_ns), Px4ClockMapper::Status::kTracked);
  EXPECT_NEAR(static_cast<double>(m.offset_ns()), static_cast<double>(before),
              static_cast<double>(link.d_max_ns));
}

TEST(Px4Clock, UpdateDoesNotAllocate) {
  Px4ClockMapper m;
  pendant::testing::AllocationGuard guard;
  for (std::uint64_t i = 0; i < 100; ++i) m.update(kEpochUs + i * 2000, kStartNs + i * kPeriodNs);
  EXPECT_EQ(guard.allocations(), 0U);
}

TEST(Px4Clock, RefusesBadParameters) {
  pendant::ingest::Px4ClockParams p;
  p.jump_confirm = 0;
  EXPECT_THROW(Px4ClockMapper{p}, std::invalid_argument);
  p = {};
  p.rise_gain = 0.0;
  EXPECT_THROW(Px4ClockMapper{p}, std::invalid_argument);
}

}  // namespace
