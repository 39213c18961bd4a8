#include "pendant/controller_switch/bumpless_blend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace pendant::controller_switch {

std::string validate(const BlendParams& p) {
  const auto bad = [](const char* field, double v, const char* why) {
    return std::string(field) + ": " + std::to_string(v) + ": " + why;
  };
  if (!std::isfinite(p.window_s) || p.window_s < 0.0)
    return bad("window_s", p.window_s, "must be >= 0 (0: no blend)");
  if (!std::isfinite(p.max_window_s) || p.max_window_s < p.window_s)
    return bad("max_window_s", p.max_window_s, "must be finite and >= window_s");
  if (!std::isfinite(p.finish_tolerance) || p.finish_tolerance < 0.0)
    return bad("finish_tolerance", p.finish_tolerance, "must be >= 0");
  return {};
}

BumplessBlend::BumplessBlend(const BlendParams& params) : params_(params) {
  if (const std::string e = validate(params); !e.empty())
    throw std::invalid_argument("bumpless blend: " + e);
}

void BumplessBlend::start(double previous_t_s, const model::Vector6d& u_previous,
                          const model::Vector6d& u_out_previous) noexcept {
  ++counters_.blends;
  if (params_.window_s <= 0.0 || !std::isfinite(previous_t_s) || !u_previous.allFinite() ||
      !u_out_previous.allFinite()) {
    active_ = false;  // no blend configured (or nothing finite to start from): a plain swap
    weight_.setOnes();
    ++counters_.completed;
    return;
  }
  active_ = true;
  have_laws_ = false;
  weight_.setZero();
  start_s_ = previous_t_s;
  last_s_ = previous_t_s;
  u_sent_ = u_previous;
  u_out_ = u_out_previous;
}

model::Vector6d BumplessBlend::step(double t_s, const model::Vector6d& u_out,
                                    const model::Vector6d& u_in) noexcept {
  if (!active_) return u_in;
  const double dt = std::max(0.0, t_s - last_s_);
  const double nominal = dt / params_.window_s;
  const bool force = t_s - start_s_ >= params_.max_window_s;
  // Each law's own step since the previous period bounds this period's step, axis by axis. In the
  // first period of a blend only the outgoing law's is known (the incoming one was not running).
  model::Vector6d bound = (u_out - u_out_).cwiseAbs();
  if (have_laws_) bound = bound.cwiseMax((u_in - u_in_).cwiseAbs());
  model::Vector6d u;
  bool held = false, forced = false, done = true;
  for (int i = 0; i < 6; ++i) {
    double& a = weight_(i);
    const double gap = u_in(i) - u_out(i);
    // The step at an unchanged weight: a convex combination of the laws' steps, within the bound.
    const double step_at_weight = u_out(i) + a * gap - u_sent_(i);
    double rise = std::min(nominal, 1.0 - a);
    if (gap != 0.0) {
      // |step_at_weight + rise * gap| <= bound, rise >= 0.
      const double limit =
          gap > 0.0 ? (bound(i) - step_at_weight) / gap : (-bound(i) - step_at_weight) / gap;
      if (limit < rise) {
        const double allowed = std::max(0.0, limit);
        if (force) {
          forced = true;  // past max_window_s: the window's rate regardless
        } else {
          rise = allowed;
          held = true;
        }
      }
    }
    a = std::min(1.0, a + rise);
    if ((1.0 - a) * std::abs(gap) <= params_.finish_tolerance) a = 1.0;
    u(i) = a >= 1.0 ? u_in(i) : u_out(i) + a * gap;
    done = done && a >= 1.0;
  }
  if (held) ++counters_.held_steps;
  if (forced) ++counters_.forced_steps;
  if (done) {
    active_ = false;
    ++counters_.completed;
  }
  u_out_ = u_out;
  u_in_ = u_in;
  have_laws_ = true;
  last_s_ = t_s;
  u_sent_ = u;
  return u;
}

}  // namespace pendant::controller_switch
