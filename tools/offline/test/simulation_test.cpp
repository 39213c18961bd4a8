// The offline loop with test controllers whose effect is known independently of the loop.
#include "pendant/offline/simulation.hpp"

#include "pendant/control/delay.hpp"
#include "pendant/control/lqr.hpp"
#include "pendant/offline/actuation_delay.hpp"

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <vector>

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

// ---- delay (issue 22) ----

// The actuation path alone on x' = F (integrated exactly piece by piece), u_k = -k x_k: the pieces
// must reproduce x_{k+1} = x_k - k (T - f) x_{k-d} - k f x_{k-d-1} for tau = d T + f.
TEST(ActuationDelay, ScalarLoopFollowsTheSampledDelayRecurrence) {
  const double T = 0.002, k = 30.0;
  for (const double tau : {0.0, 0.0007, 0.002, 0.0051, 0.02}) {
    po::ActuationDelay line(tau, 0.0, Eigen::VectorXd::Zero(1));
    const long d = static_cast<long>(std::floor(tau / T + 1e-9));
    const double f = tau - static_cast<double>(d) * T;
    std::vector<double> ref{1.0}, sim{1.0};
    double x = 1.0;
    for (long step = 0; step < 400; ++step) {
      const double t = static_cast<double>(step) * T;
      line.push(t, Eigen::VectorXd::Constant(1, -k * x));
      for (int j = 0; j < 2; ++j) {  // two 1 ms physics steps per period
        line.advance(
            t + j * 0.001, t + (j + 1) * 0.001,
            [&](double t0, double t1, const Eigen::VectorXd& u) { x += u(0) * (t1 - t0); });
      }
      sim.push_back(x);
      auto at = [&](long i) { return i >= 0 ? ref[static_cast<std::size_t>(i)] : 0.0; };
      ref.push_back(at(step) - k * (T - f) * at(step - d) - k * f * at(step - d - 1));
    }
    for (std::size_t i = 0; i < ref.size(); ++i)
      ASSERT_NEAR(sim[i], ref[i], 1e-12) << tau << " " << i;
  }
}

// A first-order lag with a constant command: the mean over a piece is the closed form
// cmd + (F0 - cmd) (lambda / h) (1 - e^{-h / lambda}) and the state decays as e^{-t / lambda}.
TEST(ActuationDelay, RotorLagIsTheFirstOrderResponse) {
  po::ActuationDelay line(0.0, 0.03, Eigen::VectorXd::Zero(1));
  line.push(0.0, Eigen::VectorXd::Constant(1, 6.0));
  double mean = 0.0;
  line.advance(0.0, 0.01, [&](double, double, const Eigen::VectorXd& f) { mean = f(0); });
  EXPECT_NEAR(mean, 6.0 - 6.0 * 3.0 * (1.0 - std::exp(-1.0 / 3.0)), 1e-12);
  EXPECT_NEAR(line.rotor_thrust()(0), 6.0 * (1.0 - std::exp(-1.0 / 3.0)), 1e-12);
  EXPECT_THROW(po::ActuationDelay(-0.001, 0.0, Eigen::VectorXd::Zero(1)), std::invalid_argument);
}

// The simulator's delay on the nonlinear pendulum against the exact discrete analysis of its
// linearisation (core/control delay.hpp, matrix exponentials): a linear law whose linear delay
// margin is between 8 and 16 ms must decay from a small state at a delay below the margin and grow
// above it, at the rate the spectral radius predicts.
TEST(OfflineSimulation, DelayMatchesTheLinearDiscreteAnalysis) {
  const auto& model = paper_model();
  const auto kind = pm::PlatformKind::kPlanarThrust;
  const auto lin = pendant::control::linearize(model, kind);
  // A stiff LQR (R = 1e-3) so that its margin is a few ms and the pendulum's slow modes do not
  // dominate the decay.
  const auto lqr = pendant::control::Lqr(
      lin.A, lin.B, Eigen::MatrixXd(pendant::control::LqrParams{}.q_diag.asDiagonal()),
      1e-3 * Eigen::MatrixXd::Identity(3, 3));
  pendant::control::SampledLoop loop;
  const auto rep = pendant::control::linear_delay_margin(lin.A, lin.B, lqr.K, loop, 0.03, 0.001);
  ASSERT_GT(rep.margin_s, 0.001);
  ASSERT_LT(rep.margin_s, 0.025);
  const Eigen::Matrix<double, 6, 10> k_full =
      Eigen::MatrixXd(pm::underactuation_matrix(kind)) * lqr.K;
  LinearController c(k_full);
  for (const double delay : {rep.margin_s - 0.001, rep.margin_s + 0.001}) {
    const double rho = pendant::control::delayed_spectral_radius(lin.A, lin.B, lqr.K, delay, loop);
    const double predicted = std::log(rho) / loop.period_s;
    // Two envelope windows far enough apart for the rate to show, close enough that a growing run
    // stays small (e^12 at most from 1e-7 rad): the loop stays linear.
    const double gap = std::min(2.0, 12.0 / std::abs(predicted));
    const double width = std::min(0.5, gap / 2.0);
    po::SimulationSettings s;
    s.duration_s = 0.3 + gap + width;
    s.initial_q << 1e-7, 1e-7, 1e-7, 0, 0;
    s.delay_s = delay;
    const auto r = po::simulate(model, pa::make_geometry(kind, 1e6), c, s);
    auto peak = [&](double t0) {
      double m = 0.0;
      for (const auto& smp : r.samples)
        if (smp.t_s >= t0 && smp.t_s < t0 + width) m = std::max(m, smp.x.cwiseAbs().maxCoeff());
      return m;
    };
    const double measured = std::log(peak(0.3 + gap) / peak(0.3)) / gap;
    EXPECT_NEAR(measured, predicted, 0.1 * std::abs(predicted) + 0.05) << "delay " << delay;
    EXPECT_EQ(measured < 0.0, rho < 1.0) << "delay " << delay;
  }
}
