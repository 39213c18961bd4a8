#include "pendant/actuation/esc_output_config.hpp"

#include <cmath>

namespace pendant::actuation {

EscOutputParams load_esc_output_params(const config::ConfigNode& node) {
  node.check_keys({"command_timeout_ms", "max_source_age_ms", "latch_faults"});
  EscOutputParams p;
  auto ns = [&](std::string_view key, std::uint64_t fallback) {
    return static_cast<std::uint64_t>(
        std::llround(node.get_positive(key, static_cast<double>(fallback) * 1e-6) * 1e6));
  };
  p.command_timeout_ns = ns("command_timeout_ms", p.command_timeout_ns);
  p.max_source_age_ns = ns("max_source_age_ms", p.max_source_age_ns);
  p.latch_faults = node.get<bool>("latch_faults", p.latch_faults);
  return p;
}

}  // namespace pendant::actuation
