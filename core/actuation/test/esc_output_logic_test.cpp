#include "pendant/actuation/esc_output_logic.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "channel_command.hpp"
#include "pendant/actuation/esc_output_config.hpp"
#include "pendant/motor/motor_model.hpp"
#include "pendant/testing/allocation_guard.hpp"

namespace pendant::actuation {
namespace {

using model::PlatformKind;
constexpr std::uint64_t kMs = 1'000'000;

WrenchCommand command(double fx, double fy, double mz, std::uint64_t t_ns) {
  WrenchCommand c;
  c.wrench_b << fx, fy, 0.0, 0.0, 0.0, mz;
  c.received_ns = t_ns;
  c.source_sample_ns = t_ns - 2 * kMs;
  c.source_seq = 42;
  return c;
}

bool all_zero(const EscOutput& o) {
  for (int i = 0; i < o.rotor_count; ++i) {
    if (o.thrust_n(i) != 0.0 || o.raw_command[static_cast<std::size_t>(i)] != 0) return false;
  }
  return true;
}

class EscOutputLogicTest : public ::testing::Test {
 protected:
  EscOutputLogic logic{allocation::make_geometry(PlatformKind::kPlanarThrust), EscOutputParams{}};
};

TEST_F(EscOutputLogicTest, DisarmedSendsZeroWhateverTheCommand) {
  const auto out = logic.on_command(command(5.0, 0.0, 0.0, 100 * kMs), 100 * kMs);
  EXPECT_EQ(out.zero_reason, ZeroReason::kDisarmed);
  EXPECT_TRUE(all_zero(out));
  EXPECT_EQ(out.rotor_count, 6);
}

TEST_F(EscOutputLogicTest, ArmedFollowsCommandAndThrustsReproduceTheWrench) {
  logic.arm();
  EXPECT_EQ(logic.on_tick(100 * kMs).zero_reason, ZeroReason::kNoCommandYet);
  const auto out = logic.on_command(command(3.0, -1.0, 0.5, 100 * kMs), 100 * kMs);
  ASSERT_EQ(out.zero_reason, ZeroReason::kNone);
  EXPECT_TRUE(out.reachable);
  // The thrusts produce the commanded [Fx, Fy, Mz] through the paper's A_p, and nothing else.
  EXPECT_NEAR(out.achieved_wrench_b(0), 3.0, 1e-6);
  EXPECT_NEAR(out.achieved_wrench_b(1), -1.0, 1e-6);
  EXPECT_NEAR(out.achieved_wrench_b(5), 0.5, 1e-6);
  EXPECT_NEAR(out.achieved_wrench_b.segment<3>(2).norm(), 0.0, 1e-12);
  for (int i = 0; i < 6; ++i) {
    EXPECT_GE(out.thrust_n(i), 0.0);
    EXPECT_LE(out.thrust_n(i), 9.0);
    EXPECT_EQ(out.raw_command[static_cast<std::size_t>(i)],
              motor::command_from_thrust(out.thrust_n(i)));
  }
  EXPECT_EQ(out.source_seq, 42u);
}

TEST_F(EscOutputLogicTest, WatchdogZeroesAfterTimeoutAndRecoversOnFreshCommand) {
  logic.arm();
  logic.on_command(command(3.0, 0.0, 0.0, 100 * kMs), 100 * kMs);
  EXPECT_EQ(logic.on_tick(118 * kMs).zero_reason, ZeroReason::kNone);  // source 20 ms old at 118
  const auto late = logic.on_tick(121 * kMs);
  EXPECT_EQ(late.zero_reason, ZeroReason::kCommandTimeout);
  EXPECT_TRUE(all_zero(late));
  EXPECT_EQ(logic.counters().command_timeouts, 1u);
  EXPECT_EQ(logic.on_command(command(3.0, 0.0, 0.0, 130 * kMs), 130 * kMs).zero_reason,
            ZeroReason::kNone);
  EXPECT_EQ(logic.arm_state(), ArmState::kArmed);
}

TEST_F(EscOutputLogicTest, NextDeadlineIsTheFirstInstantTheWatchdogZeroes) {
  constexpr auto kNone = std::numeric_limits<std::uint64_t>::max();
  EXPECT_EQ(logic.next_deadline_ns(), kNone);  // disarmed: nothing to time
  logic.arm();
  EXPECT_EQ(logic.next_deadline_ns(), kNone);  // no command yet: already zero
  // Received at 100 ms, its sample taken at 98 ms: the 20 ms source-age limit comes first.
  logic.on_command(command(3.0, 0.0, 0.0, 100 * kMs), 100 * kMs);
  const std::uint64_t deadline = logic.next_deadline_ns();
  EXPECT_EQ(deadline, 118 * kMs + 1);
  EXPECT_EQ(logic.on_tick(deadline - 1).zero_reason, ZeroReason::kNone);
  EXPECT_EQ(logic.on_tick(deadline).zero_reason, ZeroReason::kStaleSource);
  EXPECT_EQ(logic.next_deadline_ns(), kNone);  // zero already
  // A command whose sample is fresh: now the receipt timeout is the earlier limit.
  WrenchCommand fresh = command(3.0, 0.0, 0.0, 200 * kMs);
  fresh.source_sample_ns = 200 * kMs;
  logic.on_command(fresh, 200 * kMs);
  EXPECT_EQ(logic.next_deadline_ns(), 220 * kMs + 1);
  logic.disarm();
  EXPECT_EQ(logic.next_deadline_ns(), kNone);
}

TEST_F(EscOutputLogicTest, StaleSourceSampleZeroes) {
  logic.arm();
  auto c = command(3.0, 0.0, 0.0, 100 * kMs);
  c.source_sample_ns = 70 * kMs;  // the estimate behind it was 30 ms old
  EXPECT_EQ(logic.on_command(c, 100 * kMs).zero_reason, ZeroReason::kStaleSource);
  EXPECT_EQ(logic.counters().stale_sources, 1u);
}

TEST_F(EscOutputLogicTest, NonFiniteCommandLatchesFailsafeUntilExplicitArm) {
  logic.arm();
  auto bad = command(3.0, 0.0, 0.0, 100 * kMs);
  bad.wrench_b(1) = std::numeric_limits<double>::quiet_NaN();
  const auto out = logic.on_command(bad, 100 * kMs);
  EXPECT_EQ(out.zero_reason, ZeroReason::kNonFiniteCommand);
  EXPECT_TRUE(all_zero(out));
  EXPECT_EQ(logic.arm_state(), ArmState::kFailsafe);
  // A good command does not re-arm.
  EXPECT_EQ(logic.on_command(command(3.0, 0.0, 0.0, 102 * kMs), 102 * kMs).zero_reason,
            ZeroReason::kFailsafe);
  logic.arm();
  EXPECT_EQ(logic.on_command(command(3.0, 0.0, 0.0, 104 * kMs), 104 * kMs).zero_reason,
            ZeroReason::kNone);
  EXPECT_EQ(logic.counters().non_finite_commands, 1u);
}

TEST(EscOutputLogic, LatchFaultsTurnsATimeoutIntoFailsafe) {
  EscOutputParams p;
  p.latch_faults = true;
  EscOutputLogic logic{allocation::make_geometry(PlatformKind::kMinimalActuated), p};
  logic.arm();
  logic.on_command(command(1.0, 0.0, 0.0, 100 * kMs), 100 * kMs);
  EXPECT_EQ(logic.on_tick(125 * kMs).zero_reason, ZeroReason::kFailsafe);
  EXPECT_EQ(logic.on_command(command(1.0, 0.0, 0.0, 126 * kMs), 126 * kMs).zero_reason,
            ZeroReason::kFailsafe);
}

TEST(EscOutputLogic, OmnidirectionalUsesAllSixAxes) {
  EscOutputLogic logic{allocation::make_geometry(PlatformKind::kOmnidirectional),
                       EscOutputParams{}};
  logic.arm();
  WrenchCommand c = command(0.0, 0.0, 0.0, 100 * kMs);
  c.wrench_b << 1.0, -0.5, 2.0, 0.1, -0.2, 0.3;
  const auto out = logic.on_command(c, 100 * kMs);
  ASSERT_TRUE(out.reachable);
  EXPECT_EQ(out.rotor_count, 8);
  EXPECT_TRUE(out.achieved_wrench_b.isApprox(c.wrench_b, 1e-6));
}

TEST_F(EscOutputLogicTest, StepsDoNotAllocate) {
  logic.arm();
  const auto c = command(3.0, 1.0, 0.2, 100 * kMs);
  pendant::testing::AllocationGuard guard;
  logic.on_command(c, 100 * kMs);
  logic.on_tick(101 * kMs);
  logic.on_tick(150 * kMs);
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(EscOutputConfig, LoadsAndRejects) {
  const auto ok = config::ConfigNode::parse("esc_output:\n  command_timeout_ms: 15\n", "esc.yaml");
  EXPECT_EQ(load_esc_output_params(ok.child("esc_output")).command_timeout_ns, 15 * kMs);
  const auto bad = config::ConfigNode::parse("esc_output:\n  command_timeout_ms: 0\n", "esc.yaml");
  try {
    load_esc_output_params(bad.child("esc_output"));
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "esc.yaml: esc_output.command_timeout_ms: 0: must be in [0.001, 1e6] ms");
  }
}

// --- Watchdog latch: a short fault recovers on its own, a long one needs an explicit arm. ---

EscOutputParams latching() {
  EscOutputParams p;
  p.latch_after_ns = 500 * kMs;
  return p;
}

TEST(EscOutputLogic, FaultOutlastingLatchAfterNeedsAnExplicitArm) {
  // latch_after 500 ms: commands stop at 100 ms; zero from 120 ms on, failsafe from 620 ms.
  EscOutputLogic logic{allocation::make_geometry(PlatformKind::kPlanarThrust), latching()};
  logic.arm();
  logic.on_command(command(3.0, 0.0, 0.0, 100 * kMs), 100 * kMs);
  EXPECT_EQ(logic.on_tick(121 * kMs).zero_reason, ZeroReason::kCommandTimeout);
  EXPECT_EQ(logic.on_tick(600 * kMs).zero_reason, ZeroReason::kCommandTimeout);
  const auto latched = logic.on_tick(622 * kMs);
  EXPECT_EQ(latched.zero_reason, ZeroReason::kFailsafe);
  EXPECT_TRUE(all_zero(latched));
  EXPECT_EQ(logic.arm_state(), ArmState::kFailsafe);
  // The controller comes back: still zero until the operator arms again.
  EXPECT_EQ(logic.on_command(command(3.0, 0.0, 0.0, 700 * kMs), 700 * kMs).zero_reason,
            ZeroReason::kFailsafe);
  logic.arm();
  EXPECT_EQ(logic.on_command(command(3.0, 0.0, 0.0, 710 * kMs), 710 * kMs).zero_reason,
            ZeroReason::kNone);
  EXPECT_EQ(logic.counters().command_timeouts, 1u);
  EXPECT_EQ(logic.counters().failsafe_entries, 1u);
}

TEST(EscOutputLogic, StaleEstimateStreamLatchesEvenThoughCommandsKeepComing) {
  // The estimator lost its sensors and keeps predicting: commands arrive every 2 ms but all derive
  // from the sample at 100 ms. Zero once that sample is 20 ms old, failsafe 500 ms later.
  EscOutputLogic logic{allocation::make_geometry(PlatformKind::kPlanarThrust), latching()};
  logic.arm();
  std::uint64_t t = 100 * kMs;
  auto c = command(3.0, 0.0, 0.0, t);
  c.source_sample_ns = 100 * kMs;
  EXPECT_EQ(logic.on_command(c, t).zero_reason, ZeroReason::kNone);
  ZeroReason last = ZeroReason::kNone;
  std::uint64_t first_zero = 0;
  std::uint32_t seq = 1;
  for (t = 102 * kMs; t <= 700 * kMs; t += 2 * kMs) {
    c.received_ns = t;
    c.source_seq = seq++;
    c.source_sample_ns += 1;  // newer, so not a duplicate, but still 100 ms old
    last = logic.on_command(c, t).zero_reason;
    if (last != ZeroReason::kNone && first_zero == 0) first_zero = t;
  }
  EXPECT_GT(first_zero, 120 * kMs - 2 * kMs);
  EXPECT_LE(first_zero, 122 * kMs);  // within one period of the 20 ms limit
  EXPECT_EQ(last, ZeroReason::kFailsafe);
  EXPECT_GT(logic.counters().stale_sources, 250u);
}

TEST(EscOutputLogic, ByDefaultAFaultLatchesAfterHalfASecond) {
  // The default is the vehicle's: a timeout lasting 500 ms latches failsafe until arm().
  EscOutputLogic logic{allocation::make_geometry(PlatformKind::kPlanarThrust), EscOutputParams{}};
  logic.arm();
  logic.on_command(command(1.0, 0.0, 0.0, 100 * kMs), 100 * kMs);
  EXPECT_EQ(logic.on_tick(130 * kMs).zero_reason, ZeroReason::kCommandTimeout);  // fault from here
  EXPECT_EQ(logic.on_tick(629 * kMs).zero_reason, ZeroReason::kCommandTimeout);
  EXPECT_EQ(logic.on_tick(630 * kMs).zero_reason, ZeroReason::kFailsafe);
  EXPECT_EQ(logic.on_command(command(1.0, 0.0, 0.0, 631 * kMs), 631 * kMs).zero_reason,
            ZeroReason::kFailsafe);
  logic.arm();
  EXPECT_EQ(logic.on_command(command(1.0, 0.0, 0.0, 700 * kMs), 700 * kMs).zero_reason,
            ZeroReason::kNone);
}

TEST(EscOutputLogic, LatchAfterZeroNeverLatches) {
  EscOutputParams p;
  p.latch_after_ns = 0;
  EscOutputLogic logic{allocation::make_geometry(PlatformKind::kPlanarThrust), p};
  logic.arm();
  logic.on_command(command(1.0, 0.0, 0.0, 100 * kMs), 100 * kMs);
  EXPECT_EQ(logic.on_tick(130 * kMs).zero_reason, ZeroReason::kCommandTimeout);
  EXPECT_EQ(logic.on_tick(10'000 * kMs).zero_reason, ZeroReason::kCommandTimeout);
  EXPECT_EQ(logic.on_command(command(1.0, 0.0, 0.0, 10'001 * kMs), 10'001 * kMs).zero_reason,
            ZeroReason::kNone);
}

TEST_F(EscOutputLogicTest, InfiniteCommandIsTreatedAsNonFinite) {
  logic.arm();
  auto bad = command(3.0, 0.0, 0.0, 100 * kMs);
  bad.wrench_b(5) = -std::numeric_limits<double>::infinity();
  const auto out = logic.on_command(bad, 100 * kMs);
  EXPECT_EQ(out.zero_reason, ZeroReason::kNonFiniteCommand);
  EXPECT_TRUE(all_zero(out));
  EXPECT_EQ(logic.on_tick(101 * kMs).zero_reason, ZeroReason::kFailsafe);
}

TEST_F(EscOutputLogicTest, OutputIsFiniteAndBoundedForHugeCommands) {
  logic.arm();
  const auto out = logic.on_command(command(1e300, -1e300, 1e300, 100 * kMs), 100 * kMs);
  EXPECT_FALSE(out.reachable);
  for (int i = 0; i < out.rotor_count; ++i) {
    EXPECT_TRUE(std::isfinite(out.thrust_n(i)));
    EXPECT_GE(out.thrust_n(i), 0.0);
    EXPECT_LE(out.thrust_n(i), logic.geometry().max_thrust_n);
    EXPECT_GE(out.raw_command[static_cast<std::size_t>(i)], 0);
    EXPECT_LE(out.raw_command[static_cast<std::size_t>(i)], 8191);  // RawCommand full scale
  }
}

// --- Duplicates and out-of-order commands on one channel. ---

TEST_F(EscOutputLogicTest, DuplicateAndOlderCommandsAreNotSent) {
  logic.arm();
  auto c = command(3.0, 0.0, 0.0, 100 * kMs);
  EXPECT_FALSE(logic.on_command(c, 100 * kMs).superseded);
  c.received_ns = 101 * kMs;
  EXPECT_TRUE(logic.on_command(c, 101 * kMs).superseded);  // same sample again
  auto older = command(9.0, 0.0, 0.0, 100 * kMs);
  older.source_sample_ns = c.source_sample_ns - 2 * kMs;
  EXPECT_TRUE(logic.on_command(older, 101 * kMs).superseded);
  EXPECT_EQ(logic.counters().out_of_order, 2u);
  // The output still follows the first command (3 N along x), not the older 9 N one.
  const auto out = logic.on_tick(102 * kMs);
  EXPECT_NEAR(out.achieved_wrench_b(0), 3.0, 1e-6);
}

TEST_F(EscOutputLogicTest, TwoSensorsSampledAtOneInstantAreBothFollowed) {
  // Attitude and velocity taken on the same flight-controller tick: two commands with one sample
  // time and different sensor seqs. The second (computed with both updates) is sent, not dropped.
  logic.arm();
  auto from_attitude = command(3.0, 0.0, 0.0, 100 * kMs);
  from_attitude.source_seq = 500;
  EXPECT_FALSE(logic.on_command(from_attitude, 100 * kMs).superseded);
  auto from_velocity = command(4.0, 0.0, 0.0, 100 * kMs);
  from_velocity.source_seq = 100;  // the velocity stream counts its own samples
  from_velocity.received_ns = 100 * kMs + 200'000;
  EXPECT_FALSE(logic.on_command(from_velocity, from_velocity.received_ns).superseded);
  EXPECT_EQ(logic.counters().out_of_order, 0u);
  EXPECT_NEAR(logic.on_tick(101 * kMs).achieved_wrench_b(0), 4.0, 1e-6);
}

// --- Hot standby: arbitration on the command streams' sample times. ---

using test_support::on_channel;

TEST_F(EscOutputLogicTest, StandbyIsNotSentWhileThePrimaryAnswers) {
  logic.arm();
  for (std::uint64_t k = 50; k < 100; ++k) {
    const std::uint64_t t = 2 * k * kMs;
    EXPECT_FALSE(logic.on_command(on_channel(0, 3.0, t, t + kMs / 2), t + kMs / 2).superseded);
    EXPECT_TRUE(logic.on_command(on_channel(1, 2.0, t, t + kMs), t + kMs).superseded);
  }
  EXPECT_EQ(logic.active_channel(), 0);
  EXPECT_EQ(logic.counters().failovers, 0u);
  EXPECT_EQ(logic.counters().superseded, 50u);
}

TEST_F(EscOutputLogicTest, StandbyTakesOverWithinTheWindowWhenThePrimaryStops) {
  // 500 Hz samples; the primary answers up to sample 99 (t = 198 ms) and dies. The standby takes
  // over at the first of its commands whose sample is more than failover_window (5 ms) newer than
  // the primary's last: the gap on the bus is at most window + one period = 7 ms, far below the
  // 20 ms watchdog, which never fires.
  logic.arm();
  std::uint64_t last_primary_send = 0, first_standby_send = 0;
  for (std::uint64_t k = 50; k < 150; ++k) {
    const std::uint64_t t = 2 * k * kMs;
    if (k < 100) {
      EXPECT_FALSE(logic.on_command(on_channel(0, 3.0, t, t + kMs / 2), t + kMs / 2).superseded);
      last_primary_send = t + kMs / 2;
    }
    const auto out = logic.on_command(on_channel(1, 2.0, t, t + kMs), t + kMs);
    if (!out.superseded && first_standby_send == 0) {
      first_standby_send = t + kMs;
      EXPECT_EQ(out.zero_reason, ZeroReason::kNone);
      EXPECT_NEAR(out.achieved_wrench_b(0), 2.0, 1e-6);  // the standby's own command
    }
    EXPECT_NE(logic.on_tick(t + kMs + kMs / 2).zero_reason, ZeroReason::kCommandTimeout);
  }
  ASSERT_GT(first_standby_send, 0u);
  EXPECT_LE(first_standby_send - last_primary_send, 7 * kMs);
  EXPECT_EQ(logic.active_channel(), 1);
  EXPECT_EQ(logic.counters().failovers, 1u);
  EXPECT_EQ(logic.counters().command_timeouts, 0u);
  EXPECT_EQ(logic.arm_state(), ArmState::kArmed);
}

TEST_F(EscOutputLogicTest, RestartedPrimaryTakesBackControl) {
  logic.arm();
  // Only the standby is alive (the primary never answered since arming).
  for (std::uint64_t k = 50; k < 60; ++k) {
    const std::uint64_t t = 2 * k * kMs;
    EXPECT_FALSE(logic.on_command(on_channel(1, 2.0, t, t + kMs), t + kMs).superseded);
  }
  EXPECT_EQ(logic.active_channel(), 1);
  // The primary answers the current sample: it is preferred and takes over at its next sample.
  const std::uint64_t t = 120 * kMs;
  logic.on_command(on_channel(1, 2.0, t, t + kMs / 2), t + kMs / 2);
  // Its answer to a sample the standby already answered is not sent twice.
  EXPECT_TRUE(logic.on_command(on_channel(0, 3.0, t, t + kMs), t + kMs).superseded);
  EXPECT_EQ(logic.active_channel(), 0);
  const auto next = logic.on_command(on_channel(0, 3.0, t + 2 * kMs, t + 3 * kMs), t + 3 * kMs);
  EXPECT_FALSE(next.superseded);
  EXPECT_NEAR(next.achieved_wrench_b(0), 3.0, 1e-6);
}

TEST_F(EscOutputLogicTest, NonFiniteStandbyIsExcludedAndThePrimaryFliesOn) {
  logic.arm();
  const std::uint64_t t = 100 * kMs;
  logic.on_command(on_channel(0, 3.0, t, t), t);
  auto bad = on_channel(1, 0.0, t, t);
  bad.wrench_b(0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(logic.on_command(bad, t).superseded);
  EXPECT_EQ(logic.arm_state(), ArmState::kArmed);
  EXPECT_EQ(logic.counters().non_finite_commands, 1u);
  // The primary dies: the broken standby must not take over; the watchdog zeroes instead.
  for (std::uint64_t k = 1; k <= 15; ++k) {
    const std::uint64_t tk = t + 2 * k * kMs;
    EXPECT_TRUE(logic.on_command(on_channel(1, 2.0, tk, tk), tk).superseded);
  }
  EXPECT_EQ(logic.on_tick(t + 31 * kMs).zero_reason, ZeroReason::kCommandTimeout);
}

TEST_F(EscOutputLogicTest, NonFiniteOnTheActiveChannelLatchesFailsafe) {
  logic.arm();
  const std::uint64_t t = 100 * kMs;
  logic.on_command(on_channel(0, 3.0, t, t), t);
  auto bad = on_channel(0, 0.0, t + 2 * kMs, t + 2 * kMs);
  bad.wrench_b(3) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(logic.on_command(bad, t + 2 * kMs).zero_reason, ZeroReason::kNonFiniteCommand);
  // The standby's good command does not bring the thrust back: a broken controller latches.
  EXPECT_EQ(logic.on_command(on_channel(1, 2.0, t + 4 * kMs, t + 4 * kMs), t + 4 * kMs).zero_reason,
            ZeroReason::kFailsafe);
}

TEST_F(EscOutputLogicTest, ForeignChannelIsIgnored) {
  logic.arm();
  const auto out = logic.on_command(on_channel(kMaxChannels, 3.0, 100 * kMs, 100 * kMs), 100 * kMs);
  EXPECT_TRUE(out.superseded);
  EXPECT_EQ(logic.counters().bad_channel, 1u);
  EXPECT_EQ(logic.active_channel(), -1);
  EXPECT_EQ(logic.on_tick(101 * kMs).zero_reason, ZeroReason::kNoCommandYet);
}

TEST_F(EscOutputLogicTest, ArbitrationDoesNotAllocate) {
  logic.arm();
  pendant::testing::AllocationGuard guard;
  for (std::uint64_t k = 50; k < 80; ++k) {
    const std::uint64_t t = 2 * k * kMs;
    if (k < 60) logic.on_command(on_channel(0, 3.0, t, t), t);
    logic.on_command(on_channel(1, 2.0, t, t + kMs), t + kMs);
    logic.on_tick(t + kMs);
  }
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(EscOutputConfig, FailoverWindowMustBeatTheWatchdog) {
  const auto ok = config::ConfigNode::parse(
      "esc_output:\n  failover_window_ms: 4\n  latch_after_ms: 0\n", "esc.yaml");
  const auto p = load_esc_output_params(ok.child("esc_output"));
  EXPECT_EQ(p.failover_window_ns, 4 * kMs);
  EXPECT_EQ(p.latch_after_ns, 0u);
  const auto bad = config::ConfigNode::parse(
      "esc_output:\n  command_timeout_ms: 20\n  failover_window_ms: 25\n", "esc.yaml");
  try {
    load_esc_output_params(bad.child("esc_output"));
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "esc.yaml: esc_output.failover_window_ms: 25: must be below command_timeout_ms");
  }
  // Negative, rounding to 0 ns where 0 is not "off", overflowing the ns count (fuzz finding).
  for (const char* text :
       {"esc_output:\n  latch_after_ms: -1\n", "esc_output:\n  latch_after_ms: 1e-9\n",
        "esc_output:\n  max_source_age_ms: 1e-30\n",
        "esc_output:\n  failover_window_ms: 1e308\n"}) {
    const auto node = config::ConfigNode::parse(text, "esc.yaml");
    EXPECT_THROW(load_esc_output_params(node.child("esc_output")), config::ConfigError) << text;
  }
}

// The ground link: off by default, a vehicle whose operator link drops keeps flying its loop.
TEST_F(EscOutputLogicTest, ByDefaultALostGroundLinkNeverDisarms) {
  logic.arm();
  // 10 s of fresh commands, no operator heartbeat at all.
  for (std::uint64_t t = 100 * kMs; t < 10'100 * kMs; t += 2 * kMs) {
    ASSERT_EQ(logic.on_command(command(3.0, 0.0, 0.0, t), t).zero_reason, ZeroReason::kNone) << t;
  }
  EXPECT_EQ(logic.arm_state(), ArmState::kArmed);
  EXPECT_EQ(logic.counters().ground_link_disarms, 0u);
}

class GroundLinkTest : public ::testing::Test {
 protected:
  static EscOutputParams params() {
    EscOutputParams p;
    p.ground_link_timeout_ns = 500 * kMs;
    return p;
  }
  EscOutputLogic logic{allocation::make_geometry(PlatformKind::kPlanarThrust), params()};
};

TEST_F(GroundLinkTest, ConfiguredItDisarmsTheFirstStepPastTheTimeoutAndStaysDisarmed) {
  logic.arm();
  std::uint64_t t = 100 * kMs;
  // Heartbeats every 100 ms until 1.0 s, commands every 2 ms throughout.
  for (; t <= 1'000 * kMs; t += 2 * kMs) {
    if (t % (100 * kMs) == 0) logic.on_ground_heartbeat(t);
    ASSERT_EQ(logic.on_command(command(3.0, 0.0, 0.0, t), t).zero_reason, ZeroReason::kNone) << t;
  }
  // The last heartbeat came at 1.0 s: live up to 1.5 s inclusive, disarmed one step past it.
  for (; t <= 1'500 * kMs; t += 2 * kMs) {
    ASSERT_EQ(logic.on_command(command(3.0, 0.0, 0.0, t), t).zero_reason, ZeroReason::kNone) << t;
  }
  EXPECT_EQ(logic.next_deadline_ns(), 1'500 * kMs + 1);  // the link's, before the commands'
  const auto out = logic.on_tick(1'500 * kMs + 1);
  EXPECT_EQ(out.zero_reason, ZeroReason::kDisarmed);
  EXPECT_TRUE(all_zero(out));
  EXPECT_EQ(logic.arm_state(), ArmState::kDisarmed);
  EXPECT_EQ(logic.counters().ground_link_disarms, 1u);
  // The link back and commands flowing do not re-arm: only the operator's arm does.
  logic.on_ground_heartbeat(1'600 * kMs);
  EXPECT_EQ(logic.on_command(command(3.0, 0.0, 0.0, 1'602 * kMs), 1'602 * kMs).zero_reason,
            ZeroReason::kDisarmed);
  logic.arm();
  EXPECT_EQ(logic.on_command(command(3.0, 0.0, 0.0, 1'604 * kMs), 1'604 * kMs).zero_reason,
            ZeroReason::kNone);
  EXPECT_EQ(logic.counters().ground_link_disarms, 1u);
}

TEST_F(GroundLinkTest, TheTimeoutRunsFromTheArmWhenNoHeartbeatCame) {
  logic.on_ground_heartbeat(10 * kMs);  // long before the arm: does not count against it
  logic.arm();
  EXPECT_EQ(logic.on_command(command(3.0, 0.0, 0.0, 2'000 * kMs), 2'000 * kMs).zero_reason,
            ZeroReason::kNone);
  EXPECT_EQ(logic.on_command(command(3.0, 0.0, 0.0, 2'500 * kMs), 2'500 * kMs).zero_reason,
            ZeroReason::kNone);
  EXPECT_EQ(logic.on_tick(2'500 * kMs + 1).zero_reason, ZeroReason::kDisarmed);
  EXPECT_EQ(logic.counters().ground_link_disarms, 1u);
}

TEST(EscOutputConfig, GroundLinkTimeoutIsOffOrAtLeastTheCommandWatchdog) {
  const auto off = config::ConfigNode::parse("esc_output: {}\n", "esc.yaml");
  EXPECT_EQ(load_esc_output_params(off.child("esc_output")).ground_link_timeout_ns, 0u);
  const auto on =
      config::ConfigNode::parse("esc_output:\n  ground_link_timeout_ms: 1500\n", "esc.yaml");
  EXPECT_EQ(load_esc_output_params(on.child("esc_output")).ground_link_timeout_ns, 1'500 * kMs);
  const auto bad = config::ConfigNode::parse(
      "esc_output:\n  command_timeout_ms: 20\n  ground_link_timeout_ms: 10\n", "esc.yaml");
  try {
    load_esc_output_params(bad.child("esc_output"));
    FAIL();
  } catch (const config::ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "esc.yaml: esc_output.ground_link_timeout_ms: 10: must be 0 (never) or at least "
                 "command_timeout_ms");
  }
  const auto negative =
      config::ConfigNode::parse("esc_output:\n  ground_link_timeout_ms: -1\n", "esc.yaml");
  EXPECT_THROW(load_esc_output_params(negative.child("esc_output")), config::ConfigError);
}

}  // namespace
}  // namespace pendant::actuation
