#include "pendant/dronecan/decoder.hpp"

#include <algorithm>
#include <span>

namespace pendant::dronecan {
namespace {

std::size_t type_slot(MessageKind kind) noexcept {
  switch (kind) {
    case MessageKind::kRawCommand:
      return 0;
    case MessageKind::kEscStatus:
      return 1;
    default:
      return 2;
  }
}

constexpr MessageKind kSlotKinds[] = {MessageKind::kRawCommand, MessageKind::kEscStatus,
                                      MessageKind::kNodeStatus};

}  // namespace

const char* to_string(DecodeError e) noexcept {
  switch (e) {
    case DecodeError::kNone:
      return "none";
    case DecodeError::kEmptyFrame:
      return "empty frame";
    case DecodeError::kServiceFrame:
      return "service frame";
    case DecodeError::kAnonymous:
      return "anonymous frame";
    case DecodeError::kUnknownType:
      return "unknown type";
    case DecodeError::kMissingStart:
      return "missing start";
    case DecodeError::kBadToggle:
      return "bad toggle";
    case DecodeError::kBadCrc:
      return "bad crc";
    case DecodeError::kWrongLength:
      return "wrong length";
    case DecodeError::kTransferTimeout:
      return "timed out transfer";
    case DecodeError::kInterrupted:
      return "interrupted transfer";
    case DecodeError::kIncomplete:
      return "incomplete transfer";
  }
  return "?";
}

FeedResult Decoder::fail(DecodeError e) noexcept {
  switch (e) {
    case DecodeError::kNone:
      break;
    case DecodeError::kEmptyFrame:
      ++counters_.empty_frame;
      break;
    case DecodeError::kServiceFrame:
      ++counters_.service_frame;
      break;
    case DecodeError::kAnonymous:
      ++counters_.anonymous;
      break;
    case DecodeError::kUnknownType:
      ++counters_.unknown_type;
      break;
    case DecodeError::kMissingStart:
      ++counters_.missing_start;
      break;
    case DecodeError::kBadToggle:
      ++counters_.bad_toggle;
      break;
    case DecodeError::kBadCrc:
      ++counters_.bad_crc;
      break;
    case DecodeError::kWrongLength:
      ++counters_.wrong_length;
      break;
    case DecodeError::kTransferTimeout:
      ++counters_.transfer_timeout;
      break;
    case DecodeError::kInterrupted:
      ++counters_.interrupted;
      break;
    case DecodeError::kIncomplete:
      ++counters_.incomplete;
      break;
  }
  return FeedResult{FeedResult::kMalformed, e, {}};
}

DroppedTransfer Decoder::drop(RxState& s, std::size_t index, DecodeError reason) noexcept {
  s.active = false;
  --partial_;
  count(reason);
  return DroppedTransfer{reason,
                         kSlotKinds[index % kTypes],
                         static_cast<std::uint8_t>(index / kTypes),
                         s.transfer_id,
                         s.frames,
                         s.start_ns};
}

bool Decoder::finish(const DataTypeInfo& type, const std::uint8_t* payload, std::size_t len,
                     Transfer& out) noexcept {
  const std::span<const std::uint8_t> p(payload, len);
  out.kind = type.kind;
  switch (type.kind) {
    case MessageKind::kRawCommand:
      return deserialize(p, out.raw_command);
    case MessageKind::kEscStatus:
      return deserialize(p, out.esc_status);
    case MessageKind::kNodeStatus:
      return deserialize(p, out.node_status);
    case MessageKind::kNone:
      break;
  }
  return false;
}

FeedResult Decoder::feed(const CanFrame& frame, std::uint64_t t_ns, Transfer& out) noexcept {
  ++counters_.frames;
  if (frame.len == 0 || frame.len > 8) return fail(DecodeError::kEmptyFrame);
  const ParsedId id = parse_id(frame.id & kExtendedIdMask);
  if (id.service) return fail(DecodeError::kServiceFrame);
  if (id.source_node == 0) return fail(DecodeError::kAnonymous);
  const DataTypeInfo* type = find_data_type(id.type_id);
  if (type == nullptr) return fail(DecodeError::kUnknownType);

  const TailByte tail = parse_tail(frame.data[frame.len - 1]);
  const std::size_t data_len = frame.len - 1u;
  const std::size_t index = id.source_node * kTypes + type_slot(type->kind);
  RxState& s = states_[index];
  // A result that also reports the partial transfer this frame ended (if any).
  DroppedTransfer dropped;
  auto with_dropped = [&dropped](FeedResult r) {
    r.dropped = dropped;
    return r;
  };

  if (tail.start && tail.end) {  // single-frame transfer: no CRC, toggle must be 0
    if (tail.toggle) return fail(DecodeError::kBadToggle);
    // A multi-frame transfer from this node was cut short.
    if (s.active) dropped = drop(s, index, DecodeError::kInterrupted);
    if (!finish(*type, frame.data, data_len, out)) {
      return with_dropped(fail(DecodeError::kWrongLength));
    }
    s.transfer_id = static_cast<std::uint8_t>((tail.transfer_id + 1) % kTransferIdModulo);
    s.last_ns = t_ns;
    out.priority = id.priority;
    out.source_node = id.source_node;
    out.transfer_id = tail.transfer_id;
    out.timestamp_ns = t_ns;
    out.frame_count = 1;
    ++counters_.transfers;
    return with_dropped(FeedResult{FeedResult::kComplete, DecodeError::kNone, {}});
  }

  if (tail.start) {
    // Start of a multi-frame transfer: the first frame must be full (CRC + 5 payload bytes).
    if (tail.toggle) return fail(DecodeError::kBadToggle);
    if (s.active) dropped = drop(s, index, DecodeError::kInterrupted);
    if (frame.len != 8) return with_dropped(fail(DecodeError::kWrongLength));
    s.active = true;
    ++partial_;
    s.start_ns = t_ns;
    s.last_ns = t_ns;
    s.transfer_id = tail.transfer_id;
    s.priority = id.priority;
    s.frames = 1;
    s.next_toggle = true;
    std::copy(frame.data, frame.data + data_len, s.buf.begin());
    s.len = static_cast<std::uint8_t>(data_len);
    s.crc = static_cast<std::uint16_t>(s.buf[0] | (s.buf[1] << 8));
    return with_dropped(FeedResult{FeedResult::kIncomplete, DecodeError::kNone, {}});
  }

  // Continuation or end frame.
  if (!s.active) return fail(DecodeError::kMissingStart);
  if (t_ns - s.start_ns > timeout_ns_) {
    dropped = drop(s, index, DecodeError::kTransferTimeout);
    return with_dropped(fail(DecodeError::kMissingStart));
  }
  if (tail.transfer_id != s.transfer_id) return fail(DecodeError::kMissingStart);
  if (tail.toggle != s.next_toggle) return fail(DecodeError::kBadToggle);  // e.g. a duplicate
  if ((!tail.end && frame.len != 8) || s.len + data_len > s.buf.size() ||
      s.len + data_len > type->max_payload_bytes + 2u) {
    s.active = false;
    --partial_;
    return fail(DecodeError::kWrongLength);
  }
  std::copy(frame.data, frame.data + data_len, s.buf.begin() + s.len);
  s.len = static_cast<std::uint8_t>(s.len + data_len);
  s.next_toggle = !s.next_toggle;
  s.last_ns = t_ns;
  ++s.frames;
  if (!tail.end) return FeedResult{FeedResult::kIncomplete, DecodeError::kNone, {}};

  s.active = false;
  --partial_;
  const std::span<const std::uint8_t> payload(s.buf.data() + 2, s.len - 2u);
  if (crc16_ccitt_false(type->crc_seed, payload) != s.crc) {
    return fail(DecodeError::kBadCrc);
  }
  if (!finish(*type, payload.data(), payload.size(), out)) return fail(DecodeError::kWrongLength);
  s.transfer_id = static_cast<std::uint8_t>((tail.transfer_id + 1) % kTransferIdModulo);
  out.priority = s.priority;
  out.source_node = id.source_node;
  out.transfer_id = tail.transfer_id;
  out.timestamp_ns = s.start_ns;
  out.frame_count = s.frames;
  ++counters_.transfers;
  return FeedResult{FeedResult::kComplete, DecodeError::kNone, {}};
}

}  // namespace pendant::dronecan
