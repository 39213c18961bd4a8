// What esc_output decides, without any I/O: arming, the command watchdog, arbitration between
// redundant controllers, allocation of the body wrench to rotor thrusts, and the DroneCAN
// RawCommand values to send.
//
// Arming states
//   kDisarmed  - every output is zero. Only arm() leaves it.
//   kArmed     - outputs follow the commands, but drop to zero whenever the command stream is
//                unfit: no command yet, the newest command older than command_timeout (its
//                receipt time), its source sensor sample older than max_source_age (a stale
//                estimate upstream), or a non-finite command. The zero is immediate (this step)
//                and lasts while the cause does; a fault that lasts longer than latch_after (a
//                dead process, not a late sample) moves to kFailsafe. With latch_faults every
//                watchdog or staleness fault moves to kFailsafe at once.
//   kFailsafe  - zero until an explicit arm() (re-arming takes a command, as on a real vehicle).
//   A lost ground link disarms only when configured (ground_link_timeout > 0): armed, no operator
//   heartbeat (on_ground_heartbeat) for longer than that, counted from the arm at the latest, moves
//   to kDisarmed, as the operator's disarm would. Off (0), a link that drops never changes the
//   state: the vehicle's loop runs on and the operator's commands apply when it is back.
//   A non-finite command always latches kFailsafe: it means a broken controller, not a late one.
// The suspended platform is passively stable, so zero thrust is the safe output everywhere.
//
// Redundant controllers (hot standby)
//   Each controller instance writes its own command channel (the WrenchCommand key; DDS exclusive
//   ownership arbitrates writers of the same channel, the second line). Every channel answers the
//   same estimates, so the commands carry the same source sample times. One channel is active and
//   only its commands are sent; a command from another channel takes over when the active one has
//   fallen behind by more than failover_window on the source sample time (it has missed samples the
//   other answered). A lower channel number is
//   preferred: it takes back control as soon as it answers the current samples again. So a killed
//   controller is replaced within failover_window plus one control period, well inside the
//   command watchdog, while DDS ownership alone would wait for the 50 ms liveliness lease. A
//   command whose source sample is not newer than the last one sent (duplicate, out of order) is
//   not sent. A standby controller normally withholds its commands while a lower channel is live
//   on this same rule and window (standby_gate.hpp), so one stream reaches esc_output at a time.
//
// Times are CLOCK_MONOTONIC ns passed in. Every method is noexcept and allocation-free; the output
// is never non-finite and every thrust is within [0, max_thrust].
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include "pendant/allocation/allocator.hpp"
#include "pendant/model/pendulum.hpp"

namespace pendant::actuation {

struct EscOutputParams {
  std::uint64_t command_timeout_ns = 20'000'000;  ///< newest command older than this -> zero
  std::uint64_t max_source_age_ns = 20'000'000;   ///< command's sensor sample older -> zero
  bool latch_faults = false;                      ///< timeouts/staleness latch kFailsafe at once
  /// A timeout/staleness fault lasting longer than this latches kFailsafe until an explicit arm()
  /// (0: never). A fault that long is a dead process upstream, not a late sample.
  std::uint64_t latch_after_ns = 500'000'000;
  /// Another channel takes over when the active one is behind by more than this (sample time).
  std::uint64_t failover_window_ns = 5'000'000;
  /// Armed with no operator heartbeat for longer than this -> disarm (0: a lost ground link never
  /// disarms).
  std::uint64_t ground_link_timeout_ns = 0;
};

/// Command channels esc_output arbitrates (WrenchCommand.channel 0 .. kMaxChannels - 1).
inline constexpr int kMaxChannels = 4;

/// Returns "" when valid, else "field: value: reason".
std::string validate(const EscOutputParams& p);

enum class ArmState : std::uint8_t { kDisarmed = 0, kArmed = 1, kFailsafe = 2 };
std::string_view to_string(ArmState s) noexcept;

/// Why the output is zero (kNone: it follows the command).
enum class ZeroReason : std::uint8_t {
  kNone = 0,
  kDisarmed,
  kNoCommandYet,
  kCommandTimeout,
  kStaleSource,
  kNonFiniteCommand,
  kFailsafe,
};
std::string_view to_string(ZeroReason r) noexcept;

/// One body-wrench command as esc_output received it.
struct WrenchCommand {
  model::Vector6d wrench_b = model::Vector6d::Zero();  ///< [F; M] in B at the CoM, N / N m
  std::uint64_t received_ns = 0;                       ///< when esc_output received it
  std::uint64_t source_sample_ns = 0;  ///< timestamp_sample of the sensor sample it derives from
  std::uint32_t source_seq = 0;        ///< sequence number of that sensor sample
  std::uint32_t channel = 0;           ///< command channel (0 = primary controller)
};

struct EscOutput {
  allocation::ThrustVector thrust_n;                               ///< per rotor, N, in [0, max]
  std::array<std::int16_t, allocation::kMaxRotors> raw_command{};  ///< DroneCAN RawCommand values
  int rotor_count = 0;
  ZeroReason zero_reason = ZeroReason::kNone;
  bool reachable = true;  ///< allocation reproduced the wrench
  model::Vector6d achieved_wrench_b = model::Vector6d::Zero();  ///< body wrench the thrusts produce
  std::uint32_t source_seq = 0;  ///< of the command the output follows (0 if zero)
  std::uint64_t source_sample_ns = 0;
  /// on_command() only: the command was not used (another channel is active, a duplicate or out of
  /// order sample, a foreign channel): send nothing for it.
  bool superseded = false;
};

struct EscOutputCounters {
  std::uint64_t commands = 0;
  std::uint64_t non_finite_commands = 0;
  std::uint64_t command_timeouts = 0;  ///< transitions into the timed-out condition
  std::uint64_t stale_sources = 0;     ///< commands whose source sample was too old
  std::uint64_t unreachable = 0;       ///< allocations that could not reproduce the wrench
  std::uint64_t failsafe_entries = 0;
  std::uint64_t failovers = 0;            ///< the active channel changed (armed or not)
  std::uint64_t superseded = 0;           ///< commands of a non-active channel, not sent
  std::uint64_t out_of_order = 0;         ///< active-channel commands not newer than the last sent
  std::uint64_t bad_channel = 0;          ///< commands on a channel >= kMaxChannels (ignored)
  std::uint64_t ground_link_disarms = 0;  ///< disarmed because the operator's heartbeat stopped
};

class EscOutputLogic {
 public:
  /// @throws std::invalid_argument if validate(params) fails.
  EscOutputLogic(const allocation::PlatformGeometry& geometry, const EscOutputParams& params);

  void arm() noexcept;
  void disarm() noexcept;
  ArmState arm_state() const noexcept { return state_; }

  /// A new command arrived at now_ns: allocate and return what to send now.
  EscOutput on_command(const WrenchCommand& cmd, std::uint64_t now_ns) noexcept;
  /// Periodic check (call at least every few ms): what to send now (the watchdog may zero it).
  EscOutput on_tick(std::uint64_t now_ns) noexcept;
  /// The operator's heartbeat arrived at now_ns (the ground link is up).
  void on_ground_heartbeat(std::uint64_t now_ns) noexcept;

  /// When on_tick() must next run to zero the output on time if nothing arrives: the instant the
  /// newest command passes command_timeout or its source sample passes max_source_age (CLOCK_
  /// MONOTONIC ns, the first ns past the limit). UINT64_MAX when no such deadline is pending
  /// (disarmed, failsafe, no command yet, or already zero). With ground_link_timeout, armed, also
  /// the instant the operator's heartbeat passes it.
  std::uint64_t next_deadline_ns() const noexcept;

  const EscOutputCounters& counters() const noexcept { return counters_; }
  const allocation::PlatformGeometry& geometry() const noexcept { return geometry_; }
  /// The channel whose commands are sent (-1: none yet since arming).
  int active_channel() const noexcept { return active_; }

 private:
  EscOutput evaluate(std::uint64_t now_ns) noexcept;
  EscOutput zero_output(ZeroReason reason) const noexcept;
  void enter_failsafe() noexcept;
  /// Decides whether a finite command on `c` is the one to send; updates the channel table.
  bool arbitrate(const WrenchCommand& cmd, std::uint64_t now_ns) noexcept;

  struct Channel {
    bool seen = false;
    std::uint64_t last_source_ns = 0;    ///< newest source sample time on this channel
    std::uint64_t last_received_ns = 0;  ///< receipt of that command
  };

  allocation::PlatformGeometry geometry_;
  allocation::Allocator allocator_;
  model::UnderactuationMatrix b_;  ///< u = B u_p: the actuated part is B^T u
  EscOutputParams params_;
  ArmState state_ = ArmState::kDisarmed;
  bool have_command_ = false;
  bool timed_out_ = false;
  bool was_late_ = false;
  std::uint64_t fault_since_ns_ = 0;     ///< when the current timeout/staleness fault began
  std::uint64_t last_heartbeat_ns_ = 0;  ///< the operator's newest heartbeat (or the arm's step)
  bool link_from_arm_ = false;  ///< armed since the last step: the link's timeout counts from now
  std::array<Channel, kMaxChannels> channels_{};
  std::array<bool, kMaxChannels> faulted_{};  ///< sent a non-finite command while standing by
  int active_ = -1;
  std::uint64_t last_sent_source_ns_ = 0;   ///< source sample of the last command followed
  std::uint32_t last_sent_source_seq_ = 0;  ///< and its sensor sample's seq
  WrenchCommand last_{};
  EscOutput last_output_{};  ///< allocation of last_, reused by ticks while it is fresh
  EscOutputCounters counters_{};
};

}  // namespace pendant::actuation
