// libFuzzer target for the DroneCAN decoder. The input is a sequence of frames:
//   [4 bytes id, little-endian][1 byte: len in low 4 bits (>8 means invalid), time step in high 4
//   bits (x 100 ms, so transfer timeouts are reached; a step of 8 or more also runs expire() before
//   the frame, as a service's loop does)][len data bytes]
// Properties checked besides "no crash / no UB": counters add up, every partial transfer the
// decoder gives up on (interrupted, timed out - expire() runs before each frame -, incomplete at
// the end: flush()) is reported exactly once, and every decoded RawCommand re-encodes to frames
// that decode to the same values.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "pendant/dronecan/codec.hpp"
#include "pendant/dronecan/decoder.hpp"

namespace dc = pendant::dronecan;

namespace {
void check(bool ok) {
  if (!ok) __builtin_trap();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  dc::Decoder decoder;  // fresh per input: deterministic
  std::uint64_t t_ns = 0;
  std::size_t pos = 0;
  std::uint64_t complete = 0, malformed = 0, frames = 0, dropped = 0;
  auto on_dropped = [&dropped](const dc::DroppedTransfer& d) {
    check(d.reason == dc::DecodeError::kTransferTimeout ||
          d.reason == dc::DecodeError::kIncomplete);
    check(d.frames >= 1 && d.source_node >= 1);
    ++dropped;
  };
  dc::Transfer t;
  while (pos + 5 <= size) {
    dc::CanFrame f;
    std::uint32_t id = 0;
    std::memcpy(&id, data + pos, 4);
    f.id = id & dc::kExtendedIdMask;
    const std::uint8_t meta = data[pos + 4];
    pos += 5;
    f.len = static_cast<std::uint8_t>(meta & 0x0F);
    t_ns += static_cast<std::uint64_t>(meta >> 4) * 100'000'000u;
    const std::size_t n = f.len > 8 ? 0 : f.len;
    if (pos + n > size) break;
    std::memcpy(f.data, data + pos, n);
    pos += n;
    ++frames;
    if (meta & 0x80) decoder.expire(t_ns, on_dropped);  // a service's loop between frames
    const dc::FeedResult r = decoder.feed(f, t_ns, t);
    if (r.outcome == dc::FeedResult::kMalformed) ++malformed;
    if (r.dropped.reason != dc::DecodeError::kNone) {
      check(r.dropped.reason == dc::DecodeError::kInterrupted ||
            r.dropped.reason == dc::DecodeError::kTransferTimeout);
      ++dropped;
    }
    if (r.outcome != dc::FeedResult::kComplete) continue;
    ++complete;
    if (t.kind == dc::MessageKind::kRawCommand) {
      check(t.raw_command.count <= dc::kMaxRawCommands);
      dc::FrameBatch batch;
      check(dc::encode(t.raw_command, {t.priority, t.source_node, t.transfer_id}, batch));
      dc::Decoder again;
      dc::Transfer back;
      dc::FeedResult last;
      for (const auto& g : batch.view()) last = again.feed(g, 0, back);
      check(last.outcome == dc::FeedResult::kComplete);
      check(back.raw_command.count == t.raw_command.count);
      for (std::size_t i = 0; i < t.raw_command.count; ++i)
        check(back.raw_command.cmd[i] == t.raw_command.cmd[i]);
    }
  }
  decoder.flush(on_dropped);
  check(decoder.partial_transfers() == 0);
  const dc::DecoderCounters& c = decoder.counters();
  check(c.interrupted + c.transfer_timeout + c.incomplete == dropped);
  check(c.frames == frames);
  check(c.transfers == complete);
  check(c.malformed() >= malformed);  // a frame can also count an interrupted/timed-out transfer
  return 0;
}
