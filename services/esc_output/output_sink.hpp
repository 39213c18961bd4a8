// Where esc_output's motor outputs go besides the MotorThrusts report: an output sink. DroneCAN on
// SocketCAN is the default and is still written by the node itself (esc_output_node.cpp); the PX4
// offboard output (px4_output.hpp) is a sink of its own, selected by --output px4.
#pragma once

#include <cstdint>

#include "pendant/actuation/esc_output_logic.hpp"
#include "pendant/msg/header.hpp"

namespace pendant::esc_output {

class OutputSink {
 public:
  virtual ~OutputSink() = default;
  /// Sends one output (a command's answer, or a zero: disarmed, watchdog, failsafe). `command` is
  /// the wire command `out` answers, nullptr for a zero the loop sends on its own. False when the
  /// transport refused it (the caller counts it). Sample path: noexcept, no allocation.
  virtual bool send(const actuation::EscOutput& out, const msg::SampleHeader* command,
                    std::uint64_t now_ns) noexcept = 0;
  /// Called on every loop iteration (about every 2 ms): periodic traffic such as heartbeats.
  virtual void poll(std::uint64_t now_ns) noexcept = 0;
};

}  // namespace pendant::esc_output
