// What esc_output knows about its ESCs from their uavcan.equipment.esc.Status transfers, as the
// EscTelemetry it publishes: per ESC index the newest rpm, voltage, current, temperature and error
// count, how many Status transfers arrived, and whether one arrived within the status timeout
// (an ESC that stopped reporting is flagged, one that never reported too). Pure: no I/O, no heap.
#pragma once

#include <cstdint>

#include "pendant/dronecan/codec.hpp"
#include "pendant/msg/all.hpp"

namespace pendant::esc_output {

class EscTelemetryTracker {
 public:
  /// `expected`: ESCs the platform has (indices 0..expected-1 are always in the report, reporting
  /// or not; at most 8). `timeout_ns`: an ESC without a Status for longer is not reporting.
  EscTelemetryTracker(std::uint32_t expected, std::uint64_t timeout_ns) noexcept;

  /// A Status from `source_node` received at `now_ns`. Returns false (and counts it in
  /// ignored()) when its esc_index is beyond the report's 8 entries.
  bool on_status(const dronecan::EscStatus& status, std::uint8_t source_node,
                 std::uint64_t now_ns) noexcept;

  /// The report at `now_ns` (header and watchdog_tripped are the caller's).
  void fill(std::uint64_t now_ns, msg::EscTelemetry& out) const noexcept;

  /// ESCs in the report without a Status within the timeout at `now_ns`.
  std::uint32_t not_reporting(std::uint64_t now_ns) const noexcept;
  std::uint64_t ignored() const noexcept { return ignored_; }

 private:
  bool reporting(const msg::EscStatus& e, std::uint64_t now_ns) const noexcept;

  msg::EscTelemetry esc_{};
  std::uint64_t timeout_ns_;
  std::uint64_t ignored_ = 0;
};

}  // namespace pendant::esc_output
