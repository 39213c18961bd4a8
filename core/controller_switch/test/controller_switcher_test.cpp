#include "pendant/controller_switch/controller_switcher.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

TEST_F(SwitcherTest, WithoutBlendTheSwitchTakesEffectAtTheNextStepAndEqualsTheNewLaw) {
  BlendParams immediate;
  immediate.window_s = 0.0;
  ControllerSwitcher s(PlatformKind::kPlanarThrust, model, params, "lqr", immediate);
  s.step(x, 0.0);
  const auto reply = s.request("pdplus");
  EXPECT_TRUE(reply.accepted);
  EXPECT_EQ(reply.active, "pdplus");
  EXPECT_EQ(s.active_name(), "lqr") << "not before the next step";
  const model::Vector6d u = s.step(x, 0.002);
  EXPECT_EQ(s.active_name(), "pdplus");
  EXPECT_EQ(s.counters().switches, 1u);
  // The output is exactly what a fresh PD+ reset at this state asks.
  auto reference = control::make_controller("pdplus", PlatformKind::kPlanarThrust, model, params);
  reference->reset(x, 0.002);
  EXPECT_TRUE(u.isApprox(reference->step(x, 0.002), 1e-12));
}

TEST_F(SwitcherTest, DefaultSwapBlendsBothLawsThenRunsTheNewLawAlone) {
  // The laws evaluated independently at the same states.
  auto lqr = control::make_controller("lqr", PlatformKind::kPlanarThrust, model, params);
  auto pd = control::make_controller("pdplus", PlatformKind::kPlanarThrust, model, params);
  ControllerSwitcher s(PlatformKind::kPlanarThrust, model, params, "lqr");
  model::Vector10d xk = x;
  lqr->reset(xk, 0.0);
  s.step(xk, 0.0);
  s.request("pdplus");
  bool reset = false;
  int blended = 0;
  for (int k = 1; k < 800; ++k) {  // 1.6 s: past max_window_s (1 s) + the window
    const double t = 0.002 * k;
    xk(0) = 0.15 * std::cos(3.0 * t);  // a moving state, so both laws move every period
    xk(5) = -0.45 * std::sin(3.0 * t);
    const model::Vector6d u = s.step(xk, t);
    if (!reset) {
      pd->reset(xk, t);
      reset = true;
    }
    const model::Vector6d a = lqr->step(xk, t), b = pd->step(xk, t);
    EXPECT_EQ(s.active_name(), "pdplus") << "the command names the incoming law from the swap on";
    if (s.blending()) {
      ++blended;
      for (int i = 0; i < 6; ++i) {
        EXPECT_GE(u(i), std::min(a(i), b(i)) - 1e-12) << "period " << k << " axis " << i;
        EXPECT_LE(u(i), std::max(a(i), b(i)) + 1e-12) << "period " << k << " axis " << i;
      }
    } else {
      EXPECT_TRUE(u.isApprox(b, 1e-12)) << "after the blend: PD+ alone (period " << k << ")";
    }
  }
  EXPECT_GE(blended, 19) << "at least the 40 ms window (the swap period plus 19)";
  EXPECT_EQ(s.blend().counters().completed, 1u);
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
