#include "pendant/actuation/esc_output_config.hpp"

#include <cmath>
#include <string>

namespace pendant::actuation {

EscOutputParams load_esc_output_params(const config::ConfigNode& node) {
  node.check_keys({"command_timeout_ms", "max_source_age_ms", "latch_faults", "latch_after_ms",
                   "failover_window_ms", "ground_link_timeout_ms"});
  EscOutputParams p;
  // Bounded so the nanosecond value is neither 0 nor beyond what llround can represent (found by
  // fuzz/config_loader); 0 is allowed only where it means "off".
  auto ms_in = [&](std::string_view key, std::uint64_t fallback, double lo) {
    const double ms = node.get_checked(
        key, static_cast<double>(fallback) * 1e-6, [lo](double v) { return v >= lo && v <= 1e6; },
        lo > 0.0 ? "must be in [0.001, 1e6] ms" : "must be 0 (off) or in [0.001, 1e6] ms");
    if (lo == 0.0 && ms > 0.0 && ms < 1e-3)
      node.fail_at(key, "must be 0 (off) or in [0.001, 1e6] ms");
    return static_cast<std::uint64_t>(std::llround(ms * 1e6));
  };
  auto ns = [&](std::string_view key, std::uint64_t fallback) {
    return ms_in(key, fallback, 1e-3);
  };
  p.command_timeout_ns = ns("command_timeout_ms", p.command_timeout_ns);
  p.max_source_age_ns = ns("max_source_age_ms", p.max_source_age_ns);
  p.latch_faults = node.get<bool>("latch_faults", p.latch_faults);
  p.latch_after_ns = ms_in("latch_after_ms", p.latch_after_ns, 0.0);
  p.failover_window_ns = ns("failover_window_ms", p.failover_window_ns);
  p.ground_link_timeout_ns = ms_in("ground_link_timeout_ms", p.ground_link_timeout_ns, 0.0);
  if (const std::string e = validate(p); !e.empty()) {
    std::string field = e.substr(0, e.find(':'));
    if (!node.has(field)) field = "command_timeout_ms";  // the window kept its default
    node.fail_at(field, e.substr(e.rfind(": ") + 2));
  }
  return p;
}

}  // namespace pendant::actuation
