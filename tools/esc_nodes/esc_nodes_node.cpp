#include "esc_nodes_node.hpp"

#include <algorithm>

#include "pendant/allocation/geometry.hpp"
#include "pendant/rt/clock.hpp"
#include "pendant/service/message_header.hpp"
#include "pendant/service/platform_option.hpp"

namespace pendant::esc_nodes {

void EscNodesNode::add_options(CLI::App& app) {
  service::add_platform_option(app, platform_cli_);
  app.add_option("--can", can_cli_,
                 "CAN interface (overrides services.esc_nodes.can_interface, default vcan0)");
}

void EscNodesNode::configure_node(const config::ConfigNode& root) {
  const auto platform = service::resolve_platform(root, platform_cli_);
  const auto geometry = allocation::make_geometry(platform);
  // The same esc_sim: section plant_sim reads for the nodes it hosts: one description of the ESCs.
  const auto esc = root.child("esc_sim");
  esc.check_keys({"first_node_id", "time_constant_s", "watchdog_timeout_s", "status_rate_hz"});
  const int first_node = esc.get<int>("first_node_id", 20);
  for (int i = 0; i < model::rotor_count(platform); ++i) {
    esc_sim::EscConfig c;
    c.node_id = static_cast<std::uint8_t>(first_node + i);
    c.esc_index = static_cast<std::uint8_t>(i);
    c.motor.max_thrust_n = geometry.max_thrust_n;
    c.motor.time_constant_s = esc.get_positive("time_constant_s", c.motor.time_constant_s);
    c.watchdog_timeout_s = esc.get_positive("watchdog_timeout_s", c.watchdog_timeout_s);
    c.status_rate_hz = esc.get_positive("status_rate_hz", c.status_rate_hz);
    escs_.push_back(std::make_unique<esc_sim::EscNode>(c));  // validates, throws
    time_constant_s_ = c.motor.time_constant_s;
  }
  const std::string iface =
      can_cli_.empty() ? service_config().get<std::string>("can_interface", "vcan0") : can_cli_;
  socketcan::Options can_options;
  can_options.receive_buffer_bytes = 1 << 20;
  can_.emplace(socketcan::SocketCan::open(iface, can_options));  // throws naming the interface
  thrusts_ = participant().create_writer<msg::EscNodeThrusts>("stream");

  auto& h = health();
  h.add_counter("frames_rx", &frames_rx_);
  h.add_counter("commands_rx", &commands_);
  h.add_counter("status_tx", &status_tx_);
  h.add_counter("tx_dropped", &tx_dropped_);
  h.add_counter("malformed_rx", &malformed_rx_);
  h.add_counter("esc_watchdog", &watchdog_trips_);
  h.add_counter("published", &published_);
}

void EscNodesNode::send(const dronecan::CanFrame& frame) noexcept {
  if (can_->send(frame) == socketcan::SendResult::kSent) {
    ++status_tx_;
  } else {
    ++tx_dropped_;
  }
}

void EscNodesNode::spin_once(dds::WaitSet& /*waitset*/) {
  // Block on the bus for at most 5 ms (every wake-up costs a trap in a user-mode-linux guest): the
  // nodes' Status deadlines (20 ms), watchdogs (100 ms) and the 10 ms report need no finer poll,
  // and a command is handled as soon as its last frame is in.
  socketcan::RxFrame rx;
  bool got = can_->receive(rx, 5);
  const std::uint64_t before = commands_;
  while (got) {
    const std::uint64_t now = rt::monotonic_ns();
    ++frames_rx_;
    for (auto& esc : escs_) esc->on_frame(rx.frame, now);
    got = can_->receive(rx, 0);
  }
  const std::uint64_t now = rt::monotonic_ns();
  std::uint64_t trips = 0;
  for (auto& esc : escs_) {
    esc->poll(now, *this);
    trips += esc->watchdog_trips();
  }
  watchdog_trips_ = trips;
  commands_ = escs_.empty() ? 0 : escs_.front()->commands_received();
  // Node 0's decoder sees every frame (each node decodes the whole bus).
  malformed_rx_ = escs_.empty() ? 0 : escs_.front()->decoder_counters().malformed();
  if (commands_ != before || now - last_publish_ns_ >= publish_period_ns_) publish(now);
  health().tick(now);
}

void EscNodesNode::publish(std::uint64_t now_ns) noexcept {
  msg::EscNodeThrusts m{};
  m.header = service::source_header(now_ns, seq_++);
  m.count = static_cast<std::uint32_t>(std::min(escs_.size(), m.thrust.size()));
  for (std::size_t i = 0; i < m.count; ++i) {
    m.thrust[i] = escs_[i]->thrust_n();
    m.target[i] = escs_[i]->target_thrust_n();
    m.commands[i] = escs_[i]->commands_received();
    m.watchdog_trips[i] = escs_[i]->watchdog_trips();
  }
  m.time_constant_s = time_constant_s_;
  m.status_sent = status_tx_;
  m.malformed_rx = malformed_rx_;
  if (thrusts_.write(m)) ++published_;
  last_publish_ns_ = now_ns;
}

}  // namespace pendant::esc_nodes
