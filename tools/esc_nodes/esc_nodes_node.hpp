// esc_nodes: the simulated DroneCAN ESC nodes (core/esc_sim) as a process of their own, for a bus
// that plant_sim does not see: the launcher runs it beside esc_output there (launch/stack.yaml,
// `remote_escs`). Simulation only: it stands in for the real ESCs.
//
// One node per rotor (node ids esc_sim.first_node_id.., ESC index = rotor index) listens on the
// bus, decodes esc_output's RawCommand frames, integrates its rotor lag and answers with esc.Status
// (50 Hz) and NodeStatus (1 Hz) frames, as plant_sim's own nodes do on a host with vcan. What the
// nodes decoded goes out as EscNodeThrusts (idl/sim.idl) on every command they take and at least
// every publish_period: plant_sim --remote-escs applies it to the model, so the loop closes through
// the frames.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pendant/esc_sim/esc_node.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/service/service_node.hpp"
#include "pendant/socketcan/socketcan.hpp"

namespace pendant::esc_nodes {

class EscNodesNode final : public service::ServiceNode, private esc_sim::FrameSink {
 public:
  using ServiceNode::ServiceNode;
  void add_options(CLI::App& app) override;
  void spin_once(dds::WaitSet& waitset) override;

 protected:
  void configure_node(const config::ConfigNode& root) override;
  std::vector<std::string> extra_service_keys() const override { return {"can_interface"}; }

 private:
  void send(const dronecan::CanFrame& frame) noexcept override;  // FrameSink: the nodes' replies
  void publish(std::uint64_t now_ns) noexcept;

  std::string platform_cli_;
  std::string can_cli_;
  std::vector<std::unique_ptr<esc_sim::EscNode>> escs_;
  std::optional<socketcan::SocketCan> can_;
  dds::Writer<msg::EscNodeThrusts> thrusts_;
  double time_constant_s_ = 0.0;
  std::uint64_t publish_period_ns_ = 10'000'000;  ///< also without commands (watchdog decay)
  std::uint64_t last_publish_ns_ = 0;
  std::uint64_t seq_ = 0;

  // health counters
  std::uint64_t frames_rx_ = 0;
  std::uint64_t commands_ = 0;  ///< RawCommands node 0 took (every node takes each one)
  std::uint64_t status_tx_ = 0;
  std::uint64_t tx_dropped_ = 0;
  std::uint64_t malformed_rx_ = 0;
  std::uint64_t watchdog_trips_ = 0;
  std::uint64_t published_ = 0;
};

}  // namespace pendant::esc_nodes
