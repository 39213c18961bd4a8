// The offline loop with test controllers whose effect is known independently of the loop.
#include "pendant/offline/simulation.hpp"

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>

namespace po = pendant::offline;
namespace pm = pendant::model;
namespace pa = pendant::allocation;

namespace {

class ConstantController final : public pendant::control::Controller {
 public:
  explicit ConstantController(const pm::Vector6d& u) : u_(u) {}
  std::string_view name() const noexcept override { return "constant"; }
  void reset(const pm::Vector10d&, double) noexcept override {}
  pm::Vector6d step(const pm::Vector10d&, double) noexcept override { return u_; }

 private:
  pm::Vector6d u_;
};

class LinearController final : public pendant::control::Controller {
 public:
  explicit LinearController(const Eigen::Matrix<double, 6, 10>& k) : k_(k) {}
  std::string_view name() const noexcept override { return "linear"; }
  void reset(const pm::Vector10d&, double) noexcept override {}
  pm::Vector6d step(const pm::Vector10d& x, double) noexcept override { return -k_ * x; }

 private:
  Eigen::Matrix<double, 6, 10> k_;
};

const pm::PendulumModel& paper_model() {
  static const pm::PendulumModel model{pm::PendulumParams{}};
  return model;
}

}  // namespace

// Zero wrench -> zero thrust -> the unforced pendulum, whose energy RK4 at 1 ms conserves to far
// better than 1e-6 J over 5 s (the fastest mode is 4.9 Hz: (omega dt)^4 ~ 1e-6 per step relative
// truncation, and RK4's energy error for oscillators is of order (omega dt)^5 per period).
TEST(OfflineSimulation, ZeroWrenchConservesEnergy) {
  ConstantController zero(pm::Vector6d::Zero());
  po::SimulationSettings s;
  s.duration_s = 5.0;
  const auto r =
      po::simulate(paper_model(), pa::make_geometry(pm::PlatformKind::kPlanarThrust), zero, s);
  ASSERT_EQ(r.samples.size(), 2501u);
  const double e0 = r.samples.front().mechanical_energy_j;
  EXPECT_GT(e0, 0.1);
  for (const auto& sample : r.samples) {
    EXPECT_NEAR(sample.mechanical_energy_j, e0, 1e-6);
    EXPECT_EQ(sample.thrust_n.cwiseAbs().maxCoeff(), 0.0);
  }
  EXPECT_EQ(r.energy_hat, 0.0);
  EXPECT_FALSE(r.settling_time_s.has_value());  // an undamped swing never settles
}

TEST(OfflineSimulation, AtRestSettlesImmediately) {
  ConstantController zero(pm::Vector6d::Zero());
  po::SimulationSettings s;
  s.duration_s = 1.0;
  s.initial_q.setZero();
  const auto r =
      po::simulate(paper_model(), pa::make_geometry(pm::PlatformKind::kMinimalActuated), zero, s);
  ASSERT_TRUE(r.settling_time_s.has_value());
  EXPECT_EQ(*r.settling_time_s, 0.0);
  EXPECT_EQ(r.iae_q.cwiseAbs().maxCoeff(), 0.0);
}

// A wrench far outside the box: every sample saturates, thrusts stay within [0, 9] N, the plant
// gets body * F (not the command), and E-hat is the closed form sum_i F_i sqrt(F_i / 9) * duration.
TEST(OfflineSimulation, SaturatedCommandIsBoundedAndApplied) {
  pm::Vector6d u = pm::Vector6d::Zero();
  u(0) = 1000.0;  // Fx
  ConstantController big(u);
  po::SimulationSettings s;
  s.duration_s = 1.0;
  const auto g = pa::make_geometry(pm::PlatformKind::kMinimalActuated);
  const auto r = po::simulate(paper_model(), g, big, s);
  EXPECT_DOUBLE_EQ(r.unreachable_fraction, 1.0);
  EXPECT_LE(r.peak_thrust_n, 9.0);
  for (const auto& sample : r.samples) {
    EXPECT_GE(sample.thrust_n.minCoeff(), 0.0);
    EXPECT_LE(sample.thrust_n.maxCoeff(), 9.0);
    EXPECT_LT((sample.applied_wrench - g.body * sample.thrust_n).cwiseAbs().maxCoeff(), 1e-12);
  }
  // ma best fit of Fx = 1000: f2 = 9, f1 = f3 = 4.5, f4 = 0 (see the allocator tests).
  const double per_second = 9.0 * 1.0 + 2.0 * 4.5 * std::sqrt(0.5);
  EXPECT_NEAR(r.energy_hat, per_second * 1.002, 1e-9);  // 501 samples of 2 ms
}

TEST(OfflineSimulation, NonFiniteControllerOutputIsReplacedByZero) {
  pm::Vector6d u = pm::Vector6d::Constant(std::numeric_limits<double>::quiet_NaN());
  ConstantController bad(u);
  po::SimulationSettings s;
  s.duration_s = 0.5;
  const auto r =
      po::simulate(paper_model(), pa::make_geometry(pm::PlatformKind::kOmnidirectional), bad, s);
  EXPECT_EQ(r.nonfinite_wrench_count, static_cast<std::int64_t>(r.samples.size()));
  EXPECT_EQ(r.nonfinite_state_count, 0);
  EXPECT_EQ(r.peak_thrust_n, 0.0);
  for (const auto& sample : r.samples) EXPECT_TRUE(sample.x.allFinite());
}

TEST(OfflineSimulation, RejectsInconsistentSteps) {
  ConstantController zero(pm::Vector6d::Zero());
  po::SimulationSettings s;
  s.dt_physics_s = 0.0015;  // does not divide 2 ms
  EXPECT_THROW(
      po::simulate(paper_model(), pa::make_geometry(pm::PlatformKind::kPlanarThrust), zero, s),
      std::invalid_argument);
  s.dt_physics_s = 0.001;
  s.duration_s = -1.0;
  EXPECT_THROW(
      po::simulate(paper_model(), pa::make_geometry(pm::PlatformKind::kPlanarThrust), zero, s),
      std::invalid_argument);
}

// For a linear law u = -K x the closed-loop eigenvalues are eig(A - B K) exactly.
TEST(OfflineSimulation, ClosedLoopEigenvaluesOfALinearLaw) {
  Eigen::Matrix<double, 6, 10> k = Eigen::Matrix<double, 6, 10>::Zero();
  for (int i = 0; i < 6; ++i) {
    k(i, i % 5) = 3.0 + i;
    k(i, 5 + i % 5) = 1.0 + 0.5 * i;
  }
  LinearController c(k);
  pm::Matrix10d a;
  pm::Matrix10x6d b;
  paper_model().f_jacobians(pm::Vector10d::Zero(), pm::Vector6d::Zero(), &a, &b);
  const Eigen::EigenSolver<pm::Matrix10d> eig(a - b * k, false);
  const auto got = po::closed_loop_eigenvalues(paper_model(), c);
  ASSERT_EQ(got.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    double nearest = 1e300;
    for (const auto& g : got) nearest = std::min(nearest, std::abs(g - eig.eigenvalues()(i)));
    EXPECT_LT(nearest, 1e-6 * (1.0 + std::abs(eig.eigenvalues()(i))));
  }
}
