// pendantctl's view of esc_output's ESC telemetry: the per-ESC table of `status` (rpm, voltage,
// current, temperature, error count, and a flag for an ESC that stopped or never started reporting
// within esc_output's status timeout) and the "esc" array of `snapshot`.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "pendant/msg/all.hpp"

namespace pendant::ctl {

/// "ok", "STOPPED REPORTING" or "NEVER REPORTED" for one ESC of a report.
std::string esc_state(const msg::EscStatus& e);

/// The table `pendantctl status` prints; `report_age_ns`: how long ago pendantctl received this
/// report (older than 2 s: esc_output went silent, and the table says so).
std::string esc_table(const msg::EscTelemetry& t, std::uint64_t report_age_ns);
void print_esc_table(const msg::EscTelemetry& t, std::uint64_t report_age_ns);

/// One object per ESC: index, node_id, rpm, voltage_v, current_a, temperature_k, error_count,
/// power_rating_pct, status_received, reporting, state.
nlohmann::json esc_json(const msg::EscTelemetry& t);

}  // namespace pendant::ctl
