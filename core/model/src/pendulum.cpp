#include "pendant/model/pendulum.hpp"

#include <unsupported/Eigen/AutoDiff>

#include <cmath>
#include <stdexcept>
#include <string>

namespace pendant::model {

namespace {
std::string fmt(double v) {
  std::string s = std::to_string(v);
  // trim trailing zeros of std::to_string's fixed format ("4.060000" -> "4.06")
  if (s.find('.') != std::string::npos) {
    s.erase(s.find_last_not_of('0') + 1);
    if (s.back() == '.') s.pop_back();
  }
  return s;
}
}  // namespace

std::string validate(const PendulumParams& p) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(p.link1_m)) return "link1_m: " + fmt(p.link1_m) + ": must be a finite length > 0";
  if (!positive(p.link2_m)) return "link2_m: " + fmt(p.link2_m) + ": must be a finite length > 0";
  if (!positive(p.mass_kg)) return "mass_kg: " + fmt(p.mass_kg) + ": must be a finite mass > 0";
  if (!positive(p.gravity_mps2)) return "gravity_mps2: " + fmt(p.gravity_mps2) + ": must be > 0";
  const Vector3d& i = p.inertia_kgm2;
  const std::string inertia = "[" + fmt(i(0)) + ", " + fmt(i(1)) + ", " + fmt(i(2)) + "]";
  if (!positive(i(0)) || !positive(i(1)) || !positive(i(2))) {
    return "inertia_kgm2: " + inertia +
           ": principal inertias must be finite and > 0 (positive definite)";
  }
  // A rigid body's principal moments satisfy the triangle inequality.
  if (i(0) + i(1) < i(2) || i(1) + i(2) < i(0) || i(0) + i(2) < i(1)) {
    return "inertia_kgm2: " + inertia +
           ": violates the triangle inequality (Ixx + Iyy >= Izz, ...)";
  }
  return {};
}

PendulumModel::PendulumModel(const PendulumParams& params) : params_(params) {
  if (const std::string error = validate(params); !error.empty()) {
    throw std::invalid_argument("invalid pendulum parameters: " + error);
  }
}

void PendulumModel::f_jacobians(const Vector10d& x, const Vector6d& u, Matrix10d* A,
                                Matrix10x6d* B) const noexcept {
  if (A != nullptr) {
    // Forward-mode AD over the 10 states; the derivative vector is fixed-size (no allocation).
    using Ad = Eigen::AutoDiffScalar<Vector10d>;
    Eigen::Matrix<Ad, 10, 1> x_ad;
    for (int i = 0; i < 10; ++i) x_ad(i) = Ad(x(i), kNumStates, i);
    const Eigen::Matrix<Ad, 6, 1> u_ad = u.cast<Ad>();
    const Eigen::Matrix<Ad, 10, 1> xdot = f<Ad>(x_ad, u_ad);
    for (int r = 0; r < 10; ++r) A->row(r) = xdot(r).derivatives().transpose();
  }
  if (B != nullptr) {
    // f is affine in u: df/du = [0; M^-1 J^T].
    const Vector5d q = x.head<5>();
    const Matrix6x5d jb = body_jacobian(q);
    const Matrix5d m = mass_matrix(q);
    B->setZero();
    B->bottomRows<5>() = m.llt().solve(jb.transpose());
  }
}

Vector10d PendulumModel::rk4_step(const Vector10d& x, const Vector6d& u,
                                  double dt_s) const noexcept {
  return rk4_step(x, f(x, u), u, dt_s);
}

Vector10d PendulumModel::rk4_step(const Vector10d& x, const Vector10d& xdot_at_x, const Vector6d& u,
                                  double dt_s) const noexcept {
  const Vector10d& k1 = xdot_at_x;
  const Vector10d k2 = f<double>(x + 0.5 * dt_s * k1, u);
  const Vector10d k3 = f<double>(x + 0.5 * dt_s * k2, u);
  const Vector10d k4 = f<double>(x + dt_s * k3, u);
  return x + dt_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

double PendulumModel::kinetic_energy(const Vector10d& x) const noexcept {
  const Vector5d q = x.head<5>();
  const Vector5d qd = x.tail<5>();
  return 0.5 * qd.dot(mass_matrix(q) * qd);
}

double PendulumModel::potential_energy(const Vector5d& q) const noexcept {
  return params_.mass_kg * params_.gravity_mps2 * pose(q).position_m.z();
}

}  // namespace pendant::model
