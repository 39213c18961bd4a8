// YAML loader for PendulumParams (kept out of the pure model library).
//
//   model:
//     link1_m: 0.75          # suspension point to joint 2, m
//     link2_m: 0.75          # joint 2 to platform centre of mass, m
//     mass_kg: 4.06
//     inertia_kgm2: [0.0646, 0.0646, 0.0682]   # principal, body x y z
//     gravity_mps2: 9.81
#pragma once

#include "pendant/config/config_node.hpp"
#include "pendant/model/pendulum.hpp"

namespace pendant::model {

/// Reads the mapping `node` (usually root.child("model")); absent keys keep the paper's defaults.
/// @throws config::ConfigError naming file, field and value on an unknown key or invalid value.
PendulumParams load_pendulum_params(const config::ConfigNode& node);

}  // namespace pendant::model
