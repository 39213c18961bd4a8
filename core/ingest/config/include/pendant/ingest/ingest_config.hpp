// YAML loader for IngestParams.
//
//   ingest:
//     max_rate_radps: 35
//     max_speed_mps: 20
//     quaternion_norm_tolerance: 0.01
//     attitude_stale_ms: 20
//     velocity_stale_ms: 100
//     max_future_ms: 5
//     source: stack             # stack: Pendant's sensor topics; px4: PX4 over uXRCE-DDS
//     px4:                      # only with source: px4 (or imu_ingest --fc px4)
//       namespace: uav_1        # topics rt/uav_1/fmu/...; default none
//       versions: {vehicle_attitude: 1}   # PX4 v1.16+ MESSAGE_VERSION suffixes; default none
//       clock_jump_threshold_ms: 50        # px4_clock.hpp
//       clock_jump_confirm: 5
//       clock_jump_span_ms: 6
//       clock_rise_gain: 0.01
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "pendant/config/config_node.hpp"
#include "pendant/ingest/px4_clock.hpp"
#include "pendant/ingest/sensor_validator.hpp"

namespace pendant::ingest {

/// @throws config::ConfigError naming file, field and value.
IngestParams load_ingest_params(const config::ConfigNode& node);

enum class IngestSource { kStack, kPx4 };
/// ingest.source (default stack). @throws config::ConfigError listing the choices.
IngestSource load_ingest_source(const config::ConfigNode& node);

struct Px4IngestConfig {
  Px4ClockParams clock;
  std::string ns;                                              ///< PX4 DDS namespace, empty: none
  std::map<std::string, std::uint32_t, std::less<>> versions;  ///< topic -> MESSAGE_VERSION
};
/// ingest.px4 (all optional). @throws config::ConfigError naming file, field and value.
Px4IngestConfig load_px4_ingest_config(const config::ConfigNode& ingest);

}  // namespace pendant::ingest
