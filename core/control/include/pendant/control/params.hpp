// Controller parameters (LQR weights, PD+ gains) with the issue's / paper's defaults.
//
// Pure data + validation: no file I/O here. The YAML loader lives in the separate target
// pendant::control_config (core/control/config).
#pragma once

#include "pendant/model/pendulum.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pendant::control {

using model::Vector10d;
using model::Vector5d;
using model::Vector6d;

/// LQR weights for J = integral(x^T Q x + u^T R u) dt, x = [q; qdot] (rad, rad/s).
struct LqrParams {
  /// diag(Q), state order [q1..q5, q1dot..q5dot]. Default: the paper's simulation Q (section V-A),
  /// which is also the default.
  Vector10d q_diag = (Vector10d() << 200, 200, 20, 0.01, 0.01, 50, 50, 1, 0.01, 0.01).finished();
  /// diag(R) per body-wrench axis [Fx Fy Fz Mx My Mz] (1/N^2, 1/(N m)^2). For pt/ma only the
  /// entries of the actuated axes Fx, Fy, Mz are used (R_p = B^T diag(r) B). Default: R = I.
  Vector6d r_diag = Vector6d::Ones();
};

/// PD+ gains (paper, section IV-B). Task coordinates:
///   od:    x_o = [p_x, p_y, phi, theta, psi] (m, m, rad, rad, rad)
///   pt/ma: x_u = [p_x, p_y, psi]
struct PdPlusParams {
  Vector5d kp_od = (Vector5d() << 400, 400, 100, 100, 100).finished();  ///< N/m, N m/rad
  Vector5d kd_od = kp_od.cwiseSqrt() * 2.0;                             ///< N s/m, N m s/rad
  Eigen::Vector3d kp_underactuated{400, 400, 100};
  Eigen::Vector3d kd_underactuated = kp_underactuated.cwiseSqrt() * 2.0;
  /// Task setpoint. od uses all five, pt/ma use [p_x, p_y, psi] = entries 0, 1, 4. Default 0: the
  /// hanging equilibrium q = 0 (damping about the origin).
  Vector5d setpoint_od = Vector5d::Zero();
  /// false (default): reset() keeps the configured setpoint (the controller damps the platform
  /// towards it). true: reset() latches the setpoint from the task coordinates of the state it is
  /// handed (bumpless hold of the current pose).
  bool latch_setpoint_on_reset = false;
};

struct ControlParams {
  LqrParams lqr;
  PdPlusParams pdplus;
};

/// Named LQR presets: "default" (the paper's simulation Q, R = I) and "paper_experiment" (the Q of
/// the paper's experiments, section V-B: diag(100, 100, 0.1, 0.01, 0.01, 1, 1, 0.1, 1e-4, 1e-4)).
std::optional<LqrParams> lqr_preset(std::string_view name) noexcept;
std::vector<std::string_view> lqr_preset_names();

/// Named PD+ presets: "default" (Kp = diag(400, 400, 100), Kd = 2 sqrt(Kp)) and "paper_experiment"
/// (underactuated Kp = [25, 25, 0.35], Kd = [10, 10, 0.13], section V-B; od keeps the defaults).
std::optional<PdPlusParams> pdplus_preset(std::string_view name) noexcept;
std::vector<std::string_view> pdplus_preset_names();

/// Empty when valid, otherwise "field: value: reason" for the first problem (Q must be finite and
/// >= 0, R finite and > 0, Kp finite and > 0, Kd finite and >= 0, setpoint finite).
std::string validate(const ControlParams& params);

}  // namespace pendant::control
