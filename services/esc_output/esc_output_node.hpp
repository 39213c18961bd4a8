// esc_output: the body wrench command in, DroneCAN ESC commands out on SocketCAN.
//
// Every WrenchCommand is allocated to rotor thrusts (bounded, exact: core/allocation) and sent at
// once as one uavcan.equipment.esc.RawCommand transfer (core/dronecan), whose transfer id is the
// source sensor sample's seq modulo 32 so a bus observer can trace a frame back to the sample it
// answers. Arming, the 20 ms command watchdog, the stale-source check and the failsafe latch are
// core/actuation's EscOutputLogic. While the output is zero (disarmed, watchdog, failsafe) zero
// commands keep going out at keepalive_hz, as an ESC expects a live bus. ESC Status frames on the
// bus are decoded and republished as ESC telemetry. The MotorThrusts topic reports the thrusts,
// the wrench they achieve (the estimator's input) and why the output is zero.
//
// Redundant controllers: a hot standby (`controller --standby`) writes command channel 1 beside the
// primary's channel 0; EscOutputLogic follows one channel and takes over on the sample times (see
// esc_output_logic.hpp), so a dead primary is replaced within a few control periods. The health
// counters failovers / not_sent / active_channel show it.
//
// --output px4 (services.esc_output.output: px4): the outputs go to PX4 as offboard direct-actuator
// commands instead of onto the bus (px4_output.hpp); arming and watchdog rules are unchanged.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "esc_telemetry.hpp"
#include "output_sink.hpp"
#include "pendant/actuation/esc_output_logic.hpp"
#include "pendant/dds/px4_topic.hpp"
#include "pendant/dronecan/decoder.hpp"
#include "pendant/msg/all.hpp"
#include "pendant/service/service_node.hpp"
#include "pendant/socketcan/socketcan.hpp"

namespace pendant::esc_output {

class EscOutputNode final : public service::ServiceNode {
 public:
  using ServiceNode::ServiceNode;
  void add_options(CLI::App& app) override;
  void spin_once(dds::WaitSet& waitset) override;
  void process_pending() override;

 protected:
  void configure_node(const config::ConfigNode& root) override;
  std::vector<std::string> extra_service_keys() const override {
    return {"can_interface", "node_id", "priority",         "keepalive_hz",
            "telemetry_hz",  "output",  "px4_heartbeat_hz", "esc_status_timeout_ms"};
  }
  void on_deactivate() override;

 private:
  void on_arm(const msg::ArmCommand& a, std::uint64_t now_ns) noexcept;
  /// `command`: the wire command `out` answers (its header carries the upstream hop trace), or
  /// nullptr for a zero or keepalive the loop sends on its own.
  void send(const actuation::EscOutput& out, std::uint64_t now_ns,
            const msg::SampleHeader* command = nullptr) noexcept;
  void drain_can(std::uint64_t now_ns) noexcept;
  void publish_telemetry(std::uint64_t now_ns) noexcept;
  void report(const actuation::EscOutput& out, const msg::SampleHeader* command) noexcept;
  void update_arbitration_counters() noexcept;

  std::string platform_cli_;
  std::string can_cli_;
  std::string output_cli_;                   ///< --output dronecan|px4
  dds::Px4TopicOptions px4_topics_;          ///< --px4-namespace, --px4-version
  std::unique_ptr<OutputSink> px4_;          ///< --output px4 (else DroneCAN, below)
  std::int64_t source_clock_offset_ns_ = 0;  ///< local CLOCK_MONOTONIC - the sensor host's, ns
  std::optional<actuation::EscOutputLogic> logic_;
  std::optional<socketcan::SocketCan> can_;
  dronecan::Decoder decoder_;
  dds::Reader<msg::WrenchCommand> wrench_;
  dds::Reader<msg::ArmCommand> arm_;
  dds::Reader<msg::OperatorHeartbeat> heartbeat_;  ///< the ground link (ground_link_timeout_ms)
  dds::Writer<msg::MotorThrusts> thrusts_;
  dds::Writer<msg::EscTelemetry> telemetry_;
  std::uint8_t node_id_ = 10;
  std::uint8_t priority_ = 16;
  std::uint64_t keepalive_period_ns_ = 10'000'000;
  std::uint64_t telemetry_period_ns_ = 100'000'000;
  std::uint64_t last_send_ns_ = 0;
  std::uint64_t last_telemetry_ns_ = 0;
  std::uint8_t last_transfer_id_ = 0;
  std::uint64_t last_arm_request_ = 0;
  actuation::ZeroReason last_reason_ = actuation::ZeroReason::kNone;
  msg::EscTelemetry esc_{};
  std::optional<EscTelemetryTracker> esc_tracker_;  ///< the ESCs' Status transfers (esc_)
  std::uint64_t seq_ = 0;
  std::uint64_t telemetry_seq_ = 0;

  std::uint64_t commands_sent_ = 0;
  std::uint64_t zero_commands_sent_ = 0;
  std::uint64_t frames_dropped_ = 0;
  std::uint64_t can_errors_ = 0;
  std::uint64_t status_frames_ = 0;
  std::uint64_t malformed_frames_ = 0;
  std::uint64_t bus_off_ = 0;
  // Redundant controllers: commands not sent (standby channel, duplicate / out of order, foreign
  // channel) and the channel followed (kNoChannel before the first command after arming).
  static constexpr std::uint64_t kNoChannel = 255;
  std::uint64_t not_sent_ = 0;
  std::uint64_t active_channel_ = kNoChannel;
};

}  // namespace pendant::esc_output
