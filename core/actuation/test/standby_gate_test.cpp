// The standby's publishing rule alone, then together with esc_output's arbitration: the two halves
// of the failover rule must agree (the standby's first command is one esc_output takes).
#include "pendant/actuation/standby_gate.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "channel_command.hpp"
#include "pendant/actuation/esc_output_logic.hpp"
#include "pendant/allocation/geometry.hpp"
#include "pendant/testing/allocation_guard.hpp"

namespace pendant::actuation {
namespace {

constexpr std::uint64_t kMs = 1'000'000;
constexpr std::uint64_t kPeriod = 2 * kMs;  // 500 Hz sensor samples
constexpr std::uint64_t kWindow = EscOutputParams{}.failover_window_ns;
constexpr StandbyGate::Params
    kParams{};  // window 5 ms (esc_output's default), gap 50 ms, hold 0.5 s
static_assert(kParams.window_ns == kWindow, "the gate's default window is esc_output's");

TEST(StandbyGate, SilentWhenThePrimaryIsThereFromTheStart) {
  StandbyGate gate(1, kParams);
  gate.on_command(0, 100 * kMs);
  EXPECT_FALSE(gate.should_publish(100 * kMs));
  EXPECT_FALSE(gate.publishing());
  EXPECT_EQ(gate.counters().takeovers, 0u);
  EXPECT_EQ(gate.counters().withheld, 1u);
}

TEST(StandbyGate, FliesAloneThenHandsBackOnlyAfterTheHold) {
  // No primary yet: the standby flies. A primary appearing is a writer esc_output may not have
  // discovered yet, so the standby keeps publishing for the hold (0.5 s of sample time).
  StandbyGate gate(1, kParams);
  EXPECT_TRUE(gate.should_publish(100 * kMs));
  const std::uint64_t first = 102 * kMs;  // the primary's first answer
  for (std::uint64_t t = first; t < first + kParams.rejoin_hold_ns; t += kPeriod) {
    gate.on_command(0, t);
    EXPECT_TRUE(gate.should_publish(t)) << (t - first) / kMs << " ms into the hold";
  }
  gate.on_command(0, first + kParams.rejoin_hold_ns);
  EXPECT_FALSE(gate.should_publish(first + kParams.rejoin_hold_ns));
  EXPECT_EQ(gate.counters().takeovers, 1u);
  EXPECT_EQ(gate.counters().handbacks, 1u);
}

TEST(StandbyGate, ABriefLapseIsHandedBackAtOnce) {
  // The primary misses 10 ms of samples (late, not gone: under the 50 ms rejoin gap), the standby
  // covers, and goes silent at the primary's first current answer, as esc_output switches back.
  StandbyGate gate(1, kParams);
  gate.on_command(0, 100 * kMs);
  EXPECT_FALSE(gate.should_publish(102 * kMs));
  EXPECT_TRUE(gate.should_publish(106 * kMs));  // 6 ms > window
  EXPECT_TRUE(gate.should_publish(108 * kMs));
  gate.on_command(0, 110 * kMs);
  EXPECT_FALSE(gate.should_publish(110 * kMs));
  EXPECT_EQ(gate.counters().takeovers, 1u);
  EXPECT_EQ(gate.counters().handbacks, 1u);
}

TEST(StandbyGate, OwnAndHigherChannelsDoNotSilenceIt) {
  StandbyGate gate(1, kParams);
  gate.on_command(1, 100 * kMs);  // its own command, looped back by DDS
  gate.on_command(2, 100 * kMs);  // a second standby
  EXPECT_TRUE(gate.should_publish(100 * kMs));
}

TEST(StandbyGate, TheWindowBoundaryIsEscOutputsOwn) {
  // Lower channel's newest sample at 100 ms. esc_output takes another channel's command when its
  // sample is more than the window newer (strictly): at 105 ms the primary is still live, at
  // 105 ms + 1 ns it is behind.
  StandbyGate gate(1, kParams);
  gate.on_command(0, 100 * kMs);
  EXPECT_FALSE(gate.should_publish(100 * kMs + kWindow));
  EXPECT_TRUE(gate.should_publish(100 * kMs + kWindow + 1));
}

TEST(StandbyGate, AnOlderLowerCommandDoesNotMoveTheNewestBack) {
  StandbyGate gate(1, kParams);
  gate.on_command(0, 100 * kMs);
  gate.on_command(0, 90 * kMs);  // out of order
  EXPECT_FALSE(gate.should_publish(104 * kMs));
}

TEST(StandbyGate, DecisionsDoNotAllocate) {
  StandbyGate gate(1, kParams);
  testing::AllocationGuard guard;
  for (std::uint64_t k = 0; k < 100; ++k) {
    gate.on_command(0, k * kPeriod);
    gate.should_publish(k * kPeriod);
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

using test_support::on_channel;

// Primary (channel 0) and gated standby (channel 1) answer the same 500 Hz samples; the primary
// dies after `last_primary_sample`, and optionally comes back at `primary_back`. The standby sees
// the primary's command of a sample before it answers the next one (delivery < one period).
struct FailoverRun {
  std::uint64_t longest_send_gap_ns = 0;
  std::uint64_t standby_published = 0;
  std::uint64_t standby_refused_by_esc = 0;  // published, but esc_output did not send it
  std::uint64_t esc_failovers = 0;
  std::uint64_t esc_timeouts = 0;
  int final_channel = -1;
};

FailoverRun run(std::uint64_t last_primary_sample, std::uint64_t primary_back = 0) {
  EscOutputLogic esc(allocation::make_geometry(model::PlatformKind::kPlanarThrust), {});
  StandbyGate gate(1, kParams);
  esc.arm();
  FailoverRun r;
  std::uint64_t last_send = 0;
  auto send_gap = [&](std::uint64_t t) {
    if (last_send != 0 && t - last_send > r.longest_send_gap_ns)
      r.longest_send_gap_ns = t - last_send;
    last_send = t;
  };
  for (std::uint64_t k = 10; k < 800; ++k) {
    const std::uint64_t t = k * kPeriod;
    const bool primary_up = k <= last_primary_sample || (primary_back != 0 && k >= primary_back);
    if (primary_up) {
      if (!esc.on_command(on_channel(0, 3.0, t, t + kMs / 2), t + kMs / 2).superseded)
        send_gap(t + kMs / 2);
    }
    if (gate.should_publish(t)) {
      ++r.standby_published;
      if (esc.on_command(on_channel(1, 3.0, t, t + kMs), t + kMs).superseded)
        ++r.standby_refused_by_esc;
      else
        send_gap(t + kMs);
    }
    if (primary_up) gate.on_command(0, t);  // the primary's command reaches the standby
    if (esc.on_tick(t + kMs + kMs / 2).zero_reason == ZeroReason::kCommandTimeout) ++r.esc_timeouts;
  }
  r.esc_failovers = esc.counters().failovers;
  r.final_channel = esc.active_channel();
  return r;
}

TEST(StandbyGateWithEscOutput, OneStreamWhileThePrimaryLives) {
  const FailoverRun r = run(1000);  // never dies
  // The standby published nothing: it saw the primary before its first estimate... except that in
  // this run the standby answers sample 10 before it sees the primary's answer to it, so it flies
  // for the hold after "discovering" the primary: esc_output, already on channel 0, sends none of
  // those commands.
  EXPECT_EQ(r.standby_published, kParams.rejoin_hold_ns / kPeriod);
  EXPECT_EQ(r.standby_refused_by_esc, r.standby_published);
  EXPECT_EQ(r.esc_failovers, 0u);
  EXPECT_EQ(r.final_channel, 0);
  EXPECT_LE(r.longest_send_gap_ns, kPeriod);
}

TEST(StandbyGateWithEscOutput, KilledPrimaryIsReplacedWithinWindowPlusOnePeriod) {
  const FailoverRun r = run(300);
  // Only the start-up hold's commands are refused: every command after the kill is sent.
  EXPECT_EQ(r.standby_refused_by_esc, kParams.rejoin_hold_ns / kPeriod);
  EXPECT_EQ(r.esc_failovers, 1u);
  EXPECT_EQ(r.final_channel, 1);
  EXPECT_EQ(r.esc_timeouts, 0u);
  // The gap on the bus: window (5 ms) + one period (2 ms), plus the 0.5 ms between the primary's
  // and the standby's answers in this run.
  EXPECT_LE(r.longest_send_gap_ns, kWindow + kPeriod + kMs / 2);
  EXPECT_GT(r.longest_send_gap_ns, kWindow);  // it did wait for the window: not two streams
}

TEST(StandbyGateWithEscOutput, RestartedPrimaryTakesBackAndTheStandbyFallsSilentAfterTheHold) {
  // Dies after sample 300, back (a restart: 200 ms, more than the rejoin gap) at sample 400.
  const FailoverRun r = run(300, 400);
  EXPECT_EQ(r.esc_failovers, 2u);  // to the standby and back
  EXPECT_EQ(r.final_channel, 0);
  EXPECT_EQ(r.esc_timeouts, 0u);
  EXPECT_LE(r.longest_send_gap_ns, kWindow + kPeriod + kMs / 2);
  // Published: the start-up hold, samples 303..400 (301 and 302 are 2 and 4 ms behind the
  // primary's last, inside the window), then the hold after the rejoin (samples 401 .. 400 + hold).
  const std::uint64_t hold = kParams.rejoin_hold_ns / kPeriod;
  EXPECT_EQ(r.standby_published, hold + (400 - 303 + 1) + hold - 1);
}

TEST(StandbyGateWithEscOutput, NoCommandGapWhenEscOutputDiscoversTheRestartedPrimaryLate) {
  // The restarted primary's commands reach the standby at once but esc_output only 200 ms later
  // (a new writer discovered late): the hold keeps the standby's stream on the bus meanwhile.
  EscOutputLogic esc(allocation::make_geometry(model::PlatformKind::kPlanarThrust), {});
  StandbyGate gate(1, kParams);
  esc.arm();
  std::uint64_t last_send = 0, longest = 0;
  for (std::uint64_t k = 10; k < 800; ++k) {
    const std::uint64_t t = k * kPeriod;
    const bool primary_up = k <= 100 || k >= 200;
    const bool esc_sees_primary = k <= 100 || k >= 300;
    bool sent = false;
    if (esc_sees_primary)
      sent |= !esc.on_command(on_channel(0, 3.0, t, t + kMs / 2), t + kMs / 2).superseded;
    if (gate.should_publish(t))
      sent |= !esc.on_command(on_channel(1, 3.0, t, t + kMs), t + kMs).superseded;
    if (primary_up) gate.on_command(0, t);
    EXPECT_NE(esc.on_tick(t + kMs + kMs / 2).zero_reason, ZeroReason::kCommandTimeout) << k;
    if (sent) {
      if (last_send != 0) longest = std::max(longest, t - last_send);
      last_send = t;
    }
  }
  EXPECT_LE(longest, kWindow + kPeriod);
  EXPECT_EQ(esc.active_channel(), 0);
}

}  // namespace
}  // namespace pendant::actuation
