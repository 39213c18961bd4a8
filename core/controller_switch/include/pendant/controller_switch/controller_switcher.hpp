// Runtime controller swapping for the controller service: every controller valid for the platform
// is built while configuring, and a switch request only moves a pointer.
//
// A request is checked at once (unknown name, or not valid for this platform -> refused with a
// reason, and the running controller stays) and takes effect at the next step(): the new law is
// reset() with that step's state and time and becomes the active law at once (active_name()), and
// the command hands over from the old law to it through a BumplessBlend (bumpless_blend.hpp):
// both laws are stepped at every estimate of the blend window and the command is their convex
// combination, rising to the new law alone, so that no period's wrench step exceeds what either
// law alone would do between the two periods. BlendParams::window_s = 0 swaps without blending.
//
// step() never returns a non-finite wrench: a non-finite state or output gives zero (the suspended
// platform is passively stable) and is counted. request() and step() are noexcept and do not
// allocate.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "pendant/control/controller.hpp"
#include "pendant/controller_switch/bumpless_blend.hpp"
#include "pendant/model/pendulum.hpp"
#include "pendant/model/platform.hpp"

namespace pendant::controller_switch {

/// True where `name` is a controller the platform can run (every name of
/// control::controller_names() is valid for od, pt and ma today; the table is the one place to
/// say otherwise).
bool valid_for_platform(std::string_view name, model::PlatformKind platform) noexcept;

/// The switcher's time for an estimate, s: its sample time (timestamp_sample, CLOCK_MONOTONIC ns)
/// counted from the clock's zero. A fixed epoch rather than the first estimate a process saw, so
/// that a replay of a recording computes the blend's periods (differences of these times) bit for
/// bit as the live controller did, whenever either started. A double keeps nanosecond resolution
/// for months of uptime (2^-52 of the value).
inline double sample_time_s(std::uint64_t timestamp_sample_ns) noexcept {
  return static_cast<double>(timestamp_sample_ns) * 1e-9;
}

struct SwitchReply {
  bool accepted = false;
  std::string_view active;        ///< the controller running after the request
  std::array<char, 64> reason{};  ///< NUL-terminated reason when refused
};

struct SwitcherCounters {
  std::uint64_t steps = 0;
  std::uint64_t switches = 0;  ///< swaps that took effect
  std::uint64_t refused_requests = 0;
  std::uint64_t non_finite_states = 0;   ///< steps given a non-finite state (zero wrench)
  std::uint64_t non_finite_outputs = 0;  ///< steps whose law produced a non-finite wrench (zero)
};

class ControllerSwitcher {
 public:
  /// Builds all controllers valid for `platform`. @throws std::invalid_argument if `initial` is
  /// unknown or not valid for the platform (the message lists the valid names), or a law fails to
  /// build (e.g. the LQR design).
  ControllerSwitcher(model::PlatformKind platform, const model::PendulumModel& model,
                     const control::ControlParams& params, std::string_view initial,
                     const BlendParams& blend = {});

  /// Requests a switch to `name`, effective at the next step().
  SwitchReply request(std::string_view name) noexcept;
  /// Applies a pending switch (reset of the new law at x, t), then steps the active law.
  model::Vector6d step(const model::Vector10d& x, double t_s) noexcept;

  std::string_view active_name() const noexcept;
  /// Name of the switch pending for the next step (empty if none).
  std::string_view pending_name() const noexcept;
  const SwitcherCounters& counters() const noexcept { return counters_; }
  /// The hand-over in progress, if any (blending() true), and its counters.
  const BumplessBlend& blend() const noexcept { return blend_; }
  bool blending() const noexcept { return blend_.active(); }
  model::PlatformKind platform() const noexcept { return platform_; }

 private:
  int find(std::string_view name) const noexcept;

  model::PlatformKind platform_;
  std::vector<std::unique_ptr<control::Controller>> laws_;
  int active_ = 0;
  int pending_ = -1;
  int outgoing_ = -1;  ///< the law handing over while blend_ is active
  BumplessBlend blend_;
  std::vector<model::Vector6d> last_u_;  ///< each law's last wrench (preallocated, one per law)
  model::Vector6d last_sent_ = model::Vector6d::Zero();  ///< the command of the last step
  double last_t_s_ = 0.0;                                ///< its time
  bool have_sent_ = false;
  bool needs_reset_ = true;  ///< the active law has not been reset with a real state yet
  SwitcherCounters counters_{};
};

}  // namespace pendant::controller_switch
