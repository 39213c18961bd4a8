// Bounded thrust allocation: from a desired actuated wrench w to rotor thrusts F.
//
// Problem solved (lexicographic, exact up to rounding):
//   1. r* = min ||A F - w||^2  over the box 0 <= F <= F_max      (best bounded fit)
//   2. F* = argmin ||F||^2     over the box with ||A F - w||^2 = r*
// When w is reachable (r* = 0) this is min ||F||^2 s.t. A F = w, 0 <= F <= F_max (the paper's
// allocation). `reachable` is false when ||A F* - w|| exceeds kReachTolerance.
//
// Method: a primal active-set method (bounded least squares) on the strictly convex box QP
//   min ||A F - w||^2 + eps ||F||^2,  eps = 1e-9 * max diag(A^T A),
// whose active set is that of the lexicographic problem for eps small enough, started from the
// unbounded minimum-norm fit A^+ w clipped to the box; then an exact polish on that face: the free
// thrusts are the minimum-norm least-squares solution A_f^+ (w - A_b F_b), which is the
// lexicographic optimum on the face (no eps left). If rounding makes the polished
// point leave the box by more than 1e-9 * F_max, the eps solution is kept (status kUnpolished).
// Every output is clamped to [0, F_max]: the bounds are never violated.
//
// allocate() is noexcept and does not allocate (fixed maximum-size Eigen types, N <= 8, m <= 6).
#pragma once

#include "pendant/allocation/geometry.hpp"

#include <cstdint>
#include <string_view>

namespace pendant::allocation {

enum class AllocationStatus : std::uint8_t {
  kOk,              ///< converged and polished
  kUnpolished,      ///< converged, the eps-regularised solution kept (within ~1e-8 N of optimum)
  kIterationLimit,  ///< active-set iteration cap hit: best feasible iterate returned
  kNonFiniteInput,  ///< w had NaN/inf: F = 0
  kBadDimension,    ///< w.size() != rows of A: F = 0
};
std::string_view to_string(AllocationStatus status) noexcept;

struct AllocationResult {
  ThrustVector thrust_n;       ///< F, N, every entry in [0, F_max]
  WrenchVector achieved;       ///< A F, the wrench these thrusts produce
  double residual_norm = 0.0;  ///< ||A F - w||_2
  bool reachable = false;      ///< w reproduced (residual <= kReachTolerance)
  AllocationStatus status = AllocationStatus::kOk;
  int iterations = 0;       ///< active-set iterations used
  int saturated_count = 0;  ///< rotors at F_max
};

class Allocator {
 public:
  /// Residual (N or N m, 2-norm) below which w counts as reachable. Far below any physical effect.
  static constexpr double kReachTolerance = 1e-6;
  static constexpr int kMaxIterations = 64;

  /// @throws std::invalid_argument if A is empty, larger than 6x8, non-finite, or max_thrust_n <=
  /// 0.
  Allocator(const AllocationMatrix& a, double max_thrust_n);
  explicit Allocator(const PlatformGeometry& geometry);

  AllocationResult allocate(const WrenchVector& w) const noexcept;

  const AllocationMatrix& matrix() const noexcept { return a_; }
  double max_thrust_n() const noexcept { return max_thrust_n_; }
  int rotors() const noexcept { return static_cast<int>(a_.cols()); }
  int wrench_dimension() const noexcept { return static_cast<int>(a_.rows()); }

 private:
  using SquareMatrix =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRotors, kMaxRotors>;
  AllocationMatrix a_;
  SquareMatrix hessian_;  ///< A^T A + eps I
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRotors, kMaxWrench>
      pseudo_inverse_;  ///< A^+ (N x m)
  double max_thrust_n_;
};

}  // namespace pendant::allocation
