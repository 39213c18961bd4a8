// The allocator against an independent formulation: brute-force enumeration of every active set
// (each rotor free, at 0 or at F_max), the minimum-norm least-squares point of each face (by SVD),
// and the lexicographic best (smallest residual, then smallest norm) among the feasible ones. The
// optimum lies in the relative interior of one face and is that face's minimum-norm least-squares
// point, so the enumeration finds it exactly.
#include "pendant/allocation/allocator.hpp"
#include "pendant/testing/allocation_guard.hpp"

#include <gtest/gtest.h>
#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace pa = pendant::allocation;
using pendant::model::PlatformKind;

namespace {

struct BruteForce {
  Eigen::VectorXd thrust;
  double residual;
};

// Minimum-norm least-squares solution of af x = b: normal equations on the smaller Gram matrix when
// it is well conditioned (fast, also in Debug/ASan builds), SVD otherwise.
Eigen::VectorXd min_norm_least_squares(const Eigen::MatrixXd& af, const Eigen::VectorXd& b) {
  const bool wide = af.cols() >= af.rows();
  const Eigen::MatrixXd gram =
      wide ? Eigen::MatrixXd(af * af.transpose()) : Eigen::MatrixXd(af.transpose() * af);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(gram);
  const Eigen::VectorXd d = ldlt.vectorD();
  if (ldlt.info() == Eigen::Success && d.minCoeff() > 1e-8 * std::max(1.0, d.maxCoeff())) {
    return wide ? Eigen::VectorXd(af.transpose() * ldlt.solve(b))
                : Eigen::VectorXd(ldlt.solve(af.transpose() * b));
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(af, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(1e-10);
  return svd.solve(b);
}

BruteForce brute_force(const Eigen::MatrixXd& a, const Eigen::VectorXd& w, double fmax) {
  const int n = static_cast<int>(a.cols());
  int combos = 1;
  for (int i = 0; i < n; ++i) combos *= 3;
  BruteForce best{Eigen::VectorXd::Zero(n), std::numeric_limits<double>::infinity()};
  double best_norm = std::numeric_limits<double>::infinity();
  for (int code = 0; code < combos; ++code) {
    Eigen::VectorXi state(n);  // 0 free, 1 lower, 2 upper
    int c = code;
    for (int i = 0; i < n; ++i) state(i) = c % 3, c /= 3;
    Eigen::VectorXd f = Eigen::VectorXd::Zero(n);
    std::vector<int> free_idx;
    for (int i = 0; i < n; ++i) {
      if (state(i) == 2) f(i) = fmax;
      if (state(i) == 0) free_idx.push_back(i);
    }
    if (!free_idx.empty()) {
      Eigen::MatrixXd af(a.rows(), static_cast<Eigen::Index>(free_idx.size()));
      for (std::size_t k = 0; k < free_idx.size(); ++k)
        af.col(static_cast<Eigen::Index>(k)) = a.col(free_idx[k]);
      const Eigen::VectorXd target = w - a * f;
      const Eigen::VectorXd x = min_norm_least_squares(af, target);
      for (std::size_t k = 0; k < free_idx.size(); ++k)
        f(free_idx[k]) = x(static_cast<Eigen::Index>(k));
    }
    if ((f.array() < -1e-9).any() || (f.array() > fmax + 1e-9).any()) continue;
    const double res = (a * f - w).norm();
    const double nrm = f.norm();
    if (res < best.residual - 1e-9 || (res < best.residual + 1e-9 && nrm < best_norm)) {
      best = {f, res};
      best_norm = nrm;
    }
  }
  return best;
}

Eigen::MatrixXd dense(const pa::AllocationMatrix& a) {
  return Eigen::MatrixXd(a);
}

pa::WrenchVector to_wrench(const Eigen::VectorXd& v) {
  return pa::WrenchVector(v);
}

// KKT of min ||F||^2 s.t. A F = w, box: F = clip(A^T lambda, 0, F_max) for some lambda.
// Checked when the free columns span the wrench space (then lambda is unique).
void expect_kkt_reachable(const Eigen::MatrixXd& a, const Eigen::VectorXd& f, double fmax) {
  std::vector<int> free_idx;
  for (int i = 0; i < f.size(); ++i) {
    if (f(i) > 1e-7 && f(i) < fmax - 1e-7) free_idx.push_back(i);
  }
  Eigen::MatrixXd af(a.rows(), static_cast<Eigen::Index>(free_idx.size()));
  Eigen::VectorXd ff(static_cast<Eigen::Index>(free_idx.size()));
  for (std::size_t k = 0; k < free_idx.size(); ++k) {
    af.col(static_cast<Eigen::Index>(k)) = a.col(free_idx[k]);
    ff(static_cast<Eigen::Index>(k)) = f(free_idx[k]);
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(af, Eigen::ComputeThinU | Eigen::ComputeThinV);
  svd.setThreshold(1e-9);
  if (static_cast<Eigen::Index>(svd.rank()) < a.rows()) return;  // degenerate: lambda not unique
  const Eigen::VectorXd lambda = svd.matrixU() * svd.singularValues().asDiagonal().inverse() *
                                 svd.matrixV().transpose() * ff;  // af^T lambda = ff
  const Eigen::VectorXd s = a.transpose() * lambda;
  for (int i = 0; i < f.size(); ++i) {
    const double expected = std::clamp(s(i), 0.0, fmax);
    EXPECT_NEAR(f(i), expected, 1e-6) << "rotor " << i;
  }
}

}  // namespace

class AllocatorVsBruteForce : public ::testing::TestWithParam<PlatformKind> {};

TEST_P(AllocatorVsBruteForce, RandomReachableAndUnreachableWrenches) {
  const auto g = pa::make_geometry(GetParam());
  const pa::Allocator alloc(g);
  const Eigen::MatrixXd a = dense(g.actuated);
  const double fmax = g.max_thrust_n;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int trials = GetParam() == PlatformKind::kOmnidirectional ? 24 : 100;
  int unreachable_seen = 0;
  for (int t = 0; t < trials; ++t) {
    Eigen::VectorXd w(a.rows());
    if (t % 2 == 0) {
      // A thrust vector inside the box: w is reachable by construction.
      Eigen::VectorXd f(a.cols());
      for (int i = 0; i < f.size(); ++i) {
        f(i) = fmax * unit(rng) * (t % 4 == 0 ? 1.0 : 0.3);
        // Every 8th problem: thrusts exactly at the bounds (degenerate, w on a face of the box).
        if (t % 8 == 6) f(i) = i % 3 == 0 ? 0.0 : (i % 3 == 1 ? fmax : f(i));
      }
      w = a * f;
    } else {
      for (int i = 0; i < w.size(); ++i) w(i) = normal(rng) * (t % 3 == 0 ? 40.0 : 5.0);
    }
    const auto r = alloc.allocate(to_wrench(w));
    const auto ref = brute_force(a, w, fmax);
    EXPECT_EQ(r.status, pa::AllocationStatus::kOk) << "trial " << t;
    const Eigen::VectorXd f = r.thrust_n;
    EXPECT_GE(f.minCoeff(), 0.0);
    EXPECT_LE(f.maxCoeff(), fmax);
    EXPECT_NEAR(r.residual_norm, ref.residual, 1e-7) << "trial " << t;
    EXPECT_LT((f - ref.thrust).cwiseAbs().maxCoeff(), 1e-6) << "trial " << t << "\n"
                                                            << f.transpose() << "\n"
                                                            << ref.thrust.transpose();
    EXPECT_EQ(r.reachable, ref.residual < 1e-7) << "trial " << t;
    if (t % 2 == 0) {
      EXPECT_TRUE(r.reachable);
      EXPECT_LT((a * f - w).cwiseAbs().maxCoeff(), 1e-9);  // reproduced exactly
      expect_kkt_reachable(a, f, fmax);
    }
    if (!r.reachable) ++unreachable_seen;
  }
  EXPECT_GT(unreachable_seen, 0);  // the test exercised the best-bounded-fit branch
}

INSTANTIATE_TEST_SUITE_P(Platforms, AllocatorVsBruteForce,
                         ::testing::Values(PlatformKind::kOmnidirectional,
                                           PlatformKind::kPlanarThrust,
                                           PlatformKind::kMinimalActuated),
                         [](const auto& p) {
                           return std::string(pendant::model::to_string(p.param));
                         });

// Random matrices (not our geometries), including ones whose columns do not positively span.
TEST(Allocator, RandomMatricesVsBruteForce) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int t = 0; t < 90; ++t) {
    const int m = 2 + t % 3;
    const int n = m + 1 + t % 3;
    pa::AllocationMatrix a(m, n);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < n; ++j) a(i, j) = normal(rng);
    const pa::Allocator alloc(a, 9.0);
    Eigen::VectorXd w(m);
    for (int i = 0; i < m; ++i) w(i) = normal(rng) * 10.0;
    const auto r = alloc.allocate(to_wrench(w));
    const auto ref = brute_force(dense(a), w, 9.0);
    EXPECT_NEAR(r.residual_norm, ref.residual, 1e-7) << "trial " << t;
    EXPECT_LT((Eigen::VectorXd(r.thrust_n) - ref.thrust).cwiseAbs().maxCoeff(), 1e-6)
        << "trial " << t;
  }
}

// When the unbounded minimum-norm fit x0 = A^+ w lies inside the box it satisfies every constraint
// and the KKT conditions with no bound active, so it is the optimum: the method starts there
// (allocator.hpp) and stops after one iteration. x0 is built in A's row space (x0 = A^T lambda),
// where A^+ A x0 = x0.
TEST(Allocator, InteriorMinimumNormFitIsReturnedAfterOneIteration) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  int checked = 0;
  for (int t = 0; t < 2000 && checked < 20; ++t) {
    pa::AllocationMatrix a(3, 5);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 5; ++j) a(i, j) = normal(rng);
    Eigen::Vector3d lambda(normal(rng), normal(rng), normal(rng));
    const Eigen::VectorXd x0 = dense(a).transpose() * lambda;
    if (x0.minCoeff() <= 0.1 || x0.maxCoeff() >= 8.9) continue;  // not inside the box (0, 9)
    const pa::Allocator alloc(a, 9.0);
    const auto r = alloc.allocate(to_wrench(dense(a) * x0));
    EXPECT_EQ(r.status, pa::AllocationStatus::kOk) << "trial " << t;
    EXPECT_EQ(r.iterations, 1) << "trial " << t;
    EXPECT_LT((Eigen::VectorXd(r.thrust_n) - x0).cwiseAbs().maxCoeff(), 1e-12) << "trial " << t;
    ++checked;
  }
  EXPECT_EQ(checked, 20);
}

// Two rotors with the same column make every face holding both singular (the polish's Gram matrix
// has a zero pivot, so the complete orthogonal decomposition solves it). A = [e1 e1 e2], w = (2, 1,
// 0.5): the third row is unreachable (residual 0.5), F1 + F2 = 2 and F3 = 1, and the minimum norm
// splits the pair evenly: F = (1, 1, 1).
TEST(Allocator, DuplicateColumnsSplitEvenly) {
  pa::AllocationMatrix a = pa::AllocationMatrix::Zero(3, 3);
  a(0, 0) = 1.0;
  a(0, 1) = 1.0;
  a(1, 2) = 1.0;
  const pa::Allocator alloc(a, 9.0);
  pa::WrenchVector w(3);
  w << 2.0, 1.0, 0.5;
  const auto r = alloc.allocate(w);
  EXPECT_EQ(r.status, pa::AllocationStatus::kOk);
  EXPECT_FALSE(r.reachable);
  EXPECT_NEAR(r.residual_norm, 0.5, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.thrust_n(i), 1.0, 1e-12) << "rotor " << i;
}

TEST(Allocator, ZeroWrenchNeedsZeroThrust) {
  for (auto kind : {PlatformKind::kOmnidirectional, PlatformKind::kPlanarThrust,
                    PlatformKind::kMinimalActuated}) {
    const pa::Allocator alloc(pa::make_geometry(kind));
    const auto r = alloc.allocate(pa::WrenchVector::Zero(alloc.wrench_dimension()));
    EXPECT_TRUE(r.reachable);
    EXPECT_EQ(r.thrust_n.cwiseAbs().maxCoeff(), 0.0);
  }
}

// Analytic case: ma produces +Fx only with rotor 2 (column [1, 0, 0.4]) and rotor 4 ([-1, 0, 0.4]);
// Fx = f2 - f4 with Mz = 0.4 (f2 + f4) - 0.4 (f1 + f3) = 0 and Fy = f3 - f1 = 0. The minimum-norm
// positive solution of Fx = 2 N is f2 = 2, f4 = 0 and f1 = f3 = 1 (cancelling Mz).
TEST(Allocator, MinimalActuatedPureForceClosedForm) {
  const pa::Allocator alloc(pa::make_geometry(PlatformKind::kMinimalActuated));
  const auto r = alloc.allocate((pa::WrenchVector(3) << 2.0, 0.0, 0.0).finished());
  ASSERT_TRUE(r.reachable);
  EXPECT_NEAR(r.thrust_n(0), 1.0, 1e-12);
  EXPECT_NEAR(r.thrust_n(1), 2.0, 1e-12);
  EXPECT_NEAR(r.thrust_n(2), 1.0, 1e-12);
  EXPECT_NEAR(r.thrust_n(3), 0.0, 1e-12);
}

// Beyond the box: Fx = 40 N on ma needs f2 - f4 = 40 > 9: best fit is f2 = 9 with Mz = 0 kept by
// f1 = f3 = 4.5, residual 31 N.
TEST(Allocator, UnreachableGivesBestBoundedFitAndFlag) {
  const pa::Allocator alloc(pa::make_geometry(PlatformKind::kMinimalActuated));
  const auto r = alloc.allocate((pa::WrenchVector(3) << 40.0, 0.0, 0.0).finished());
  EXPECT_FALSE(r.reachable);
  EXPECT_NEAR(r.residual_norm, 31.0, 1e-9);
  EXPECT_NEAR(r.thrust_n(1), 9.0, 1e-12);
  EXPECT_NEAR(r.thrust_n(0), 4.5, 1e-9);
  EXPECT_NEAR(r.thrust_n(2), 4.5, 1e-9);
  EXPECT_NEAR(r.thrust_n(3), 0.0, 1e-12);
  EXPECT_EQ(r.saturated_count, 1);
}

TEST(Allocator, NonFiniteInputGivesZeroThrustAndStatus) {
  const pa::Allocator alloc(pa::make_geometry(PlatformKind::kOmnidirectional));
  pa::WrenchVector w = pa::WrenchVector::Zero(6);
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    w(3) = bad;
    const auto r = alloc.allocate(w);
    EXPECT_EQ(r.status, pa::AllocationStatus::kNonFiniteInput);
    EXPECT_FALSE(r.reachable);
    EXPECT_TRUE(r.thrust_n.allFinite());
    EXPECT_EQ(r.thrust_n.cwiseAbs().maxCoeff(), 0.0);
  }
  const auto r = alloc.allocate(pa::WrenchVector::Zero(3));
  EXPECT_EQ(r.status, pa::AllocationStatus::kBadDimension);
}

TEST(Allocator, DoesNotAllocate) {
  for (auto kind : {PlatformKind::kOmnidirectional, PlatformKind::kPlanarThrust,
                    PlatformKind::kMinimalActuated}) {
    const pa::Allocator alloc(pa::make_geometry(kind));
    pa::WrenchVector w = pa::WrenchVector::Constant(alloc.wrench_dimension(), 30.0);  // saturating
    pendant::testing::AllocationGuard guard;
    double sink = 0.0;
    for (int i = 0; i < 10; ++i) {
      w(0) = -30.0 + 6.0 * i;
      sink += alloc.allocate(w).thrust_n.sum();
    }
    EXPECT_EQ(guard.allocations(), 0u);
    EXPECT_TRUE(std::isfinite(sink));
  }
}

TEST(Allocator, RejectsBadConfiguration) {
  EXPECT_THROW(pa::Allocator(pa::AllocationMatrix::Ones(3, 4), 0.0), std::invalid_argument);
  pa::AllocationMatrix bad = pa::AllocationMatrix::Ones(3, 4);
  bad(1, 1) = std::nan("");
  EXPECT_THROW(pa::Allocator(bad, 9.0), std::invalid_argument);
}
