#include "pendant/actuation/esc_output_logic.hpp"

#include <gtest/gtest.h>

#include <limits>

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
    EXPECT_STREQ(e.what(), "esc.yaml: esc_output.command_timeout_ms: 0: must be > 0");
  }
}

}  // namespace
}  // namespace pendant::actuation
