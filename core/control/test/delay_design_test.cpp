// The delay-robust presets and the design functions (delay_design.hpp): every platform x law of
// the "delay_robust" presets is stable for every delay of a 1 ms grid up to 20 ms (finer than the
// design's 2 ms grid), with and without the 30 ms rotor lag, and without the lag its slowest mode
// keeps at least 1 / 1.5 of its delay-free decay rate (the linear counterpart of "settles within
// 1.5 x"); PD+ on
// pt/ma damps the second pendulum mode (time constant <= 5 s, no delay). The design functions
// improve on their start where it was fragile.
// GCC 12 at -O3 reports false null dereferences inside Eigen's dynamic storage (as in lqr.cpp).
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include "pendant/control/delay_design.hpp"

#include "pendant/control/lqr.hpp"

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <numbers>
#include <string>

namespace pendant::control {
namespace {

using model::PlatformKind;

const model::PendulumModel& paper_model() {
  static const model::PendulumModel m{model::PendulumParams{}};
  return m;
}

ControlParams preset(const std::string& law, const std::string& name, PlatformKind k) {
  ControlParams p;
  if (law == "lqr") p.lqr_by_platform[static_cast<std::size_t>(k)] = *lqr_preset(name, k);
  if (law == "pdplus") p.pdplus_by_platform[static_cast<std::size_t>(k)] = *pdplus_preset(name, k);
  return p;
}

struct Case {
  PlatformKind platform;
  const char* law;
};

class DelayRobustPreset : public ::testing::TestWithParam<Case> {};

TEST_P(DelayRobustPreset, StableAndFastUpToTwentyMilliseconds) {
  const auto [platform, law] = GetParam();
  const LinearModel lin = linearize(paper_model(), platform);
  const Eigen::MatrixXd k =
      linear_gain(paper_model(), platform, law, preset(law, "delay_robust", platform));
  SampledLoop loop;
  const double nominal =
      decay_rate_per_s(delayed_spectral_radius(lin.A, lin.B, k, 0.0, loop), 0.002);
  EXPECT_GT(nominal, 0.0);
  for (const double lag : {0.0, 0.03}) {
    loop.actuator_time_constant_s = lag;
    const auto rep = linear_delay_margin(lin.A, lin.B, k, loop, 0.020, 0.001);
    EXPECT_NEAR(rep.margin_s, 0.020, 1e-12)
        << "lag " << lag << ": worst rho " << rep.worst_spectral_radius << " at "
        << rep.worst_delay_s;
    // The claim is on the transport delay; with the rotor lag on top only stability is.
    if (lag == 0.0) {
      EXPECT_GE(decay_rate_per_s(rep.worst_spectral_radius, 0.002), nominal / 1.5)
          << "nominal decay " << nominal << " 1/s, worst at " << rep.worst_delay_s;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllPlatformsAndLaws, DelayRobustPreset,
                         ::testing::Values(Case{PlatformKind::kOmnidirectional, "lqr"},
                                           Case{PlatformKind::kPlanarThrust, "lqr"},
                                           Case{PlatformKind::kMinimalActuated, "lqr"},
                                           Case{PlatformKind::kOmnidirectional, "pdplus"},
                                           Case{PlatformKind::kPlanarThrust, "pdplus"},
                                           Case{PlatformKind::kMinimalActuated, "pdplus"}));

// The second pendulum mode (open loop 4.86 Hz): under the delay-robust PD+ of pt/ma its
// closed-loop pair (the eigenvalues of A - B K near 2 pi 4.86 rad/s) decays with a time constant
// <= 5 s; under the paper's experimental gains it is far slower (the 3-4 mrad ripple).
TEST(DelayRobustPreset, PdPlusDampsTheSecondMode) {
  const LinearModel lin = linearize(paper_model(), PlatformKind::kPlanarThrust);
  const double w2 = 2.0 * std::numbers::pi * open_loop_mode_frequencies_hz(lin.A).back();
  auto second_mode_tau = [&](const std::string& name) {
    const Eigen::MatrixXd k = linear_gain(paper_model(), PlatformKind::kPlanarThrust, "pdplus",
                                          preset("pdplus", name, PlatformKind::kPlanarThrust));
    const Eigen::VectorXcd eig = (lin.A - lin.B * k).eigenvalues();
    std::complex<double> nearest = eig(0);
    for (Eigen::Index i = 0; i < eig.size(); ++i)
      if (std::abs(eig(i) - std::complex<double>(0.0, w2)) <
          std::abs(nearest - std::complex<double>(0.0, w2)))
        nearest = eig(i);
    return -1.0 / nearest.real();
  };
  EXPECT_LE(second_mode_tau("delay_robust"), 5.0);
  EXPECT_GT(second_mode_tau("paper_experiment"), 10.0);
}

// The LQR design on a platform whose unscaled weights are fragile with delay: the paper's Q with
// R = 1e-3 (a stiff loop) is unstable at 20 ms; the design must return a loop stable over the grid.
TEST(DelayDesign, LqrRepairsAFragileWeighting) {
  LqrParams stiff;
  stiff.r_diag *= 1e-3;
  DelayDesignSpec spec;
  spec.delay_step_s = 0.005;
  spec.stability_time_constants_s = {};
  const auto d = design_lqr_for_delay(paper_model(), PlatformKind::kPlanarThrust, stiff, spec);
  EXPECT_GT(d.unscaled.worst_spectral_radius, 1.0);
  EXPECT_LT(d.robustness.worst_spectral_radius, 1.0);
  EXPECT_GT(std::max(d.r_force, d.r_moment), 1.0);
  EXPECT_NEAR(d.params.r_diag(0), 1e-3 * d.r_force, 1e-12);
  EXPECT_NEAR(d.params.r_diag(5), 1e-3 * d.r_moment, 1e-12);
}

}  // namespace
}  // namespace pendant::control
