// PD+ and the Controller factory: no allocation in step, finite outputs, the task Jacobians against
// finite differences, the inertial decoupling of the task/null-space split, and closed-loop
// damping.
#include "pendant/control/pdplus.hpp"

#include "pendant/control/controller.hpp"
#include "pendant/testing/allocation_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace pendant::control {
namespace {

using model::PlatformKind;
using model::Vector10d;
using model::Vector5d;
using model::Vector6d;

const PlatformKind kPlatforms[] = {PlatformKind::kOmnidirectional, PlatformKind::kPlanarThrust,
                                   PlatformKind::kMinimalActuated};

Vector10d random_state(std::mt19937& rng, double q_range = 0.4, double qd_range = 0.8) {
  std::uniform_real_distribution<double> uq(-q_range, q_range), uv(-qd_range, qd_range);
  Vector10d x;
  for (int i = 0; i < 5; ++i) x(i) = uq(rng);
  for (int i = 5; i < 10; ++i) x(i) = uv(rng);
  return x;
}

class ControlTest : public ::testing::Test {
 protected:
  model::PendulumModel model_{model::PendulumParams{}};
  ControlParams params_;
};

TEST_F(ControlTest, FactoryNamesAndErrors) {
  EXPECT_EQ(controller_names().size(), 2u);
  for (const auto p : kPlatforms) {
    for (const auto n : controller_names())
      EXPECT_EQ(make_controller(n, p, model_, params_)->name(), n);
  }
  try {
    (void)make_controller("mpc", PlatformKind::kPlanarThrust, model_, params_);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("mpc"), std::string::npos) << what;
    EXPECT_NE(what.find("lqr"), std::string::npos) << what;
    EXPECT_NE(what.find("pdplus"), std::string::npos) << what;
  }
  ControlParams bad;
  bad.pdplus.kp_underactuated(2) = -1.0;
  try {
    (void)make_controller("pdplus", PlatformKind::kPlanarThrust, model_, bad);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pdplus.kp_underactuated[2]: -1"), std::string::npos)
        << e.what();
  }
}

TEST_F(ControlTest, StepDoesNotAllocateAndIsFinite) {
  std::mt19937 rng(3);
  for (const auto p : kPlatforms) {
    for (const auto n : controller_names()) {
      auto c = make_controller(n, p, model_, params_);
      c->reset(Vector10d::Zero(), 0.0);
      for (int k = 0; k < 50; ++k) {
        const Vector10d x = random_state(rng);
        Vector6d u;
        {
          testing::AllocationGuard guard;
          u = c->step(x, 0.002 * k);
          EXPECT_EQ(guard.allocations(), 0u) << n << " " << model::to_string(p);
        }
        EXPECT_TRUE(u.allFinite());
        if (p != PlatformKind::kOmnidirectional) {
          // Only Fx, Fy, Mz are actuated.
          EXPECT_EQ(u(2), 0.0);
          EXPECT_EQ(u(3), 0.0);
          EXPECT_EQ(u(4), 0.0);
        }
      }
      Vector10d nan_state = Vector10d::Zero();
      nan_state(3) = std::numeric_limits<double>::quiet_NaN();
      EXPECT_TRUE(c->step(nan_state, 0.0).isZero()) << "non-finite input must give a zero wrench";
    }
  }
}

TEST_F(ControlTest, ZeroWrenchAtEquilibrium) {
  for (const auto p : kPlatforms)
    for (const auto n : controller_names())
      EXPECT_LT(make_controller(n, p, model_, params_)->step(Vector10d::Zero(), 0.0).norm(), 1e-12);
}

TEST_F(ControlTest, EulerAnglesInvertRotation) {
  const Eigen::Vector3d e(0.3, -0.7, 2.5);
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(e(0), Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(e(1), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(e(2), Eigen::Vector3d::UnitZ()))
                                .toRotationMatrix();
  EXPECT_LT((euler_xyz<double>(r) - e).norm(), 1e-12);
}

TEST_F(ControlTest, TaskJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(5);
  const double h = 1e-6;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector10d x = random_state(rng);
    const Vector5d q = x.head<5>();
    const OdTask od = od_task(model_, q);
    const UnderactuatedTask ua = underactuated_task(model_, x);
    for (int j = 0; j < 5; ++j) {
      Vector10d xp = x, xm = x;
      xp(j) += h;
      xm(j) -= h;
      const Vector5d d_od =
          (od_task(model_, xp.head<5>()).x - od_task(model_, xm.head<5>()).x) / (2 * h);
      EXPECT_LT((d_od - od.jacobian.col(j)).norm(), 1e-6);
      const Eigen::Vector3d d_ua =
          (underactuated_task(model_, xp).x - underactuated_task(model_, xm).x) / (2 * h);
      EXPECT_LT((d_ua - ua.J_u.col(j)).norm(), 1e-6);
    }
    // The u-task coordinates are the od ones [p_x, p_y, psi].
    EXPECT_LT((ua.x - Eigen::Vector3d(od.x(0), od.x(1), od.x(4))).norm(), 1e-12);
  }
}

TEST_F(ControlTest, NullSpaceDecouplesTaskInertia) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Vector10d x = random_state(rng);
    const UnderactuatedTask t = underactuated_task(model_, x);
    const double scale = t.M.norm();
    EXPECT_LT((t.J_u * t.Z.transpose()).norm(), 1e-12);  // Z spans ker J_u
    EXPECT_LT((t.T * t.T_inv - model::Matrix5d::Identity()).norm(), 1e-9);
    const model::Matrix5d lambda = t.T_inv.transpose() * t.M * t.T_inv;
    EXPECT_LT((lambda.topRightCorner<3, 2>().norm()), 1e-9 * scale)
        << "task/null-space inertia not decoupled";
    EXPECT_LT((lambda.topLeftCorner<3, 3>() - t.Lambda_x).norm(), 1e-9 * t.Lambda_x.norm());
    EXPECT_LT((lambda.bottomRightCorner<2, 2>() - t.Lambda_n).norm(), 1e-9 * scale);
  }
}

TEST_F(ControlTest, NullSpaceCouplingMatchesFiniteDifferenceDerivative) {
  // mu = T^-T (C T^-1 + M d/dt T^-1); check the AD time derivative against a central difference of
  // T^-1 along qdot, by rebuilding mu_xn from that.
  std::mt19937 rng(13);
  const double h = 1e-6;
  for (int trial = 0; trial < 5; ++trial) {
    const Vector10d x = random_state(rng);
    const UnderactuatedTask t = underactuated_task(model_, x);
    Vector10d xp = x, xm = x;
    xp.head<5>() += h * x.tail<5>();
    xm.head<5>() -= h * x.tail<5>();
    const model::Matrix5d t_inv_dot =
        (underactuated_task(model_, xp).T_inv - underactuated_task(model_, xm).T_inv) / (2 * h);
    const model::Matrix5d c = model_.coriolis_matrix(Vector5d(x.head<5>()), Vector5d(x.tail<5>()));
    const model::Matrix5d mu = t.T_inv.transpose() * (c * t.T_inv + t.M * t_inv_dot);
    const double mu_err = (mu.topRightCorner<3, 2>() - t.mu_xn).norm();
    EXPECT_LT(mu_err, 1e-5 * std::max(1.0, t.mu_xn.norm()));
  }
}

TEST_F(ControlTest, UnderactuatedWrenchProducesTheTaskForce) {
  // tau = J^T B u_p must equal J_u^T F_x + N^T F_n, i.e. the task part of T^-T tau is F_x.
  std::mt19937 rng(17);
  for (const auto p : {PlatformKind::kPlanarThrust, PlatformKind::kMinimalActuated}) {
    PdPlusController c(p, model_, params_.pdplus);
    for (int trial = 0; trial < 10; ++trial) {
      const Vector10d x = random_state(rng, 0.3, 0.5);
      const Vector6d u = c.step(x, 0.0);
      const UnderactuatedTask t = underactuated_task(model_, x);
      const Vector5d tau = model_.body_jacobian(Vector5d(x.head<5>())).transpose() * u;
      const Eigen::Vector3d fx = params_.pdplus.kp_underactuated.cwiseProduct(-t.x) -
                                 params_.pdplus.kd_underactuated.cwiseProduct(t.J_u * x.tail<5>()) +
                                 t.mu_xn * t.v_n;
      const Vector5d generalized = t.T_inv.transpose() * tau;  // [F_x; F_n]
      EXPECT_LT((generalized.head<3>() - fx).norm(), 1e-8 * std::max(1.0, fx.norm()));
    }
  }
}

TEST_F(ControlTest, OdWrenchProducesTheTaskTorque) {
  std::mt19937 rng(19);
  PdPlusController c(PlatformKind::kOmnidirectional, model_, params_.pdplus);
  for (int trial = 0; trial < 10; ++trial) {
    const Vector10d x = random_state(rng, 0.3, 0.5);
    const OdTask t = od_task(model_, x.head<5>());
    const Vector5d f = params_.pdplus.kp_od.cwiseProduct(-t.x) -
                       params_.pdplus.kd_od.cwiseProduct(t.jacobian * x.tail<5>());
    const Vector5d tau = model_.body_jacobian(Vector5d(x.head<5>())).transpose() * c.step(x, 0.0);
    EXPECT_LT((tau - t.jacobian.transpose() * f).norm(), 1e-8 * std::max(1.0, f.norm()));
  }
}

TEST_F(ControlTest, ResetLatchesSetpointOnlyWhenAsked) {
  Vector10d x = Vector10d::Zero();
  x.head<5>() << 0.15, 0.2, 0.2, 0, 0;
  PdPlusController keep(PlatformKind::kPlanarThrust, model_, params_.pdplus);
  keep.reset(x, 0.0);
  EXPECT_TRUE(keep.setpoint().isZero());
  PdPlusParams latch = params_.pdplus;
  latch.latch_setpoint_on_reset = true;
  PdPlusController hold(PlatformKind::kPlanarThrust, model_, latch);
  hold.reset(x, 0.0);
  EXPECT_LT((hold.setpoint() - od_task(model_, x.head<5>()).x).norm(), 1e-12);
  EXPECT_LT(hold.step(x, 0.0).norm(), 1e-9) << "holding the current pose at rest needs no wrench";
}

// Closed loop with the nonlinear model: RK4 at 1 ms, controller at 500 Hz (wrench held over each
// 2 ms period), no thrust limits, from the paper's initial condition. The swing energy above the
// hanging equilibrium must fall well below its initial value.
TEST_F(ControlTest, ClosedLoopDampsPaperInitialCondition) {
  const double sim_s = 8.0;
  for (const auto p : kPlatforms) {
    for (const auto n : controller_names()) {
      auto c = make_controller(n, p, model_, params_);
      Vector10d x = Vector10d::Zero();
      x.head<5>() << 0.15, 0.2, 0.2, 0, 0;
      const double e_rest = model_.energy(Vector10d::Zero());
      const double e0 = model_.energy(x) - e_rest;
      c->reset(x, 0.0);
      Vector6d u = Vector6d::Zero();
      for (int k = 0; k < static_cast<int>(sim_s * 1000); ++k) {
        if (k % 2 == 0) u = c->step(x, k * 1e-3);
        x = model_.rk4_step(x, u, 1e-3);
      }
      ASSERT_TRUE(x.allFinite()) << n << " " << model::to_string(p);
      const double e_end = model_.energy(x) - e_rest;
      EXPECT_LT(e_end, 0.05 * e0) << n << " " << model::to_string(p)
                                  << " |q| = " << x.head<5>().norm();
    }
  }
}

}  // namespace
}  // namespace pendant::control
