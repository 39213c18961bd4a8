// When a hot-standby controller publishes its commands: the standby's half of the failover rule
// whose other half is esc_output's arbitration (esc_output_logic.hpp, "Redundant controllers").
//
// A standby (command channel c > 0) runs the same law on the same estimates as the primary, so its
// state is always current, but it withholds its commands while a lower (preferred) channel is live:
// while the newest command seen on any lower channel answers a sensor sample no more than `window`
// older than the one the standby is answering. esc_output switches channels on the same rule and
// the same window (esc_output.failover_window_ms, one config file for both), so the standby's first
// command is one esc_output takes at once: a killed primary is replaced within window + one control
// period, as with two full streams, but the bus side carries one command stream instead of two.
// That matters where the bus side is slow: in a user-mode-linux guest the doubled stream made
// esc_output flap between channels on queueing delays (496 failovers in 10 s, tests/reliability).
//
// Handing back. A lower channel that lapsed briefly (behind by less than rejoin_gap, the 50 ms DDS
// liveliness lease: the same writer, late) silences the standby as soon as it answers current
// samples again, as esc_output gives it control back on that condition. A lower channel that was
// gone longer has most likely been restarted: a new DDS writer, which esc_output has to discover
// on its own, later than this process did when it is slower or farther away (~200 ms into a
// user-mode-linux guest). Going silent at once would leave esc_output with no command; the standby
// keeps publishing for rejoin_hold of sample time after the lower channel is back.
//
// Only sample times are compared, never receipt times, as in esc_output: scheduling jitter must not
// make the standby flap. Times are the commands' source sample times in ns (any one clock).
// noexcept, allocation-free.
#pragma once

#include <cstdint>

namespace pendant::actuation {

class StandbyGate {
 public:
  struct Counters {
    std::uint64_t withheld = 0;   ///< commands not published (a lower channel was live)
    std::uint64_t takeovers = 0;  ///< silent -> publishing (the lower channels fell behind)
    std::uint64_t handbacks = 0;  ///< publishing -> silent (a lower channel answers again)
  };

  struct Params {
    std::uint64_t window_ns = 5'000'000;  ///< esc_output.failover_window: a lower channel is live
    /// A lower channel behind by more than this has left (DDS's liveliness lease: 50 ms).
    std::uint64_t rejoin_gap_ns = 50'000'000;
    /// After such a channel is back, keep publishing this long (sample time): esc_output may
    /// discover the new writer after this process did.
    std::uint64_t rejoin_hold_ns = 500'000'000;
  };

  /// own_channel: this controller's command channel (> 0 for a standby; 0 has nothing lower and
  /// always publishes).
  StandbyGate(std::uint32_t own_channel, const Params& params) noexcept
      : own_channel_(own_channel), params_(params) {}

  /// A command seen on the command topic (any channel; the own and higher ones do not count).
  void on_command(std::uint32_t channel, std::uint64_t source_sample_ns) noexcept {
    if (channel >= own_channel_) return;
    if (lower_seen_ && source_sample_ns <= newest_lower_ns_) return;  // duplicate, out of order
    // Back after an absence longer than the rejoin gap, or seen for the first time while this
    // standby flies: the hold starts at the first sample it answers again.
    const bool rejoined =
        lower_seen_ ? source_sample_ns > newest_lower_ns_ + params_.rejoin_gap_ns : publishing_;
    if (rejoined) hold_until_ns_ = source_sample_ns + params_.rejoin_hold_ns;
    newest_lower_ns_ = source_sample_ns;
    lower_seen_ = true;
  }

  /// Publish the command answering the sample taken at `source_sample_ns`? Counts the decision.
  bool should_publish(std::uint64_t source_sample_ns) noexcept {
    // Live: the newest lower command is not more than the window behind (esc_output's
    // "active_behind" is the negation of this).
    const bool lower_live = lower_seen_ && source_sample_ns <= newest_lower_ns_ + params_.window_ns;
    const bool holding = publishing_ && lower_live && source_sample_ns < hold_until_ns_;
    if (lower_live && !holding) {
      if (publishing_) ++counters_.handbacks;
      publishing_ = false;
      ++counters_.withheld;
      return false;
    }
    if (!publishing_) ++counters_.takeovers;
    publishing_ = true;
    return true;
  }

  bool publishing() const noexcept { return publishing_; }
  const Counters& counters() const noexcept { return counters_; }

 private:
  std::uint32_t own_channel_;
  Params params_;
  bool lower_seen_ = false;
  std::uint64_t newest_lower_ns_ = 0;
  std::uint64_t hold_until_ns_ = 0;  ///< publish while live until here (a rejoined lower channel)
  bool publishing_ = false;
  Counters counters_{};
};

}  // namespace pendant::actuation
