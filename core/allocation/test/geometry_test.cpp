// Geometry facts: the paper's matrices entry for entry, and the rank / positive-spanning properties
// that make each platform able to produce its whole wrench space with positive thrusts.
#include "pendant/allocation/geometry.hpp"
#include "pendant/allocation/allocator.hpp"

#include <gtest/gtest.h>
#include <Eigen/SVD>

#include <cmath>
#include <random>

namespace pa = pendant::allocation;
using pendant::model::PlatformKind;

namespace {

int rank_of(const pa::AllocationMatrix& a) {
  const Eigen::MatrixXd dense = a;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(dense);
  svd.setThreshold(1e-9);
  return static_cast<int>(svd.rank());
}

}  // namespace

TEST(Geometry, PlanarThrustIsThePapersAp) {
  const auto g = pa::make_geometry(PlatformKind::kPlanarThrust);
  Eigen::MatrixXd expected(3, 6);
  expected << 1, 1, -0.5, -0.5, -0.5, -0.5, 0, 0, 0.86, 0.86, -0.86, -0.86, 0.4, -0.4, 0.4, -0.4,
      -0.4, 0.4;
  EXPECT_EQ(Eigen::MatrixXd(g.actuated), expected);
}

TEST(Geometry, MinimalActuatedIsThePapersAm) {
  const auto g = pa::make_geometry(PlatformKind::kMinimalActuated);
  Eigen::MatrixXd expected(3, 4);
  expected << 0, 1, 0, -1, -1, 0, 1, 0, -0.4, 0.4, -0.4, 0.4;
  EXPECT_EQ(Eigen::MatrixXd(g.actuated), expected);
}

TEST(Geometry, BodyMatrixIsBTimesActuated) {
  for (auto kind : {PlatformKind::kPlanarThrust, PlatformKind::kMinimalActuated}) {
    const auto g = pa::make_geometry(kind);
    ASSERT_EQ(g.body.cols(), pendant::model::rotor_count(kind));
    // Planar thrusts through the centre of mass: no Fz, Mx, My.
    EXPECT_EQ(g.body.row(2).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(g.body.row(3).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(g.body.row(4).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ(Eigen::MatrixXd(g.body.row(0)), Eigen::MatrixXd(g.actuated.row(0)));
    EXPECT_EQ(Eigen::MatrixXd(g.body.row(1)), Eigen::MatrixXd(g.actuated.row(1)));
    EXPECT_EQ(Eigen::MatrixXd(g.body.row(5)), Eigen::MatrixXd(g.actuated.row(2)));
  }
  const auto od = pa::make_geometry(PlatformKind::kOmnidirectional);
  EXPECT_EQ(Eigen::MatrixXd(od.body), Eigen::MatrixXd(od.actuated));
}

TEST(Geometry, FullRankForEveryPlatform) {
  EXPECT_EQ(rank_of(pa::make_geometry(PlatformKind::kOmnidirectional).actuated), 6);
  EXPECT_EQ(rank_of(pa::make_geometry(PlatformKind::kPlanarThrust).actuated), 3);
  EXPECT_EQ(rank_of(pa::make_geometry(PlatformKind::kMinimalActuated).actuated), 3);
}

// Columns positively span R^m  <=>  they span R^m and A v = 0 for some v > 0. For all three
// platforms v = (1, ..., 1) works: the rotors cancel pairwise / around the ring.
TEST(Geometry, StrictlyPositiveNullVectorExists) {
  for (auto kind : {PlatformKind::kOmnidirectional, PlatformKind::kPlanarThrust,
                    PlatformKind::kMinimalActuated}) {
    const auto g = pa::make_geometry(kind);
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(g.actuated.cols());
    EXPECT_LT((g.actuated * ones).cwiseAbs().maxCoeff(), 1e-12) << pendant::model::to_string(kind);
  }
}

// Positive reachability directly: every +-axis wrench and random directions are produced exactly
// with thrusts in [0, 9] N.
TEST(Geometry, EveryWrenchDirectionIsReachableWithPositiveThrust) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (auto kind : {PlatformKind::kOmnidirectional, PlatformKind::kPlanarThrust,
                    PlatformKind::kMinimalActuated}) {
    const auto g = pa::make_geometry(kind);
    const pa::Allocator alloc(g);
    const int m = static_cast<int>(g.actuated.rows());
    for (int trial = 0; trial < 2 * m + 50; ++trial) {
      Eigen::VectorXd dir = Eigen::VectorXd::Zero(m);
      if (trial < 2 * m) {
        dir(trial / 2) = trial % 2 == 0 ? 1.0 : -1.0;
      } else {
        for (int i = 0; i < m; ++i) dir(i) = normal(rng);
        dir.normalize();
      }
      const pa::WrenchVector w = 0.5 * dir;
      const auto r = alloc.allocate(w);
      EXPECT_TRUE(r.reachable) << pendant::model::to_string(kind) << " trial " << trial;
      EXPECT_GE(r.thrust_n.minCoeff(), 0.0);
    }
  }
}

TEST(Geometry, OmnidirectionalRotorsAreBalanced) {
  const auto a = pa::omnidirectional_matrix();
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(a.col(i).head<3>().norm(), 1.0, 1e-12);              // unit thrust direction
    EXPECT_NEAR(a.col(i).tail<3>().norm(), pa::kArmLengthM, 1e-12);  // p _|_ d, |p| = arm
  }
  // Same share of every wrench axis: the Gram matrix A A^T is what the ring symmetry predicts.
  const Eigen::MatrixXd gram = Eigen::MatrixXd(a) * Eigen::MatrixXd(a).transpose();
  EXPECT_NEAR(gram(0, 0), 2.0, 1e-12);  // 8 cos^2(45) / 2
  EXPECT_NEAR(gram(1, 1), 2.0, 1e-12);
  EXPECT_NEAR(gram(2, 2), 4.0, 1e-12);  // 8 sin^2(45)
  EXPECT_NEAR(gram(5, 5), 8 * 0.16 * 0.5, 1e-12);
}

TEST(Geometry, RejectsBadMaxThrust) {
  EXPECT_THROW(pa::make_geometry(PlatformKind::kPlanarThrust, -1.0), std::invalid_argument);
  EXPECT_THROW(pa::make_geometry(PlatformKind::kPlanarThrust, std::nan("")), std::invalid_argument);
}
