#include "pendant/actuation/esc_output_logic.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "pendant/motor/motor_model.hpp"

namespace pendant::actuation {

std::string validate(const EscOutputParams& p) {
  if (p.command_timeout_ns == 0) return "command_timeout_ms: 0: must be > 0";
  if (p.max_source_age_ns == 0) return "max_source_age_ms: 0: must be > 0";
  if (p.failover_window_ns == 0) return "failover_window_ms: 0: must be > 0";
  // A heartbeat timeout below the command watchdog would disarm on the jitter of a healthy link.
  if (p.ground_link_timeout_ns > 0 && p.ground_link_timeout_ns < p.command_timeout_ns) {
    return "ground_link_timeout_ms: " +
           std::to_string(static_cast<double>(p.ground_link_timeout_ns) * 1e-6) +
           ": must be 0 (never) or at least command_timeout_ms";
  }
  // Takeover must beat the watchdog, or a dead controller zeroes the output before the standby
  // is used.
  if (p.failover_window_ns >= p.command_timeout_ns) {
    return "failover_window_ms: " +
           std::to_string(static_cast<double>(p.failover_window_ns) * 1e-6) +
           ": must be below command_timeout_ms";
  }
  return {};
}

std::string_view to_string(ArmState s) noexcept {
  switch (s) {
    case ArmState::kDisarmed:
      return "disarmed";
    case ArmState::kArmed:
      return "armed";
    case ArmState::kFailsafe:
      return "failsafe";
  }
  return "?";
}

std::string_view to_string(ZeroReason r) noexcept {
  switch (r) {
    case ZeroReason::kNone:
      return "none";
    case ZeroReason::kDisarmed:
      return "disarmed";
    case ZeroReason::kNoCommandYet:
      return "no_command_yet";
    case ZeroReason::kCommandTimeout:
      return "command_timeout";
    case ZeroReason::kStaleSource:
      return "stale_source";
    case ZeroReason::kNonFiniteCommand:
      return "non_finite_command";
    case ZeroReason::kFailsafe:
      return "failsafe";
  }
  return "?";
}

EscOutputLogic::EscOutputLogic(const allocation::PlatformGeometry& geometry,
                               const EscOutputParams& params)
    : geometry_(geometry),
      allocator_(geometry),
      b_(model::underactuation_matrix(geometry.kind)),
      params_(params) {
  if (const std::string e = validate(params); !e.empty()) {
    throw std::invalid_argument("invalid esc_output parameters: " + e);
  }
  last_output_ = zero_output(ZeroReason::kNoCommandYet);
}

void EscOutputLogic::arm() noexcept {
  state_ = ArmState::kArmed;
  // The arm came over the ground link: the link's timeout runs from the next step on.
  link_from_arm_ = true;
  // Commands from before arming do not count: wait for a fresh one.
  have_command_ = false;
  timed_out_ = false;
  was_late_ = false;
  channels_ = {};
  faulted_ = {};
  active_ = -1;
  last_sent_source_ns_ = 0;
  last_sent_source_seq_ = 0;
}

void EscOutputLogic::disarm() noexcept {
  state_ = ArmState::kDisarmed;
}

void EscOutputLogic::enter_failsafe() noexcept {
  if (state_ != ArmState::kFailsafe) ++counters_.failsafe_entries;
  state_ = ArmState::kFailsafe;
}

EscOutput EscOutputLogic::zero_output(ZeroReason reason) const noexcept {
  EscOutput out;
  out.rotor_count = static_cast<int>(geometry_.actuated.cols());
  out.thrust_n = allocation::ThrustVector::Zero(out.rotor_count);
  out.raw_command.fill(0);
  out.zero_reason = reason;
  return out;
}

bool EscOutputLogic::arbitrate(const WrenchCommand& cmd, std::uint64_t now_ns) noexcept {
  const int c = static_cast<int>(cmd.channel);
  Channel& ch = channels_[static_cast<std::size_t>(c)];
  if (!ch.seen || cmd.source_sample_ns > ch.last_source_ns)
    ch.last_source_ns = cmd.source_sample_ns;
  ch.last_received_ns = now_ns;
  ch.seen = true;
  if (faulted_[static_cast<std::size_t>(c)]) {
    ++counters_.superseded;
    return false;
  }
  if (active_ < 0) {
    active_ = c;
  } else if (c != active_) {
    const Channel& a = channels_[static_cast<std::size_t>(active_)];
    const std::uint64_t w = params_.failover_window_ns;
    // The active channel missed samples this one answered (on the sample times only: receipt
    // times jitter with scheduling and would make the channels flap).
    const bool active_behind = cmd.source_sample_ns > a.last_source_ns + w;
    // A preferred (lower) channel that answers the current samples again takes back control.
    const bool preferred_current = c < active_ && cmd.source_sample_ns + w >= a.last_source_ns;
    if (!active_behind && !preferred_current) {
      ++counters_.superseded;
      return false;
    }
    active_ = c;
    ++counters_.failovers;  // armed or not: the health topic shows every switch
  }
  // Older sample, or the same sample again: the bus already has that or a newer answer. Two
  // sensors sampled at the same instant (attitude and velocity on one flight-controller tick) give
  // two commands with one sample time and different sensor seqs: the second, computed with both
  // updates, is sent too.
  const bool older = cmd.source_sample_ns < last_sent_source_ns_;
  const bool same_sample =
      cmd.source_sample_ns == last_sent_source_ns_ && cmd.source_seq == last_sent_source_seq_;
  if (have_command_ && (older || same_sample)) {
    ++counters_.out_of_order;
    return false;
  }
  return true;
}

EscOutput EscOutputLogic::on_command(const WrenchCommand& cmd, std::uint64_t now_ns) noexcept {
  ++counters_.commands;
  if (cmd.channel >= static_cast<std::uint32_t>(kMaxChannels)) {
    ++counters_.bad_channel;
    EscOutput out = evaluate(now_ns);
    out.superseded = true;
    return out;
  }
  if (!cmd.wrench_b.allFinite()) {
    ++counters_.non_finite_commands;
    const int c = static_cast<int>(cmd.channel);
    if (active_ >= 0 && c != active_) {
      // A broken standby: never take over from it until the next arm(); the active one flies on.
      faulted_[static_cast<std::size_t>(c)] = true;
      EscOutput out = evaluate(now_ns);
      out.superseded = true;
      return out;
    }
    if (state_ == ArmState::kArmed) enter_failsafe();
    return zero_output(state_ == ArmState::kDisarmed ? ZeroReason::kDisarmed
                                                     : ZeroReason::kNonFiniteCommand);
  }
  if (now_ns > cmd.source_sample_ns && now_ns - cmd.source_sample_ns > params_.max_source_age_ns) {
    ++counters_.stale_sources;
  }
  if (!arbitrate(cmd, now_ns)) {
    EscOutput out = evaluate(now_ns);
    out.superseded = true;
    return out;
  }
  last_ = cmd;
  have_command_ = true;
  last_sent_source_ns_ = cmd.source_sample_ns;
  last_sent_source_seq_ = cmd.source_seq;
  // Allocate now; ticks reuse the result while the command stays fresh.
  const allocation::WrenchVector w = b_.transpose() * cmd.wrench_b;
  const allocation::AllocationResult r = allocator_.allocate(w);
  EscOutput out = zero_output(ZeroReason::kNone);
  out.thrust_n = r.thrust_n;
  for (int i = 0; i < out.rotor_count; ++i) {
    out.raw_command[static_cast<std::size_t>(i)] =
        motor::command_from_thrust(r.thrust_n(i), geometry_.max_thrust_n);
  }
  out.reachable = r.reachable;
  if (!r.reachable) ++counters_.unreachable;
  out.achieved_wrench_b = geometry_.body * r.thrust_n;
  out.source_seq = cmd.source_seq;
  out.source_sample_ns = cmd.source_sample_ns;
  last_output_ = out;
  return evaluate(now_ns);
}

EscOutput EscOutputLogic::on_tick(std::uint64_t now_ns) noexcept {
  return evaluate(now_ns);
}

void EscOutputLogic::on_ground_heartbeat(std::uint64_t now_ns) noexcept {
  last_heartbeat_ns_ = std::max(last_heartbeat_ns_, now_ns);
}

std::uint64_t EscOutputLogic::next_deadline_ns() const noexcept {
  constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();
  if (state_ != ArmState::kArmed) return kNone;
  // evaluate() acts when an age is strictly greater than its limit: one ns past it.
  const std::uint64_t link = params_.ground_link_timeout_ns == 0 || link_from_arm_
                                 ? kNone
                                 : last_heartbeat_ns_ + params_.ground_link_timeout_ns + 1;
  if (!have_command_ || timed_out_) return link;
  return std::min(link, std::min(last_.received_ns + params_.command_timeout_ns,
                                 last_.source_sample_ns + params_.max_source_age_ns) +
                            1);
}

EscOutput EscOutputLogic::evaluate(std::uint64_t now_ns) noexcept {
  if (state_ == ArmState::kArmed && params_.ground_link_timeout_ns > 0) {
    if (link_from_arm_) {
      last_heartbeat_ns_ = std::max(last_heartbeat_ns_, now_ns);
      link_from_arm_ = false;
    } else if (now_ns > last_heartbeat_ns_ &&
               now_ns - last_heartbeat_ns_ > params_.ground_link_timeout_ns) {
      // Configured: no word from the ground for that long, as if the operator had disarmed.
      ++counters_.ground_link_disarms;
      disarm();
    }
  }
  if (state_ == ArmState::kDisarmed) return zero_output(ZeroReason::kDisarmed);
  if (state_ == ArmState::kFailsafe) return zero_output(ZeroReason::kFailsafe);
  if (!have_command_) return zero_output(ZeroReason::kNoCommandYet);
  const bool late =
      now_ns > last_.received_ns && now_ns - last_.received_ns > params_.command_timeout_ns;
  const bool stale = now_ns > last_.source_sample_ns &&
                     now_ns - last_.source_sample_ns > params_.max_source_age_ns;
  if (late || stale) {
    if (!timed_out_) {
      timed_out_ = true;
      fault_since_ns_ = now_ns;
    }
    if (late && !was_late_) ++counters_.command_timeouts;
    was_late_ = late;
    // A fault that outlasts latch_after is a dead process upstream, not a late sample: from then
    // on only an explicit arm() brings the thrust back.
    if (params_.latch_faults || (params_.latch_after_ns > 0 && now_ns >= fault_since_ns_ &&
                                 now_ns - fault_since_ns_ >= params_.latch_after_ns)) {
      enter_failsafe();
      return zero_output(ZeroReason::kFailsafe);
    }
    return zero_output(late ? ZeroReason::kCommandTimeout : ZeroReason::kStaleSource);
  }
  timed_out_ = false;
  was_late_ = false;
  return last_output_;
}

}  // namespace pendant::actuation
