// Frame conventions at the flight-controller boundary.
//
// The flight controller (PX4 and the sensor topics plant_sim publishes) reports in aerospace
// conventions: world NED (x north, y east, z down) and body FRD (x forward, y right, z down).
// Inside Pendant the model's frames are used (core/model/pendulum.hpp): world W with z up and
// body B with z up, towards the cables. Both pairs share the x axis; the other two axes flip, i.e.
// W = Rx(pi) NED and B = Rx(pi) FRD, so with F = diag(1, -1, -1) = Rx(pi):
//   R_WB = F * R_NED_FRD * F,   v_W = F * v_NED,   w_B = F * w_FRD,   a_B = F * a_FRD.
// The maps are their own inverses (F * F = I), so the same functions convert back.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace pendant::ingest {

/// diag(1, -1, -1) applied to a vector: NED <-> W and FRD <-> B.
inline Eigen::Vector3d flip_yz(const Eigen::Vector3d& v) noexcept {
  return {v.x(), -v.y(), -v.z()};
}

/// q_WB from the flight controller's q_NED_FRD (and back). Conjugating a rotation by Rx(pi) keeps
/// the quaternion's x component and flips y and z: Rx(pi) q Rx(pi)^-1 = (w, x, -y, -z).
inline Eigen::Quaterniond attitude_fc_to_model(const Eigen::Quaterniond& q_ned_frd) noexcept {
  return {q_ned_frd.w(), q_ned_frd.x(), -q_ned_frd.y(), -q_ned_frd.z()};
}
inline Eigen::Quaterniond attitude_model_to_fc(const Eigen::Quaterniond& q_wb) noexcept {
  return attitude_fc_to_model(q_wb);
}

}  // namespace pendant::ingest
