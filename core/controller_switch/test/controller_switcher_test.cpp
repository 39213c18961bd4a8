#include "pendant/controller_switch/controller_switcher.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "pendant/testing/allocation_guard.hpp"

namespace pendant::controller_switch {
namespace {

using model::PlatformKind;

class SwitcherTest : public ::testing::Test {
 protected:
  model::PendulumModel model{model::PendulumParams{}};
  control::ControlParams params{};
  model::Vector10d x = (model::Vector10d() << 0.15, 0.2, 0.2, 0, 0, 0.1, -0.1, 0, 0, 0).finished();
};

TEST_F(SwitcherTest, StartsWithTheInitialControllerAndRefusesUnknownOnes) {
  ControllerSwitcher s(PlatformKind::kPlanarThrust, model, params, "lqr");
  EXPECT_EQ(s.active_name(), "lqr");
  const auto reply = s.request("mpc");
  EXPECT_FALSE(reply.accepted);
  EXPECT_EQ(reply.active, "lqr");
  EXPECT_STREQ(reply.reason.data(), "unknown controller: mpc");
  EXPECT_EQ(s.counters().refused_requests, 1u);
  s.step(x, 0.0);
  EXPECT_EQ(s.active_name(), "lqr") << "a refused request leaves the running controller";
}

TEST_F(SwitcherTest, UnknownInitialControllerThrowsWithTheValidNames) {
  try {
    ControllerSwitcher s(PlatformKind::kMinimalActuated, model, params, "pid");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unknown controller 'pid' for platform ma (valid: lqr, pdplus)");
  }
}

TEST_F(SwitcherTest, SwitchTakesEffectAtTheNextStepAndEqualsTheNewLaw) {
  ControllerSwitcher s(PlatformKind::kPlanarThrust, model, params, "lqr");
  s.step(x, 0.0);
  const auto reply = s.request("pdplus");
  EXPECT_TRUE(reply.accepted);
  EXPECT_EQ(reply.active, "pdplus");
  EXPECT_EQ(s.active_name(), "lqr") << "not before the next step";
  const model::Vector6d u = s.step(x, 0.002);
  EXPECT_EQ(s.active_name(), "pdplus");
  EXPECT_EQ(s.counters().switches, 1u);
  // Bumpless: the output is exactly what a fresh PD+ reset at this state asks.
  auto reference = control::make_controller("pdplus", PlatformKind::kPlanarThrust, model, params);
  reference->reset(x, 0.002);
  EXPECT_TRUE(u.isApprox(reference->step(x, 0.002), 1e-12));
}

TEST_F(SwitcherTest, NonFiniteStateGivesZeroWrench) {
  ControllerSwitcher s(PlatformKind::kOmnidirectional, model, params, "pdplus");
  model::Vector10d bad = x;
  bad(3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(s.step(bad, 0.0), model::Vector6d::Zero());
  EXPECT_EQ(s.counters().non_finite_states, 1u);
}

TEST_F(SwitcherTest, RequestAndStepDoNotAllocate) {
  ControllerSwitcher s(PlatformKind::kPlanarThrust, model, params, "lqr");
  s.step(x, 0.0);
  pendant::testing::AllocationGuard guard;
  s.request("pdplus");
  s.step(x, 0.002);
  s.request("nope");
  s.request("lqr");
  s.step(x, 0.004);
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace pendant::controller_switch
