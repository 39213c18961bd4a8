// Bumpless transfer between two control laws: the wrench hands over from the outgoing law to the
// incoming one over a blend window instead of jumping by the difference between the laws.
//
// Each period k both laws are stepped at the same estimate (u_out(k), u_in(k)) and the command is,
// per body axis i, the convex combination
//   u_i(k) = (1 - a_i,k) u_out,i(k) + a_i,k u_in,i(k),   a_i = 0 at the swap, rising to 1.
// The invariant (what "bumpless" means here), per axis and every period of the blend:
//   |u_i(k) - u_i(k-1)| <= max(|u_out,i(k) - u_out,i(k-1)|, |u_in,i(k) - u_in,i(k-1)|)
// i.e. no period's wrench step exceeds what either law alone would do between the same two
// periods. With a fixed weight the convex part of the step meets it by itself; raising the weight
// adds (a_k - a_{k-1}) (u_in - u_out), so each axis' weight rises by
//   min(dt / window_s, the largest rise that keeps the invariant on that axis, 1 - a):
// never faster than the window (the shortest hand-over, default 40 ms), and slower where the laws
// differ much more than they move in a period (a swinging pendulum: the rise waits for the half
// swing in which the laws' steps run against the gap). An axis still short of 1 after
// max_window_s (both laws standing still with a gap between them) rises at dt / window_s
// regardless; those periods are counted in `forced_steps` (the invariant then holds only up to
// gap * dt / window_s). When an axis' remaining gap (1 - a) |u_in - u_out| is below
// `finish_tolerance` its weight becomes 1 (that period's step may exceed the bound by at most the
// tolerance). window_s = 0 turns blending off (the swap is immediate).
//
// Pure: no clock (times are passed in), noexcept steps, no allocation.
#pragma once

#include <cstdint>
#include <string>

#include "pendant/model/pendulum.hpp"

namespace pendant::controller_switch {

struct BlendParams {
  double window_s = 0.040;    ///< shortest hand-over (the weight's fastest rise is dt / window)
  double max_window_s = 1.0;  ///< then the weight rises at dt / window_s regardless
  double finish_tolerance = 1e-6;  ///< N, N m: a remaining gap this small ends the blend
};

/// Empty when valid, else "field: value: reason" (window_s > 0 or 0 = no blend, max_window_s >=
/// window_s, finish_tolerance >= 0, all finite).
std::string validate(const BlendParams& params);

struct BlendCounters {
  std::uint64_t blends = 0;        ///< hand-overs started
  std::uint64_t completed = 0;     ///< hand-overs that reached the incoming law alone
  std::uint64_t forced_steps = 0;  ///< periods past max_window_s with an axis rising regardless
  std::uint64_t held_steps = 0;    ///< periods with an axis the invariant held below dt / window_s
};

class BumplessBlend {
 public:
  /// @throws std::invalid_argument if validate(params) reports a problem.
  explicit BumplessBlend(const BlendParams& params = {});

  /// Starts a hand-over after the period at `previous_t_s`: `u_previous` is the command sent then
  /// (the outgoing law's, or a blend's if one was running: a swap during a blend starts from where
  /// that blend was), `u_out_previous` the outgoing law's own wrench then (equal to u_previous
  /// unless a blend was running). The next step() is the first blended period.
  void start(double previous_t_s, const model::Vector6d& u_previous,
             const model::Vector6d& u_out_previous) noexcept;
  /// While active(): the command for this period from both laws' wrenches at the same estimate.
  /// Not active: returns u_in.
  model::Vector6d step(double t_s, const model::Vector6d& u_out,
                       const model::Vector6d& u_in) noexcept;

  bool active() const noexcept { return active_; }
  /// a per axis: the incoming law's share.
  const model::Vector6d& weight() const noexcept { return weight_; }
  const BlendCounters& counters() const noexcept { return counters_; }
  const BlendParams& params() const noexcept { return params_; }

 private:
  BlendParams params_;
  bool active_ = false;
  bool have_laws_ = false;  ///< u_out_/u_in_ hold the previous period's law outputs
  model::Vector6d weight_ = model::Vector6d::Ones();
  double start_s_ = 0.0;
  double last_s_ = 0.0;
  model::Vector6d u_sent_ = model::Vector6d::Zero();
  model::Vector6d u_out_ = model::Vector6d::Zero();
  model::Vector6d u_in_ = model::Vector6d::Zero();
  BlendCounters counters_{};
};

}  // namespace pendant::controller_switch
