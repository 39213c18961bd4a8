// YAML loader for SensorParams (kept out of the pure sensors library).
//
//   sensors:
//     orientation_rate_hz: 500
//     velocity_rate_hz: 100
//     angular_rate_rate_hz: 0          # 0 = not published
//     orientation_noise_rad: 0.005     # 1 sigma, body-frame rotation vector
//     velocity_noise_mps: 0.02         # 1 sigma, world frame
//     angular_rate_noise_radps: 0.01   # 1 sigma, body frame
//     jitter_s: 0.0002                 # each sample late by U[0, jitter_s)
//     dropout_probability: 0.0
#pragma once

#include "pendant/config/config_node.hpp"
#include "pendant/sensors/sensor_simulator.hpp"

namespace pendant::sensors {

/// Reads the mapping `node` (usually root.child("sensors")); absent keys keep the defaults.
/// @throws config::ConfigError naming file, field and value on an unknown key or invalid value.
SensorParams load_sensor_params(const config::ConfigNode& node);

}  // namespace pendant::sensors
