// Continuous-time LQR design (Drake-style free functions), the CARE solver behind it, and the
// linearisation of the pendulum at the hanging equilibrium.
//
// The CARE  A^T S + S A - S B R^-1 B^T S + Q = 0  is solved here (no Debian package ships one):
//   1. the stable invariant subspace of the Hamiltonian H = [A, -B R^-1 B^T; -Q, -A^T] from the
//      matrix sign function (Newton iteration Z <- (c Z + (c Z)^-1) / 2 with determinant scaling,
//      Roberts 1971 / Byers 1987): sign(H) + I annihilates [I; S];
//   2. Newton-Kleinman refinement (each step a Lyapunov equation solved exactly through its
//      Kronecker form) started from that S, until the residual stops decreasing.
// Configuration-time code: allocates, may throw. Sizes here are small (n = 10).
#pragma once

#include "pendant/model/pendulum.hpp"
#include "pendant/model/platform.hpp"

#include <Eigen/Core>

#include <vector>

namespace pendant::control {

struct LqrResult {
  Eigen::MatrixXd K;  ///< optimal gain, u = -K x (m x n)
  Eigen::MatrixXd S;  ///< stabilising CARE solution, symmetric positive semi-definite (n x n)
  Eigen::VectorXcd closed_loop_eigenvalues;  ///< eig(A - B K), sorted by real part
};

/// Stabilising solution of A^T S + S A - S B R^-1 B^T S + Q = 0.
/// @throws std::invalid_argument on inconsistent sizes, non-symmetric Q or R, R not positive
///         definite, non-finite entries.
/// @throws std::runtime_error when no stabilising solution exists (Hamiltonian eigenvalues on the
///         imaginary axis: (A, B) not stabilisable or (Q, A) with unobservable imaginary-axis
///         modes).
Eigen::MatrixXd solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);

/// ||A^T S + S A - S B R^-1 B^T S + Q||_F / max(1, ||Q||_F + 2 ||A||_F ||S||_F + ||S B R^-1 B^T
/// S||_F): a relative residual, independent of the problem's scale.
double care_relative_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                              const Eigen::MatrixXd& S);

/// Solves A X + X A^T = C (continuous Lyapunov/Sylvester with A^T), via the Kronecker form.
/// @throws std::runtime_error if the equation is singular (A has eigenvalues lambda_i + lambda_j =
/// 0).
Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C);

/// K = R^-1 B^T S with S = solve_care(A, B, Q, R); eigenvalues of A - B K. Same @throws as
/// solve_care.
LqrResult Lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
              const Eigen::MatrixXd& R);

/// Linearisation xdot = A x + B_u u_act of f at x = 0, u = 0 (the hanging equilibrium). B_u is
/// df/du * underactuation_matrix(platform): 10 x 6 for od, 10 x 3 ([Fx, Fy, Mz]) for pt and ma.
struct LinearModel {
  Eigen::MatrixXd A;  ///< 10 x 10
  Eigen::MatrixXd B;  ///< 10 x m
};
LinearModel linearize(const model::PendulumModel& model, model::PlatformKind platform);

/// Oscillation frequencies of A in Hz, |Im(lambda)| / (2 pi) of each complex-conjugate pair with
/// Im > 0 (zero-frequency modes such as the free yaw q3 are left out), sorted ascending.
std::vector<double> open_loop_mode_frequencies_hz(const Eigen::MatrixXd& A);

/// Controllability of (A, B), robust to the scaling of states and inputs.
struct ControllabilityReport {
  /// Numerical rank of the Kalman matrix [B, Ah B, ..., Ah^(n-1) B] of the time-scaled system
  /// Ah = A / omega (omega = max |lambda(A)|, so the powers stay bounded), with each column
  /// normalised to unit length; rank by SVD with relative tolerance `relative_tolerance`.
  int kalman_rank = 0;
  /// PBH: min over the eigenvalues lambda of A of sigma_min / sigma_max of [lambda I - A, B] after
  /// row and column equilibration (diagonal scalings, which preserve the rank).
  /// (A, B) is controllable iff this is > 0; compared with `relative_tolerance`.
  double pbh_min_relative_margin = 0.0;
  bool pbh_controllable = false;
  int state_dimension = 0;
  bool controllable() const noexcept { return pbh_controllable && kalman_rank == state_dimension; }
};
ControllabilityReport controllability(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                      double relative_tolerance = 1e-9);

}  // namespace pendant::control
