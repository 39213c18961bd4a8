#include "esc_output_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "pendant/actuation/esc_output_config.hpp"
#include "pendant/allocation/geometry.hpp"
#include "pendant/dronecan/codec.hpp"
#include "pendant/rt/clock.hpp"
#include "pendant/service/message_header.hpp"
#include "pendant/service/platform_option.hpp"
#include "px4_output.hpp"
#include "wire_enums.hpp"

namespace pendant::esc_output {

using actuation::ZeroReason;

void EscOutputNode::add_options(CLI::App& app) {
  service::add_platform_option(app, platform_cli_);
  app.add_option("--can", can_cli_,
                 "CAN interface (overrides services.esc_output.can_interface); 'none': DDS only, "
                 "no bus (MotorThrusts only)");
  app.add_option("--source-clock-offset-ns", source_clock_offset_ns_,
                 "this host's CLOCK_MONOTONIC minus that of the host whose sensor sample times the "
                 "commands carry, ns (0: one host). A split deployment (esc_output on another "
                 "host than the sensors, whose clock started elsewhere) needs it for the "
                 "staleness check");
  app.add_option("--output", output_cli_,
                 "where the motor outputs go: dronecan (the bus, default) or px4 (PX4 offboard "
                 "ActuatorMotors over uXRCE-DDS); overrides services.esc_output.output")
      ->check(CLI::IsMember({"dronecan", "px4"}));
  dds::add_px4_cli_options(app, px4_topics_);
}

void EscOutputNode::configure_node(const config::ConfigNode& root) {
  const auto platform = service::resolve_platform(root, platform_cli_);
  const auto& svc = service_config();
  const bool px4 = (output_cli_.empty() ? svc.get_choice("output", "dronecan", {"dronecan", "px4"})
                                        : output_cli_) == "px4";
  const std::string iface = px4                ? "none"
                            : can_cli_.empty() ? svc.get<std::string>("can_interface", "vcan0")
                                               : can_cli_;
  const int node = svc.get<int>("node_id", node_id_);
  if (node < 1 || node > dronecan::kMaxNodeId)
    svc.fail_at("node_id", "must be a DroneCAN node id 1..127");
  node_id_ = static_cast<std::uint8_t>(node);
  const int prio = svc.get<int>("priority", priority_);
  if (prio < 0 || prio > dronecan::kPriorityLowest)
    svc.fail_at("priority", "must be 0 (highest) .. 31");
  priority_ = static_cast<std::uint8_t>(prio);
  keepalive_period_ns_ = static_cast<std::uint64_t>(1e9 / svc.get_positive("keepalive_hz", 100.0));
  telemetry_period_ns_ = static_cast<std::uint64_t>(1e9 / svc.get_positive("telemetry_hz", 10.0));
  // An ESC without a Status for this long is flagged as not reporting (ESCs send at ~50 Hz).
  const double esc_timeout_ms = svc.get_positive("esc_status_timeout_ms", 500.0);

  logic_.emplace(allocation::make_geometry(platform),
                 actuation::load_esc_output_params(root.child("esc_output")));
  socketcan::Options can_options;
  can_options.receive_buffer_bytes = 1 << 20;
  if (iface != "none") {  // none: no bus, MotorThrusts only (`pendant latency --bus none`)
    can_.emplace(socketcan::SocketCan::open(iface, can_options));  // throws naming the interface
  }
  // No bus, no ESCs to expect; on a bus every rotor's ESC is in the report, reporting or not.
  esc_tracker_.emplace(can_ ? static_cast<std::uint32_t>(logic_->geometry().body.cols()) : 0u,
                       static_cast<std::uint64_t>(esc_timeout_ms * 1e6));

  if (px4) {
    Px4OutputParams p;
    p.heartbeat_hz = svc.get_positive("px4_heartbeat_hz", p.heartbeat_hz);
    p.max_thrust_n = allocation::make_geometry(platform).max_thrust_n;
    px4_ = std::make_unique<Px4Output>(participant(), px4_topics_, p);
  }
  wrench_ = participant().create_reader<msg::WrenchCommand>("command");
  arm_ = participant().create_reader<msg::ArmCommand>("state");
  heartbeat_ = participant().create_reader<msg::OperatorHeartbeat>("event");
  thrusts_ = participant().create_writer<msg::MotorThrusts>("stream");
  telemetry_ = participant().create_writer<msg::EscTelemetry>("diagnostics");
  if (!fed_by_chain()) waitset().attach(wrench_);  // chained: the controller's thread sends it
  waitset().attach(arm_);
  waitset().attach(heartbeat_);
  const auto& c = logic_->counters();
  auto& h = health();
  h.add_counter("commands", &c.commands);
  h.add_counter("sent", &commands_sent_);
  h.add_counter("zero_sent", &zero_commands_sent_);
  h.add_counter("timeouts", &c.command_timeouts);
  h.add_counter("stale_source", &c.stale_sources);
  h.add_counter("non_finite", &c.non_finite_commands);
  h.add_counter("unreachable", &c.unreachable);
  h.add_counter("failsafe", &c.failsafe_entries);
  h.add_counter("tx_dropped", &frames_dropped_);
  h.add_counter("can_errors", &can_errors_);
  h.add_counter("esc_status", &status_frames_);
  h.add_counter("malformed_rx", &malformed_frames_);
  h.add_counter("bus_off", &bus_off_);
  h.add_counter("failovers", &c.failovers);
  h.add_counter("not_sent", &not_sent_);
  h.add_counter("active_channel", &active_channel_);
  h.add_counter("ground_link_disarms", &c.ground_link_disarms);
}

void EscOutputNode::update_arbitration_counters() noexcept {
  const auto& c = logic_->counters();
  not_sent_ = c.superseded + c.out_of_order + c.bad_channel;
  const int a = logic_->active_channel();
  active_channel_ = a < 0 ? kNoChannel : static_cast<std::uint64_t>(a);
}

void EscOutputNode::on_deactivate() {
  // Inactive allows no thrust: leave the bus with a zero command.
  logic_->disarm();
  send(logic_->on_tick(rt::monotonic_ns()), rt::monotonic_ns());
}

void EscOutputNode::spin_once(dds::WaitSet& waitset) {
  // Wake at the watchdog's deadline when one is due before the 2 ms keepalive/CAN poll, so the
  // zero goes out when the command expires, not up to a poll period later.
  constexpr std::uint64_t kPollNs = 2'000'000;
  const std::uint64_t before = rt::monotonic_ns();
  const std::uint64_t deadline = logic_ ? logic_->next_deadline_ns() : before + kPollNs;
  const std::uint64_t wait_ns = deadline <= before ? 0 : std::min(kPollNs, deadline - before);
  waitset.wait(std::chrono::nanoseconds(wait_ns));
}

void EscOutputNode::process_pending() {
  msg::ArmCommand a;
  while (arm_.take(a)) on_arm(a, rt::monotonic_ns());
  msg::OperatorHeartbeat hb;
  while (heartbeat_.take(hb)) logic_->on_ground_heartbeat(rt::monotonic_ns());
  msg::WrenchCommand w;
  while (wrench_.take(w)) {
    const std::uint64_t now = rt::monotonic_ns();
    actuation::WrenchCommand cmd;
    for (int i = 0; i < 6; ++i) cmd.wrench_b(i) = w.wrench_b[static_cast<std::size_t>(i)];
    cmd.received_ns = now;
    // On this host's clock, so the staleness check compares like with like.
    cmd.source_sample_ns =
        w.header.source_timestamp_sample + static_cast<std::uint64_t>(source_clock_offset_ns_);
    cmd.source_seq = static_cast<std::uint32_t>(w.header.source_seq);
    cmd.channel = w.channel;
    if (state() == rt::LifecycleState::kActive) {
      const actuation::EscOutput out = logic_->on_command(cmd, now);
      // A standby channel's command (or a duplicate) is not sent: the active one answers it.
      if (!out.superseded) send(out, now, &w.header);
      update_arbitration_counters();
    }
    health().tick(now);
  }
  const std::uint64_t now = rt::monotonic_ns();
  const actuation::EscOutput out = logic_->on_tick(now);
  // A zero output goes out at once when it starts (watchdog within 20 ms), then at keepalive rate.
  if (out.zero_reason != ZeroReason::kNone &&
      (out.zero_reason != last_reason_ || now - last_send_ns_ >= keepalive_period_ns_)) {
    send(out, now);
  }
  drain_can(now);
  if (px4_) px4_->poll(now);
  if (now - last_telemetry_ns_ >= telemetry_period_ns_) publish_telemetry(now);
}

void EscOutputNode::on_arm(const msg::ArmCommand& a, std::uint64_t now_ns) noexcept {
  if (a.request_id == last_arm_request_) return;
  last_arm_request_ = a.request_id;
  if (a.arm) {
    logic_->arm();
  } else {
    logic_->disarm();
    send(logic_->on_tick(now_ns), now_ns);  // zero on the bus now, not at the next keepalive
  }
}

void EscOutputNode::send(const actuation::EscOutput& out, std::uint64_t now_ns,
                         const msg::SampleHeader* command) noexcept {
  if (px4_) {  // --output px4: the same bookkeeping, another transport
    const bool ok = px4_->send(out, command, now_ns);
    if (!ok) {
      ++frames_dropped_;
    } else if (out.zero_reason == ZeroReason::kNone) {
      ++commands_sent_;
    } else {
      ++zero_commands_sent_;
    }
    last_send_ns_ = now_ns;
    last_reason_ = out.zero_reason;
    report(out, command);
    return;
  }
  dronecan::RawCommand raw;
  raw.count = static_cast<std::uint8_t>(out.rotor_count);
  for (int i = 0; i < out.rotor_count; ++i)
    raw.cmd[static_cast<std::size_t>(i)] = out.raw_command[static_cast<std::size_t>(i)];
  // Commands carry their sensor sample's seq in the transfer id; keepalives continue the sequence.
  const bool following = out.zero_reason == ZeroReason::kNone;
  const std::uint8_t tid =
      following ? static_cast<std::uint8_t>(out.source_seq % dronecan::kTransferIdModulo)
                : static_cast<std::uint8_t>((last_transfer_id_ + 1) % dronecan::kTransferIdModulo);
  dronecan::FrameBatch batch;
  if (!dronecan::encode(raw, dronecan::TransferHeader{priority_, node_id_, tid}, batch)) {
    ++can_errors_;
    return;
  }
  const std::size_t sent = can_ ? can_->send_transfer(batch.view()) : batch.count;
  if (sent < batch.count) {
    ++frames_dropped_;
  } else if (following) {
    ++commands_sent_;
  } else {
    ++zero_commands_sent_;
  }
  last_transfer_id_ = tid;
  last_send_ns_ = now_ns;
  last_reason_ = out.zero_reason;
  report(out, command);
}

void EscOutputNode::report(const actuation::EscOutput& out,
                           const msg::SampleHeader* command) noexcept {
  msg::MotorThrusts m{};
  // An answer to a command derives from it: the report carries the command's upstream hop trace
  // plus the command's own publish time (the latency recorder reads every hop off this message).
  m.header = command != nullptr ? service::derived_header(*command, seq_++)
                                : service::source_header(out.source_sample_ns, seq_++);
  m.header.source_seq = out.source_seq;
  m.header.source_timestamp_sample =  // back on the sensor host's clock, as the command carried it
      out.source_sample_ns == 0
          ? 0
          : out.source_sample_ns - static_cast<std::uint64_t>(source_clock_offset_ns_);
  m.count = static_cast<std::uint32_t>(out.rotor_count);
  for (int i = 0; i < out.rotor_count; ++i) m.thrust[static_cast<std::size_t>(i)] = out.thrust_n(i);
  m.reachable = out.reachable;
  for (int i = 0; i < 6; ++i)
    m.achieved_wrench_b[static_cast<std::size_t>(i)] = out.achieved_wrench_b(i);
  m.arm_state = to_wire(logic_->arm_state());
  m.zero_reason = to_wire(out.zero_reason);
  thrusts_.write(m);
  if (out.zero_reason == ZeroReason::kNone || out.zero_reason == ZeroReason::kDisarmed) {
    health().set_degraded(false);
  } else {
    health().set_error(actuation::to_string(out.zero_reason));
  }
}

void EscOutputNode::drain_can(std::uint64_t now_ns) noexcept {
  if (!can_) return;
  decoder_.expire(now_ns);  // a Status whose last frame never came: timed out, counted
  socketcan::RxFrame rx;
  while (can_->receive(rx, 0)) {
    dronecan::Transfer t;
    const auto r = decoder_.feed(rx.frame, now_ns, t);
    if (r.outcome != dronecan::FeedResult::kComplete || t.kind != dronecan::MessageKind::kEscStatus)
      continue;
    ++status_frames_;
    esc_tracker_->on_status(t.esc_status, t.source_node, now_ns);
  }
  // Every malformed input, unfinished transfers (interrupted, timed out) included.
  malformed_frames_ = decoder_.counters().malformed();
  can_errors_ = can_->counters().tx_errors + can_->counters().rx_errors;
  bus_off_ = can_->counters().bus_off_events;
}

void EscOutputNode::publish_telemetry(std::uint64_t now_ns) noexcept {
  last_telemetry_ns_ = now_ns;
  esc_tracker_->fill(now_ns, esc_);
  esc_.header = service::source_header(now_ns, telemetry_seq_++);
  esc_.watchdog_tripped =
      last_reason_ == ZeroReason::kCommandTimeout || last_reason_ == ZeroReason::kFailsafe;
  telemetry_.write(esc_);
}

}  // namespace pendant::esc_output
