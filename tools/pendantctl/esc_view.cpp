#include "esc_view.hpp"

#include <cstdio>

namespace pendant::ctl {

namespace {
constexpr std::uint64_t kSilentNs = 2'000'000'000;  // esc_output reports at 10 Hz by default
}

std::string esc_state(const msg::EscStatus& e) {
  if (e.reporting) return "ok";
  return e.status_received == 0 ? "NEVER REPORTED" : "STOPPED REPORTING";
}

std::string esc_table(const msg::EscTelemetry& t, std::uint64_t report_age_ns) {
  std::string out;
  char line[160];
  std::snprintf(line, sizeof line, "ESC  idx node    rpm      V       A      K  errors  %s%s\n",
                "status (timeout ", (std::to_string(t.status_timeout_ms) + " ms)").c_str());
  out += line;
  if (t.watchdog_tripped) out += "     esc_output's command watchdog: TRIPPED\n";
  if (report_age_ns > kSilentNs) {
    std::snprintf(line, sizeof line,
                  "     esc_output silent for %.1f s: the values below are its last report\n",
                  static_cast<double>(report_age_ns) * 1e-9);
    out += line;
  }
  for (std::uint32_t i = 0; i < t.count && i < t.esc.size(); ++i) {
    const auto& e = t.esc[i];
    if (e.status_received == 0) {
      std::snprintf(line, sizeof line, "     %3u    -      -      -       -      -       -  %s\n",
                    e.index, esc_state(e).c_str());
    } else {
      // Age of the newest Status when esc_output reported (both times on esc_output's clock).
      const double age_s =
          t.header.timestamp > e.timestamp_received
              ? static_cast<double>(t.header.timestamp - e.timestamp_received) * 1e-9
              : 0.0;
      char state[64];
      if (e.reporting) {
        std::snprintf(state, sizeof state, "ok");
      } else {
        std::snprintf(state, sizeof state, "%s (last %.1f s ago)", esc_state(e).c_str(), age_s);
      }
      std::snprintf(line, sizeof line, "     %3u %4u %6d %6.1f %7.2f %6.1f %7u  %s\n", e.index,
                    e.node_id, e.rpm, static_cast<double>(e.voltage),
                    static_cast<double>(e.current), static_cast<double>(e.temperature),
                    e.error_count, state);
    }
    out += line;
  }
  return out;
}

void print_esc_table(const msg::EscTelemetry& t, std::uint64_t report_age_ns) {
  std::fputs(esc_table(t, report_age_ns).c_str(), stdout);
}

nlohmann::json esc_json(const msg::EscTelemetry& t) {
  nlohmann::json a = nlohmann::json::array();
  for (std::uint32_t i = 0; i < t.count && i < t.esc.size(); ++i) {
    const auto& e = t.esc[i];
    a.push_back({{"index", e.index},
                 {"node_id", e.node_id},
                 {"rpm", e.rpm},
                 {"voltage_v", e.voltage},
                 {"current_a", e.current},
                 {"temperature_k", e.temperature},
                 {"error_count", e.error_count},
                 {"power_rating_pct", e.power_rating_pct},
                 {"status_received", e.status_received},
                 {"reporting", e.reporting},
                 {"state", esc_state(e)}});
  }
  return a;
}

}  // namespace pendant::ctl
