// Controller parameters (LQR weights, PD+ gains) with the issue's / paper's defaults.
//
// Pure data + validation: no file I/O here. The YAML loader lives in the separate target
// pendant::control_config (core/control/config).
#pragma once

#include "pendant/model/pendulum.hpp"
#include "pendant/model/platform.hpp"

#include <array>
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
  /// pt/ma: damping of the nullspace (the second pendulum mode, which the task x_u does not see):
  /// F_x += -kn_underactuated v_n, v_n = N qdot (N s, N m s per rad/s of nullspace velocity).
  /// Zero (the paper's law) by default.
  Eigen::Matrix<double, 3, 2> kn_underactuated = Eigen::Matrix<double, 3, 2>::Zero();
  /// Task setpoint. od uses all five, pt/ma use [p_x, p_y, psi] = entries 0, 1, 4. Default 0: the
  /// hanging equilibrium q = 0 (damping about the origin).
  Vector5d setpoint_od = Vector5d::Zero();
  /// false (default): reset() keeps the configured setpoint (the controller damps the platform
  /// towards it). true: reset() latches the setpoint from the task coordinates of the state it is
  /// handed (bumpless hold of the current pose).
  bool latch_setpoint_on_reset = false;
};

/// Parameters of both laws. `lqr` and `pdplus` apply to every platform without an entry of its own
/// in `lqr_by_platform` / `pdplus_by_platform` (indexed by PlatformKind: od, pt, ma); the config
/// loader fills those from the per-platform preset selection.
struct ControlParams {
  LqrParams lqr;
  PdPlusParams pdplus;
  std::array<std::optional<LqrParams>, 3> lqr_by_platform{};
  std::array<std::optional<PdPlusParams>, 3> pdplus_by_platform{};

  const LqrParams& lqr_for(model::PlatformKind platform) const noexcept {
    const auto& p = lqr_by_platform[static_cast<std::size_t>(platform)];
    return p ? *p : lqr;
  }
  const PdPlusParams& pdplus_for(model::PlatformKind platform) const noexcept {
    const auto& p = pdplus_by_platform[static_cast<std::size_t>(platform)];
    return p ? *p : pdplus;
  }
};

/// Named LQR presets for a platform (the weights the LQR is designed with on that platform's
/// linear model; core/control/README.md, "Presets", has each one's measured delay margin):
///  - "default" = "paper_simulation": the paper's simulation Q, R = I (section V-A);
///  - "paper_experiment": the Q of the paper's experiments (section V-B),
///    diag(100, 100, 0.1, 0.01, 0.01, 1, 1, 0.1, 1e-4, 1e-4), R = I;
///  - "delay_robust": the paper's simulation Q with R scaled by design_lqr_for_delay
///    (delay_design.hpp) for delays up to 20 ms with and without the 30 ms rotor lag.
std::optional<LqrParams> lqr_preset(std::string_view name, model::PlatformKind platform) noexcept;
/// The preset as designed for pt (the platform-independent presets are the same everywhere).
std::optional<LqrParams> lqr_preset(std::string_view name) noexcept;
std::vector<std::string_view> lqr_preset_names();

/// Named PD+ presets:
///  - "default" = "paper_simulation": Kp = diag(400, 400, 100) (od 400, 400, 100, 100, 100),
///    Kd = 2 sqrt(Kp) (section V-A);
///  - "paper_experiment": pt/ma Kp = [25, 25, 0.35], Kd = [10, 10, 0.13] (section V-B); od keeps
///  the
///    simulation gains (the paper has no od experiment);
///  - "delay_robust": design_pdplus_for_delay's gains, with the nullspace damping on pt/ma.
std::optional<PdPlusParams> pdplus_preset(std::string_view name,
                                          model::PlatformKind platform) noexcept;
std::optional<PdPlusParams> pdplus_preset(std::string_view name) noexcept;
std::vector<std::string_view> pdplus_preset_names();

/// Empty when valid, otherwise "field: value: reason" for the first problem (Q must be finite and
/// >= 0, R finite and > 0, Kp finite and > 0, Kd finite and >= 0, kn and setpoint finite), for the
/// base parameters and every per-platform entry.
std::string validate(const ControlParams& params);

}  // namespace pendant::control
