#include "pendant/allocation/allocator.hpp"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pendant::allocation {

namespace {

// Per-variable state of the active-set method.
enum Bound : signed char { kFree = 0, kLower = -1, kUpper = 1 };

constexpr int kN = kMaxRotors;

// Cholesky L L^T of the leading n x n block of g (lower triangle read and overwritten), then g x =
// b solved in place of b. Returns false, with b undefined, when a pivot is not above min_pivot
// (singular, or too ill-conditioned for the caller's purpose). Plain loops: n <= 8, and Eigen's LLT
// on a runtime-sized block goes through its blocked kernels, which cost more than the arithmetic.
bool cholesky_solve(double (&g)[kN][kN], int n, double* b, double min_pivot) noexcept {
  for (int j = 0; j < n; ++j) {
    double d = g[j][j];
    for (int k = 0; k < j; ++k) d -= g[j][k] * g[j][k];
    if (!(d > min_pivot)) return false;  // also false for NaN
    const double ljj = std::sqrt(d);
    g[j][j] = ljj;
    for (int i = j + 1; i < n; ++i) {
      double s = g[i][j];
      for (int k = 0; k < j; ++k) s -= g[i][k] * g[j][k];
      g[i][j] = s / ljj;
    }
  }
  for (int i = 0; i < n; ++i) {
    double s = b[i];
    for (int k = 0; k < i; ++k) s -= g[i][k] * b[k];
    b[i] = s / g[i][i];
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = b[i];
    for (int k = i + 1; k < n; ++k) s -= g[k][i] * b[k];
    b[i] = s / g[i][i];
  }
  return true;
}

// Relative pivot below which the polish's Gram matrix counts as too ill-conditioned for the normal
// equations (condition number above ~1e8, i.e. more than ~1e-8 relative error): the complete
// orthogonal decomposition solves those faces instead.
constexpr double kGramRelativePivot = 1e-8;

}  // namespace

std::string_view to_string(AllocationStatus status) noexcept {
  switch (status) {
    case AllocationStatus::kOk:
      return "ok";
    case AllocationStatus::kUnpolished:
      return "unpolished";
    case AllocationStatus::kIterationLimit:
      return "iteration_limit";
    case AllocationStatus::kNonFiniteInput:
      return "non_finite_input";
    case AllocationStatus::kBadDimension:
      return "bad_dimension";
  }
  return "?";
}

Allocator::Allocator(const PlatformGeometry& geometry)
    : Allocator(geometry.actuated, geometry.max_thrust_n) {}

Allocator::Allocator(const AllocationMatrix& a, double max_thrust_n)
    : a_(a), max_thrust_n_(max_thrust_n) {
  if (a.rows() < 1 || a.cols() < 1 || a.rows() > kMaxWrench || a.cols() > kMaxRotors) {
    throw std::invalid_argument("allocation matrix: " + std::to_string(a.rows()) + "x" +
                                std::to_string(a.cols()) + ": must be 1..6 x 1..8");
  }
  if (!a.allFinite()) throw std::invalid_argument("allocation matrix: non-finite entry");
  if (!std::isfinite(max_thrust_n) || max_thrust_n <= 0.0) {
    throw std::invalid_argument("max_thrust_n: " + std::to_string(max_thrust_n) +
                                ": must be finite and > 0");
  }
  hessian_ = a_.transpose() * a_;
  // eps only selects the face; the polish removes its effect (see the header).
  const double eps = 1e-9 * std::max(hessian_.diagonal().maxCoeff(), 1e-300);
  hessian_.diagonal().array() += eps;
  // The starting point of every allocation (see allocate): A^+ w, the unbounded minimum-norm fit.
  pseudo_inverse_ = Eigen::CompleteOrthogonalDecomposition<AllocationMatrix>(a_).pseudoInverse();
}

AllocationResult Allocator::allocate(const WrenchVector& w) const noexcept {
  const int n = rotors();
  const int m = wrench_dimension();
  AllocationResult result;
  result.thrust_n = ThrustVector::Zero(n);
  if (w.size() != m) {
    result.achieved = WrenchVector::Zero(m);
    result.residual_norm = 0.0;
    result.status = AllocationStatus::kBadDimension;
    return result;
  }
  if (!w.allFinite()) {
    result.achieved = WrenchVector::Zero(m);
    result.status = AllocationStatus::kNonFiniteInput;
    return result;
  }

  // Box QP: min 1/2 F^T H F - c^T F, 0 <= F <= F_max. A primal active-set method may start at any
  // feasible point whose working set holds only bounds it touches: the unbounded minimum-norm fit
  // A^+ w clipped to the box (rotors clipped to a bound in the working set, the others free) is
  // one, and it starts with most rotors where they end, so far fewer iterations than from F = 0.
  const ThrustVector c = a_.transpose() * w;
  const ThrustVector start = pseudo_inverse_ * w;
  double f[kN];
  Bound state[kN];
  for (int i = 0; i < n; ++i) {
    const double s = start(i);
    if (!(s > 0.0)) {
      f[i] = 0.0, state[i] = kLower;  // NaN (cannot happen for finite w) also starts at 0
    } else if (s >= max_thrust_n_) {
      f[i] = max_thrust_n_, state[i] = kUpper;
    } else {
      f[i] = s, state[i] = kFree;
    }
  }
  const double mu_tolerance = 1e-13 * (1.0 + c.cwiseAbs().maxCoeff()) * (1.0 + max_thrust_n_);

  bool converged = false;
  int iteration = 0;
  int free_idx[kN];
  double h_ff[kN][kN];
  double x[kN];
  for (; iteration < kMaxIterations && !converged; ++iteration) {
    int nf = 0;
    for (int i = 0; i < n; ++i) {
      if (state[i] == kFree) free_idx[nf++] = i;
    }
    bool feasible = true;
    if (nf > 0) {
      // Equality-subproblem: H_ff x = c_f - H_fb F_b.
      for (int r = 0; r < nf; ++r) {
        const int i = free_idx[r];
        double s = c(i);
        for (int j = 0; j < n; ++j) {
          if (state[j] != kFree) s -= hessian_(i, j) * f[j];
        }
        x[r] = s;
        for (int k = 0; k <= r; ++k) h_ff[r][k] = hessian_(i, free_idx[k]);
      }
      // H_ff >= eps I: a pivot at or below 0 only from rounding on a pathological matrix. Then
      // stop with the current feasible iterate (reported as kIterationLimit).
      if (!cholesky_solve(h_ff, nf, x, 0.0)) break;
      double alpha = 1.0;
      int blocking = -1;
      Bound blocking_bound = kLower;
      for (int r = 0; r < nf; ++r) {
        const double current = f[free_idx[r]];
        if (x[r] < 0.0) {
          const double a = current / (current - x[r]);
          if (a < alpha) alpha = a, blocking = r, blocking_bound = kLower;
        } else if (x[r] > max_thrust_n_) {
          const double a = (max_thrust_n_ - current) / (x[r] - current);
          if (a < alpha) alpha = a, blocking = r, blocking_bound = kUpper;
        }
      }
      if (blocking >= 0) {
        feasible = false;
        for (int r = 0; r < nf; ++r) f[free_idx[r]] += alpha * (x[r] - f[free_idx[r]]);
        const int j = free_idx[blocking];
        state[j] = blocking_bound;
        f[j] = blocking_bound == kLower ? 0.0 : max_thrust_n_;
      } else {
        for (int r = 0; r < nf; ++r) f[free_idx[r]] = x[r];
      }
    }
    if (!feasible) continue;
    // Multipliers of the bound constraints: gradient g = H F - c; at the lower bound g_j >= 0, at
    // the upper bound g_j <= 0. Release the most violated one, or stop.
    int release = -1;
    double worst = -mu_tolerance;
    for (int j = 0; j < n; ++j) {
      if (state[j] == kFree) continue;
      double g = -c(j);
      for (int k = 0; k < n; ++k) g += hessian_(j, k) * f[k];
      const double mu = state[j] == kLower ? g : -g;
      if (mu < worst) worst = mu, release = j;
    }
    if (release < 0) {
      converged = true;
    } else {
      state[release] = kFree;
    }
  }
  result.iterations = iteration;
  result.status = converged ? AllocationStatus::kOk : AllocationStatus::kIterationLimit;

  if (converged) {
    // Exact polish on the identified face: free thrusts = A_f^+ t, t = w - A_b F_b, the
    // minimum-norm least-squares point. With the smaller Gram matrix: A_f^T A_f x = A_f^T t when
    // A_f is tall (nf <= m), x = A_f^T y with A_f A_f^T y = t when it is wide; the complete
    // orthogonal decomposition when that Gram matrix is (near) singular.
    int nf = 0;
    for (int i = 0; i < n; ++i) {
      if (state[i] == kFree) free_idx[nf++] = i;
    }
    if (nf > 0) {
      double t[kMaxWrench];
      for (int i = 0; i < m; ++i) {
        double s = w(i);
        for (int j = 0; j < n; ++j) {
          if (state[j] != kFree) s -= a_(i, j) * f[j];
        }
        t[i] = s;
      }
      double polished[kN];
      double gram[kN][kN];
      const bool tall = nf <= m;
      const int k_dim = tall ? nf : m;
      double max_diag = 0.0;
      for (int r = 0; r < k_dim; ++r) {
        for (int k = 0; k <= r; ++k) {
          double s = 0.0;
          if (tall) {
            for (int i = 0; i < m; ++i) s += a_(i, free_idx[r]) * a_(i, free_idx[k]);
          } else {
            for (int q = 0; q < nf; ++q) s += a_(r, free_idx[q]) * a_(k, free_idx[q]);
          }
          gram[r][k] = s;
        }
        max_diag = std::max(max_diag, gram[r][r]);
      }
      double y[kN];
      if (tall) {
        for (int r = 0; r < nf; ++r) {
          double s = 0.0;
          for (int i = 0; i < m; ++i) s += a_(i, free_idx[r]) * t[i];
          y[r] = s;
        }
      } else {
        for (int i = 0; i < m; ++i) y[i] = t[i];
      }
      bool solved = max_diag > 0.0 && cholesky_solve(gram, k_dim, y, kGramRelativePivot * max_diag);
      if (solved) {
        for (int r = 0; r < nf; ++r) {
          if (tall) {
            polished[r] = y[r];
          } else {
            double s = 0.0;
            for (int i = 0; i < m; ++i) s += a_(i, free_idx[r]) * y[i];
            polished[r] = s;
          }
        }
      } else {
        AllocationMatrix a_f(m, nf);
        WrenchVector target(m);
        for (int i = 0; i < m; ++i) target(i) = t[i];
        for (int r = 0; r < nf; ++r) a_f.col(r) = a_.col(free_idx[r]);
        const ThrustVector x_cod =
            Eigen::CompleteOrthogonalDecomposition<AllocationMatrix>(a_f).solve(target);
        for (int r = 0; r < nf; ++r) polished[r] = x_cod(r);
      }
      const double slack = 1e-9 * max_thrust_n_;
      bool inside = true;
      for (int r = 0; r < nf; ++r) {
        const double v = polished[r];
        inside = inside && std::isfinite(v) && v >= -slack && v <= max_thrust_n_ + slack;
      }
      if (inside) {
        for (int r = 0; r < nf; ++r) f[free_idx[r]] = polished[r];
      } else {
        result.status = AllocationStatus::kUnpolished;
      }
    }
  }

  // Bounds are a hard guarantee (rounding can leave 1e-16 outside).
  for (int i = 0; i < n; ++i) {
    result.thrust_n(i) = std::clamp(std::isfinite(f[i]) ? f[i] : 0.0, 0.0, max_thrust_n_);
  }
  const ThrustVector& f_out = result.thrust_n;
  result.achieved = a_ * f_out;
  result.residual_norm = (result.achieved - w).norm();
  result.reachable = result.residual_norm <= kReachTolerance;
  result.saturated_count = static_cast<int>((f_out.array() >= max_thrust_n_).count());
  return result;
}

}  // namespace pendant::allocation
