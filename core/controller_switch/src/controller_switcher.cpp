#include "pendant/controller_switch/controller_switcher.hpp"

#include <stdexcept>
#include <string>

namespace pendant::controller_switch {

namespace {
template <std::size_t N>
void set_reason(std::array<char, N>& out, std::string_view a, std::string_view b = {},
                std::string_view c = {}) noexcept {
  std::size_t n = 0;
  for (std::string_view part : {a, b, c}) {
    for (char ch : part) {
      if (n + 1 < N) out[n++] = ch;
    }
  }
  out[n] = '\0';
}

std::string valid_names(model::PlatformKind platform) {
  std::string list;
  for (auto n : control::controller_names()) {
    if (!valid_for_platform(n, platform)) continue;
    if (!list.empty()) list += ", ";
    list += n;
  }
  return list;
}
}  // namespace

bool valid_for_platform(std::string_view name, model::PlatformKind /*platform*/) noexcept {
  // Both laws of the paper run on all three platforms (LQR on the actuated inputs, PD+ with the
  // od task or the pt/ma task plus null space).
  return name == "lqr" || name == "pdplus";
}

ControllerSwitcher::ControllerSwitcher(model::PlatformKind platform,
                                       const model::PendulumModel& model,
                                       const control::ControlParams& params,
                                       std::string_view initial, const BlendParams& blend)
    : platform_(platform), blend_(blend) {
  for (auto name : control::controller_names()) {
    if (valid_for_platform(name, platform))
      laws_.push_back(control::make_controller(name, platform, model, params));
  }
  last_u_.assign(laws_.size(), model::Vector6d::Zero());
  active_ = find(initial);
  if (active_ < 0) {
    throw std::invalid_argument("unknown controller '" + std::string(initial) + "' for platform " +
                                std::string(model::to_string(platform)) +
                                " (valid: " + valid_names(platform) + ")");
  }
}

int ControllerSwitcher::find(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < laws_.size(); ++i) {
    if (laws_[i]->name() == name) return static_cast<int>(i);
  }
  return -1;
}

std::string_view ControllerSwitcher::active_name() const noexcept {
  return laws_[static_cast<std::size_t>(active_)]->name();
}

std::string_view ControllerSwitcher::pending_name() const noexcept {
  return pending_ < 0 ? std::string_view{} : laws_[static_cast<std::size_t>(pending_)]->name();
}

SwitchReply ControllerSwitcher::request(std::string_view name) noexcept {
  SwitchReply reply;
  const int index = find(name);
  if (index < 0) {
    ++counters_.refused_requests;
    const bool known = name == "lqr" || name == "pdplus";
    set_reason(reply.reason,
               known ? "not valid for this platform: " : "unknown controller: ", name);
    reply.active = active_name();
    return reply;
  }
  reply.accepted = true;
  pending_ = index == active_ ? -1 : index;
  reply.active = pending_ < 0 ? active_name() : pending_name();
  return reply;
}

model::Vector6d ControllerSwitcher::step(const model::Vector10d& x, double t_s) noexcept {
  ++counters_.steps;
  if (!x.allFinite() || !std::isfinite(t_s)) {
    ++counters_.non_finite_states;
    return model::Vector6d::Zero();
  }
  if (pending_ >= 0) {
    // Hand over from what was sent last (a blend's mix if one was running) to the new law.
    outgoing_ = active_;
    active_ = pending_;
    pending_ = -1;
    needs_reset_ = true;
    ++counters_.switches;
    if (have_sent_) {
      blend_.start(last_t_s_, last_sent_, last_u_[static_cast<std::size_t>(outgoing_)]);
    }
  }
  auto& law = *laws_[static_cast<std::size_t>(active_)];
  if (needs_reset_) {
    law.reset(x, t_s);
    needs_reset_ = false;
  }
  model::Vector6d u = law.step(x, t_s);
  if (!u.allFinite()) {
    ++counters_.non_finite_outputs;
    return model::Vector6d::Zero();
  }
  last_u_[static_cast<std::size_t>(active_)] = u;
  if (blend_.active()) {
    const model::Vector6d u_out = laws_[static_cast<std::size_t>(outgoing_)]->step(x, t_s);
    if (u_out.allFinite()) {
      last_u_[static_cast<std::size_t>(outgoing_)] = u_out;
      u = blend_.step(t_s, u_out, u);
    } else {
      ++counters_.non_finite_outputs;  // the outgoing law failed: the new one alone, at once
      u = blend_.step(t_s, u, u);
    }
  }
  last_sent_ = u;
  last_t_s_ = t_s;
  have_sent_ = true;
  return u;
}

}  // namespace pendant::controller_switch
