// plant_sim --remote-escs: the rotor thrusts of ESC nodes that run in another process (esc_nodes,
// beside esc_output on a bus plant_sim cannot reach), from their EscNodeThrusts reports. Between
// reports each rotor follows the nodes' own first-order lag from the reported thrust towards the
// reported target, timed from the report's arrival here:
//     T(t) = target + (T_report - target) * exp(-(t - t_arrival) / time_constant_s)
// so a 500 Hz report stream drives a 1 kHz plant without steps. Reports that stop for longer than
// `silence_s` (the ESCs' own command watchdog) count once as a silence and the target becomes 0
// from then on, as the nodes' watchdog would do. Pure: no I/O, no heap.
#pragma once

#include <array>
#include <cstdint>

#include "pendant/allocation/geometry.hpp"
#include "pendant/msg/all.hpp"

namespace pendant::plant_sim {

class RemoteEscModel {
 public:
  RemoteEscModel(std::size_t rotors, double silence_s) noexcept;

  /// A report that arrived at now_ns (plant_sim's CLOCK_MONOTONIC). Non-finite values count as
  /// rejected and leave the rotor as it was.
  void on_report(const msg::EscNodeThrusts& report, std::uint64_t now_ns) noexcept;
  /// Thrust of rotor i at now_ns (>= the last report's arrival), N.
  double thrust_n(std::size_t i, std::uint64_t now_ns) noexcept;

  std::uint64_t reports() const noexcept { return reports_; }
  std::uint64_t rejected() const noexcept { return rejected_; }
  std::uint64_t silences() const noexcept { return silences_; }
  /// Arrival intervals between two reports longer than kLongGapNs (ten control periods: the
  /// rotors follow the previous report's target meanwhile), and the longest interval, ns.
  static constexpr std::uint64_t kLongGapNs = 20'000'000;
  std::uint64_t long_gaps() const noexcept { return long_gaps_; }
  std::uint64_t max_gap_ns() const noexcept { return max_gap_ns_; }
  /// The nodes' own counters from the newest report.
  std::uint64_t commands() const noexcept { return commands_; }
  std::uint64_t status_sent() const noexcept { return status_sent_; }
  std::uint64_t malformed_rx() const noexcept { return malformed_rx_; }
  std::uint64_t watchdog_trips() const noexcept { return watchdog_trips_; }

 private:
  struct Rotor {
    double thrust_n = 0.0;  ///< at t_ns
    double target_n = 0.0;
    std::uint64_t t_ns = 0;
  };
  std::size_t rotors_;
  std::uint64_t silence_ns_;
  double tau_s_ = 0.05;
  std::array<Rotor, allocation::kMaxRotors> rotor_{};
  bool have_report_ = false;
  bool silent_ = false;
  std::uint64_t last_report_ns_ = 0;
  std::uint64_t reports_ = 0;
  std::uint64_t rejected_ = 0;
  std::uint64_t silences_ = 0;
  std::uint64_t long_gaps_ = 0;
  std::uint64_t max_gap_ns_ = 0;
  std::uint64_t commands_ = 0;
  std::uint64_t status_sent_ = 0;
  std::uint64_t malformed_rx_ = 0;
  std::uint64_t watchdog_trips_ = 0;
};

}  // namespace pendant::plant_sim
