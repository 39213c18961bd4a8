#include "pendant/ingest/ingest_config.hpp"

#include <cmath>

namespace pendant::ingest {

namespace {
std::uint64_t ms_to_ns(const config::ConfigNode& node, std::string_view key,
                       std::uint64_t fallback_ns) {
  // Bounded so the nanosecond value is neither 0 (a positive value below 0.5 ns rounded away) nor
  // beyond what llround can represent (found by fuzz/config_loader).
  const double ms = node.get_checked(
      key, static_cast<double>(fallback_ns) * 1e-6, [](double v) { return v >= 1e-3 && v <= 1e6; },
      "must be in [0.001, 1e6] ms");
  return static_cast<std::uint64_t>(std::llround(ms * 1e6));
}
}  // namespace

IngestParams load_ingest_params(const config::ConfigNode& node) {
  node.check_keys({"max_rate_radps", "max_speed_mps", "quaternion_norm_tolerance",
                   "attitude_stale_ms", "velocity_stale_ms", "max_future_ms"});
  IngestParams p;
  p.max_rate_radps = node.get_positive("max_rate_radps", p.max_rate_radps);
  p.max_speed_mps = node.get_positive("max_speed_mps", p.max_speed_mps);
  p.quaternion_norm_tolerance = node.get_checked(
      "quaternion_norm_tolerance", p.quaternion_norm_tolerance,
      [](double v) { return v > 0.0 && v < 0.5; }, "must be in (0, 0.5)");
  p.attitude_stale_ns = ms_to_ns(node, "attitude_stale_ms", p.attitude_stale_ns);
  p.velocity_stale_ns = ms_to_ns(node, "velocity_stale_ms", p.velocity_stale_ns);
  p.max_future_ns = ms_to_ns(node, "max_future_ms", p.max_future_ns);
  return p;
}

}  // namespace pendant::ingest
