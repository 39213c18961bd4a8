#include "pendant/actuation/esc_output_config.hpp"

#include <cmath>
#include <string>

namespace pendant::actuation {

EscOutputParams load_esc_output_params(const config::ConfigNode& node) {
  node.check_keys({"command_timeout_ms", "max_source_age_ms", "latch_faults", "latch_after_ms",
                   "failover_window_ms"});
  EscOutputParams p;
  auto ns = [&](std::string_view key, std::uint64_t fallback) {
    return static_cast<std::uint64_t>(
        std::llround(node.get_positive(key, static_cast<double>(fallback) * 1e-6) * 1e6));
  };
  p.command_timeout_ns = ns("command_timeout_ms", p.command_timeout_ns);
  p.max_source_age_ns = ns("max_source_age_ms", p.max_source_age_ns);
  p.latch_faults = node.get<bool>("latch_faults", p.latch_faults);
  p.latch_after_ns = static_cast<std::uint64_t>(std::llround(
      node.get_non_negative("latch_after_ms", static_cast<double>(p.latch_after_ns) * 1e-6) * 1e6));
  p.failover_window_ns = ns("failover_window_ms", p.failover_window_ns);
  if (const std::string e = validate(p); !e.empty()) {
    std::string field = e.substr(0, e.find(':'));
    if (!node.has(field)) field = "command_timeout_ms";  // the window kept its default
    node.fail_at(field, e.substr(e.rfind(": ") + 2));
  }
  return p;
}

}  // namespace pendant::actuation
