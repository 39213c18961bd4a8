// PD+ task-space controllers (paper, section IV-B).
//
// Task coordinates (all in the world frame W, see pendulum.hpp):
//   od:    x_o = [p_x, p_y, phi, theta, psi]; p = platform centre of mass (m); phi, theta, psi the
//          intrinsic x-y-z Euler angles of R_WB = Rx(phi) Ry(theta) Rz(psi), the same rotation
//          order as the model's joints, so at small angles phi ~ q1 + q4, theta ~ q2 + q5, psi ~
//          q3.
//   pt/ma: x_u = [p_x, p_y, psi].
// With a constant setpoint x_d (xdot_d = xddot_d = 0) the task force is F = Kp (x_d - x) - Kd xdot
// (+ mu_xn v_n for pt/ma). Gravity is NOT compensated (rho = 0): about the hanging equilibrium
// gravity is restoring (the paper's footnote), and the platforms' actuated wrench cannot hold an
// arbitrary deflected pose anyway.
//
// od: tau = J_o^T F; the body wrench is the least-norm u with J^T u = tau, u = J (J^T J)^-1 tau.
// pt/ma: the dynamically consistent (inertially decoupled, Garofalo et al. 2015) null space:
//   Z (2x5) with J_u Z^T = 0, here Z^T = [-J_a^-1 J_b; I2] for J_u = [J_a | J_b] split after q3
//   (J_a, the q1..q3 columns, is invertible near the origin);
//   N = (Z M Z^T)^-1 Z M,  v_n = N qdot,  T = [J_u; N],  T^-1 = [M^-1 J_u^T Lambda_x, Z^T];
//   T^-T M T^-1 = blockdiag(Lambda_x, Lambda_n) with Lambda_x = (J_u M^-1 J_u^T)^-1, Lambda_n = Z M
//   Z^T; mu = T^-T (C T^-1 + M d/dt(T^-1)), mu_xn its upper-right 3x2 block; [u_p; F_n] = [J^T B,
//   -N^T]^-1 J_u^T F_x, u = B u_p.
// Everything is fixed-size; step() does not allocate. Far from the origin J_a (or the Euler map at
// theta = +-pi/2) can become singular; step() then returns a zero wrench rather than a non-finite
// one.
#pragma once

#include "pendant/control/controller.hpp"

#include <Eigen/Core>

namespace pendant::control {

using Vector3d = Eigen::Vector3d;
using Matrix3x5d = Eigen::Matrix<double, 3, 5>;
using Matrix2x5d = Eigen::Matrix<double, 2, 5>;

/// [phi, theta, psi] of R = Rx(phi) Ry(theta) Rz(psi), theta in [-pi/2, pi/2].
template <typename S>
Eigen::Matrix<S, 3, 1> euler_xyz(const Eigen::Matrix<S, 3, 3>& r);

/// od task coordinates and their Jacobian d x_o / dq (5x5).
struct OdTask {
  model::Vector5d x;
  model::Matrix5d jacobian;
};
OdTask od_task(const model::PendulumModel& model, const model::Vector5d& q) noexcept;

/// The decoupled task/null-space quantities of pt/ma at (q, qdot).
struct UnderactuatedTask {
  Vector3d x;                         ///< [p_x, p_y, psi]
  Matrix3x5d J_u;                     ///< d x_u / dq
  Matrix2x5d Z;                       ///< J_u Z^T = 0
  Matrix2x5d N;                       ///< (Z M Z^T)^-1 Z M
  model::Matrix5d T;                  ///< [J_u; N]
  model::Matrix5d T_inv;              ///< [M^-1 J_u^T Lambda_x, Z^T]
  model::Matrix5d M;                  ///< joint inertia
  Eigen::Matrix3d Lambda_x;           ///< task inertia
  Eigen::Matrix2d Lambda_n;           ///< null-space inertia
  Eigen::Matrix<double, 3, 2> mu_xn;  ///< task/null-space velocity coupling
  Eigen::Vector2d v_n;                ///< N qdot
};
UnderactuatedTask underactuated_task(const model::PendulumModel& model,
                                     const model::Vector10d& x) noexcept;

class PdPlusController final : public Controller {
 public:
  /// @throws std::invalid_argument if params are invalid.
  PdPlusController(model::PlatformKind platform, const model::PendulumModel& model,
                   const PdPlusParams& params);
  std::string_view name() const noexcept override { return "pdplus"; }
  void reset(const model::Vector10d& x, double t_s) noexcept override;
  model::Vector6d step(const model::Vector10d& x, double t_s) noexcept override;
  const model::Vector5d& setpoint() const noexcept { return setpoint_; }

 private:
  model::Vector6d step_od(const model::Vector10d& x) const noexcept;
  model::Vector6d step_underactuated(const model::Vector10d& x) const noexcept;

  model::PlatformKind platform_;
  const model::PendulumModel* model_;
  PdPlusParams params_;
  model::Vector5d setpoint_;  ///< od order [p_x, p_y, phi, theta, psi]
};

class LqrController final : public Controller {
 public:
  /// Designs K on linearize(model, platform) with R_p = B^T diag(r) B.
  /// @throws std::invalid_argument / std::runtime_error as Lqr().
  LqrController(model::PlatformKind platform, const model::PendulumModel& model,
                const LqrParams& params);
  std::string_view name() const noexcept override { return "lqr"; }
  void reset(const model::Vector10d&, double) noexcept override {}
  model::Vector6d step(const model::Vector10d& x, double t_s) noexcept override;
  /// Gain on the full body wrench: u = -gain() x (rows of unactuated axes are zero).
  const Eigen::Matrix<double, 6, 10>& gain() const noexcept { return k_full_; }

 private:
  Eigen::Matrix<double, 6, 10> k_full_;
};

// ---- template definition ----
template <typename S>
Eigen::Matrix<S, 3, 1> euler_xyz(const Eigen::Matrix<S, 3, 3>& r) {
  using std::asin;
  using std::atan2;
  // R = Rx Ry Rz: R(0,2) = s_theta, R(1,2) = -s_phi c_theta, R(2,2) = c_phi c_theta,
  // R(0,1) = -c_theta s_psi, R(0,0) = c_theta c_psi.
  S s_theta = r(0, 2);
  if (s_theta > S(1)) s_theta = S(1);
  if (s_theta < S(-1)) s_theta = S(-1);
  Eigen::Matrix<S, 3, 1> e;
  e(0) = atan2(S(-r(1, 2)), S(r(2, 2)));
  e(1) = asin(s_theta);
  e(2) = atan2(S(-r(0, 1)), S(r(0, 0)));
  return e;
}

}  // namespace pendant::control
