// Publishes a service's health (pendant/diagnostics/health) at a fixed rate: lifecycle state, the
// loop rate it measures, named counters and the last error. Counters are registered while
// configuring (up to kMaxCounters) as pointers to values the service updates in its loop; tick(),
// set_error() and maybe_publish() are noexcept and do not allocate.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "pendant/dds/dds.hpp"
#include "pendant/msg/diagnostics.hpp"
#include "pendant/rt/lifecycle.hpp"

namespace pendant::service {

class HealthReporter {
 public:
  static constexpr int kMaxCounters = 24;
  static_assert(kMaxCounters == std::tuple_size_v<decltype(msg::ServiceHealth::counters)>,
                "one counter slot per ServiceHealth.counters entry (idl/diagnostics.idl)");

  /// @throws std::invalid_argument if rate_hz is not in (0, 100].
  HealthReporter(dds::Participant& participant, std::string_view instance_name, double rate_hz);

  /// Registers a counter shown as `name` (truncated to 23 characters). `value` must outlive this.
  /// @throws std::length_error beyond kMaxCounters.
  void add_counter(std::string_view name, const std::uint64_t* value);

  /// Records one loop iteration at now_ns (for the measured loop rate and longest period).
  void tick(std::uint64_t now_ns) noexcept;
  /// Remembers `text` as the last error (truncated to 95 characters) and marks the service degraded
  /// until clear_degraded().
  void set_error(std::string_view text) noexcept;
  void set_degraded(bool degraded) noexcept { degraded_ = degraded; }
  bool degraded() const noexcept { return degraded_; }

  /// Publishes when a report period has passed since the last one.
  void maybe_publish(rt::LifecycleState state, std::uint64_t now_ns) noexcept;
  /// Publishes now (state changes, shutdown).
  void publish(rt::LifecycleState state, std::uint64_t now_ns) noexcept;

  const msg::ServiceHealth& last_report() const noexcept { return report_; }

 private:
  dds::Writer<msg::ServiceHealth> writer_;
  msg::ServiceHealth report_{};
  std::array<const std::uint64_t*, kMaxCounters> values_{};
  int counter_count_ = 0;
  std::uint64_t period_ns_;
  std::uint64_t last_publish_ns_ = 0;
  std::uint64_t ticks_in_period_ = 0;
  std::uint64_t last_tick_ns_ = 0;
  std::uint64_t max_tick_gap_ns_ = 0;
  std::uint64_t seq_ = 0;
  bool degraded_ = false;
};

/// Copies `text` into a fixed char array, NUL-terminated, truncating. Does not allocate.
template <std::size_t N>
void copy_text(std::array<char, N>& out, std::string_view text) noexcept {
  const std::size_t n = text.size() < N - 1 ? text.size() : N - 1;
  for (std::size_t i = 0; i < n; ++i) out[i] = text[i];
  for (std::size_t i = n; i < N; ++i) out[i] = '\0';
}

/// The text of a NUL-terminated fixed char array.
template <std::size_t N>
std::string_view text_of(const std::array<char, N>& in) noexcept {
  std::size_t n = 0;
  while (n < N && in[n] != '\0') ++n;
  return {in.data(), n};
}

}  // namespace pendant::service
