#include "pendant/allocation/allocator.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pendant::allocation {

namespace {

// Per-variable state of the active-set method.
enum Bound : signed char { kFree = 0, kLower = -1, kUpper = 1 };

using IndexList = Eigen::Matrix<int, Eigen::Dynamic, 1, 0, kMaxRotors, 1>;
using SquareMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRotors, kMaxRotors>;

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

  // Box QP: min 1/2 F^T H F - c^T F, 0 <= F <= F_max. Start at F = 0 with every variable bound.
  const ThrustVector c = a_.transpose() * w;
  ThrustVector f = ThrustVector::Zero(n);
  Bound state[kMaxRotors];
  for (int i = 0; i < n; ++i) state[i] = kLower;
  const double mu_tolerance = 1e-13 * (1.0 + c.cwiseAbs().maxCoeff()) * (1.0 + max_thrust_n_);

  bool converged = false;
  int iteration = 0;
  SquareMatrix h_ff;
  ThrustVector rhs, x;
  IndexList free_idx(n);
  for (; iteration < kMaxIterations && !converged; ++iteration) {
    int nf = 0;
    for (int i = 0; i < n; ++i) {
      if (state[i] == kFree) free_idx(nf++) = i;
    }
    bool feasible = true;
    if (nf > 0) {
      // Equality-subproblem: H_ff x = c_f - H_fb F_b.
      h_ff.resize(nf, nf);
      rhs.resize(nf);
      for (int r = 0; r < nf; ++r) {
        double s = c(free_idx(r));
        for (int j = 0; j < n; ++j) {
          if (state[j] != kFree) s -= hessian_(free_idx(r), j) * f(j);
        }
        rhs(r) = s;
        for (int k = 0; k < nf; ++k) h_ff(r, k) = hessian_(free_idx(r), free_idx(k));
      }
      Eigen::LLT<SquareMatrix> llt(h_ff);
      x = llt.solve(rhs);
      double alpha = 1.0;
      int blocking = -1;
      Bound blocking_bound = kLower;
      for (int r = 0; r < nf; ++r) {
        const double current = f(free_idx(r));
        if (x(r) < 0.0) {
          const double a = current / (current - x(r));
          if (a < alpha) alpha = a, blocking = r, blocking_bound = kLower;
        } else if (x(r) > max_thrust_n_) {
          const double a = (max_thrust_n_ - current) / (x(r) - current);
          if (a < alpha) alpha = a, blocking = r, blocking_bound = kUpper;
        }
      }
      if (blocking >= 0) {
        feasible = false;
        for (int r = 0; r < nf; ++r) {
          f(free_idx(r)) += alpha * (x(r) - f(free_idx(r)));
        }
        const int j = free_idx(blocking);
        state[j] = blocking_bound;
        f(j) = blocking_bound == kLower ? 0.0 : max_thrust_n_;
      } else {
        for (int r = 0; r < nf; ++r) f(free_idx(r)) = x(r);
      }
    }
    if (!feasible) continue;
    // Multipliers of the bound constraints: gradient g = H F - c; at the lower bound g_j >= 0, at
    // the upper bound g_j <= 0. Release the most violated one, or stop.
    int release = -1;
    double worst = -mu_tolerance;
    for (int j = 0; j < n; ++j) {
      if (state[j] == kFree) continue;
      const double g = hessian_.row(j).head(n).dot(f) - c(j);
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
    // Exact polish on the identified face: free thrusts = A_f^+ (w - A_b F_b).
    int nf = 0;
    for (int i = 0; i < n; ++i) {
      if (state[i] == kFree) free_idx(nf++) = i;
    }
    if (nf > 0) {
      AllocationMatrix a_f(m, nf);
      WrenchVector target = w;
      for (int j = 0; j < n; ++j) {
        if (state[j] != kFree) target -= a_.col(j) * f(j);
      }
      for (int r = 0; r < nf; ++r) a_f.col(r) = a_.col(free_idx(r));
      Eigen::CompleteOrthogonalDecomposition<AllocationMatrix> cod(a_f);
      const ThrustVector polished = cod.solve(target);
      const double slack = 1e-9 * max_thrust_n_;
      const bool inside = polished.allFinite() && (polished.array() >= -slack).all() &&
                          (polished.array() <= max_thrust_n_ + slack).all();
      if (inside) {
        for (int r = 0; r < nf; ++r) f(free_idx(r)) = polished(r);
      } else {
        result.status = AllocationStatus::kUnpolished;
      }
    }
  }

  // Bounds are a hard guarantee (rounding can leave 1e-16 outside).
  for (int i = 0; i < n; ++i) {
    f(i) = std::clamp(std::isfinite(f(i)) ? f(i) : 0.0, 0.0, max_thrust_n_);
  }
  result.thrust_n = f;
  result.achieved = a_ * f;
  result.residual_norm = (result.achieved - w).norm();
  result.reachable = result.residual_norm <= kReachTolerance;
  result.saturated_count = static_cast<int>((f.array() >= max_thrust_n_).count());
  return result;
}

}  // namespace pendant::allocation
