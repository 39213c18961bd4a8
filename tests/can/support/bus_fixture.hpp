// Shared pieces of the vcan tests: a paced RawCommand sender whose values encode a sequence
// number (so the receiver can check every transfer, in order, value by value), and a receiver
// thread that hosts ESC nodes and checks the stream.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

#include "pendant/dronecan/decoder.hpp"
#include "pendant/esc_sim/esc_node.hpp"
#include "pendant/rt/clock.hpp"
#include "pendant/socketcan/socketcan.hpp"

namespace pendant::cantest {

using rt::monotonic_ns;

/// Command k of a stream for n ESCs: ESC i gets (k * 13 + i * 997) mod 8192 (covers the range).
dronecan::RawCommand sequence_command(std::uint64_t k, std::size_t n_escs) noexcept;

struct SendStats {
  std::uint64_t transfers = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t dropped = 0;
  double max_late_ms = 0;  ///< worst wake-up lateness of the pacing loop
};

/// Sends `count` sequence commands from `source_node` at `rate_hz` (absolute-time pacing).
SendStats send_stream(socketcan::SocketCan& can, std::size_t n_escs, double rate_hz,
                      std::uint64_t count, std::uint8_t source_node = 10);

/// Receiver thread: feeds every frame to `n_escs` ESC nodes (node ids 20.., index i) and to a
/// checking decoder that verifies RawCommands from `source_node` arrive as sequence 0, 1, 2, ...
class EscBank {
 public:
  EscBank(std::size_t n_escs, std::uint8_t source_node = 10, bool send_status = true);
  ~EscBank();
  void stop();

  std::uint64_t in_sequence() const noexcept { return in_sequence_; }
  std::uint64_t mismatches() const noexcept { return mismatches_; }  ///< wrong values or gaps
  const std::vector<esc_sim::EscNode>& escs() const noexcept { return escs_; }
  const dronecan::DecoderCounters& checker_counters() const noexcept { return checker_.counters(); }
  const socketcan::Counters& socket_counters() const noexcept { return can_.counters(); }

 private:
  void run();
  std::size_t n_escs_;
  std::uint8_t source_;
  bool send_status_;
  socketcan::SocketCan can_;
  std::vector<esc_sim::EscNode> escs_;
  dronecan::Decoder checker_;
  std::uint64_t in_sequence_ = 0;
  std::uint64_t mismatches_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace pendant::cantest
