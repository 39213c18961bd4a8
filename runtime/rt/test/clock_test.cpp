// The clock module against the kernel's clocks read directly (clock_gettime), not against itself.
#include "pendant/rt/clock.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace rt = pendant::rt;

namespace {
std::int64_t raw(clockid_t c) {
  timespec ts{};
  clock_gettime(c, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

TEST(Clock, ReadsTheNamedKernelClock) {
  const std::int64_t m0 = raw(CLOCK_MONOTONIC);
  const auto m = static_cast<std::int64_t>(rt::monotonic_ns());
  const std::int64_t m1 = raw(CLOCK_MONOTONIC);
  EXPECT_LE(m0, m);
  EXPECT_LE(m, m1);
  const std::int64_t r0 = raw(CLOCK_REALTIME);
  const auto r = static_cast<std::int64_t>(rt::realtime_ns());
  const std::int64_t r1 = raw(CLOCK_REALTIME);
  EXPECT_LE(r0, r);
  EXPECT_LE(r, r1);
}

TEST(Clock, RealtimeMinusMonotonicConvertsAKernelRealtimeStamp) {
  const rt::ClockOffset off = rt::realtime_minus_monotonic(5);
  // A CLOCK_REALTIME stamp taken between two monotonic reads maps back between them, within the
  // offset's uncertainty (plus 1 us for the reads of this test itself).
  const std::int64_t m0 = raw(CLOCK_MONOTONIC);
  const std::int64_t stamp = raw(CLOCK_REALTIME);
  const std::int64_t m1 = raw(CLOCK_MONOTONIC);
  const std::int64_t mapped = stamp - off.offset_ns;
  const auto slack = static_cast<std::int64_t>(off.uncertainty_ns) + 1'000;
  EXPECT_GE(mapped, m0 - slack);
  EXPECT_LE(mapped, m1 + slack);
}

TEST(Clock, SecondsBetweenIsSigned) {
  EXPECT_DOUBLE_EQ(rt::seconds_between(2'000'000'000u, 3'500'000'000u), 1.5);
  EXPECT_DOUBLE_EQ(rt::seconds_between(3'500'000'000u, 2'000'000'000u), -1.5);
}
