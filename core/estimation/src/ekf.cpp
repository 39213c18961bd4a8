#include "pendant/estimation/ekf.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <type_traits>

#include "pendant/model/dual.hpp"
#include "pendant/sensors/measurement_models.hpp"

namespace pendant::estimation {
namespace {

// Forward-mode derivatives over the five joint angles, fixed size: no heap allocation.
using Ad5 = model::Dual<5>;

// A measurement stamped this much before the filter time still counts as "now" (clock rounding).
constexpr double kTimeToleranceS = 1e-6;

enum SensorIndex : int { kOrientation = 0, kVelocity = 1, kAngularRate = 2 };

std::string problem(const char* field, double value, const char* reason) {
  return std::string(field) + ": " + std::to_string(value) + ": " + reason;
}

/// Wraps an angle to (-pi, pi]; f is 2 pi-periodic in every joint angle, so this changes nothing
/// physical and keeps the state bounded when a joint (e.g. q3) keeps turning.
double wrap_angle(double a) noexcept {
  if (a > -std::numbers::pi && a <= std::numbers::pi) return a;
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

void symmetrize(Matrix10d* p) noexcept {
  *p = 0.5 * (*p + p->transpose()).eval();
}

}  // namespace

Matrix3x10d orientation_measurement_jacobian(const model::PendulumModel& model, const Vector10d& x,
                                             Eigen::Matrix3d* rotation_world_body) noexcept {
  // h(q) = R_WB(q); residual and Jacobian both in the body frame at R_pred:
  //   r = Log(R_pred^T R_meas),   H = d/dq vee(skew(R_pred^T R(q))) |_{q_pred}.
  // Joint i turns everything after it about its world axis a_i, so dR/dq_i = [a_i]x R and
  // R^T dR/dq_i = [R^T a_i]x: column i of H is the axis in B, i.e. H = [J_B,ang(q) 0].
  const auto g = model::detail::chain_geometry<double>(x.head<5>(), model.params().link1_m,
                                                       model.params().link2_m);
  Matrix3x10d h = Matrix3x10d::Zero();
  h.leftCols<5>() = g.r_wb.transpose() * g.axes;
  if (rotation_world_body != nullptr) *rotation_world_body = g.r_wb;
  return h;
}

PENDANT_FLATTEN Matrix3x10d rate_measurement_jacobian(RateSensor sensor,
                                                      const model::PendulumModel& model,
                                                      const Vector10d& x,
                                                      Vector3d* h_of_x) noexcept {
  // h = J_s(q) qdot, linear in qdot: dh/dqdot = J_s(q) exactly, dh/dq by forward-mode AD over the
  // five joint angles only (qdot enters as a constant).
  const auto rows = [&](const auto& q) {
    using S = typename std::decay_t<decltype(q)>::Scalar;
    if (sensor == RateSensor::kVelocityWorld)
      return Eigen::Matrix<S, 3, 5>(model.world_jacobian<S>(q).template topRows<3>());
    return Eigen::Matrix<S, 3, 5>(model.body_jacobian<S>(q).template bottomRows<3>());
  };
  Eigen::Matrix<Ad5, 5, 1> qa;
  for (int i = 0; i < 5; ++i) qa(i) = Ad5::variable(x(i), i);
  const Eigen::Matrix<Ad5, 3, 5> js = rows(qa);
  Matrix3x10d h;
  for (int r = 0; r < 3; ++r) {
    Ad5 value(0.0);
    for (int c = 0; c < 5; ++c) {
      value += js(r, c) * x(5 + c);
      h(r, 5 + c) = js(r, c).v;
    }
    for (int c = 0; c < 5; ++c) h(r, c) = value.d[c];
    if (h_of_x != nullptr) (*h_of_x)(r) = value.v;
  }
  return h;
}

PENDANT_FLATTEN void process_jacobian(const model::PendulumModel& model, const Vector10d& x,
                                      const Vector6d& u, Matrix10d* a, Vector10d* f_of_x) noexcept {
  // xdot = [qdot; qddot], qddot = M(q)^-1 (J^T u - c(q, qdot) - g(q)), so
  //   A = [0 I; dqddot/dq dqddot/dqdot].
  // dqddot/dq by forward-mode dual numbers over the five angles (qdot and u constant).
  // dqddot/dqdot = -M^-1 dc/dqdot analytically: c = J^T (Lambda Jdot(qdot) qdot + b(J qdot)) with
  // Jdot linear in its argument and the Newton-Euler bias b = [m w x v; w x I w] quadratic in qdot,
  // so along qdot_j:
  //   dc_j = J^T (Lambda (Jdot(e_j) qdot + Jdot(qdot) e_j) + db(nu, J e_j)).
  const auto& p = model.params();
  const Vector5d q = x.head<5>();
  const Vector5d qd = x.tail<5>();
  Eigen::Matrix<Ad5, 10, 1> xa;
  for (int i = 0; i < 5; ++i) xa(i) = Ad5::variable(x(i), i);
  for (int i = 5; i < 10; ++i) xa(i) = Ad5(x(i));
  const Eigen::Matrix<Ad5, 10, 1> xdot = model.f<Ad5>(xa, u.cast<Ad5>());
  a->setZero();
  a->topRightCorner<5, 5>().setIdentity();
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 5; ++c) (*a)(5 + r, c) = xdot(5 + r).d[c];
  }
  if (f_of_x != nullptr) {
    for (int r = 0; r < 10; ++r) (*f_of_x)(r) = xdot(r).v;
  }

  const auto g = model::detail::chain_geometry<double>(q, p.link1_m, p.link2_m);
  const Eigen::Matrix<double, 6, 5> jw = model::detail::world_jacobian(g);
  const Eigen::Matrix<double, 6, 5> jb = model::detail::to_body(g.r_wb, jw);
  const Eigen::Matrix<double, 6, 5> jw_dot = model::detail::world_jacobian_dot<double>(g, jw, qd);
  const Eigen::Matrix<double, 6, 1> nu_world = jw * qd;
  const Vector3d v_world = nu_world.head<3>(), w_world = nu_world.tail<3>();
  const Vector3d v = g.r_wb.transpose() * v_world, w = g.r_wb.transpose() * w_world;
  const Vector3d inertia = p.inertia_kgm2;
  const Vector3d iw = inertia.cwiseProduct(w);
  const Vector3d joint2_lever = g.com - g.joint2;
  model::Matrix5d dc;
  for (int j = 0; j < 5; ++j) {
    // World frame: Jdot(e_j) qdot + Jdot(qdot) e_j - [w_W x] J e_j - [(J e_j)_ang x] J qdot, the
    // derivative of Jdot_B(qdot) qdot = R^T (Jdot_W(qdot) - [w_W x] J_W) qdot along qdot_j (before
    // R^T). Along e_j, axis i > j turns at a_j x a_i, the centre of mass moves at (J_W e_j)_lin and
    // joint 2 at a_j x joint2 when j < 3 (it rides on joint 1).
    const Vector3d a_j = g.axes.col(j);
    const Vector3d com_vel = jw.block<3, 1>(0, j);
    const Vector3d joint2_vel = j < 3 ? Vector3d(a_j.cross(g.joint2)) : Vector3d::Zero();
    Vector3d lin = jw_dot.block<3, 1>(0, j) - w_world.cross(com_vel) - a_j.cross(v_world);
    Vector3d ang = jw_dot.block<3, 1>(3, j);  // - w_W x a_j - a_j x w_W = 0
    for (int i = 0; i < 5; ++i) {
      const Vector3d a_i = g.axes.col(i);
      const Vector3d lever = i < 3 ? g.com : joint2_lever;
      const Vector3d lever_dot = i < 3 ? com_vel : Vector3d(com_vel - joint2_vel);
      lin += qd(i) * a_i.cross(lever_dot);
      if (i > j) {
        const Vector3d a_dot = a_j.cross(a_i);
        lin += qd(i) * a_dot.cross(lever);
        ang += qd(i) * a_dot;
      }
    }
    Eigen::Matrix<double, 6, 1> d;
    d.head<3>() = g.r_wb.transpose() * lin;
    d.tail<3>() = g.r_wb.transpose() * ang;
    const Vector3d ve = jb.block<3, 1>(0, j), we = jb.block<3, 1>(3, j);
    d.head<3>() *= p.mass_kg;
    d.tail<3>() = inertia.cwiseProduct(d.tail<3>());
    d.head<3>() += p.mass_kg * (we.cross(v) + w.cross(ve));
    d.tail<3>() += we.cross(iw) + w.cross(Vector3d(inertia.cwiseProduct(we)));
    dc.col(j) = jb.transpose() * d;
  }
  const model::Matrix5d m = model::detail::joint_mass_matrix(jb, p.mass_kg, inertia);
  a->bottomRightCorner<5, 5>() = -model::detail::solve_spd(m, dc);
}

const char* to_string(EkfStatus status) noexcept {
  switch (status) {
    case EkfStatus::kOk:
      return "ok";
    case EkfStatus::kNotInitialized:
      return "not initialised";
    case EkfStatus::kNonFinite:
      return "non-finite or invalid input";
    case EkfStatus::kGated:
      return "gated (NIS)";
    case EkfStatus::kOutOfOrder:
      return "out of order";
    case EkfStatus::kTimeJump:
      return "time jump";
    case EkfStatus::kDisabled:
      return "disabled";
    case EkfStatus::kNumericalFault:
      return "numerical fault";
  }
  return "?";
}

std::string validate(const EkfParams& p) {
  struct Field {
    const char* name;
    double value;
  };
  for (const Field& f :
       {Field{"orientation_noise_rad", p.orientation_noise_rad},
        Field{"velocity_noise_mps", p.velocity_noise_mps},
        Field{"angular_rate_noise_radps", p.angular_rate_noise_radps},
        Field{"initial_std_q123_rad", p.initial_std_q123_rad},
        Field{"initial_std_q45_rad", p.initial_std_q45_rad},
        Field{"initial_std_qdot_radps", p.initial_std_qdot_radps}, Field{"nis_gate", p.nis_gate},
        Field{"max_step_s", p.max_step_s}, Field{"max_prediction_s", p.max_prediction_s}}) {
    if (!std::isfinite(f.value) || f.value <= 0.0) return problem(f.name, f.value, "must be > 0");
  }
  for (const Field& f : {Field{"process_noise_q", p.process_noise_q},
                         Field{"process_noise_qdot", p.process_noise_qdot}}) {
    if (!std::isfinite(f.value) || f.value < 0.0) return problem(f.name, f.value, "must be >= 0");
  }
  if (p.process_noise_q + p.process_noise_qdot <= 0.0) {
    return problem("process_noise_qdot", p.process_noise_qdot,
                   "process noise must not be zero everywhere (the covariance would collapse)");
  }
  if (p.max_consecutive_gated < 1) {
    return "max_consecutive_gated: " + std::to_string(p.max_consecutive_gated) + ": must be >= 1";
  }
  if (p.max_step_s > p.max_prediction_s) {
    return problem("max_step_s", p.max_step_s, "must not exceed max_prediction_s");
  }
  return {};
}

Ekf::Ekf(const model::PendulumModel& model, const EkfParams& params)
    : model_(model), params_(params) {
  if (const std::string error = validate(params); !error.empty()) {
    throw std::invalid_argument("EKF parameters: " + error);
  }
  q_continuous_.setZero();
  q_continuous_.diagonal().head<5>().setConstant(params.process_noise_q);
  q_continuous_.diagonal().tail<5>().setConstant(params.process_noise_qdot);
}

EkfStatus Ekf::initialize(double t_s, const Vector10d& x0, const Matrix10d& p0) noexcept {
  if (!std::isfinite(t_s) || !x0.allFinite() || !p0.allFinite()) {
    ++counters_.rejected_non_finite;
    return EkfStatus::kNonFinite;
  }
  const Matrix10d sym = 0.5 * (p0 + p0.transpose());
  if (Eigen::LLT<Matrix10d>(sym).info() != Eigen::Success) {
    ++counters_.numerical_faults;
    return EkfStatus::kNumericalFault;
  }
  time_s_ = t_s;
  x_ = x0;
  for (int i = 0; i < 5; ++i) x_(i) = wrap_angle(x_(i));
  p_ = sym;
  u_held_.setZero();
  jacobian_valid_ = false;
  for (Innovation& in : innov_) in = Innovation{};
  for (int& c : consecutive_gated_) c = 0;
  initialized_ = true;
  return EkfStatus::kOk;
}

EkfStatus Ekf::initialize_from_orientation(double t_s,
                                           const Eigen::Quaterniond& q_world_body) noexcept {
  const double norm = q_world_body.norm();
  if (!std::isfinite(t_s) || !q_world_body.coeffs().allFinite() || !(std::abs(norm - 1.0) < 0.1)) {
    ++counters_.rejected_non_finite;
    return EkfStatus::kNonFinite;
  }
  // With q4 = q5 = 0, R_WB = Rx(q1) Ry(q2) Rz(q3):
  //   R(0,2) = sin q2, R(1,2) = -sin q1 cos q2, R(2,2) = cos q1 cos q2,
  //   R(0,1) = -cos q2 sin q3, R(0,0) = cos q2 cos q3.
  const Eigen::Matrix3d r = q_world_body.normalized().toRotationMatrix();
  Vector10d x0 = Vector10d::Zero();
  x0(0) = std::atan2(-r(1, 2), r(2, 2));
  x0(1) = std::asin(std::clamp(r(0, 2), -1.0, 1.0));
  x0(2) = std::atan2(-r(0, 1), r(0, 0));
  Matrix10d p0 = Matrix10d::Zero();
  const double s123 = params_.initial_std_q123_rad, s45 = params_.initial_std_q45_rad,
               sqd = params_.initial_std_qdot_radps;
  p0.diagonal() << s123 * s123, s123 * s123, s123 * s123, s45 * s45, s45 * s45, sqd * sqd,
      sqd * sqd, sqd * sqd, sqd * sqd, sqd * sqd;
  return initialize(t_s, x0, p0);
}

void Ekf::reset() noexcept {
  initialized_ = false;
  time_s_ = 0.0;
  x_.setZero();
  p_.setIdentity();
  u_held_.setZero();
  jacobian_valid_ = false;
  for (Innovation& in : innov_) in = Innovation{};
  for (int& c : consecutive_gated_) c = 0;
}

EkfStatus Ekf::check_time(double t_s) noexcept {
  if (!initialized_) {
    ++counters_.not_initialized;
    return EkfStatus::kNotInitialized;
  }
  if (!std::isfinite(t_s)) {
    ++counters_.rejected_non_finite;
    return EkfStatus::kNonFinite;
  }
  if (t_s < time_s_ - kTimeToleranceS) {
    ++counters_.out_of_order;
    return EkfStatus::kOutOfOrder;
  }
  if (t_s - time_s_ > params_.max_prediction_s) {
    ++counters_.time_jumps;
    return EkfStatus::kTimeJump;
  }
  return EkfStatus::kOk;
}

EkfStatus Ekf::advance_to(double t_s) noexcept {
  if (const EkfStatus s = check_time(t_s); s != EkfStatus::kOk) return s;
  const double span = t_s - time_s_;
  if (span <= 0.0) return EkfStatus::kOk;  // already there (within the tolerance)

  const int steps = static_cast<int>(std::ceil(span / params_.max_step_s - 1e-9));
  const double h = span / static_cast<double>(steps);
  Vector10d x = x_;
  Matrix10d p = p_;
  Matrix10d a = jacobian_;
  double a_time = jacobian_time_s_;
  bool a_valid = jacobian_valid_ && jacobian_u_ == u_held_;
  for (int i = 0; i < steps; ++i) {
    const double t_sub = time_s_ + h * static_cast<double>(i);
    // f(x) is RK4's first stage; the Jacobian's evaluation yields it when A is re-evaluated here.
    Vector10d xdot;
    bool have_xdot = false;
    if (!a_valid || t_sub - a_time >= params_.max_step_s - kTimeToleranceS || t_sub < a_time) {
      process_jacobian(model_, x, u_held_, &a, &xdot);
      have_xdot = true;
      a_time = t_sub;
      a_valid = true;
    }
    // Pdot = A P + P A^T + Q with A frozen over the sub-step, classical RK4. A = [0 I; A21 A22],
    // so A P is P's lower half on top and a 5x10 by 10x10 product below (half a full product).
    const auto lyap = [&](const Matrix10d& pp) -> Matrix10d {
      Matrix10d ap;
      ap.topRows<5>() = pp.bottomRows<5>();
      ap.bottomRows<5>().noalias() = a.bottomRows<5>().lazyProduct(pp);
      return ap + ap.transpose() + q_continuous_;
    };
    const Matrix10d k1 = lyap(p);
    const Matrix10d k2 = lyap(p + 0.5 * h * k1);
    const Matrix10d k3 = lyap(p + 0.5 * h * k2);
    const Matrix10d k4 = lyap(p + h * k3);
    p += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    x = have_xdot ? model_.rk4_step(x, xdot, u_held_, h) : model_.rk4_step(x, u_held_, h);
  }
  if (const EkfStatus st = commit(x, p); st != EkfStatus::kOk) return st;
  time_s_ = t_s;
  jacobian_ = a;
  jacobian_u_ = u_held_;
  jacobian_time_s_ = a_time;
  jacobian_valid_ = true;
  ++counters_.predictions;
  return EkfStatus::kOk;
}

EkfStatus Ekf::predict_to(double t_s, const Vector6d& u_body_wrench) noexcept {
  if (!u_body_wrench.allFinite()) {
    ++counters_.rejected_non_finite;
    return EkfStatus::kNonFinite;
  }
  const Vector6d previous = u_held_;
  u_held_ = u_body_wrench;
  const EkfStatus s = advance_to(t_s);
  if (s != EkfStatus::kOk) u_held_ = previous;
  return s;
}

EkfStatus Ekf::hold_input(const Vector6d& u_body_wrench) noexcept {
  if (!u_body_wrench.allFinite()) {
    ++counters_.rejected_non_finite;
    return EkfStatus::kNonFinite;
  }
  u_held_ = u_body_wrench;
  return EkfStatus::kOk;
}

EkfStatus Ekf::correct(int sensor, const Vector3d& residual, const Matrix3x10d& h, double sigma,
                       std::uint64_t* accepted, std::uint64_t* gated) noexcept {
  const Eigen::Matrix3d r_noise = Eigen::Matrix3d::Identity() * (sigma * sigma);
  const Eigen::Matrix<double, 10, 3> pht = p_.lazyProduct(h.transpose());
  const Eigen::Matrix3d s = h.lazyProduct(pht) + r_noise;
  const Eigen::LLT<Eigen::Matrix3d> llt(s);
  if (llt.info() != Eigen::Success || !residual.allFinite()) {
    ++counters_.numerical_faults;
    return EkfStatus::kNumericalFault;
  }
  Innovation& innov = innov_[sensor];
  innov.residual = residual;
  innov.nis = residual.dot(llt.solve(residual));
  innov.valid = true;
  if (!(innov.nis <= params_.nis_gate)) {
    if (consecutive_gated_[sensor] < params_.max_consecutive_gated) {
      ++consecutive_gated_[sensor];
      ++*gated;
      return EkfStatus::kGated;
    }
    ++counters_.gate_reopened;  // persistent disagreement: trust the sensor again
  }
  consecutive_gated_[sensor] = 0;

  // K = P H^T S^-1 (S symmetric).
  const Eigen::Matrix<double, 10, 3> k = llt.solve(pht.transpose()).transpose();
  // Joseph form: P = (I - K H) P (I - K H)^T + K R K^T stays symmetric positive definite.
  const Matrix10d ikh = Matrix10d::Identity() - k.lazyProduct(h);
  const Matrix10d ikh_p = ikh.lazyProduct(p_);
  const Matrix10d p =
      ikh_p.lazyProduct(ikh.transpose()) + (sigma * sigma) * k.lazyProduct(k.transpose());
  if (const EkfStatus st = commit(x_ + k * residual, p); st != EkfStatus::kOk) return st;
  ++*accepted;
  return EkfStatus::kOk;
}

EkfStatus Ekf::commit(Vector10d x, Matrix10d p) noexcept {
  symmetrize(&p);
  if (!x.allFinite() || !p.allFinite()) {
    ++counters_.numerical_faults;
    return EkfStatus::kNumericalFault;
  }
  for (int i = 0; i < 5; ++i) x(i) = wrap_angle(x(i));
  x_ = x;
  p_ = p;
  return EkfStatus::kOk;
}

EkfStatus Ekf::update_orientation(double t_s, const Eigen::Quaterniond& q_world_body) noexcept {
  const double norm = q_world_body.norm();
  if (!std::isfinite(t_s) || !q_world_body.coeffs().allFinite() || !(std::abs(norm - 1.0) < 0.1)) {
    ++counters_.rejected_non_finite;
    return EkfStatus::kNonFinite;
  }
  if (const EkfStatus s = advance_to(t_s); s != EkfStatus::kOk) return s;

  Eigen::Matrix3d r_pred;
  const Matrix3x10d h = orientation_measurement_jacobian(model_, x_, &r_pred);
  const Eigen::Quaterniond q_pred(r_pred);
  const Vector3d residual = sensors::rotation_log(q_pred.conjugate() * q_world_body.normalized());
  return correct(kOrientation, residual, h, params_.orientation_noise_rad,
                 &counters_.orientation_updates, &counters_.gated_orientation);
}

EkfStatus Ekf::update_velocity(double t_s, const Vector3d& v_world_mps) noexcept {
  return update_rate(RateSensor::kVelocityWorld, t_s, v_world_mps);
}

EkfStatus Ekf::update_angular_rate(double t_s, const Vector3d& w_body_radps) noexcept {
  if (!params_.use_angular_rate) return EkfStatus::kDisabled;
  return update_rate(RateSensor::kAngularRateBody, t_s, w_body_radps);
}

EkfStatus Ekf::update_rate(RateSensor sensor, double t_s, const Vector3d& z) noexcept {
  if (!std::isfinite(t_s) || !z.allFinite()) {
    ++counters_.rejected_non_finite;
    return EkfStatus::kNonFinite;
  }
  if (const EkfStatus s = advance_to(t_s); s != EkfStatus::kOk) return s;
  Vector3d predicted;
  const Matrix3x10d h = rate_measurement_jacobian(sensor, model_, x_, &predicted);
  const bool velocity = sensor == RateSensor::kVelocityWorld;
  return velocity ? correct(kVelocity, z - predicted, h, params_.velocity_noise_mps,
                            &counters_.velocity_updates, &counters_.gated_velocity)
                  : correct(kAngularRate, z - predicted, h, params_.angular_rate_noise_radps,
                            &counters_.angular_rate_updates, &counters_.gated_angular_rate);
}

}  // namespace pendant::estimation
