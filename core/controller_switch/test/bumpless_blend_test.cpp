// BumplessBlend against its invariant (bumpless_blend.hpp): every period's wrench step is at most
// the larger of the two laws' own steps, axis by axis; the command is a convex combination of the
// two laws; the hand-over never takes less than the window and ends on the incoming law alone.
#include "pendant/controller_switch/bumpless_blend.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "pendant/testing/allocation_guard.hpp"

namespace pendant::controller_switch {
namespace {

using model::Vector6d;
constexpr double kDt = 0.002;  // 500 Hz

/// A smooth law output: per axis offset + amplitude sin(w t + phase), random per law.
struct Law {
  Vector6d offset, amplitude, omega, phase;
  Vector6d at(double t) const {
    Vector6d u;
    for (int i = 0; i < 6; ++i) u(i) = offset(i) + amplitude(i) * std::sin(omega(i) * t + phase(i));
    return u;
  }
};

struct BlendRun {
  int periods = 0;           ///< periods until the blend ended (inactive)
  double worst_excess = 0;   ///< max over periods and axes of |du| - max(|du_out|, |du_in|)
  double worst_outside = 0;  ///< how far a command left the segment between the two laws
};
// (Periods past max_window_s, counted as forced, are held to the convex combination only.)

/// Swaps at t0 from `out` to `in`, one call per period, checking the invariant independently.
BlendRun run_blend(BumplessBlend& blend, const Law& out, const Law& in, double t0 = 1.0) {
  BlendRun r;
  Vector6d sent = out.at(t0 - kDt);  // the outgoing law alone before the swap
  blend.start(t0 - kDt, sent, sent);
  for (int k = 0; blend.active() && k < 100000; ++k) {
    const double t = t0 + kDt * k;
    const Vector6d uo = out.at(t), ui = in.at(t);
    const std::uint64_t forced_before = blend.counters().forced_steps;
    const Vector6d u = blend.step(t, uo, ui);
    const bool forced = blend.counters().forced_steps != forced_before;
    // The previous period's law outputs: the incoming law's own step counts from the second
    // blended period on (it was not running before the swap).
    const Vector6d step_out = (uo - out.at(t - kDt)).cwiseAbs();
    const Vector6d step_in = k == 0 ? Vector6d::Zero() : Vector6d((ui - in.at(t - kDt)).cwiseAbs());
    if (blend.active() && !forced) {  // the period it ends may add up to finish_tolerance
      for (int i = 0; i < 6; ++i) {
        const double excess = std::abs(u(i) - sent(i)) - std::max(step_out(i), step_in(i));
        r.worst_excess = std::max(r.worst_excess, excess);
      }
    }
    for (int i = 0; i < 6; ++i) {
      const double lo = std::min(uo(i), ui(i)), hi = std::max(uo(i), ui(i));
      r.worst_outside = std::max(r.worst_outside, std::max(lo - u(i), u(i) - hi));
    }
    if (!blend.active()) {
      EXPECT_TRUE(u.isApprox(ui, 1e-12)) << "the blend ends on the incoming law alone";
    }
    sent = u;
    r.periods = k + 1;
  }
  return r;
}

TEST(BumplessBlend, NoPeriodStepsFurtherThanEitherLawAloneOverManyRandomSwaps) {
  // Two feedback laws of the same swinging state (the pendulum's 0.4 Hz mode and faster ones),
  // with gains up to a factor 5 apart per axis: the gap between the laws is ~1 N where each moves
  // a few mN per period, a hundred times more than the window's 20 periods could hide.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> pos(0.0, 1.0);
  int held_trials = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Law out, in;
    for (int i = 0; i < 6; ++i) {
      const double amplitude = 0.2 + pos(rng);  // N (or N m): the state times the first gain
      out.offset(i) = in.offset(i) = 0.0;
      out.amplitude(i) = amplitude;
      in.amplitude(i) = amplitude * (0.2 + 4.8 * pos(rng));
      out.omega(i) = in.omega(i) = 2.0 * 3.14159265358979 * (0.4 + 2.0 * pos(rng));
      out.phase(i) = in.phase(i) = 6.28318530717959 * pos(rng);
    }
    BumplessBlend blend;
    const BlendRun r = run_blend(blend, out, in, 1.0 + 0.01 * trial);
    // An axis whose remaining gap falls below finish_tolerance (1e-6) ends at once.
    EXPECT_LE(r.worst_excess, BlendParams{}.finish_tolerance + 1e-12) << "trial " << trial;
    EXPECT_LE(r.worst_outside, 1e-12) << "trial " << trial << ": not a convex combination";
    EXPECT_EQ(blend.counters().forced_steps, 0u) << "trial " << trial;
    EXPECT_GE(r.periods, 20) << "never faster than the 40 ms window (20 periods at 500 Hz)";
    if (blend.counters().held_steps > 0) ++held_trials;
  }
  std::printf("%d of 200 swaps rose slower than the window somewhere to keep the invariant\n",
              held_trials);
}

TEST(BumplessBlend, FastMovingLawsHandOverInExactlyTheWindow) {
  // Steps of the laws (amplitude 5 N at 1-3 Hz: ~0.1 N per period) dwarf gap * dt / window, so the
  // invariant never holds the weight back: the hand-over takes the window, 40 ms = 20 periods.
  Law out, in;
  out.offset.setConstant(0.2);
  in.offset.setConstant(-0.2);
  out.amplitude.setConstant(5.0);
  in.amplitude.setConstant(5.0);
  out.omega.setConstant(2.0 * 3.14159265358979 * 2.0);
  in.omega = out.omega;
  out.phase.setZero();
  in.phase.setZero();
  BumplessBlend blend;
  const BlendRun r = run_blend(blend, out, in, 0.0);
  EXPECT_EQ(r.periods, 20);
  EXPECT_EQ(blend.counters().held_steps, 0u);
  EXPECT_LE(r.worst_excess, 1e-12);
}

TEST(BumplessBlend, StandingLawsWithAGapAreHeldThenForcedByTheMaximumWindow) {
  // Both laws constant, 1 N apart on Fx: neither moves, so the invariant allows no rise at all
  // until max_window_s; then the weight rises at dt / window_s (counted as forced).
  Law out, in;
  out.offset.setZero();
  in.offset.setZero();
  in.offset(0) = 1.0;
  out.amplitude.setZero();
  in.amplitude.setZero();
  out.omega.setOnes();
  in.omega.setOnes();
  out.phase.setZero();
  in.phase.setZero();
  BlendParams p;
  p.window_s = 0.04;
  p.max_window_s = 0.101;  // off the period grid: no rounding question at the boundary
  BumplessBlend blend(p);
  blend.start(-kDt, out.at(-kDt), out.at(-kDt));
  int k = 0;
  for (; blend.active() && k < 1000; ++k) {
    const double t = kDt * k;
    const Vector6d u = blend.step(t, out.at(t), in.at(t));
    if (t + kDt < p.max_window_s) {
      EXPECT_EQ(u(0), 0.0) << "held at period " << k;
    }
  }
  // 50 periods held (0.002 .. 0.1 s after the last outgoing period), then 20 forced ones of 0.05.
  EXPECT_EQ(k, 50 + 20);
  EXPECT_EQ(blend.counters().forced_steps, 20u);
  EXPECT_EQ(blend.counters().completed, 1u);
}

TEST(BumplessBlend, EqualLawsEndTheBlendAtOnce) {
  BumplessBlend blend;
  const Vector6d u = Vector6d::Constant(0.3);
  blend.start(0.0, u, u);
  EXPECT_TRUE(blend.step(0.0, u, u).isApprox(u));
  EXPECT_FALSE(blend.active()) << "no gap: nothing to hand over";
}

TEST(BumplessBlend, ZeroWindowSwapsImmediately) {
  BlendParams p;
  p.window_s = 0.0;
  BumplessBlend blend(p);
  blend.start(0.0, Vector6d::Zero(), Vector6d::Zero());
  EXPECT_FALSE(blend.active());
  EXPECT_TRUE(blend.step(0.0, Vector6d::Zero(), Vector6d::Ones()).isApprox(Vector6d::Ones()));
}

TEST(BumplessBlend, InvalidParametersNameTheField) {
  BlendParams p;
  p.max_window_s = 0.01;  // < window_s
  EXPECT_EQ(validate(p).rfind("max_window_s: ", 0), 0u) << validate(p);
  p = BlendParams{};
  p.window_s = std::nan("");
  EXPECT_EQ(validate(p).rfind("window_s: ", 0), 0u) << validate(p);
  EXPECT_THROW(BumplessBlend{p}, std::invalid_argument);
  EXPECT_EQ(validate(BlendParams{}), "");
}

TEST(BumplessBlend, StepDoesNotAllocate) {
  BumplessBlend blend;
  blend.start(0.0, Vector6d::Zero(), Vector6d::Zero());
  pendant::testing::AllocationGuard guard;
  for (int k = 0; k < 50; ++k) blend.step(kDt * k, Vector6d::Zero(), Vector6d::Ones());
  EXPECT_EQ(guard.allocations(), 0u);
}

}  // namespace
}  // namespace pendant::controller_switch
