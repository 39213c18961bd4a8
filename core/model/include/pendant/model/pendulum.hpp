// The suspended platform as a 5-DoF spherical double pendulum (paper, section II).
//
// Frames and conventions
// - World frame W: origin at the suspension point on the carrier, z up (gravity along -z), x and y
//   horizontal. The carrier is assumed fixed.
// - Joint 1 (spherical, at the suspension point): R1 = Rx(q1) * Ry(q2) * Rz(q3), i.e. rotations
// about
//   x, then the new y, then the new z (intrinsic x-y-z). Link 1 (length L1, massless) points along
//   -z of the frame after joint 1.
// - Joint 2 (at the end of link 1): R2 = Rx(q4) * Ry(q5) (no rotation about z: the cables forbid
// it).
//   Link 2 (length L2, massless) points along -z of the frame after joint 2, and ends at the
//   platform's centre of mass.
// - Platform (body) frame B: origin at the centre of mass, R_WB = R1 * R2, so at q = 0 the platform
//   hangs level below the suspension point with B parallel to W. Body z points up, towards the
//   cables.
// - Body wrench u = [F; M] (N, N m): force and moment on the platform, expressed in B, applied at
// the
//   centre of mass. Joint torques tau = J(q)^T u.
// - Body Jacobian J(q) (6x5): [v_B; w_B] = J(q) qdot, with v_B the centre of mass velocity and w_B
// the
//   angular velocity, both expressed in B.
// - Dynamics M(q) qddot + C(q, qdot) qdot + g(q) = J(q)^T u, with M = J^T Lambda J,
//   Lambda = blockdiag(m I3, I_B). C is chosen so that Mdot - 2C is skew-symmetric.
// - State x = [q; qdot] (rad, rad/s).
//
// Everything is templated on the scalar type so dependents can differentiate it with forward-mode
// automatic differentiation (Eigen::AutoDiffScalar, or the lighter Dual<N> of dual.hpp, both with
// fixed-size derivatives: no heap allocation). The `PendulumModel` class wraps the double-precision
// evaluation and the Jacobians of f.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>

namespace pendant::model {

inline constexpr int kNumJoints = 5;   ///< q1..q5
inline constexpr int kNumStates = 10;  ///< [q; qdot]
inline constexpr int kNumWrench = 6;   ///< [Fx Fy Fz Mx My Mz] in the body frame

using Vector3d = Eigen::Vector3d;
using Vector5d = Eigen::Matrix<double, 5, 1>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Vector10d = Eigen::Matrix<double, 10, 1>;
using Matrix5d = Eigen::Matrix<double, 5, 5>;
using Matrix6x5d = Eigen::Matrix<double, 6, 5>;
using Matrix10d = Eigen::Matrix<double, 10, 10>;
using Matrix10x6d = Eigen::Matrix<double, 10, 6>;

/// Physical parameters; defaults are the paper's (section V-A).
struct PendulumParams {
  double link1_m = 0.75;                          ///< L1, suspension point to joint 2, m
  double link2_m = 0.75;                          ///< L2, joint 2 to platform centre of mass, m
  double mass_kg = 4.06;                          ///< platform mass, kg
  Vector3d inertia_kgm2{0.0646, 0.0646, 0.0682};  ///< principal inertia about body x, y, z, kg m^2
  double gravity_mps2 = 9.81;                     ///< g, m/s^2
};

/// Checks physical validity. Returns an empty string when valid, otherwise "field: value: reason"
/// for the first problem (non-finite, non-positive mass/lengths/inertia, inertia violating the
/// triangle inequality).
std::string validate(const PendulumParams& params);

/// Platform pose in the world frame.
template <typename Scalar>
struct Pose {
  Eigen::Matrix<Scalar, 3, 1> position_m;           ///< centre of mass in W, m
  Eigen::Matrix<Scalar, 3, 3> rotation_world_body;  ///< R_WB
};

/// The five joint axes and the points they pass through, in W (used by the Jacobians).
template <typename Scalar>
struct JointAxes {
  Eigen::Matrix<Scalar, 3, 5> axis_world;    ///< unit axis of joint i (column i)
  Eigen::Matrix<Scalar, 3, 1> joint2_point;  ///< position of joint 2 (end of link 1), m
};

/// Dynamics of the spherical double pendulum with a rigid platform at its end.
class PendulumModel {
 public:
  /// @throws std::invalid_argument if validate(params) reports a problem.
  explicit PendulumModel(const PendulumParams& params);

  const PendulumParams& params() const noexcept { return params_; }

  // ---- kinematics (templated: usable with AutoDiff scalars) ----
  template <typename Scalar>
  Pose<Scalar> pose(const Eigen::Matrix<Scalar, 5, 1>& q) const noexcept;
  template <typename Scalar>
  JointAxes<Scalar> joint_axes(const Eigen::Matrix<Scalar, 5, 1>& q) const noexcept;
  /// Body Jacobian J(q), 6x5: [v_B; w_B] = J qdot.
  template <typename Scalar>
  Eigen::Matrix<Scalar, 6, 5> body_jacobian(const Eigen::Matrix<Scalar, 5, 1>& q) const noexcept;
  /// World Jacobian, 6x5: [v_W; w_W] = J_W qdot (centre of mass velocity and angular velocity in
  /// W).
  template <typename Scalar>
  Eigen::Matrix<Scalar, 6, 5> world_jacobian(const Eigen::Matrix<Scalar, 5, 1>& q) const noexcept;
  /// d/dt J(q) along qdot.
  template <typename Scalar>
  Eigen::Matrix<Scalar, 6, 5> body_jacobian_dot(
      const Eigen::Matrix<Scalar, 5, 1>& q, const Eigen::Matrix<Scalar, 5, 1>& qd) const noexcept;
  /// Jdot(q, qdot) * qdot for the body Jacobian (the velocity-product acceleration).
  template <typename Scalar>
  Eigen::Matrix<Scalar, 6, 1> body_jacobian_dot_times_qdot(
      const Eigen::Matrix<Scalar, 5, 1>& q, const Eigen::Matrix<Scalar, 5, 1>& qd) const noexcept;

  // ---- dynamics ----
  /// Lambda = blockdiag(m I3, I_B), the platform's spatial inertia in B at the centre of mass.
  template <typename Scalar>
  Eigen::Matrix<Scalar, 6, 6> spatial_inertia() const noexcept;
  template <typename Scalar>
  Eigen::Matrix<Scalar, 5, 5> mass_matrix(const Eigen::Matrix<Scalar, 5, 1>& q) const noexcept;
  /// C(q, qdot) with Mdot - 2C skew-symmetric.
  template <typename Scalar>
  Eigen::Matrix<Scalar, 5, 5> coriolis_matrix(const Eigen::Matrix<Scalar, 5, 1>& q,
                                              const Eigen::Matrix<Scalar, 5, 1>& qd) const noexcept;
  /// g(q) = dV/dq.
  template <typename Scalar>
  Eigen::Matrix<Scalar, 5, 1> gravity_torque(const Eigen::Matrix<Scalar, 5, 1>& q) const noexcept;
  /// xdot = f(x, u) = [qdot; M^-1 (J^T u - C qdot - g)].
  template <typename Scalar>
  Eigen::Matrix<Scalar, 10, 1> f(const Eigen::Matrix<Scalar, 10, 1>& x,
                                 const Eigen::Matrix<Scalar, 6, 1>& u) const noexcept;

  // ---- double-precision conveniences ----
  /// A = df/dx and B = df/du at (x, u), by forward-mode automatic differentiation (exact up to
  /// rounding; no finite differences). Does not allocate.
  void f_jacobians(const Vector10d& x, const Vector6d& u, Matrix10d* A,
                   Matrix10x6d* B) const noexcept;
  /// One fixed-step classical Runge-Kutta step of xdot = f(x, u), u held constant.
  Vector10d rk4_step(const Vector10d& x, const Vector6d& u, double dt_s) const noexcept;
  /// The same step with its first stage f(x, u) already evaluated (xdot_at_x).
  Vector10d rk4_step(const Vector10d& x, const Vector10d& xdot_at_x, const Vector6d& u,
                     double dt_s) const noexcept;

  double kinetic_energy(const Vector10d& x) const noexcept;  ///< 1/2 qdot^T M qdot, J
  double potential_energy(
      const Vector5d& q) const noexcept;  ///< m g z_com, J (0 at the suspension point)
  double energy(const Vector10d& x) const noexcept {
    return kinetic_energy(x) + potential_energy(x.head<5>());
  }

 private:
  PendulumParams params_;
};

}  // namespace pendant::model

#include "pendant/model/pendulum_impl.hpp"
