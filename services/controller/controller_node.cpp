#include "controller_node.hpp"

#include <algorithm>
#include <chrono>

#include "pendant/actuation/esc_output_config.hpp"
#include "pendant/control/control_config.hpp"
#include "pendant/model/model_config.hpp"
#include "pendant/rt/clock.hpp"
#include "pendant/service/message_header.hpp"
#include "pendant/service/platform_option.hpp"

namespace pendant::controller {

using service::copy_text;
using service::text_of;

namespace {
msg::ControllerKind kind_of(std::string_view name) noexcept {
  if (name == "lqr") return msg::ControllerKind::CONTROLLER_LQR;
  if (name == "pdplus") return msg::ControllerKind::CONTROLLER_PDPLUS;
  return msg::ControllerKind::CONTROLLER_NONE;
}
msg::PlatformKind wire_platform(model::PlatformKind p) noexcept {
  switch (p) {
    case model::PlatformKind::kOmnidirectional:
      return msg::PlatformKind::PLATFORM_OD;
    case model::PlatformKind::kPlanarThrust:
      return msg::PlatformKind::PLATFORM_PT;
    case model::PlatformKind::kMinimalActuated:
      return msg::PlatformKind::PLATFORM_MA;
  }
  return msg::PlatformKind::PLATFORM_PT;
}
}  // namespace

void ControllerNode::add_options(CLI::App& app) {
  service::add_platform_option(app, platform_cli_);
  app.add_option("--controller", initial_controller_, "initial law: lqr | pdplus")
      ->capture_default_str();
  app.add_option("--strength", strength_,
                 "exclusive-ownership strength of the wrench writer (higher wins)")
      ->capture_default_str();
  app.add_option("--instance", instance_, "instance id reported in the wrench command")
      ->capture_default_str();
  app.add_option("--channel", channel_,
                 "command channel written (0: primary; esc_output follows the lowest live one)")
      ->capture_default_str();
  app.add_flag("--standby", standby_,
               "hot standby: write channel 1 (unless --channel says otherwise); esc_output takes "
               "it over within a few control periods when the primary stops");
  app.add_option("--standby-publish", standby_publish_,
                 "standby channels: when-primary-silent (publish only while every lower channel "
                 "is more than esc_output.failover_window_ms behind) | always (both streams)")
      ->check(CLI::IsMember({"when-primary-silent", "always"}))
      ->capture_default_str();
}

void ControllerNode::configure_node(const config::ConfigNode& root) {
  platform_ = service::resolve_platform(root, platform_cli_);
  if (standby_ && channel_ == 0) channel_ = 1;
  model_.emplace(model::load_pendulum_params(root.child("model")));
  const auto params = control::load_control_params(root.child("control"));
  controller_switch::BlendParams blend;
  const auto& svc = service_config();
  blend.window_s =
      svc.get_checked(
          "swap_blend_ms", blend.window_s * 1e3, [](double v) { return v >= 0.0 && v <= 10'000.0; },
          "must be 0 (no blend) .. 10000 ms") *
      1e-3;
  blend.max_window_s = svc.get_checked(
                           "swap_blend_max_ms", blend.max_window_s * 1e3,
                           [&](double v) { return v >= blend.window_s * 1e3 && v <= 60'000.0; },
                           "must be >= swap_blend_ms and <= 60000 ms") *
                       1e-3;
  // throws: unknown controller
  switcher_.emplace(platform_, *model_, params, initial_controller_, blend);
  const auto b = model::underactuation_matrix(platform_);
  for (int axis = 0; axis < 6; ++axis)
    actuated_axes_[static_cast<std::size_t>(axis)] = b.row(axis).cwiseAbs().sum() > 0.0;

  if (channel_ > 0 && standby_publish_ == "when-primary-silent") {
    // The same window esc_output switches on, from the same file: the halves must agree.
    const auto esc = actuation::load_esc_output_params(root.child("esc_output"));
    actuation::StandbyGate::Params gate;
    gate.window_ns = esc.failover_window_ns;
    standby_gate_.emplace(channel_, gate);
    // Not attached to the wait set: read when an estimate is stepped, the only time it matters.
    lower_commands_ = participant().create_reader<msg::WrenchCommand>("command");
  }
  estimate_ = participant().create_reader<msg::JointStateEstimate>("stream");
  switch_requests_ = participant().create_reader<msg::ControllerSwitchRequest>("event");
  dds::WriterOptions wo;
  wo.ownership_strength = strength_;
  wrench_ = participant().create_writer<msg::WrenchCommand>("command", wo);
  active_ = participant().create_writer<msg::ActiveController>("state");
  if (!fed_by_chain()) waitset().attach(estimate_);  // chained: the estimator's thread steps it
  waitset().attach(switch_requests_);
  const auto& c = switcher_->counters();
  auto& h = health();
  h.add_counter("estimates", &estimates_);
  h.add_counter("published", &published_);
  h.add_counter("switches", &c.switches);
  h.add_counter("refused_switches", &c.refused_requests);
  h.add_counter("non_finite_state", &c.non_finite_states);
  h.add_counter("non_finite_out", &c.non_finite_outputs);
  const auto& bc = switcher_->blend().counters();
  h.add_counter("blends_done", &bc.completed);
  h.add_counter("blend_held", &bc.held_steps);
  h.add_counter("blend_forced", &bc.forced_steps);
  h.add_counter("diverged_est", &diverged_estimates_);
  h.add_counter("channel", &channel_counter_);
  if (standby_gate_) {
    const auto& g = standby_gate_->counters();
    h.add_counter("standby_withheld", &g.withheld);
    h.add_counter("standby_takeovers", &g.takeovers);
    h.add_counter("standby_handbacks", &g.handbacks);
  }
  channel_counter_ = channel_;
  publish_active(0, true, "");
}

void ControllerNode::spin_once(dds::WaitSet& waitset) {
  waitset.wait(std::chrono::milliseconds(20));
}

void ControllerNode::process_pending() {
  msg::ControllerSwitchRequest r;
  while (switch_requests_.take(r)) on_switch_request(r);
  msg::JointStateEstimate e;
  while (estimate_.take(e)) {
    on_estimate(e);
    health().tick(rt::monotonic_ns());
  }
}

void ControllerNode::on_estimate(const msg::JointStateEstimate& e) noexcept {
  ++estimates_;
  if (e.diverged) {
    ++diverged_estimates_;
    return;
  }
  if (state() != rt::LifecycleState::kActive) return;
  model::Vector10d x;
  for (int i = 0; i < 5; ++i) {
    x(i) = e.q[static_cast<std::size_t>(i)];
    x(5 + i) = e.qdot[static_cast<std::size_t>(i)];
  }
  const double t_s = controller_switch::sample_time_s(e.header.timestamp_sample);
  const bool switching = !switcher_->pending_name().empty();
  const model::Vector6d u = switcher_->step(x, t_s);  // finite by construction (zero otherwise)
  if (switching) publish_active(last_request_id_, last_accepted_, "");
  msg::WrenchCommand cmd{};
  cmd.channel = channel_;
  cmd.header = service::derived_header(e.header, seq_++);
  for (int i = 0; i < 6; ++i) cmd.wrench_b[static_cast<std::size_t>(i)] = u(i);
  cmd.actuated_axes = actuated_axes_;
  cmd.controller = kind_of(switcher_->active_name());
  cmd.platform = wire_platform(platform_);
  cmd.controller_instance = instance_;
  if (standby_gate_) {
    while (lower_commands_.take(seen_command_))
      standby_gate_->on_command(seen_command_.channel,
                                seen_command_.header.source_timestamp_sample);
    if (!standby_gate_->should_publish(e.header.source_timestamp_sample)) return;
  }
  cmd.header.timestamp = rt::monotonic_ns();
  if (wrench_.write(cmd)) ++published_;
}

void ControllerNode::on_switch_request(const msg::ControllerSwitchRequest& r) noexcept {
  const auto reply = switcher_->request(text_of(r.controller_name));
  last_request_id_ = r.request_id;
  last_accepted_ = reply.accepted;
  if (!reply.accepted) health().set_error(text_of(reply.reason));
  publish_active(r.request_id, reply.accepted, text_of(reply.reason));
}

void ControllerNode::publish_active(std::uint64_t request_id, bool accepted,
                                    std::string_view reason) noexcept {
  msg::ActiveController a{};
  a.header = service::source_header(rt::monotonic_ns(), active_seq_++);
  // A pending switch is reported as the active law: it takes over at the next estimate (<= 2 ms).
  const std::string_view name =
      switcher_->pending_name().empty() ? switcher_->active_name() : switcher_->pending_name();
  a.controller = kind_of(name);
  copy_text(a.controller_name, name);
  a.last_request_id = request_id;
  a.last_request_accepted = accepted;
  copy_text(a.last_request_reason, reason);
  active_.write(a);
}

}  // namespace pendant::controller
