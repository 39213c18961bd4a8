// Template definitions for pendulum.hpp. Included from there; not a public header on its own.
#pragma once

#include <cmath>
#include <limits>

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

// R <- R * (rotation by angle a about axis k of R's frame), c = cos a, s = sin a, in place: only
// the two columns i, j (i, j, k cyclic) change, col_i <- c col_i + s col_j and col_j <- c col_j -
// s col_i (12 products instead of a full 3x3 product with its structural zeros and ones).
template <typename S>
void post_rotate(Mat3<S>* r, int k, const S& c, const S& s) {
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  const Vec3<S> ci = r->col(i), cj = r->col(j);
  r->col(i) = c * ci + s * cj;
  r->col(j) = c * cj - s * ci;
}

template <typename S>
ChainGeometry<S> chain_geometry(const Eigen::Matrix<S, 5, 1>& q, double l1, double l2) {
  using std::cos;
  using std::sin;
  ChainGeometry<S> g;
  // R_W1 = Rx(q1) Ry(q2) Rz(q3), R_WB = R_W1 Rx(q4) Ry(q5), built left to right. The axis of each
  // elementary rotation, in W, is its own axis mapped by the rotations before it.
  Mat3<S> r = rot_x(q(0));
  g.axes.col(0) = Vec3<S>::UnitX();
  g.axes.col(1) = r.col(1);
  post_rotate(&r, 1, S(cos(q(1))), S(sin(q(1))));
  g.axes.col(2) = r.col(2);
  post_rotate(&r, 2, S(cos(q(2))), S(sin(q(2))));
  g.r1 = r;
  g.axes.col(3) = r.col(0);
  post_rotate(&r, 0, S(cos(q(3))), S(sin(q(3))));
  g.axes.col(4) = r.col(1);
  post_rotate(&r, 1, S(cos(q(4))), S(sin(q(4))));
  g.r_wb = r;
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

// Solves M X = B for a symmetric positive definite M of fixed size N by M = L D L^T (L unit lower
// triangular, D diagonal): no square roots on the dependency chain, every loop bound known at
// compile time, only M's lower triangle read. Eigen's LLT hands a fixed 5x5 to its dynamic-size
// blocked kernels at several times this cost; the model solves with M in every evaluation of f.
// A non-positive pivot (M not positive definite: never for a valid model) gives NaN.
template <typename S, int N, int K>
Eigen::Matrix<S, N, K> solve_spd(const Eigen::Matrix<S, N, N>& m, const Eigen::Matrix<S, N, K>& b) {
  Eigen::Matrix<S, N, N> l;  // strictly lower triangle used; its unit diagonal implied
  Eigen::Matrix<S, N, 1> d, inv_d;
  Eigen::Matrix<S, N, 1> d_l;  // row j: D_k L_jk for k < j, reused by the rows below
  for (int j = 0; j < N; ++j) {
    S pivot = m(j, j);
    for (int k = 0; k < j; ++k) {
      d_l(k) = l(j, k) * d(k);
      pivot -= l(j, k) * d_l(k);
    }
    d(j) = pivot;
    inv_d(j) = pivot > S(0) ? S(1) / pivot : S(std::numeric_limits<double>::quiet_NaN());
    for (int i = j + 1; i < N; ++i) {
      S sum = m(i, j);
      for (int k = 0; k < j; ++k) sum -= l(i, k) * d_l(k);
      l(i, j) = sum * inv_d(j);
    }
  }
  Eigen::Matrix<S, N, K> x = b;
  for (int c = 0; c < K; ++c) {
    for (int i = 0; i < N; ++i) {  // L y = b
      for (int k = 0; k < i; ++k) x(i, c) -= l(i, k) * x(k, c);
    }
    for (int i = 0; i < N; ++i) x(i, c) *= inv_d(i);  // D z = y
    for (int i = N - 1; i >= 0; --i) {                // L^T x = z
      for (int k = i + 1; k < N; ++k) x(i, c) -= l(k, i) * x(k, c);
    }
  }
  return x;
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

// M = J_B^T Lambda J_B with Lambda = blockdiag(m I3, diag(inertia)) diagonal: rows scaled instead
// of a 6x6 product, the lower triangle computed and mirrored. f and the EKF's Jacobian use it;
// PendulumModel::mass_matrix keeps the plain product, the reference the tests compare f against.
template <typename S>
Eigen::Matrix<S, 5, 5> joint_mass_matrix(const Eigen::Matrix<S, 6, 5>& jb, double mass,
                                         const Eigen::Vector3d& inertia) {
  Eigen::Matrix<S, 6, 5> lambda_jb;
  lambda_jb.template topRows<3>() = mass * jb.template topRows<3>();
  for (int r = 0; r < 3; ++r) lambda_jb.row(3 + r) = inertia(r) * jb.row(3 + r);
  Eigen::Matrix<S, 5, 5> m;
  for (int j = 0; j < 5; ++j) {
    for (int i = j; i < 5; ++i) m(j, i) = m(i, j) = jb.col(i).dot(lambda_jb.col(j));
  }
  return m;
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
  using Vec3 = detail::Vec3<Scalar>;
  const Eigen::Matrix<Scalar, 5, 1> q = x.template head<5>();
  const Eigen::Matrix<Scalar, 5, 1> qd = x.template tail<5>();
  const auto g = detail::chain_geometry(q, params_.link1_m, params_.link2_m);
  const auto jw = detail::world_jacobian(g);
  const auto jb = detail::to_body(g.r_wb, jw);
  const Eigen::Matrix<Scalar, 6, 1> nu_world = jw * qd;  // [v_W; w_W]
  const Vec3 v_world = nu_world.template head<3>(), w_world = nu_world.template tail<3>();
  // Jdot_B qdot = R^T (Jdot_W qdot - [w_W x] J_W qdot) (detail::to_body_dot times qdot; the angular
  // row's w_W x w_W vanishes).
  const Eigen::Matrix<Scalar, 6, 1> jwd_qd = detail::world_jacobian_dot(g, jw, qd) * qd;
  const Vec3 a_lin = g.r_wb.transpose() * Vec3(jwd_qd.template head<3>() - w_world.cross(v_world));
  const Vec3 a_ang = g.r_wb.transpose() * Vec3(jwd_qd.template tail<3>());
  const Vec3 v_b = g.r_wb.transpose() * v_world;
  const Vec3 w_b = g.r_wb.transpose() * w_world;
  // Lambda = blockdiag(m I3, I_B) is diagonal: scale rows instead of a 6x6 product.
  const double mass = params_.mass_kg;
  const Eigen::Vector3d inertia = params_.inertia_kgm2;
  const Vec3 iw_b(inertia(0) * w_b(0), inertia(1) * w_b(1), inertia(2) * w_b(2));
  // Lambda Jdot_B qdot plus the Newton-Euler bias in B (m w x v, w x I w): C(q, qdot) qdot = J^T of
  // it.
  Eigen::Matrix<Scalar, 6, 1> bias;
  bias.template head<3>() = mass * Vec3(a_lin + w_b.cross(v_b));
  bias.template tail<3>() =
      Vec3(inertia(0) * a_ang(0), inertia(1) * a_ang(1), inertia(2) * a_ang(2)) + w_b.cross(iw_b);
  const Eigen::Matrix<Scalar, 5, 5> m = detail::joint_mass_matrix(jb, mass, inertia);
  // J^T (u - bias) - g(q), with g(q) = m g (row z of the linear world Jacobian)^T.
  const Eigen::Matrix<Scalar, 5, 1> rhs = jb.transpose() * Eigen::Matrix<Scalar, 6, 1>(u - bias) -
                                          (mass * params_.gravity_mps2) * jw.row(2).transpose();
  Eigen::Matrix<Scalar, 10, 1> xdot;
  xdot.template head<5>() = qd;
  xdot.template tail<5>() = detail::solve_spd(m, rhs);
  return xdot;
}

}  // namespace pendant::model
