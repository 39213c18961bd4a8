// Template definitions for pendulum.hpp. Included from there; not a public header on its own.
#pragma once

#include <cmath>

namespace pendant::model {
namespace detail {

template <typename S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Mat3 = Eigen::Matrix<S, 3, 3>;

// Elementary rotations (active, right-handed).
template <typename S>
Mat3<S> rot_x(const S& a) {
  using std::cos;
  using std::sin;
  const S c = cos(a), s = sin(a);
  Mat3<S> r;
  r << S(1), S(0), S(0), S(0), c, -s, S(0), s, c;
  return r;
}
template <typename S>
Mat3<S> rot_y(const S& a) {
  using std::cos;
  using std::sin;
  const S c = cos(a), s = sin(a);
  Mat3<S> r;
  r << c, S(0), s, S(0), S(1), S(0), -s, S(0), c;
  return r;
}
template <typename S>
Mat3<S> rot_z(const S& a) {
  using std::cos;
  using std::sin;
  const S c = cos(a), s = sin(a);
  Mat3<S> r;
  r << c, -s, S(0), s, c, S(0), S(0), S(0), S(1);
  return r;
}

// Everything the Jacobians need, computed once per configuration.
template <typename S>
struct ChainGeometry {
  Mat3<S> r1;                   // R_W1 after joint 1 (q1, q2, q3)
  Mat3<S> r_wb;                 // R_WB = R1 * R2
  Vec3<S> joint2;               // joint 2 position in W
  Vec3<S> com;                  // platform centre of mass in W
  Eigen::Matrix<S, 3, 5> axes;  // joint axes in W
};

template <typename S>
ChainGeometry<S> chain_geometry(const Eigen::Matrix<S, 5, 1>& q, double l1, double l2) {
  ChainGeometry<S> g;
  const Mat3<S> rx1 = rot_x(q(0));
  const Mat3<S> rx1ry2 = rx1 * rot_y(q(1));
  g.r1 = rx1ry2 * rot_z(q(2));
  const Mat3<S> r1rx4 = g.r1 * rot_x(q(3));
  g.r_wb = r1rx4 * rot_y(q(4));
  // Axis of each elementary rotation, in W: the rotation's own axis mapped by the rotations before
  // it.
  g.axes.col(0) = Vec3<S>::UnitX();
  g.axes.col(1) = rx1.col(1);
  g.axes.col(2) = rx1ry2.col(2);
  g.axes.col(3) = g.r1.col(0);
  g.axes.col(4) = r1rx4.col(1);
  g.joint2 = -S(l1) * g.r1.col(2);           // link 1 along -z of frame 1
  g.com = g.joint2 - S(l2) * g.r_wb.col(2);  // link 2 along -z of the body frame
  return g;
}

// World Jacobian [v_W; w_W] = J_W qdot for the geometry g.
template <typename S>
Eigen::Matrix<S, 6, 5> world_jacobian(const ChainGeometry<S>& g) {
  Eigen::Matrix<S, 6, 5> j;
  for (int i = 0; i < 5; ++i) {
    const Vec3<S> a = g.axes.col(i);
    const Vec3<S> lever = i < 3 ? Vec3<S>(g.com) : Vec3<S>(g.com - g.joint2);
    j.template block<3, 1>(0, i) = a.cross(lever);
    j.template block<3, 1>(3, i) = a;
  }
  return j;
}

// Time derivative of the world Jacobian along qdot. Axis i is fixed in the frame that joints before
// it rotate, so its rate is (sum_{j<i} a_j qd_j) x a_i.
template <typename S>
Eigen::Matrix<S, 6, 5> world_jacobian_dot(const ChainGeometry<S>& g,
                                          const Eigen::Matrix<S, 6, 5>& jw,
                                          const Eigen::Matrix<S, 5, 1>& qd) {
  Eigen::Matrix<S, 6, 5> jd;
  const Vec3<S> com_vel = jw.template topRows<3>() * qd;
  Vec3<S> frame_rate = Vec3<S>::Zero();  // angular velocity of the frame carrying axis i
  Vec3<S> joint2_vel = Vec3<S>::Zero();
  for (int i = 0; i < 5; ++i) {
    if (i == 3) joint2_vel = frame_rate.cross(g.joint2);  // joint 2 moves with joint 1's frame
    const Vec3<S> a = g.axes.col(i);
    const Vec3<S> a_dot = frame_rate.cross(a);
    const Vec3<S> lever = i < 3 ? Vec3<S>(g.com) : Vec3<S>(g.com - g.joint2);
    const Vec3<S> lever_dot = i < 3 ? com_vel : Vec3<S>(com_vel - joint2_vel);
    jd.template block<3, 1>(0, i) = a_dot.cross(lever) + a.cross(lever_dot);
    jd.template block<3, 1>(3, i) = a_dot;
    frame_rate += a * qd(i);
  }
  return jd;
}

template <typename S>
Mat3<S> skew(const Vec3<S>& v) {
  Mat3<S> m;
  m << S(0), -v(2), v(1), v(2), S(0), -v(0), -v(1), v(0), S(0);
  return m;
}

// Body Jacobian from the world one: both 3-blocks rotated into B.
template <typename S>
Eigen::Matrix<S, 6, 5> to_body(const Mat3<S>& r_wb, const Eigen::Matrix<S, 6, 5>& jw) {
  Eigen::Matrix<S, 6, 5> jb;
  jb.template topRows<3>() = r_wb.transpose() * jw.template topRows<3>();
  jb.template bottomRows<3>() = r_wb.transpose() * jw.template bottomRows<3>();
  return jb;
}

// d/dt (R^T X) = R^T (Xdot - [w_W x] X): the body Jacobian's derivative.
template <typename S>
Eigen::Matrix<S, 6, 5> to_body_dot(const Mat3<S>& r_wb, const Eigen::Matrix<S, 6, 5>& jw,
                                   const Eigen::Matrix<S, 6, 5>& jw_dot, const Vec3<S>& w_world) {
  const Mat3<S> w_x = skew(w_world);
  Eigen::Matrix<S, 6, 5> jbd;
  jbd.template topRows<3>() =
      r_wb.transpose() * (jw_dot.template topRows<3>() - w_x * jw.template topRows<3>());
  jbd.template bottomRows<3>() =
      r_wb.transpose() * (jw_dot.template bottomRows<3>() - w_x * jw.template bottomRows<3>());
  return jbd;
}

}  // namespace detail

template <typename Scalar>
Pose<Scalar> PendulumModel::pose(const Eigen::Matrix<Scalar, 5, 1>& q) const noexcept {
  const auto g = detail::chain_geometry(q, params_.link1_m, params_.link2_m);
  return Pose<Scalar>{g.com, g.r_wb};
}

template <typename Scalar>
JointAxes<Scalar> PendulumModel::joint_axes(const Eigen::Matrix<Scalar, 5, 1>& q) const noexcept {
  const auto g = detail::chain_geometry(q, params_.link1_m, params_.link2_m);
  return JointAxes<Scalar>{g.axes, g.joint2};
}

template <typename Scalar>
Eigen::Matrix<Scalar, 6, 5> PendulumModel::world_jacobian(
    const Eigen::Matrix<Scalar, 5, 1>& q) const noexcept {
  return detail::world_jacobian(detail::chain_geometry(q, params_.link1_m, params_.link2_m));
}

template <typename Scalar>
Eigen::Matrix<Scalar, 6, 5> PendulumModel::body_jacobian(
    const Eigen::Matrix<Scalar, 5, 1>& q) const noexcept {
  const auto g = detail::chain_geometry(q, params_.link1_m, params_.link2_m);
  return detail::to_body(g.r_wb, detail::world_jacobian(g));
}

template <typename Scalar>
Eigen::Matrix<Scalar, 6, 5> PendulumModel::body_jacobian_dot(
    const Eigen::Matrix<Scalar, 5, 1>& q, const Eigen::Matrix<Scalar, 5, 1>& qd) const noexcept {
  const auto g = detail::chain_geometry(q, params_.link1_m, params_.link2_m);
  const auto jw = detail::world_jacobian(g);
  const auto jw_dot = detail::world_jacobian_dot(g, jw, qd);
  const detail::Vec3<Scalar> w_world = jw.template bottomRows<3>() * qd;
  return detail::to_body_dot(g.r_wb, jw, jw_dot, w_world);
}

template <typename Scalar>
Eigen::Matrix<Scalar, 6, 1> PendulumModel::body_jacobian_dot_times_qdot(
    const Eigen::Matrix<Scalar, 5, 1>& q, const Eigen::Matrix<Scalar, 5, 1>& qd) const noexcept {
  return body_jacobian_dot(q, qd) * qd;
}

template <typename Scalar>
Eigen::Matrix<Scalar, 6, 6> PendulumModel::spatial_inertia() const noexcept {
  Eigen::Matrix<Scalar, 6, 6> lambda = Eigen::Matrix<Scalar, 6, 6>::Zero();
  for (int i = 0; i < 3; ++i) {
    lambda(i, i) = Scalar(params_.mass_kg);
    lambda(3 + i, 3 + i) = Scalar(params_.inertia_kgm2(i));
  }
  return lambda;
}

template <typename Scalar>
Eigen::Matrix<Scalar, 5, 5> PendulumModel::mass_matrix(
    const Eigen::Matrix<Scalar, 5, 1>& q) const noexcept {
  const auto jb = body_jacobian(q);
  return jb.transpose() * spatial_inertia<Scalar>() * jb;
}

template <typename Scalar>
Eigen::Matrix<Scalar, 5, 5> PendulumModel::coriolis_matrix(
    const Eigen::Matrix<Scalar, 5, 1>& q, const Eigen::Matrix<Scalar, 5, 1>& qd) const noexcept {
  const auto g = detail::chain_geometry(q, params_.link1_m, params_.link2_m);
  const auto jw = detail::world_jacobian(g);
  const auto jb = detail::to_body(g.r_wb, jw);
  const detail::Vec3<Scalar> w_world = jw.template bottomRows<3>() * qd;
  const auto jb_dot =
      detail::to_body_dot(g.r_wb, jw, detail::world_jacobian_dot(g, jw, qd), w_world);
  // Rigid-body velocity-product terms in B, m w x v and w x I w, written as D(nu) nu with D skew:
  // D = blockdiag(m [w x], -[(I w) x]). Skew D makes Mdot - 2C skew-symmetric.
  const detail::Vec3<Scalar> w_body = g.r_wb.transpose() * w_world;
  const detail::Vec3<Scalar> iw = params_.inertia_kgm2.cast<Scalar>().cwiseProduct(w_body);
  Eigen::Matrix<Scalar, 6, 6> d = Eigen::Matrix<Scalar, 6, 6>::Zero();
  d.template topLeftCorner<3, 3>() = Scalar(params_.mass_kg) * detail::skew(w_body);
  d.template bottomRightCorner<3, 3>() = -detail::skew(iw);
  return jb.transpose() * (spatial_inertia<Scalar>() * jb_dot + d * jb);
}

template <typename Scalar>
Eigen::Matrix<Scalar, 5, 1> PendulumModel::gravity_torque(
    const Eigen::Matrix<Scalar, 5, 1>& q) const noexcept {
  // dV/dq with V = m g z_com: the z row of the linear world Jacobian times m g.
  const auto jw = world_jacobian(q);
  return Scalar(params_.mass_kg * params_.gravity_mps2) * jw.row(2).transpose();
}

template <typename Scalar>
Eigen::Matrix<Scalar, 10, 1> PendulumModel::f(const Eigen::Matrix<Scalar, 10, 1>& x,
                                              const Eigen::Matrix<Scalar, 6, 1>& u) const noexcept {
  const Eigen::Matrix<Scalar, 5, 1> q = x.template head<5>();
  const Eigen::Matrix<Scalar, 5, 1> qd = x.template tail<5>();
  const auto g = detail::chain_geometry(q, params_.link1_m, params_.link2_m);
  const auto jw = detail::world_jacobian(g);
  const auto jb = detail::to_body(g.r_wb, jw);
  const detail::Vec3<Scalar> w_world = jw.template bottomRows<3>() * qd;
  const auto jb_dot =
      detail::to_body_dot(g.r_wb, jw, detail::world_jacobian_dot(g, jw, qd), w_world);
  const Eigen::Matrix<Scalar, 6, 1> nu = jb * qd;  // [v_B; w_B]
  const Eigen::Matrix<Scalar, 6, 6> lambda = spatial_inertia<Scalar>();
  // Newton-Euler bias in B: m w x v and w x I w.
  Eigen::Matrix<Scalar, 6, 1> bias;
  const detail::Vec3<Scalar> v_b = nu.template head<3>();
  const detail::Vec3<Scalar> w_b = nu.template tail<3>();
  bias.template head<3>() = Scalar(params_.mass_kg) * w_b.cross(v_b);
  bias.template tail<3>() =
      w_b.cross(detail::Vec3<Scalar>(lambda.template bottomRightCorner<3, 3>() * w_b));
  const Eigen::Matrix<Scalar, 5, 5> m = jb.transpose() * lambda * jb;
  const Eigen::Matrix<Scalar, 5, 1> c_qd = jb.transpose() * (lambda * (jb_dot * qd) + bias);
  const Eigen::Matrix<Scalar, 5, 1> grav =
      Scalar(params_.mass_kg * params_.gravity_mps2) * jw.row(2).transpose();
  Eigen::Matrix<Scalar, 10, 1> xdot;
  xdot.template head<5>() = qd;
  xdot.template tail<5>() = m.llt().solve(jb.transpose() * u - c_qd - grav);
  return xdot;
}

}  // namespace pendant::model
