// Dual numbers (pendant/model/dual.hpp) against derivatives worked out by hand, and the model's
// fixed-size SPD solve against the defining equation M X = B. The EKF's use of both (its process
// Jacobian against Eigen's AutoDiffScalar) is tested in core/estimation/test/ekf_test.cpp.
#include "pendant/model/dual.hpp"
#include "pendant/model/pendulum.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace pendant::model {
namespace {

using D2 = Dual<2>;

TEST(Dual, ArithmeticFollowsTheProductAndQuotientRules) {
  // f(x, y) = (x y + 3) / (x - y) at (2, 0.5): df/dx = (y (x - y) - (x y + 3)) / (x - y)^2,
  // df/dy = (x (x - y) + (x y + 3)) / (x - y)^2.
  const double x = 2.0, y = 0.5;
  const D2 dx = D2::variable(x, 0), dy = D2::variable(y, 1);
  const D2 f = (dx * dy + 3.0) / (dx - dy);
  const double den = (x - y) * (x - y);
  EXPECT_DOUBLE_EQ(f.v, (x * y + 3.0) / (x - y));
  EXPECT_NEAR(f.d[0], (y * (x - y) - (x * y + 3.0)) / den, 1e-15);
  EXPECT_NEAR(f.d[1], (x * (x - y) + (x * y + 3.0)) / den, 1e-15);
  // Mixed with plain doubles on either side, and negation.
  const D2 g = 2.0 - 3.0 * dx / 4.0 + (-dy) * 2.0;  // dg/dx = -3/4, dg/dy = -2
  EXPECT_DOUBLE_EQ(g.v, 2.0 - 1.5 - 1.0);
  EXPECT_DOUBLE_EQ(g.d[0], -0.75);
  EXPECT_DOUBLE_EQ(g.d[1], -2.0);
}

TEST(Dual, ElementaryFunctionsHaveTheirTextbookDerivatives) {
  const double a = 0.7;
  const D2 x = D2::variable(a, 0);
  EXPECT_DOUBLE_EQ(sin(x).v, std::sin(a));
  EXPECT_DOUBLE_EQ(sin(x).d[0], std::cos(a));
  EXPECT_DOUBLE_EQ(cos(x).d[0], -std::sin(a));
  EXPECT_DOUBLE_EQ(sqrt(x).d[0], 0.5 / std::sqrt(a));
  EXPECT_DOUBLE_EQ(abs(-x).d[0], 1.0);  // |-x| = x for x > 0
  EXPECT_EQ(sin(x).d[1], 0.0);          // no dependence on the second direction
  // Chain rule through a composition: d/dx sin(x)^2 + cos(x)^2 = 0.
  const D2 one = sin(x) * sin(x) + cos(x) * cos(x);
  EXPECT_NEAR(one.v, 1.0, 1e-15);
  EXPECT_NEAR(one.d[0], 0.0, 1e-15);
  EXPECT_TRUE(isfinite(one));
  EXPECT_FALSE(isfinite(sqrt(D2::variable(0.0, 0))));  // d sqrt at 0 is infinite
}

TEST(Dual, ThroughEigenGivesTheGradientOfAQuadraticForm) {
  // f(x) = x^T A x has gradient (A + A^T) x.
  Eigen::Matrix3d a;
  a << 1, 2, 0, -1, 3, 4, 0.5, 0, 2;
  const Eigen::Vector3d x0(0.3, -1.2, 0.8);
  Eigen::Matrix<Dual<3>, 3, 1> x;
  for (int i = 0; i < 3; ++i) x(i) = Dual<3>::variable(x0(i), i);
  const Dual<3> f = x.dot(a.cast<Dual<3>>() * x);
  const Eigen::Vector3d grad = (a + a.transpose()) * x0;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.d[i], grad(i), 1e-14);
}

TEST(SolveSpd, SolvesTheDefiningEquationAndRejectsAnIndefiniteMatrix) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix<double, 5, 5> r;
    for (int i = 0; i < 25; ++i) r(i) = u(rng);
    const Matrix5d m = r * r.transpose() + 0.1 * Matrix5d::Identity();  // SPD
    Eigen::Matrix<double, 5, 3> b;
    for (int i = 0; i < 15; ++i) b(i) = u(rng);
    const Eigen::Matrix<double, 5, 3> x = detail::solve_spd(m, b);
    EXPECT_LT((m * x - b).norm(), 1e-11 * (1.0 + x.norm())) << "trial " << trial;
  }
  Matrix5d indefinite = Matrix5d::Identity();
  indefinite(2, 2) = -1.0;
  const Vector5d x = detail::solve_spd(indefinite, Vector5d::Ones().eval());
  EXPECT_FALSE(x.allFinite());
}

}  // namespace
}  // namespace pendant::model
