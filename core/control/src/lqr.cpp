#include "pendant/control/lqr.hpp"

// GCC 12 at -O3 reports false "potential null pointer dereference" inside Eigen's dynamic-size
// storage and std::complex (the pointers come from successful allocations). This file is
// configuration-time linear algebra on dynamic matrices only, so the check is silenced here alone.
#pragma GCC diagnostic ignored "-Wnull-dereference"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace pendant::control {
namespace {

std::string dims(const Eigen::MatrixXd& m) {
  std::ostringstream s;
  s << m.rows() << "x" << m.cols();
  return s.str();
}

void check_inputs(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                  const Eigen::MatrixXd& R) {
  const auto n = A.rows();
  if (n == 0 || A.cols() != n)
    throw std::invalid_argument("solve_care: A must be square and non-empty, is " + dims(A));
  if (B.rows() != n || B.cols() == 0)
    throw std::invalid_argument("solve_care: B must be " + std::to_string(n) + "xm, is " + dims(B));
  if (Q.rows() != n || Q.cols() != n)
    throw std::invalid_argument("solve_care: Q must be " + std::to_string(n) + "x" +
                                std::to_string(n) + ", is " + dims(Q));
  const auto m = B.cols();
  if (R.rows() != m || R.cols() != m)
    throw std::invalid_argument("solve_care: R must be " + std::to_string(m) + "x" +
                                std::to_string(m) + ", is " + dims(R));
  if (!A.allFinite() || !B.allFinite() || !Q.allFinite() || !R.allFinite())
    throw std::invalid_argument("solve_care: A, B, Q and R must be finite");
  const double tol = 1e-10;
  if ((Q - Q.transpose()).norm() > tol * std::max(1.0, Q.norm()))
    throw std::invalid_argument("solve_care: Q must be symmetric");
  if ((R - R.transpose()).norm() > tol * std::max(1.0, R.norm()))
    throw std::invalid_argument("solve_care: R must be symmetric");
  Eigen::LLT<Eigen::MatrixXd> llt(R);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("solve_care: R must be positive definite");
}

Eigen::MatrixXd care_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                              const Eigen::MatrixXd& Q, const Eigen::MatrixXd& S) {
  return A.transpose() * S + S * A - S * G * S + Q;
}

// Stable invariant subspace of H via the scaled Newton iteration for sign(H).
Eigen::MatrixXd care_by_sign_function(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G,
                                      const Eigen::MatrixXd& Q) {
  const auto n = A.rows();
  Eigen::MatrixXd H(2 * n, 2 * n);
  H << A, -G, -Q, -A.transpose();
  Eigen::MatrixXd Z = H;
  const double dim = static_cast<double>(2 * n);
  for (int it = 0; it < 100; ++it) {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(Z);
    const double det = std::abs(lu.determinant());
    if (!(det > 0.0) || !std::isfinite(det))
      throw std::runtime_error(
          "solve_care: Hamiltonian matrix has eigenvalues on the imaginary axis "
          "(no stabilising solution: check stabilisability of (A, B) and Q)");
    const Eigen::MatrixXd Zinv = lu.inverse();
    // Determinant scaling c = |det Z|^(-1/N) speeds up the early iterations.
    const double c = it < 20 ? std::pow(det, -1.0 / dim) : 1.0;
    const Eigen::MatrixXd next = 0.5 * (c * Z + Zinv / c);
    const double change = (next - Z).norm() / std::max(1.0, next.norm());
    Z = next;
    if (!Z.allFinite()) throw std::runtime_error("solve_care: sign iteration diverged");
    if (change < 1e-13) break;
  }
  // (sign(H) + I) [I; S] = 0  ->  [W12; W22 + I] S = -[W11 + I; W21] (least squares, consistent).
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd lhs(2 * n, n), rhs(2 * n, n);
  lhs << Z.topRightCorner(n, n), Z.bottomRightCorner(n, n) + I;
  rhs << -(Z.topLeftCorner(n, n) + I), -Z.bottomLeftCorner(n, n);
  Eigen::MatrixXd S = lhs.colPivHouseholderQr().solve(rhs);
  return 0.5 * (S + S.transpose());
}

}  // namespace

Eigen::MatrixXd solve_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C) {
  const auto n = A.rows();
  // vec(A X + X A^T) = (I kron A + A kron I) vec(X).
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd kron = Eigen::MatrixXd::Zero(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      kron.block(i * n, j * n, n, n) += I(i, j) * A + A(i, j) * I;
    }
  }
  const Eigen::Map<const Eigen::VectorXd> c(C.data(), n * n);
  Eigen::FullPivLU<Eigen::MatrixXd> lu(kron);
  if (!lu.isInvertible())
    throw std::runtime_error("solve_lyapunov: singular equation (lambda_i + lambda_j = 0)");
  Eigen::VectorXd x = lu.solve(c);
  return Eigen::Map<Eigen::MatrixXd>(x.data(), n, n);
}

Eigen::MatrixXd solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                           const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  check_inputs(A, B, Q, R);
  const Eigen::MatrixXd Rinv_Bt = R.llt().solve(B.transpose());
  const Eigen::MatrixXd G = B * Rinv_Bt;
  Eigen::MatrixXd S = care_by_sign_function(A, G, Q);
  double residual = care_residual(A, G, Q, S).norm();
  // Newton-Kleinman: (A - G S)^T S+ + S+ (A - G S) = -(Q + S G S). Converges quadratically from a
  // stabilising S; stop when it no longer improves.
  for (int it = 0; it < 8; ++it) {
    const Eigen::MatrixXd Acl = A - G * S;
    Eigen::MatrixXd next;
    try {
      next = solve_lyapunov(Acl.transpose(), -(Q + S * G * S));
    } catch (const std::runtime_error&) {
      break;
    }
    next = 0.5 * (next + next.transpose());
    const double r = care_residual(A, G, Q, next).norm();
    if (!(r < residual)) break;
    S = next;
    residual = r;
  }
  // Verify: stabilising (closed loop strictly stable) and a small residual.
  const Eigen::VectorXcd eig = (A - G * S).eigenvalues();
  if (eig.real().maxCoeff() >= 0.0)
    throw std::runtime_error("solve_care: no stabilising solution found (closed loop not Hurwitz)");
  if (care_relative_residual(A, B, Q, R, S) > 1e-8)
    throw std::runtime_error("solve_care: Riccati residual too large (ill-conditioned problem)");
  return S;
}

double care_relative_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                              const Eigen::MatrixXd& S) {
  const Eigen::MatrixXd G = B * R.llt().solve(B.transpose());
  const double scale = Q.norm() + 2.0 * A.norm() * S.norm() + (S * G * S).norm();
  return care_residual(A, G, Q, S).norm() / std::max(1.0, scale);
}

LqrResult Lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
              const Eigen::MatrixXd& R) {
  LqrResult result;
  result.S = solve_care(A, B, Q, R);
  result.K = R.llt().solve(B.transpose() * result.S);
  Eigen::VectorXcd eig = (A - B * result.K).eigenvalues();
  std::sort(eig.data(), eig.data() + eig.size(),
            [](const std::complex<double>& a, const std::complex<double>& b) {
              return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
            });
  result.closed_loop_eigenvalues = eig;
  return result;
}

LinearModel linearize(const model::PendulumModel& model, model::PlatformKind platform) {
  model::Matrix10d a;
  model::Matrix10x6d b_full;
  model.f_jacobians(model::Vector10d::Zero(), model::Vector6d::Zero(), &a, &b_full);
  const model::UnderactuationMatrix sel = model::underactuation_matrix(platform);
  LinearModel lin;
  lin.A = a;
  lin.B = b_full * sel;
  return lin;
}

std::vector<double> open_loop_mode_frequencies_hz(const Eigen::MatrixXd& A) {
  const Eigen::VectorXcd eig = A.eigenvalues();
  const double scale = std::max(1.0, eig.cwiseAbs().maxCoeff());
  std::vector<double> f;
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    if (eig(i).imag() > 1e-9 * scale) f.push_back(eig(i).imag() / (2.0 * std::numbers::pi));
  }
  std::sort(f.begin(), f.end());
  return f;
}

ControllabilityReport controllability(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                      double relative_tolerance) {
  const auto n = A.rows();
  const auto m = B.cols();
  ControllabilityReport rep;
  rep.state_dimension = static_cast<int>(n);
  const Eigen::VectorXcd eig = A.eigenvalues();
  // Scaled Kalman matrix.
  const double omega = std::max(eig.cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::MatrixXd Ah = A / omega;
  Eigen::MatrixXd kalman(n, n * m);
  Eigen::MatrixXd block = B;
  for (Eigen::Index k = 0; k < n; ++k) {
    kalman.middleCols(k * m, m) = block;
    block = Ah * block;
  }
  for (Eigen::Index c = 0; c < kalman.cols(); ++c) {
    const double norm = kalman.col(c).norm();
    if (norm > 0.0) kalman.col(c) /= norm;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(kalman);
  const Eigen::VectorXd sv = svd.singularValues();
  rep.kalman_rank = static_cast<int>((sv.array() > relative_tolerance * sv(0)).count());
  // PBH at each eigenvalue.
  double margin = std::numeric_limits<double>::infinity();
  const Eigen::MatrixXcd Ac = A.cast<std::complex<double>>();
  const Eigen::MatrixXcd Bc = B.cast<std::complex<double>>();
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    Eigen::MatrixXcd pbh(n, n + m);
    pbh << eig(i) * Eigen::MatrixXcd::Identity(n, n) - Ac, Bc;
    // Equilibrate rows and columns (diagonal left/right scalings keep the rank) so that a change of
    // state or input units cannot fake a small singular value.
    for (int sweep = 0; sweep < 4; ++sweep) {
      for (Eigen::Index r = 0; r < pbh.rows(); ++r) {
        const double norm = pbh.row(r).norm();
        if (norm > 0.0) pbh.row(r) /= norm;
      }
      for (Eigen::Index c = 0; c < pbh.cols(); ++c) {
        const double norm = pbh.col(c).norm();
        if (norm > 0.0) pbh.col(c) /= norm;
      }
    }
    Eigen::JacobiSVD<Eigen::MatrixXcd> s(pbh);
    const Eigen::VectorXd v = s.singularValues();
    margin = std::min(margin, v(n - 1) / v(0));
  }
  rep.pbh_min_relative_margin = margin;
  rep.pbh_controllable = margin > relative_tolerance;
  return rep;
}

}  // namespace pendant::control
