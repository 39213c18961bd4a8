// Comma-separated numbers from a command line or a config string ("0.15,0.2,0.2,0,0"), validated:
// every item a finite number with nothing left over, and the count the caller needs. The one
// parser for such lists (plant_sim --initial/--disturbance, pendantctl --wrench, pendant-offline
// --initial).
#pragma once

#include <cstddef>
#include <string_view>
#include <vector>

#include "pendant/config/config_node.hpp"

namespace pendant::config {

/// Parses `text` as comma-separated finite numbers (spaces around an item are allowed).
/// `expected` = 0 accepts any count >= 1. `what` names the option or field in the message.
/// @throws ConfigError "<what>: '<text>': '<item>' is not a finite number" or
///         "<what>: '<text>': needs <expected> comma-separated numbers, got <n>".
std::vector<double> parse_number_list(std::string_view text, std::string_view what,
                                      std::size_t expected = 0);

}  // namespace pendant::config
