// EscTelemetryTracker: Status values land at their ESC index unchanged, the reporting flag follows
// the configured timeout (boundary included), an ESC that never reported is flagged, indices
// beyond the report are refused, and tracking allocates nothing.
#include "../esc_telemetry.hpp"

#include <gtest/gtest.h>

#include "pendant/testing/allocation_guard.hpp"

namespace {

using pendant::esc_output::EscTelemetryTracker;
namespace dc = pendant::dronecan;

constexpr std::uint64_t kMs = 1'000'000;

dc::EscStatus status(std::uint8_t index, std::int32_t rpm) {
  dc::EscStatus s;
  s.esc_index = index;
  s.rpm = rpm;
  s.voltage_v = 15.5f;
  s.current_a = -2.25f;
  s.temperature_k = 310.0f;
  s.error_count = 7u + index;
  s.power_rating_pct = 40;
  return s;
}

TEST(EscTelemetry, ValuesPerIndexAndTheReportingTimeout) {
  EscTelemetryTracker tracker(4, 200 * kMs);
  ASSERT_TRUE(tracker.on_status(status(0, 1000), 20, 1000 * kMs));
  ASSERT_TRUE(tracker.on_status(status(2, 3000), 22, 1100 * kMs));
  pendant::msg::EscTelemetry t{};
  t.watchdog_tripped = true;  // the caller's field survives
  tracker.fill(1150 * kMs, t);
  EXPECT_TRUE(t.watchdog_tripped);
  EXPECT_EQ(t.count, 4u);  // the platform's four, though only two reported
  EXPECT_EQ(t.status_timeout_ms, 200u);
  EXPECT_EQ(t.esc[0].rpm, 1000);
  EXPECT_EQ(t.esc[0].node_id, 20u);
  EXPECT_EQ(t.esc[0].error_count, 7u);
  EXPECT_EQ(t.esc[0].voltage, 15.5f);
  EXPECT_EQ(t.esc[0].current, -2.25f);
  EXPECT_EQ(t.esc[0].temperature, 310.0f);
  EXPECT_EQ(t.esc[0].power_rating_pct, 40u);
  EXPECT_EQ(t.esc[0].status_received, 1u);
  EXPECT_TRUE(t.esc[0].reporting);
  EXPECT_EQ(t.esc[2].rpm, 3000);
  EXPECT_EQ(t.esc[2].error_count, 9u);
  EXPECT_TRUE(t.esc[2].reporting);
  for (const int i : {1, 3}) {  // never reported
    EXPECT_EQ(t.esc[i].index, static_cast<std::uint32_t>(i));
    EXPECT_EQ(t.esc[i].status_received, 0u);
    EXPECT_FALSE(t.esc[i].reporting);
  }
  EXPECT_EQ(tracker.not_reporting(1150 * kMs), 2u);
  // ESC 0 stops: reporting up to exactly 200 ms after its last Status, not after.
  tracker.fill(1200 * kMs, t);
  EXPECT_TRUE(t.esc[0].reporting);
  tracker.fill(1200 * kMs + 1, t);
  EXPECT_FALSE(t.esc[0].reporting);
  EXPECT_TRUE(t.esc[2].reporting);
  EXPECT_EQ(t.esc[0].rpm, 1000);  // its last values stay in view
  EXPECT_EQ(tracker.not_reporting(1200 * kMs + 1), 3u);
  // It comes back.
  tracker.on_status(status(0, 1500), 20, 1250 * kMs);
  tracker.fill(1260 * kMs, t);
  EXPECT_TRUE(t.esc[0].reporting);
  EXPECT_EQ(t.esc[0].rpm, 1500);
  EXPECT_EQ(t.esc[0].status_received, 2u);
}

TEST(EscTelemetry, IndicesBeyondThePlatformGrowTheReportUpToEight) {
  EscTelemetryTracker tracker(4, 100 * kMs);
  EXPECT_TRUE(tracker.on_status(status(6, 10), 26, 0));
  EXPECT_FALSE(tracker.on_status(status(8, 10), 28, 0));
  EXPECT_FALSE(tracker.on_status(status(31, 10), 51, 0));
  EXPECT_EQ(tracker.ignored(), 2u);
  pendant::msg::EscTelemetry t{};
  tracker.fill(0, t);
  EXPECT_EQ(t.count, 7u);
  EXPECT_TRUE(t.esc[6].reporting);
}

TEST(EscTelemetry, TrackingDoesNotAllocate) {
  EscTelemetryTracker tracker(8, 100 * kMs);
  pendant::msg::EscTelemetry t{};
  pendant::testing::AllocationGuard guard;
  for (std::uint8_t i = 0; i < 64; ++i) {
    tracker.on_status(status(i % 8, i), 20 + i % 8, i * kMs);
    tracker.fill(i * kMs, t);
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
