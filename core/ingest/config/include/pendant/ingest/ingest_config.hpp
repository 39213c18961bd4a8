// YAML loader for IngestParams.
//
//   ingest:
//     max_rate_radps: 35
//     max_speed_mps: 20
//     quaternion_norm_tolerance: 0.01
//     attitude_stale_ms: 20
//     velocity_stale_ms: 100
//     max_future_ms: 5
#pragma once

#include "pendant/config/config_node.hpp"
#include "pendant/ingest/sensor_validator.hpp"

namespace pendant::ingest {

/// @throws config::ConfigError naming file, field and value.
IngestParams load_ingest_params(const config::ConfigNode& node);

}  // namespace pendant::ingest
