#include "esc_telemetry.hpp"

#include <algorithm>

namespace pendant::esc_output {

EscTelemetryTracker::EscTelemetryTracker(std::uint32_t expected, std::uint64_t timeout_ns) noexcept
    : timeout_ns_(timeout_ns) {
  esc_.count = std::min<std::uint32_t>(expected, static_cast<std::uint32_t>(esc_.esc.size()));
  for (std::uint32_t i = 0; i < esc_.esc.size(); ++i) esc_.esc[i].index = i;
  esc_.status_timeout_ms = static_cast<std::uint32_t>(timeout_ns / 1'000'000u);
}

bool EscTelemetryTracker::on_status(const dronecan::EscStatus& s, std::uint8_t source_node,
                                    std::uint64_t now_ns) noexcept {
  const std::uint32_t index = s.esc_index;
  if (index >= esc_.esc.size()) {
    ++ignored_;
    return false;
  }
  auto& e = esc_.esc[index];
  e.index = index;
  e.error_count = s.error_count;
  e.voltage = s.voltage_v;
  e.current = s.current_a;
  e.temperature = s.temperature_k;
  e.rpm = s.rpm;
  e.power_rating_pct = s.power_rating_pct;
  e.timestamp_received = now_ns;
  e.node_id = source_node;
  ++e.status_received;
  esc_.count = std::max(esc_.count, index + 1);
  return true;
}

bool EscTelemetryTracker::reporting(const msg::EscStatus& e, std::uint64_t now_ns) const noexcept {
  return e.status_received > 0 &&
         (now_ns <= e.timestamp_received || now_ns - e.timestamp_received <= timeout_ns_);
}

void EscTelemetryTracker::fill(std::uint64_t now_ns, msg::EscTelemetry& out) const noexcept {
  const auto header = out.header;
  const bool watchdog = out.watchdog_tripped;
  out = esc_;
  out.header = header;
  out.watchdog_tripped = watchdog;
  for (std::uint32_t i = 0; i < out.count; ++i)
    out.esc[i].reporting = reporting(esc_.esc[i], now_ns);
}

std::uint32_t EscTelemetryTracker::not_reporting(std::uint64_t now_ns) const noexcept {
  std::uint32_t n = 0;
  for (std::uint32_t i = 0; i < esc_.count; ++i) n += reporting(esc_.esc[i], now_ns) ? 0 : 1;
  return n;
}

}  // namespace pendant::esc_output
