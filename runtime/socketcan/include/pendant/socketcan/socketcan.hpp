// SocketCAN (CAN_RAW) adapter: extended-id frames in and out of a named interface.
//
// - Transmit never blocks: the socket is non-blocking and a frame the kernel will not take
//   (ENOBUFS: device queue full, EAGAIN: socket buffer full) is dropped and counted. A control
//   loop must never queue stale commands; the next cycle sends a fresh one.
// - Receive carries the kernel receive timestamp (SO_TIMESTAMPNS), turned from the kernel's
//   CLOCK_REALTIME into the stack's CLOCK_MONOTONIC here, the one place that converts it.
// - Error frames are received (CAN_RAW_ERR_FILTER) and summarised in BusState; bus-off is latched
//   until a "restarted" error frame arrives.
// Opening/configuring throws std::runtime_error naming the interface, the call and errno's text;
// send/receive are noexcept and count problems instead.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "pendant/dronecan/can_frame.hpp"

namespace pendant::socketcan {

using dronecan::CanFrame;

/// Accept frames whose 29-bit id satisfies (id & mask) == (filter.id & mask).
struct Filter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
};

struct Options {
  std::vector<Filter> filters;  ///< empty: every extended frame
  bool receive_error_frames = true;
  bool receive_own_frames = false;  ///< CAN_RAW_RECV_OWN_MSGS
  int send_buffer_bytes = 0;        ///< SO_SNDBUF, 0 = kernel default
  /// SO_RCVBUF(FORCE), 0 = kernel default (~200 kB, a few hundred frames: a receiver that can
  /// stall, e.g. under user-mode-linux, wants more).
  int receive_buffer_bytes = 0;
};

struct RxFrame {
  CanFrame frame;
  /// Kernel receive time, ns CLOCK_MONOTONIC (converted from the kernel's CLOCK_REALTIME stamp at
  /// receive()); 0 if the kernel gave none.
  std::uint64_t timestamp_ns = 0;
};

/// A kernel CLOCK_REALTIME stamp (SO_TIMESTAMPNS, candump -L) on CLOCK_MONOTONIC, with the clocks'
/// offset measured now (right for stamps of the last moments: a wall-clock step in between moves
/// it). 0 stays 0 (no stamp). Noexcept, no allocation.
std::uint64_t realtime_to_monotonic_ns(std::uint64_t realtime_ns) noexcept;

struct Counters {
  std::uint64_t tx_frames = 0;
  std::uint64_t tx_dropped = 0;       ///< ENOBUFS / EAGAIN: stale frame dropped
  std::uint64_t tx_errors = 0;        ///< other send errors (e.g. ENETDOWN)
  std::uint64_t rx_frames = 0;        ///< extended data frames delivered
  std::uint64_t rx_ignored = 0;       ///< standard-id or RTR frames
  std::uint64_t rx_errors = 0;        ///< recvmsg errors or short reads
  std::uint64_t rx_kernel_drops = 0;  ///< frames the kernel dropped (SO_RXQ_OVFL)
  std::uint64_t error_frames = 0;
  std::uint64_t bus_off_events = 0;
};

struct BusState {
  bool bus_off = false;
  bool error_passive = false;
  bool error_warning = false;
  std::uint32_t last_error_class = 0;  ///< CAN_ERR_* bits of the last error frame
};

enum class SendResult : std::uint8_t { kSent, kDropped, kError };

class SocketCan {
 public:
  /// Opens CAN_RAW on `interface` (e.g. "vcan0"). Throws std::runtime_error.
  static SocketCan open(const std::string& interface, const Options& options = {});
  /// Adopts an already-open datagram socket carrying `struct can_frame`s (tests).
  static SocketCan adopt(int fd, std::string name);

  SocketCan(SocketCan&& other) noexcept;
  SocketCan& operator=(SocketCan&& other) noexcept;
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;
  ~SocketCan();

  SendResult send(const CanFrame& frame) noexcept;
  /// Sends the frames of one transfer; after a drop the rest of the transfer is dropped too
  /// (a partial transfer is useless to the receiver). Returns frames sent.
  std::size_t send_transfer(std::span<const CanFrame> frames) noexcept;

  /// Waits up to `timeout_ms` (0: poll, <0: forever) for one extended data frame. Error frames
  /// update bus_state() and are not returned. False on timeout.
  bool receive(RxFrame& out, int timeout_ms) noexcept;

  int fd() const noexcept { return fd_; }
  const std::string& name() const noexcept { return name_; }
  const Counters& counters() const noexcept { return counters_; }
  const BusState& bus_state() const noexcept { return bus_; }

 private:
  SocketCan(int fd, std::string name) noexcept : fd_(fd), name_(std::move(name)) {}
  void handle_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept;

  int fd_ = -1;
  std::string name_;
  Counters counters_;
  BusState bus_;
  std::uint32_t last_kernel_drops_ = 0;
};

}  // namespace pendant::socketcan
