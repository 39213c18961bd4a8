// YAML loader for ControlParams (kept out of the pure controller library).
//
//   control:
//     lqr:
//       preset: default            # or paper_experiment; the keys below override the preset
//       q_diag: [200, 200, 20, 0.01, 0.01, 50, 50, 1, 0.01, 0.01]   # [q1..q5, q1dot..q5dot]
//       r_diag: [1, 1, 1, 1, 1, 1]  # [Fx Fy Fz Mx My Mz]; pt/ma use Fx, Fy, Mz
//     pdplus:
//       preset: default            # or paper_experiment
//       kp_od: [400, 400, 100, 100, 100]   # [p_x, p_y, phi, theta, psi]
//       kd_od: [40, 40, 20, 20, 20]        # default 2 sqrt(kp_od) when kp_od is given alone
//       kp_underactuated: [400, 400, 100]  # [p_x, p_y, psi]
//       kd_underactuated: [40, 40, 20]     # default 2 sqrt(kp_underactuated)
//       setpoint_od: [0, 0, 0, 0, 0]
//       latch_setpoint_on_reset: false
//       kn_underactuated: [0, 0, 0, 0, 0, 0]  # pt/ma nullspace damping, row-major 3x2 (Fx; Fy; Mz)
//       pt: {preset: paper_experiment}     # per platform (od | pt | ma): the same keys, applied
//                                          # on top of the section's for that platform only
//
// A preset resolves per platform (lqr_preset(name, platform)): delay_robust has its own values for
// od and for pt/ma.
#pragma once

#include "pendant/config/config_node.hpp"
#include "pendant/control/params.hpp"

namespace pendant::control {

/// Reads the mapping `node` (usually root.child("control")); absent keys keep the defaults. Fills
/// lqr_by_platform / pdplus_by_platform for od, pt and ma; lqr / pdplus are pt's.
/// @throws config::ConfigError naming file, field and value on an unknown key or invalid value.
ControlParams load_control_params(const config::ConfigNode& node);

}  // namespace pendant::control
