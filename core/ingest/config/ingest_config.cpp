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
                   "attitude_stale_ms", "velocity_stale_ms", "max_future_ms", "source", "px4"});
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

IngestSource load_ingest_source(const config::ConfigNode& node) {
  return node.get_choice("source", "stack", {"stack", "px4"}) == "px4" ? IngestSource::kPx4
                                                                       : IngestSource::kStack;
}

Px4IngestConfig load_px4_ingest_config(const config::ConfigNode& ingest) {
  const auto node = ingest.child("px4");
  node.check_keys({"namespace", "versions", "clock_jump_threshold_ms", "clock_jump_confirm",
                   "clock_jump_span_ms", "clock_rise_gain"});
  Px4IngestConfig c;
  c.ns = node.get<std::string>("namespace", "");
  const auto versions = node.child("versions");
  for (const auto& kv : versions.yaml()) {
    const auto name = kv.first.as<std::string>();
    const int v = versions.get<int>(name, 0);
    if (v < 0) versions.fail_at(name, "must be a MESSAGE_VERSION >= 0");
    c.versions[name] = static_cast<std::uint32_t>(v);
  }
  c.clock.jump_threshold_ns = static_cast<std::int64_t>(
      std::llround(node.get_checked(
                       "clock_jump_threshold_ms", 50.0,
                       [](double v) { return v >= 1.0 && v <= 1e5; }, "must be in [1, 1e5] ms") *
                   1e6));
  const int confirm = node.get<int>("clock_jump_confirm", c.clock.jump_confirm);
  if (confirm < 1 || confirm > 1000) node.fail_at("clock_jump_confirm", "must be in 1..1000");
  c.clock.jump_confirm = confirm;
  c.clock.jump_span_ns = static_cast<std::int64_t>(
      std::llround(node.get_checked(
                       "clock_jump_span_ms", 6.0, [](double v) { return v >= 0.0 && v <= 1e4; },
                       "must be in [0, 1e4] ms") *
                   1e6));
  c.clock.rise_gain = node.get_checked(
      "clock_rise_gain", c.clock.rise_gain, [](double v) { return v > 0.0 && v <= 1.0; },
      "must be in (0, 1]");
  return c;
}

}  // namespace pendant::ingest
