// controller: the joint-state estimate in, the body wrench command out; LQR or PD+ swapped at run
// time (core/controller_switch).
//
// Each estimate is stepped at once with the active law and published as a WrenchCommand on the
// `command` QoS profile. Redundancy: a hot standby (`--standby`, the same executable) writes
// channel 1 and esc_output switches to it on the command streams' sample times within a few control
// periods (core/actuation); writers of the same channel are arbitrated by DDS exclusive ownership
// (--strength, the second line: the 50 ms liveliness lease). The standby steps its law on every
// estimate but, by default, withholds the command while a lower channel answers current samples
// (actuation::StandbyGate, on esc_output.failover_window_ms), so the bus side carries one command
// stream; `--standby-publish always` publishes both streams and leaves everything to esc_output.
// Switch requests (pendantctl controller NAME) are answered on the transient-local
// active-controller topic; a refused request (unknown name, not valid for the platform) leaves the
// running law. An accepted swap is bumpless: over services.controller.swap_blend_ms (default 40;
// 0 = immediate) the command blends the outgoing and the incoming law's wrench at each estimate
// (controller_switch/bumpless_blend.hpp); the command names the incoming law from the swap on.
// Nothing non-finite is ever published.
//
// Triggering: one command per estimate, and the estimator publishes one estimate per attitude
// sample (services/estimator/estimator_node.hpp), so the controller steps once per control period.
// An estimate is never skipped or merged here; a wake-up that finds several steps each in order.
#pragma once

#include <optional>
#include <string>

#include "pendant/actuation/standby_gate.hpp"
#include "pendant/controller_switch/controller_switcher.hpp"
#include "pendant/model/pendulum.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/service/service_node.hpp"

namespace pendant::controller {

class ControllerNode final : public service::ServiceNode {
 public:
  using ServiceNode::ServiceNode;
  void add_options(CLI::App& app) override;
  void spin_once(dds::WaitSet& waitset) override;
  void process_pending() override;

 protected:
  void configure_node(const config::ConfigNode& root) override;
  std::vector<std::string> extra_service_keys() const override {
    return {"swap_blend_ms", "swap_blend_max_ms"};
  }

 private:
  void on_estimate(const msg::JointStateEstimate& e) noexcept;
  void on_switch_request(const msg::ControllerSwitchRequest& r) noexcept;
  void publish_active(std::uint64_t request_id, bool accepted, std::string_view reason) noexcept;

  std::string platform_cli_;
  std::string initial_controller_ = "lqr";
  int strength_ = 100;
  std::uint32_t instance_ = 0;
  std::uint32_t channel_ = 0;  ///< WrenchCommand key: 0 primary, 1.. standbys
  bool standby_ = false;
  std::string standby_publish_ = "when-primary-silent";  ///< | always
  std::uint64_t channel_counter_ = 0;                    ///< channel_, shown on the health topic

  std::optional<model::PendulumModel> model_;
  std::optional<controller_switch::ControllerSwitcher> switcher_;
  /// Set on a standby channel with --standby-publish when-primary-silent: the lower channels'
  /// commands (read from the command topic) decide whether this one publishes.
  std::optional<actuation::StandbyGate> standby_gate_;
  dds::Reader<msg::WrenchCommand> lower_commands_;
  msg::WrenchCommand seen_command_{};  ///< take() target, a member: no copy on the stack per step
  model::PlatformKind platform_ = model::PlatformKind::kPlanarThrust;
  std::array<bool, 6> actuated_axes_{};
  dds::Reader<msg::JointStateEstimate> estimate_;
  dds::Reader<msg::ControllerSwitchRequest> switch_requests_;
  dds::Writer<msg::WrenchCommand> wrench_;
  dds::Writer<msg::ActiveController> active_;
  std::uint64_t seq_ = 0;
  std::uint64_t active_seq_ = 0;
  std::uint64_t last_request_id_ = 0;
  bool last_accepted_ = true;

  std::uint64_t estimates_ = 0;
  std::uint64_t published_ = 0;
  std::uint64_t diverged_estimates_ = 0;
};

}  // namespace pendant::controller
