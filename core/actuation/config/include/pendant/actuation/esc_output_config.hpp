// YAML loader for EscOutputParams.
//
//   esc_output:
//     command_timeout_ms: 20   # newest wrench command older than this -> zero thrust
//     max_source_age_ms: 20    # command derived from a sensor sample older than this -> zero
//                             # thrust
//     latch_faults: false      # true: a timeout/stale fault also needs an explicit re-arm at once
//     latch_after_ms: 500      # a timeout/stale fault lasting longer latches failsafe until an
//                             # explicit arm (0: never)
//     failover_window_ms: 5    # standby channel takes over when the active one is this far behind
//     ground_link_timeout_ms: 0  # armed with no operator heartbeat this long -> disarm (0: never)
#pragma once

#include "pendant/actuation/esc_output_logic.hpp"
#include "pendant/config/config_node.hpp"

namespace pendant::actuation {

/// @throws config::ConfigError naming file, field and value.
EscOutputParams load_esc_output_params(const config::ConfigNode& node);

}  // namespace pendant::actuation
