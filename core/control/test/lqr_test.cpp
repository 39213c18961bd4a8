// LQR / CARE / controllability against closed-form solutions and invariants.
#include "pendant/control/lqr.hpp"

#include "pendant/control/params.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <stdexcept>

namespace pendant::control {
namespace {

using model::PlatformKind;

const PlatformKind kPlatforms[] = {PlatformKind::kOmnidirectional, PlatformKind::kPlanarThrust,
                                   PlatformKind::kMinimalActuated};

TEST(Care, ScalarClosedForm) {
  // a s + s a - s^2 b^2 / r + q = 0  ->  s = r (a + sqrt(a^2 + b^2 q / r)) / b^2 (the positive
  // root).
  for (const double a : {-2.0, 0.0, 0.5, 3.0}) {
    const double b = 1.7, q = 4.0, r = 0.3;
    const Eigen::MatrixXd S =
        solve_care(Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Constant(1, 1, b),
                   Eigen::MatrixXd::Constant(1, 1, q), Eigen::MatrixXd::Constant(1, 1, r));
    EXPECT_NEAR(S(0, 0), r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b), 1e-10)
        << "a = " << a;
  }
}

TEST(Lqr, DoubleIntegratorClosedForm) {
  // xddot = u, Q = diag(q1, q2), R = r:  K = [sqrt(q1/r), sqrt((q2 + 2 sqrt(q1 r)) / r)].
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  for (const auto& [q1, q2, r] :
       {std::tuple{1.0, 1.0, 1.0}, std::tuple{200.0, 50.0, 1.0}, std::tuple{3.0, 0.01, 0.2}}) {
    const Eigen::MatrixXd Q = Eigen::Vector2d(q1, q2).asDiagonal();
    const LqrResult res = Lqr(A, B, Q, Eigen::MatrixXd::Constant(1, 1, r));
    EXPECT_NEAR(res.K(0, 0), std::sqrt(q1 / r), 1e-9);
    EXPECT_NEAR(res.K(0, 1), std::sqrt((q2 + 2.0 * std::sqrt(q1 * r)) / r), 1e-9);
    EXPECT_NEAR(res.S(0, 1), std::sqrt(q1 * r), 1e-9);
    EXPECT_LT(care_relative_residual(A, B, Q, Eigen::MatrixXd::Constant(1, 1, r), res.S), 1e-12);
  }
}

TEST(Lqr, RandomProblemsHaveSmallResidualAndStableClosedLoop) {
  std::srand(7);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 6, m = 1 + trial % 3;
    const Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, n) * 2.0;
    const Eigen::MatrixXd B = Eigen::MatrixXd::Random(n, m);
    const Eigen::MatrixXd L = Eigen::MatrixXd::Random(n, n);
    const Eigen::MatrixXd Q = L * L.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(m, m);
    const LqrResult res = Lqr(A, B, Q, R);
    EXPECT_LT(care_relative_residual(A, B, Q, R, res.S), 1e-10);
    EXPECT_LT(res.closed_loop_eigenvalues.real().maxCoeff(), 0.0);
    EXPECT_LT((res.S - res.S.transpose()).norm(), 1e-9 * res.S.norm());
    EXPECT_GT(res.S.selfadjointView<Eigen::Lower>().eigenvalues().minCoeff(),
              0.0);  // Q > 0 -> S > 0
  }
}

TEST(Lyapunov, SolvesEquation) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Random(5, 5) - 4.0 * Eigen::MatrixXd::Identity(5, 5);
  const Eigen::MatrixXd C = Eigen::MatrixXd::Random(5, 5);
  const Eigen::MatrixXd X = solve_lyapunov(A, C);
  EXPECT_LT((A * X + X * A.transpose() - C).norm(), 1e-10);
}

TEST(Care, RejectsBadInput) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(2, 2), B = Eigen::MatrixXd::Ones(2, 1);
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_THROW(solve_care(A, B, Q, Eigen::MatrixXd::Constant(1, 1, -1.0)), std::invalid_argument);
  EXPECT_THROW(solve_care(A, B, Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Ones(1, 1)),
               std::invalid_argument);
  Eigen::MatrixXd q_asym = Q;
  q_asym(0, 1) = 1.0;
  EXPECT_THROW(solve_care(A, B, q_asym, Eigen::MatrixXd::Ones(1, 1)), std::invalid_argument);
  // Unstable mode the input cannot reach: not stabilisable.
  Eigen::MatrixXd b_blind(2, 1);
  b_blind << 1, 0;
  EXPECT_THROW(solve_care(A, b_blind, Q, Eigen::MatrixXd::Ones(1, 1)), std::runtime_error);
  // Undamped oscillator, no input effect: Hamiltonian eigenvalues on the imaginary axis.
  Eigen::MatrixXd osc(2, 2);
  osc << 0, 1, -1, 0;
  EXPECT_THROW(solve_care(osc, Eigen::MatrixXd::Zero(2, 1), Q, Eigen::MatrixXd::Ones(1, 1)),
               std::runtime_error);
}

TEST(Controllability, DetectsUncontrollableAndIsScaleRobust) {
  // Two decoupled double integrators, the input drives only the first: rank 2 of 4.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(4, 4), B = Eigen::MatrixXd::Zero(4, 1);
  A(0, 1) = 1;
  A(2, 3) = 1;
  B(1, 0) = 1;
  const auto bad = controllability(A, B);
  EXPECT_EQ(bad.kalman_rank, 2);
  EXPECT_FALSE(bad.pbh_controllable);
  EXPECT_FALSE(bad.controllable());

  // The pendulum, with states rescaled over 8 decades (a change of units): still rank 10.
  const model::PendulumModel model{model::PendulumParams{}};
  const LinearModel lin = linearize(model, PlatformKind::kMinimalActuated);
  Eigen::VectorXd scale(10);
  for (int i = 0; i < 10; ++i) scale(i) = std::pow(10.0, -4.0 + 8.0 * i / 9.0);
  const Eigen::MatrixXd T = scale.asDiagonal();
  const Eigen::MatrixXd A_scaled = T * lin.A * T.inverse();
  const Eigen::MatrixXd B_scaled = T * lin.B * 1e3;
  const auto rep = controllability(A_scaled, B_scaled);
  EXPECT_EQ(rep.kalman_rank, 10);
  EXPECT_TRUE(rep.pbh_controllable);
}

TEST(PendulumLqr, ControllableForEveryPlatform) {
  const model::PendulumModel model{model::PendulumParams{}};
  for (const auto p : kPlatforms) {
    const LinearModel lin = linearize(model, p);
    EXPECT_EQ(lin.A.rows(), 10);
    EXPECT_EQ(lin.B.cols(), model::actuated_dimension(p));
    const auto rep = controllability(lin.A, lin.B);
    EXPECT_EQ(rep.kalman_rank, 10) << model::to_string(p);
    EXPECT_TRUE(rep.pbh_controllable) << model::to_string(p);
  }
}

TEST(PendulumLqr, ResidualAndStabilityForDefaultAndPaperQ) {
  const model::PendulumModel model{model::PendulumParams{}};
  for (const char* preset : {"default", "paper_experiment"}) {
    const LqrParams params = *lqr_preset(preset);
    for (const auto p : kPlatforms) {
      const LinearModel lin = linearize(model, p);
      const Eigen::MatrixXd sel = model::underactuation_matrix(p);
      const Eigen::MatrixXd R = sel.transpose() * params.r_diag.asDiagonal() * sel;
      const Eigen::MatrixXd Q = params.q_diag.asDiagonal();
      const LqrResult res = Lqr(lin.A, lin.B, Q, R);
      EXPECT_LT(care_relative_residual(lin.A, lin.B, Q, R, res.S), 1e-10)
          << preset << " " << model::to_string(p);
      EXPECT_LT(res.closed_loop_eigenvalues.real().maxCoeff(), 0.0)
          << preset << " " << model::to_string(p);
    }
  }
}

TEST(PendulumLqr, YawAxisMatchesDoubleIntegratorClosedForm) {
  // At the origin the yaw q3 is a free rotation about the vertical: I_zz q3ddot = M_z, decoupled
  // from the swing. With Q_q3 = 20, Q_q3dot = 1, R_Mz = 1 and b = 1 / I_zz the double-integrator
  // gains are K = [sqrt(q/r), sqrt((qd + 2 sqrt(q r) / b) / r)].
  const model::PendulumModel model{model::PendulumParams{}};
  const double izz = 0.0682, q = 20.0, qd = 1.0, r = 1.0;
  for (const auto p : kPlatforms) {
    const LinearModel lin = linearize(model, p);
    const Eigen::MatrixXd sel = model::underactuation_matrix(p);
    const Eigen::MatrixXd R = sel.transpose() * sel;
    const LqrResult res = Lqr(lin.A, lin.B, Eigen::MatrixXd(LqrParams{}.q_diag.asDiagonal()), R);
    const Eigen::MatrixXd k_full = sel * res.K;  // 6 x 10, rows [Fx Fy Fz Mx My Mz]
    EXPECT_NEAR(k_full(5, 2), std::sqrt(q / r), 1e-6) << model::to_string(p);
    EXPECT_NEAR(k_full(5, 7), std::sqrt((qd + 2.0 * std::sqrt(q * r) * izz) / r), 1e-6)
        << model::to_string(p);
    for (int j = 0; j < 10; ++j) {
      if (j == 2 || j == 7) continue;
      EXPECT_NEAR(k_full(5, j), 0.0, 1e-6) << "Mz gain on state " << j;
    }
  }
}

TEST(PendulumLqr, ModeFrequenciesAreFourPositiveValues) {
  const model::PendulumModel model{model::PendulumParams{}};
  const auto f = open_loop_mode_frequencies_hz(linearize(model, PlatformKind::kOmnidirectional).A);
  ASSERT_EQ(f.size(), 4u);  // two swing modes in x and two in y; the yaw q3 has none
  for (std::size_t i = 1; i < f.size(); ++i) EXPECT_LE(f[i - 1], f[i]);
  EXPECT_GT(f.front(), 0.0);
}

}  // namespace
}  // namespace pendant::control
