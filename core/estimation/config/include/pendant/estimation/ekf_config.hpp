// YAML loader for EkfParams (kept out of the pure EKF library).
//
//   estimator:                         # deploy/config/pendant.yaml
//     orientation_noise_rad: 0.005     # 1 sigma, body-frame rotation vector
//     velocity_noise_mps: 0.02         # 1 sigma, world frame
//     angular_rate_noise_radps: 0.01   # 1 sigma, body frame
//     use_angular_rate: false          # the paper uses orientation and velocity only
//     process_noise_q: 1.0e-8          # rad^2/s
//     process_noise_qdot: 0.01         # rad^2/s^3
//     initial_std_q123_rad: 0.05
//     initial_std_q45_rad: 0.1
//     initial_std_qdot_radps: 0.5
//     nis_gate: 16.266                 # chi-square, 3 dof, p = 0.999
//     max_consecutive_gated: 50
//     max_step_s: 0.002
//     max_prediction_s: 1.0
#pragma once

#include "pendant/config/config_node.hpp"
#include "pendant/estimation/ekf.hpp"

namespace pendant::estimation {

/// Reads the mapping `node` (usually root.child("estimator")); absent keys keep the defaults.
/// @throws config::ConfigError naming file, field and value on an unknown key or invalid value.
EkfParams load_ekf_params(const config::ConfigNode& node);

}  // namespace pendant::estimation
