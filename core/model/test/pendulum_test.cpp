// The pendulum model against facts derived independently of its code: geometry by hand, mechanics
// invariants (symmetry, skew-symmetry, energy and power balance), finite differences, and the
// small-oscillation frequencies of a planar double pendulum derived on paper.
#include "pendant/model/pendulum.hpp"
#include "pendant/model/platform.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace pendant::model {
namespace {

constexpr double kL1 = 0.75, kL2 = 0.75, kMass = 4.06, kG = 9.81;
const Vector3d kInertia{0.0646, 0.0646, 0.0682};

Vector5d random_q(std::mt19937& rng, double range = 1.0) {
  std::uniform_real_distribution<double> u(-range, range);
  Vector5d q;
  for (int i = 0; i < 5; ++i) q(i) = u(rng);
  return q;
}

class PendulumTest : public ::testing::Test {
 protected:
  PendulumModel model_{PendulumParams{}};
  std::mt19937 rng_{42};
};

TEST_F(PendulumTest, DefaultsAreThePapersParameters) {
  const PendulumParams p;
  EXPECT_EQ(p.link1_m, kL1);
  EXPECT_EQ(p.link2_m, kL2);
  EXPECT_EQ(p.mass_kg, kMass);
  EXPECT_EQ(p.inertia_kgm2, kInertia);
  EXPECT_EQ(p.gravity_mps2, kG);
}

TEST_F(PendulumTest, RejectsInvalidParameters) {
  PendulumParams p;
  p.mass_kg = -4.06;
  EXPECT_NE(validate(p).find("mass_kg"), std::string::npos);
  EXPECT_THROW(PendulumModel{p}, std::invalid_argument);
  p = PendulumParams{};
  p.inertia_kgm2 = Vector3d(0.01, 0.01, 0.5);  // violates Ixx + Iyy >= Izz
  EXPECT_NE(validate(p).find("inertia_kgm2"), std::string::npos);
  p.inertia_kgm2 = Vector3d(0.1, -0.1, 0.1);
  EXPECT_FALSE(validate(p).empty());
}

TEST_F(PendulumTest, PoseMatchesHandGeometry) {
  // q = 0: hanging straight down, L1 + L2 below the suspension point, level.
  const auto p0 = model_.pose(Vector5d(Vector5d::Zero()));
  EXPECT_LT((p0.position_m - Vector3d(0, 0, -(kL1 + kL2))).norm(), 1e-12);
  EXPECT_LT((p0.rotation_world_body - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  // A swing theta about y (q2) tilts the whole chain: a rotation about +y takes -z towards -x.
  const double th = 0.4, ph = -0.3;
  Vector5d q = Vector5d::Zero();
  q(1) = th;
  EXPECT_LT((model_.pose(q).position_m -
             Vector3d(-(kL1 + kL2) * std::sin(th), 0, -(kL1 + kL2) * std::cos(th)))
                .norm(),
            1e-12);
  // Second-joint bend q5 only moves link 2.
  q.setZero();
  q(4) = th;
  EXPECT_LT(
      (model_.pose(q).position_m - Vector3d(-kL2 * std::sin(th), 0, -kL1 - kL2 * std::cos(th)))
          .norm(),
      1e-12);
  // A swing about x (q1) takes -z towards +y.
  q.setZero();
  q(0) = ph;
  EXPECT_LT((model_.pose(q).position_m -
             Vector3d(0, (kL1 + kL2) * std::sin(ph), -(kL1 + kL2) * std::cos(ph)))
                .norm(),
            1e-12);
  // Yaw q3 alone spins the platform about the vertical without moving it.
  q.setZero();
  q(2) = 1.0;
  const auto py = model_.pose(q);
  EXPECT_LT((py.position_m - p0.position_m).norm(), 1e-12);
  EXPECT_LT((py.rotation_world_body - Eigen::AngleAxisd(1.0, Vector3d::UnitZ()).toRotationMatrix())
                .norm(),
            1e-12);
}

TEST_F(PendulumTest, BodyJacobianMatchesFiniteDifferenceOfPose) {
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector5d q = random_q(rng_);
    const Vector5d qd = random_q(rng_);
    const auto pp = model_.pose(Vector5d(q + h * qd));
    const auto pm = model_.pose(Vector5d(q - h * qd));
    const Eigen::Matrix3d r = model_.pose(q).rotation_world_body;
    const Vector3d v_world = (pp.position_m - pm.position_m) / (2 * h);
    const Eigen::Matrix3d r_dot = (pp.rotation_world_body - pm.rotation_world_body) / (2 * h);
    const Eigen::Matrix3d w_body_x = r.transpose() * r_dot;  // [w_B x] = R^T Rdot
    const Vector3d w_body(w_body_x(2, 1), w_body_x(0, 2), w_body_x(1, 0));
    const Vector6d nu = model_.body_jacobian(q) * qd;
    EXPECT_LT((nu.head<3>() - r.transpose() * v_world).norm(), 1e-7);
    EXPECT_LT((nu.tail<3>() - w_body).norm(), 1e-7);
    const Vector6d nu_w = model_.world_jacobian(q) * qd;
    EXPECT_LT((nu_w.head<3>() - v_world).norm(), 1e-7);
    EXPECT_LT((nu_w.tail<3>() - r * w_body).norm(), 1e-7);
    // Jdot qdot against a central difference of J along qdot.
    const Matrix6x5d j_dot =
        (model_.body_jacobian(Vector5d(q + h * qd)) - model_.body_jacobian(Vector5d(q - h * qd))) /
        (2 * h);
    EXPECT_LT((model_.body_jacobian_dot_times_qdot(q, qd) - j_dot * qd).norm(), 1e-6);
  }
}

TEST_F(PendulumTest, MassMatrixSymmetricPositiveDefinite) {
  for (int trial = 0; trial < 100; ++trial) {
    const Vector5d q = random_q(rng_, 1.5);
    const Matrix5d m = model_.mass_matrix(q);
    EXPECT_LT((m - m.transpose()).norm(), 1e-12 * m.norm());
    const Vector5d eig = Eigen::SelfAdjointEigenSolver<Matrix5d>(m).eigenvalues();
    EXPECT_GT(eig.minCoeff(), 0.0) << "q = " << q.transpose();
    // Kinetic energy is 1/2 m |v|^2 + 1/2 w^T I w for the body velocity.
    const Vector5d qd = random_q(rng_);
    const Vector6d nu = model_.body_jacobian(q) * qd;
    const double t = 0.5 * kMass * nu.head<3>().squaredNorm() +
                     0.5 * nu.tail<3>().dot(kInertia.cwiseProduct(nu.tail<3>()));
    EXPECT_NEAR(0.5 * qd.dot(m * qd), t, 1e-10 * std::max(1.0, t));
  }
}

TEST_F(PendulumTest, MdotMinusTwoCIsSkewSymmetric) {
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const Vector5d q = random_q(rng_, 1.2);
    const Vector5d qd = random_q(rng_, 2.0);
    const Matrix5d m_dot =
        (model_.mass_matrix(Vector5d(q + h * qd)) - model_.mass_matrix(Vector5d(q - h * qd))) /
        (2 * h);
    const Matrix5d n = m_dot - 2.0 * model_.coriolis_matrix(q, qd);
    EXPECT_LT((n + n.transpose()).norm(), 1e-6 * std::max(1.0, m_dot.norm()));
  }
}

TEST_F(PendulumTest, GravityIsGradientOfPotential) {
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    const Vector5d q = random_q(rng_, 1.2);
    Vector5d grad;
    for (int i = 0; i < 5; ++i) {
      Vector5d qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      grad(i) = (model_.potential_energy(qp) - model_.potential_energy(qm)) / (2 * h);
    }
    EXPECT_LT((grad - model_.gravity_torque(q)).norm(), 1e-6);
    EXPECT_NEAR(model_.potential_energy(q), kMass * kG * model_.pose(q).position_m.z(), 1e-10);
  }
}

TEST_F(PendulumTest, DynamicsSatisfyEquationOfMotion) {
  for (int trial = 0; trial < 20; ++trial) {
    Vector10d x;
    x << random_q(rng_), random_q(rng_, 2.0);
    Vector6d u = Vector6d::Random() * 5.0;
    const Vector10d xd = model_.f(x, u);
    const Vector5d q = x.head<5>(), qd = x.tail<5>();
    EXPECT_LT((xd.head<5>() - qd).norm(), 1e-15);
    const Vector5d lhs = model_.mass_matrix(q) * xd.tail<5>() + model_.coriolis_matrix(q, qd) * qd +
                         model_.gravity_torque(q);
    EXPECT_LT((lhs - model_.body_jacobian(q).transpose() * u).norm(), 1e-9);
  }
}

TEST_F(PendulumTest, JacobiansMatchFiniteDifferences) {
  const double h = 1e-6;
  for (int trial = 0; trial < 20; ++trial) {
    Vector10d x;
    x << random_q(rng_), random_q(rng_, 2.0);
    const Vector6d u = Vector6d::Random() * 5.0;
    Matrix10d a;
    Matrix10x6d b;
    model_.f_jacobians(x, u, &a, &b);
    for (int j = 0; j < 10; ++j) {
      Vector10d xp = x, xm = x;
      xp(j) += h;
      xm(j) -= h;
      const Vector10d col = (model_.f(xp, u) - model_.f(xm, u)) / (2 * h);
      EXPECT_LT((col - a.col(j)).norm(), 1e-5 * std::max(1.0, col.norm())) << "df/dx column " << j;
    }
    for (int j = 0; j < 6; ++j) {
      Vector6d up = u, um = u;
      up(j) += h;
      um(j) -= h;
      const Vector10d col = (model_.f(x, up) - model_.f(x, um)) / (2 * h);
      EXPECT_LT((col - b.col(j)).norm(), 1e-6 * std::max(1.0, col.norm())) << "df/du column " << j;
    }
  }
}

// Unforced motion from the paper's initial condition plus a velocity kick, 20 s of RK4 at 1 ms.
// For an oscillation at w, RK4 scales the energy per step by |R(i w dt)|^2 = 1 - (w dt)^6 / 72 +
// ...; the fastest mode here is the 4.86 Hz second-joint swing (w dt = 0.031), so even with all the
// energy in it the drift over 2e4 steps is < 2.3e-7 of the swing energy. Bound: 1e-6.
TEST_F(PendulumTest, UnforcedEnergyIsConservedUnderRk4) {
  Vector10d x;
  x << 0.15, 0.2, 0.2, 0.0, 0.0, 0.1, -0.2, 0.3, 0.5, -0.4;
  const double e_rest = model_.energy(Vector10d::Zero());
  const double e0 = model_.energy(x);
  const double swing = e0 - e_rest;
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    x = model_.rk4_step(x, Vector6d::Zero(), 1e-3);
    worst = std::max(worst, std::abs(model_.energy(x) - e0));
  }
  ASSERT_TRUE(x.allFinite());
  EXPECT_LT(worst / swing, 1e-6) << "max |E - E0| = " << worst << " J of " << swing
                                 << " J swing energy";
}

// Constant body wrench: E(T) - E(0) = integral of qdot^T J^T u dt (work of the wrench), with the
// power integrated by Simpson's rule on the 1 ms RK4 samples.
TEST_F(PendulumTest, PowerBalanceUnderConstantWrench) {
  Vector10d x = Vector10d::Zero();
  x.head<5>() << 0.15, 0.2, 0.2, 0.0, 0.0;
  Vector6d u;
  u << 1.5, -0.8, 0.5, 0.05, -0.04, 0.03;
  const double dt = 1e-3;
  const int steps = 3000;  // even, for Simpson
  const auto power = [&](const Vector10d& s) {
    return s.tail<5>().dot(model_.body_jacobian(Vector5d(s.head<5>())).transpose() * u);
  };
  const double e0 = model_.energy(x);
  double work = power(x), abs_work = std::abs(power(x));
  for (int k = 1; k <= steps; ++k) {
    x = model_.rk4_step(x, u, dt);
    const double w = (k == steps) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    work += w * power(x);
    abs_work += w * std::abs(power(x));
  }
  work *= dt / 3.0;
  abs_work *= dt / 3.0;
  EXPECT_GT(abs_work, 0.1) << "the test wrench must do noticeable work";
  EXPECT_NEAR(model_.energy(x) - e0, work, 1e-6 * std::max(1.0, abs_work));
}

// Small oscillations about q = 0 decouple into a swing in the x-z plane (q2, q5 about y, body
// inertia Iyy) and one in the y-z plane (q1, q4 about x, Ixx); the yaw q3 has no restoring force.
// For the planar double pendulum with massless links L1, L2 and a rigid body (m, I) at the end, in
// absolute angles th1 (link 1) and th2 (link 2 and body):
//   T = 1/2 m (L1 th1' + L2 th2')^2 + 1/2 I th2'^2,   V = 1/2 m g (L1 th1^2 + L2 th2^2),
// so det(K - w^2 M) = 0 with M = [[m L1^2, m L1 L2], [m L1 L2, m L2^2 + I]], K = diag(m g L1, m g
// L2):
//   (m L1^2 I) w^4 - m g (L1 (m L2^2 + I) + m L1^2 L2) w^2 + m^2 g^2 L1 L2 = 0.
std::vector<double> planar_frequencies_hz(double inertia) {
  const double a = kMass * kL1 * kL1 * inertia;
  const double b = -kMass * kG * (kL1 * (kMass * kL2 * kL2 + inertia) + kMass * kL1 * kL1 * kL2);
  const double c = kMass * kMass * kG * kG * kL1 * kL2;
  const double disc = std::sqrt(b * b - 4 * a * c);
  return {std::sqrt((-b - disc) / (2 * a)) / (2 * M_PI),
          std::sqrt((-b + disc) / (2 * a)) / (2 * M_PI)};
}

TEST_F(PendulumTest, LinearisedModeFrequenciesMatchPlanarDoublePendulum) {
  Matrix10d a;
  model_.f_jacobians(Vector10d::Zero(), Vector6d::Zero(), &a, nullptr);
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Matrix10d>(a).eigenvalues();
  std::vector<double> model_hz;
  int zero_modes = 0;
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    EXPECT_LT(std::abs(eig(i).real()), 1e-9) << "an unforced conservative system has no damping";
    if (eig(i).imag() > 1e-6) model_hz.push_back(eig(i).imag() / (2 * M_PI));
    if (std::abs(eig(i)) < 1e-6) ++zero_modes;
  }
  EXPECT_EQ(zero_modes, 2) << "the free yaw q3 is a double zero eigenvalue";
  std::vector<double> expected = planar_frequencies_hz(kInertia(0));
  const std::vector<double> y = planar_frequencies_hz(kInertia(1));
  expected.insert(expected.end(), y.begin(), y.end());
  std::sort(expected.begin(), expected.end());
  std::sort(model_hz.begin(), model_hz.end());
  ASSERT_EQ(model_hz.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_NEAR(model_hz[i], expected[i], 1e-6 * expected[i]);
  // Sanity of the hand formula itself: with a point mass (I -> 0) the middle joint carries no
  // inertia, so the slow mode is a simple pendulum of length L1 + L2 and the fast one goes to
  // infinity.
  EXPECT_NEAR(planar_frequencies_hz(1e-9)[0], std::sqrt(kG / (kL1 + kL2)) / (2 * M_PI), 1e-6);
  EXPECT_GT(planar_frequencies_hz(1e-9)[1], 100.0);
}

TEST_F(PendulumTest, PlatformKindsAndUnderactuation) {
  EXPECT_EQ(parse_platform("od"), PlatformKind::kOmnidirectional);
  EXPECT_EQ(parse_platform("pt"), PlatformKind::kPlanarThrust);
  EXPECT_EQ(parse_platform("ma"), PlatformKind::kMinimalActuated);
  EXPECT_FALSE(parse_platform("xx").has_value());
  EXPECT_EQ(rotor_count(PlatformKind::kOmnidirectional), 8);
  EXPECT_EQ(rotor_count(PlatformKind::kPlanarThrust), 6);
  EXPECT_EQ(rotor_count(PlatformKind::kMinimalActuated), 4);
  const UnderactuationMatrix b = underactuation_matrix(PlatformKind::kPlanarThrust);
  ASSERT_EQ(b.cols(), 3);
  Eigen::Vector3d up(1.0, 2.0, 3.0);
  Vector6d expected;
  expected << 1.0, 2.0, 0.0, 0.0, 0.0, 3.0;  // u_p = [Fx, Fy, Mz]
  EXPECT_EQ(Vector6d(b * up), expected);
  EXPECT_TRUE(underactuation_matrix(PlatformKind::kOmnidirectional).isIdentity());
}

}  // namespace
}  // namespace pendant::model
