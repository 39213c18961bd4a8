#include "pendant/control/pdplus.hpp"

#include <unsupported/Eigen/AutoDiff>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <cmath>
#include <stdexcept>

namespace pendant::control {
namespace {

// Shortest signed angle a - b, rad, in (-pi, pi].
double angle_difference(double a, double b) noexcept {
  return std::remainder(a - b, 2.0 * M_PI);
}

// The configuration-only part of the pt/ma decomposition, templated so one forward-mode AD pass
// along qdot yields d/dt of every matrix (needed for mu).
template <typename S>
struct UaCore {
  Eigen::Matrix<S, 3, 1> x;
  Eigen::Matrix<S, 3, 5> J_u;
  Eigen::Matrix<S, 2, 5> Z;
  Eigen::Matrix<S, 2, 5> N;
  Eigen::Matrix<S, 5, 5> M;
  Eigen::Matrix<S, 5, 5> T_inv;
  Eigen::Matrix<S, 3, 3> Lambda_x;
  Eigen::Matrix<S, 2, 2> Lambda_n;
};

template <typename S>
UaCore<S> ua_core(const model::PendulumModel& model, const Eigen::Matrix<S, 5, 1>& q) noexcept {
  using std::cos;
  using std::sin;
  UaCore<S> c;
  const Eigen::Matrix<S, 6, 5> jw = model.world_jacobian(q);
  const auto pose = model.pose(q);
  const Eigen::Matrix<S, 3, 1> e = euler_xyz<S>(pose.rotation_world_body);
  c.x << pose.position_m(0), pose.position_m(1), e(2);
  // psidot = (-s_phi w_y + c_phi w_z) / c_theta for the x-y-z Euler rates (w in W).
  c.J_u.row(0) = jw.row(0);
  c.J_u.row(1) = jw.row(1);
  c.J_u.row(2) = (-sin(e(0)) * jw.row(4) + cos(e(0)) * jw.row(5)) / cos(e(1));
  const Eigen::Matrix<S, 3, 3> j_a = c.J_u.template leftCols<3>();
  const Eigen::Matrix<S, 3, 2> j_b = c.J_u.template rightCols<2>();
  Eigen::Matrix<S, 5, 2> z_t;
  z_t.template topRows<3>() = -(j_a.inverse() * j_b);
  z_t.template bottomRows<2>().setIdentity();
  c.Z = z_t.transpose();
  c.M = model.mass_matrix(q);
  c.Lambda_n = c.Z * c.M * z_t;
  c.N = c.Lambda_n.inverse() * c.Z * c.M;
  const Eigen::Matrix<S, 5, 5> m_inv = c.M.llt().solve(Eigen::Matrix<S, 5, 5>::Identity());
  c.Lambda_x = (c.J_u * m_inv * c.J_u.transpose()).inverse();
  c.T_inv.template leftCols<3>() = m_inv * c.J_u.transpose() * c.Lambda_x;
  c.T_inv.template rightCols<2>() = z_t;
  return c;
}

}  // namespace

OdTask od_task(const model::PendulumModel& model, const model::Vector5d& q) noexcept {
  const model::Matrix6x5d jw = model.world_jacobian(q);
  const auto pose = model.pose(q);
  const Eigen::Vector3d e = euler_xyz<double>(pose.rotation_world_body);
  OdTask t;
  t.x << pose.position_m(0), pose.position_m(1), e;
  // Inverse of the x-y-z Euler-rate map w_W = [e_x, Rx(phi) e_y, Rx(phi) Ry(theta) e_z] edot.
  const double sp = std::sin(e(0)), cp = std::cos(e(0)), st = std::sin(e(1)), ct = std::cos(e(1));
  const Eigen::Matrix<double, 1, 5> psi_row = (-sp * jw.row(4) + cp * jw.row(5)) / ct;
  t.jacobian.row(0) = jw.row(0);
  t.jacobian.row(1) = jw.row(1);
  t.jacobian.row(2) = jw.row(3) - st * psi_row;
  t.jacobian.row(3) = cp * jw.row(4) + sp * jw.row(5);
  t.jacobian.row(4) = psi_row;
  return t;
}

UnderactuatedTask underactuated_task(const model::PendulumModel& model,
                                     const model::Vector10d& x) noexcept {
  // One AD direction: the derivative of every quantity along qdot is its time derivative.
  using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;
  Eigen::Matrix<Ad, 5, 1> q_ad;
  for (int i = 0; i < 5; ++i) {
    q_ad(i).value() = x(i);
    q_ad(i).derivatives()(0) = x(5 + i);
  }
  const UaCore<Ad> c = ua_core<Ad>(model, q_ad);
  const auto val = [](const auto& m) {
    using M = std::decay_t<decltype(m)>;
    Eigen::Matrix<double, M::RowsAtCompileTime, M::ColsAtCompileTime> out;
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j) out(i, j) = m(i, j).value();
    return out;
  };
  UnderactuatedTask t;
  t.x = val(c.x);
  t.J_u = val(c.J_u);
  t.Z = val(c.Z);
  t.N = val(c.N);
  t.M = val(c.M);
  t.T_inv = val(c.T_inv);
  t.Lambda_x = val(c.Lambda_x);
  t.Lambda_n = val(c.Lambda_n);
  t.T.topRows<3>() = t.J_u;
  t.T.bottomRows<2>() = t.N;
  model::Matrix5d t_inv_dot;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) t_inv_dot(i, j) = c.T_inv(i, j).derivatives()(0);
  const model::Vector5d qd = x.tail<5>();
  const model::Matrix5d coriolis = model.coriolis_matrix(model::Vector5d(x.head<5>()), qd);
  const model::Matrix5d mu = t.T_inv.transpose() * (coriolis * t.T_inv + t.M * t_inv_dot);
  t.mu_xn = mu.topRightCorner<3, 2>();
  t.v_n = t.N * qd;
  return t;
}

PdPlusController::PdPlusController(model::PlatformKind platform, const model::PendulumModel& model,
                                   const PdPlusParams& params)
    : platform_(platform), model_(&model), params_(params), setpoint_(params.setpoint_od) {
  ControlParams all;
  all.pdplus = params;
  const std::string problem = validate(all);
  if (!problem.empty()) throw std::invalid_argument("PdPlusController: " + problem);
}

void PdPlusController::reset(const model::Vector10d& x, double /*t_s*/) noexcept {
  if (!params_.latch_setpoint_on_reset || !x.allFinite()) {
    setpoint_ = params_.setpoint_od;
    return;
  }
  setpoint_ = od_task(*model_, x.head<5>()).x;
}

model::Vector6d PdPlusController::step(const model::Vector10d& x, double /*t_s*/) noexcept {
  if (!x.allFinite()) return model::Vector6d::Zero();
  const model::Vector6d u =
      platform_ == model::PlatformKind::kOmnidirectional ? step_od(x) : step_underactuated(x);
  return u.allFinite() ? u : model::Vector6d::Zero();
}

model::Vector6d PdPlusController::step_od(const model::Vector10d& x) const noexcept {
  const model::Vector5d q = x.head<5>();
  const model::Vector5d qd = x.tail<5>();
  const OdTask task = od_task(*model_, q);
  model::Vector5d error = setpoint_ - task.x;
  for (int i = 2; i < 5; ++i) error(i) = angle_difference(setpoint_(i), task.x(i));
  const model::Vector5d force =
      params_.kp_od.cwiseProduct(error) - params_.kd_od.cwiseProduct(task.jacobian * qd);
  const model::Vector5d tau = task.jacobian.transpose() * force;
  // Least-norm body wrench with J^T u = tau.
  const model::Matrix6x5d jb = model_->body_jacobian(q);
  const model::Matrix5d jtj = jb.transpose() * jb;
  return jb * jtj.llt().solve(tau);
}

model::Vector6d PdPlusController::step_underactuated(const model::Vector10d& x) const noexcept {
  const model::Vector5d q = x.head<5>();
  const model::Vector5d qd = x.tail<5>();
  const UnderactuatedTask task = underactuated_task(*model_, x);
  const Eigen::Vector3d target(setpoint_(0), setpoint_(1), setpoint_(4));
  const Eigen::Vector3d error(target(0) - task.x(0), target(1) - task.x(1),
                              angle_difference(target(2), task.x(2)));
  const Eigen::Vector3d force = params_.kp_underactuated.cwiseProduct(error) -
                                params_.kd_underactuated.cwiseProduct(task.J_u * qd) +
                                task.mu_xn * task.v_n - params_.kn_underactuated * task.v_n;
  // [J^T B, -N^T] [u_p; F_n] = J_u^T F_x; J^T B = the Fx, Fy, Mz rows of the body Jacobian.
  const model::Matrix6x5d jb = model_->body_jacobian(q);
  model::Matrix5d p;
  p.col(0) = jb.row(0).transpose();
  p.col(1) = jb.row(1).transpose();
  p.col(2) = jb.row(5).transpose();
  p.rightCols<2>() = -task.N.transpose();
  const model::Vector5d sol = p.partialPivLu().solve(task.J_u.transpose() * force);
  model::Vector6d u = model::Vector6d::Zero();
  u(0) = sol(0);
  u(1) = sol(1);
  u(5) = sol(2);
  return u;
}

}  // namespace pendant::control
