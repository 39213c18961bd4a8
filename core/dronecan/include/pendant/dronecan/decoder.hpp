// Reassembling DroneCAN decoder: frames in, complete transfers out. One reassembly state per
// (source node, data type), fixed storage, no heap, no exceptions; every malformed input is
// counted by kind.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "pendant/dronecan/can_frame.hpp"
#include "pendant/dronecan/codec.hpp"

namespace pendant::dronecan {

enum class DecodeError : std::uint8_t {
  kNone = 0,
  kEmptyFrame,       ///< no tail byte (len 0) or len > 8
  kServiceFrame,     ///< service request/response (not handled here)
  kAnonymous,        ///< source node 0 (anonymous transfers are not used by ESCs)
  kUnknownType,      ///< message type id this decoder does not know
  kMissingStart,     ///< continuation frame without a matching start of transfer
  kBadToggle,        ///< toggle bit out of sequence (frame dropped)
  kBadCrc,           ///< multi-frame transfer CRC mismatch
  kWrongLength,      ///< payload length invalid for the type, or a short non-final frame
  kTransferTimeout,  ///< a partial transfer went stale (its frames were dropped)
  kInterrupted,      ///< a new start arrived while a transfer was still being reassembled
  kIncomplete,       ///< a partial transfer still open at the end of the input (flush())
};
const char* to_string(DecodeError e) noexcept;

struct DecoderCounters {
  std::uint64_t frames = 0;
  std::uint64_t transfers = 0;  ///< complete, valid transfers
  std::uint64_t empty_frame = 0;
  std::uint64_t service_frame = 0;
  std::uint64_t anonymous = 0;
  std::uint64_t unknown_type = 0;
  std::uint64_t missing_start = 0;
  std::uint64_t bad_toggle = 0;
  std::uint64_t bad_crc = 0;
  std::uint64_t wrong_length = 0;
  std::uint64_t transfer_timeout = 0;
  std::uint64_t interrupted = 0;
  std::uint64_t incomplete = 0;
  std::uint64_t malformed() const noexcept {
    return empty_frame + service_frame + anonymous + unknown_type + missing_start + bad_toggle +
           bad_crc + wrong_length + transfer_timeout + interrupted + incomplete;
  }
};

struct Transfer {
  MessageKind kind = MessageKind::kNone;
  std::uint8_t priority = 0;
  std::uint8_t source_node = 0;
  std::uint8_t transfer_id = 0;
  std::uint64_t timestamp_ns = 0;  ///< time of the first frame, as passed to feed()
  std::uint8_t frame_count = 0;
  RawCommand raw_command;  ///< valid when kind == kRawCommand
  EscStatus esc_status;    ///< valid when kind == kEscStatus
  NodeStatus node_status;  ///< valid when kind == kNodeStatus
};

/// A partial multi-frame transfer the decoder gave up on: its frames are dropped, and it is counted
/// under its reason like any other malformed input.
struct DroppedTransfer {
  DecodeError reason = DecodeError::kNone;  ///< kInterrupted, kTransferTimeout or kIncomplete
  MessageKind kind = MessageKind::kNone;
  std::uint8_t source_node = 0;
  std::uint8_t transfer_id = 0;
  std::uint8_t frames = 0;     ///< frames received before it was dropped
  std::uint64_t start_ns = 0;  ///< time of its first frame, as passed to feed()
};

struct FeedResult {
  enum Outcome : std::uint8_t { kIncomplete, kComplete, kMalformed };
  Outcome outcome = kIncomplete;
  DecodeError error = DecodeError::kNone;  ///< set when kMalformed
  /// The partial transfer of the same source and type that this frame ended, besides its own
  /// outcome: reason kInterrupted (a new start) or kTransferTimeout (a continuation after the
  /// timeout); reason kNone when there was none.
  DroppedTransfer dropped;
};

class Decoder {
 public:
  /// Default transfer-id timeout 2 s (the value the UAVCAN v0 libraries use).
  static constexpr std::uint64_t kDefaultTransferTimeoutNs = 2'000'000'000;

  explicit Decoder(std::uint64_t transfer_timeout_ns = kDefaultTransferTimeoutNs) noexcept
      : timeout_ns_(transfer_timeout_ns) {}

  /// Feeds one frame received at `t_ns` (monotonic). On kComplete, `out` holds the transfer.
  FeedResult feed(const CanFrame& frame, std::uint64_t t_ns, Transfer& out) noexcept;

  /// Drops every partial transfer whose first frame is more than the transfer timeout older than
  /// `now_ns`, counts each as kTransferTimeout and passes it to `on_dropped(const
  /// DroppedTransfer&)`. Returns how many. Call it periodically (a service: every loop): a
  /// transfer whose last frame never arrives is otherwise noticed only when its source sends again.
  template <class OnDropped>
  std::size_t expire(std::uint64_t now_ns, OnDropped&& on_dropped) noexcept {
    if (partial_ == 0) return 0;
    return drop_if(DecodeError::kTransferTimeout, on_dropped, [&](const RxState& s) {
      return now_ns > s.start_ns && now_ns - s.start_ns > timeout_ns_;
    });
  }
  std::size_t expire(std::uint64_t now_ns) noexcept {
    return expire(now_ns, [](const DroppedTransfer&) {});
  }
  /// End of the input (a log ends, a service stops): drops every partial transfer as kIncomplete.
  template <class OnDropped>
  std::size_t flush(OnDropped&& on_dropped) noexcept {
    if (partial_ == 0) return 0;
    return drop_if(DecodeError::kIncomplete, on_dropped, [](const RxState&) { return true; });
  }
  /// Partial transfers being reassembled now.
  std::size_t partial_transfers() const noexcept { return partial_; }

  const DecoderCounters& counters() const noexcept { return counters_; }
  void reset_counters() noexcept { counters_ = {}; }

 private:
  static constexpr std::size_t kTypes = 3;
  static constexpr std::size_t kMaxBuffer = 2 + 35 + 7;  // CRC + largest payload + one frame slack

  struct RxState {
    std::uint64_t start_ns = 0;
    std::uint64_t last_ns = 0;
    std::uint16_t crc = 0;  ///< transmitted CRC
    std::uint8_t len = 0;   ///< bytes collected (CRC included)
    std::uint8_t transfer_id = 0;
    std::uint8_t frames = 0;
    std::uint8_t priority = 0;
    bool next_toggle = false;
    bool active = false;
    std::array<std::uint8_t, kMaxBuffer> buf{};
  };

  FeedResult fail(DecodeError e) noexcept;
  void count(DecodeError e) noexcept { fail(e); }
  /// Ends `s` (slot `index`) as dropped for `reason`: counted, described for the caller.
  DroppedTransfer drop(RxState& s, std::size_t index, DecodeError reason) noexcept;
  template <class OnDropped, class Pred>
  std::size_t drop_if(DecodeError reason, OnDropped& on_dropped, Pred pred) noexcept {
    std::size_t n = 0;
    for (std::size_t i = 0; i < states_.size() && partial_ > 0; ++i) {
      if (!states_[i].active || !pred(states_[i])) continue;
      on_dropped(drop(states_[i], i, reason));
      ++n;
    }
    return n;
  }
  bool finish(const DataTypeInfo& type, const std::uint8_t* payload, std::size_t len,
              Transfer& out) noexcept;

  std::uint64_t timeout_ns_;
  DecoderCounters counters_;
  std::array<RxState, (kMaxNodeId + 1) * kTypes> states_{};
  std::size_t partial_ = 0;  ///< states_ entries with active set
};

}  // namespace pendant::dronecan
