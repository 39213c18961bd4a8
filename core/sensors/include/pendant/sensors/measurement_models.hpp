// Measurement models h(x) of the platform's onboard sensors (what a flight controller such as PX4
// reports), shared by the EKF and the sensor simulator so there is one definition of each.
//
// - Orientation: R_WB, body -> world rotation of the platform (as a unit quaternion with w >= 0
//   on the wire). The noise model and the EKF residual are both a rotation vector in the BODY
//   frame: R_meas = R_WB(q) * Exp(n), n ~ N(0, sigma^2 I3) (rad).
// - Translational velocity of the platform centre of mass, expressed in the WORLD frame, m/s.
// - Angular rate of the platform, expressed in the BODY frame, rad/s (gyro-like).
//
// The templated functions accept Eigen::AutoDiffScalar so the EKF differentiates them exactly.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

#include "pendant/model/pendulum.hpp"

namespace pendant::sensors {

using model::Vector10d;
using model::Vector3d;
using model::Vector5d;

/// R_WB(q), body -> world.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 3> attitude(const model::PendulumModel& model,
                                     const Eigen::Matrix<Scalar, 5, 1>& q) noexcept {
  return model.pose<Scalar>(q).rotation_world_body;
}

/// Centre of mass velocity in W, m/s: v_W = J_W,lin(q) qdot.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 1> velocity_world(const model::PendulumModel& model,
                                           const Eigen::Matrix<Scalar, 10, 1>& x) noexcept {
  const Eigen::Matrix<Scalar, 5, 1> q = x.template head<5>();
  const Eigen::Matrix<Scalar, 5, 1> qd = x.template tail<5>();
  return model.world_jacobian<Scalar>(q).template topRows<3>() * qd;
}

/// Angular velocity in B, rad/s: w_B = J_B,ang(q) qdot.
template <typename Scalar>
Eigen::Matrix<Scalar, 3, 1> angular_rate_body(const model::PendulumModel& model,
                                              const Eigen::Matrix<Scalar, 10, 1>& x) noexcept {
  const Eigen::Matrix<Scalar, 5, 1> q = x.template head<5>();
  const Eigen::Matrix<Scalar, 5, 1> qd = x.template tail<5>();
  return model.body_jacobian<Scalar>(q).template bottomRows<3>() * qd;
}

/// Unit quaternion of a rotation matrix, canonicalised to w >= 0 (q and -q are the same rotation).
inline Eigen::Quaterniond canonical_quaternion(const Eigen::Matrix3d& rotation) noexcept {
  Eigen::Quaterniond quat(rotation);
  quat.normalize();
  if (quat.w() < 0.0) quat.coeffs() = -quat.coeffs();
  return quat;
}

/// Orientation measurement model as a canonical quaternion of R_WB(q).
inline Eigen::Quaterniond attitude_quaternion(const model::PendulumModel& model,
                                              const Vector5d& q) noexcept {
  return canonical_quaternion(attitude<double>(model, q));
}

/// Exp: rotation vector (rad) -> rotation matrix.
inline Eigen::Matrix3d rotation_exp(const Vector3d& rotation_vector) noexcept {
  const double angle = rotation_vector.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rotation_vector / angle).toRotationMatrix();
}

/// Log: rotation matrix -> rotation vector (rad), angle in [0, pi]. Works on a quaternion so it is
/// independent of the sign of the quaternion (q and -q give the same vector).
inline Vector3d rotation_log(const Eigen::Quaterniond& rotation) noexcept {
  Eigen::Quaterniond quat = rotation.normalized();
  if (quat.w() < 0.0) quat.coeffs() = -quat.coeffs();  // shortest way round: angle <= pi
  const double sin_half = quat.vec().norm();
  if (sin_half < 1e-12) return 2.0 * quat.vec();  // first order, exact in the limit
  const double angle = 2.0 * std::atan2(sin_half, quat.w());
  return quat.vec() * (angle / sin_half);
}

inline Vector3d rotation_log(const Eigen::Matrix3d& rotation) noexcept {
  return rotation_log(Eigen::Quaterniond(rotation));
}

}  // namespace pendant::sensors
