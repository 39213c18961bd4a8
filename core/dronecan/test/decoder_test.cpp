// Decoder tests: round trips through the encoder (values chosen by the test, compared with the
// input), the spec example decoded, and every malformed-input counter driven by a hand-built frame.
#include <gtest/gtest.h>

#include <vector>

#include "pendant/dronecan/decoder.hpp"
#include "pendant/testing/allocation_guard.hpp"

namespace dc = pendant::dronecan;

namespace {

dc::CanFrame frame(std::uint32_t id, std::vector<std::uint8_t> bytes) {
  dc::CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i) f.data[i] = bytes[i];
  return f;
}

dc::RawCommand make_cmd(std::size_t n, int base) {
  dc::RawCommand c;
  c.count = static_cast<std::uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i)
    c.cmd[i] = static_cast<std::int16_t>(base + 37 * static_cast<int>(i));
  return c;
}

}  // namespace

TEST(Decoder, SpecExampleDecodes) {
  dc::Decoder dec;
  dc::Transfer t;
  const auto r =
      dec.feed(frame(0x1004060A, {0x00, 0x03, 0xa0, 0x3f, 0xf7, 0xc0, 0x20, 0xc0}), 1, t);
  ASSERT_EQ(r.outcome, dc::FeedResult::kComplete);
  EXPECT_EQ(t.kind, dc::MessageKind::kRawCommand);
  EXPECT_EQ(t.source_node, 10);
  EXPECT_EQ(t.priority, 16);
  EXPECT_EQ(t.transfer_id, 0);
  ASSERT_EQ(t.raw_command.count, 4);
  EXPECT_EQ(t.raw_command.cmd[0], 0);
  EXPECT_EQ(t.raw_command.cmd[1], 1000);
  EXPECT_EQ(t.raw_command.cmd[2], 8191);
  EXPECT_EQ(t.raw_command.cmd[3], -8192);
}

TEST(Decoder, RoundTripsEveryRawCommandLength) {
  dc::Decoder dec;
  std::uint64_t t_ns = 0;
  for (std::size_t n = 0; n <= 20; ++n) {
    const dc::RawCommand in = make_cmd(n, -3000);
    dc::FrameBatch batch;
    ASSERT_TRUE(dc::encode(in, {16, 10, static_cast<std::uint8_t>(n)}, batch));
    dc::Transfer t;
    for (std::size_t i = 0; i < batch.count; ++i) {
      const auto r = dec.feed(batch.frames[i], t_ns += 1000, t);
      ASSERT_EQ(r.outcome,
                i + 1 == batch.count ? dc::FeedResult::kComplete : dc::FeedResult::kIncomplete);
    }
    ASSERT_EQ(t.raw_command.count, n);
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(t.raw_command.cmd[i], in.cmd[i]);
    EXPECT_EQ(t.frame_count, batch.count);
  }
  EXPECT_EQ(dec.counters().transfers, 21u);
  EXPECT_EQ(dec.counters().malformed(), 0u);
}

TEST(Decoder, RoundTripsStatusAndNodeStatus) {
  dc::Decoder dec;
  dc::EscStatus st;
  st.error_count = 77;
  st.voltage_v = 15.5f;
  st.current_a = -1.25f;
  st.temperature_k = 310.0f;
  st.rpm = -131072;
  st.power_rating_pct = 127;
  st.esc_index = 31;
  dc::FrameBatch batch;
  ASSERT_TRUE(dc::encode(st, {16, 40, 1}, batch));
  dc::Transfer t;
  dc::FeedResult r;
  for (std::size_t i = 0; i < batch.count; ++i) r = dec.feed(batch.frames[i], 10, t);
  ASSERT_EQ(r.outcome, dc::FeedResult::kComplete);
  ASSERT_EQ(t.kind, dc::MessageKind::kEscStatus);
  EXPECT_EQ(t.esc_status.error_count, 77u);
  EXPECT_EQ(t.esc_status.voltage_v, 15.5f);
  EXPECT_EQ(t.esc_status.current_a, -1.25f);
  EXPECT_EQ(t.esc_status.temperature_k, 310.0f);
  EXPECT_EQ(t.esc_status.rpm, -131072);
  EXPECT_EQ(t.esc_status.power_rating_pct, 127);
  EXPECT_EQ(t.esc_status.esc_index, 31);

  dc::NodeStatus ns;
  ns.uptime_sec = 123456;
  ns.health = dc::NodeStatus::kCritical;
  ns.mode = dc::NodeStatus::kOffline;
  ns.sub_mode = 7;
  ns.vendor_specific_status_code = 0xFFFF;
  ASSERT_TRUE(dc::encode(ns, {16, 40, 2}, batch));
  ASSERT_EQ(dec.feed(batch.frames[0], 20, t).outcome, dc::FeedResult::kComplete);
  ASSERT_EQ(t.kind, dc::MessageKind::kNodeStatus);
  EXPECT_EQ(t.node_status.uptime_sec, 123456u);
  EXPECT_EQ(t.node_status.health, 3);
  EXPECT_EQ(t.node_status.mode, 7);
  EXPECT_EQ(t.node_status.sub_mode, 7);
  EXPECT_EQ(t.node_status.vendor_specific_status_code, 0xFFFF);
}

TEST(Decoder, InterleavedNodesReassembleSeparately) {
  dc::Decoder dec;
  dc::FrameBatch a, b;
  ASSERT_TRUE(dc::encode(make_cmd(8, 100), {16, 10, 3}, a));
  ASSERT_TRUE(dc::encode(make_cmd(8, 200), {16, 11, 3}, b));
  dc::Transfer t;
  int complete = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    for (const auto* batch : {&a, &b}) {
      if (dec.feed(batch->frames[i], 5, t).outcome == dc::FeedResult::kComplete) {
        ++complete;
        EXPECT_EQ(t.raw_command.cmd[0], t.source_node == 10 ? 100 : 200);
      }
    }
  }
  EXPECT_EQ(complete, 2);
  EXPECT_EQ(dec.counters().malformed(), 0u);
}

TEST(Decoder, CountsEveryMalformedKind) {
  dc::Decoder dec(1'000'000);  // 1 ms transfer timeout
  dc::Transfer t;
  const std::uint32_t raw_id = dc::make_message_id(16, 1030, 10);
  dc::FrameBatch six;
  ASSERT_TRUE(dc::encode(make_cmd(6, 10), {16, 10, 4}, six));  // 2 frames

  // empty frame
  EXPECT_EQ(dec.feed(frame(raw_id, {}), 0, t).error, dc::DecodeError::kEmptyFrame);
  // service frame (bit 7 set)
  EXPECT_EQ(dec.feed(frame(raw_id | 0x80, {0xC0}), 0, t).error, dc::DecodeError::kServiceFrame);
  // anonymous
  EXPECT_EQ(dec.feed(frame(dc::make_message_id(16, 1030, 0), {0xC0}), 0, t).error,
            dc::DecodeError::kAnonymous);
  // unknown type
  EXPECT_EQ(dec.feed(frame(dc::make_message_id(16, 1031, 10), {0xC0}), 0, t).error,
            dc::DecodeError::kUnknownType);
  // continuation without start
  EXPECT_EQ(dec.feed(six.frames[1], 0, t).error, dc::DecodeError::kMissingStart);
  // single frame with toggle set
  EXPECT_EQ(dec.feed(frame(raw_id, {0x00, 0xE0}), 0, t).error, dc::DecodeError::kBadToggle);
  // corrupted CRC
  dc::CanFrame bad = six.frames[0];
  bad.data[0] ^= 0x01;
  EXPECT_EQ(dec.feed(bad, 0, t).outcome, dc::FeedResult::kIncomplete);
  EXPECT_EQ(dec.feed(six.frames[1], 0, t).error, dc::DecodeError::kBadCrc);
  // corrupted payload byte: CRC catches it as well
  bad = six.frames[1];
  bad.data[2] ^= 0x40;
  dec.feed(six.frames[0], 0, t);
  EXPECT_EQ(dec.feed(bad, 0, t).error, dc::DecodeError::kBadCrc);
  // wrong length: NodeStatus must be 7 bytes; 1-byte RawCommand holds no whole int14
  EXPECT_EQ(dec.feed(frame(dc::make_message_id(16, 341, 10), {1, 2, 3, 0xC0}), 0, t).error,
            dc::DecodeError::kWrongLength);
  EXPECT_EQ(dec.feed(frame(raw_id, {0x55, 0xC0}), 0, t).error, dc::DecodeError::kWrongLength);
  // duplicated middle frame: bad toggle, and the transfer still completes
  dc::FrameBatch eight;
  ASSERT_TRUE(dc::encode(make_cmd(8, 10), {16, 10, 5}, eight));
  dec.feed(eight.frames[0], 0, t);
  dec.feed(eight.frames[1], 0, t);
  EXPECT_EQ(dec.feed(eight.frames[1], 0, t).error, dc::DecodeError::kBadToggle);
  EXPECT_EQ(dec.feed(eight.frames[2], 0, t).outcome, dc::FeedResult::kComplete);
  // interrupted: a new start before the end of the previous transfer
  dec.feed(eight.frames[0], 0, t);
  EXPECT_EQ(dec.feed(six.frames[0], 0, t).outcome, dc::FeedResult::kIncomplete);  // restarts
  EXPECT_EQ(dec.feed(six.frames[1], 0, t).outcome, dc::FeedResult::kComplete);
  // transfer timeout: the end frame comes 2 ms after the start
  dec.feed(six.frames[0], 10'000'000, t);
  EXPECT_EQ(dec.feed(six.frames[1], 12'000'000, t).error, dc::DecodeError::kMissingStart);

  const dc::DecoderCounters& c = dec.counters();
  EXPECT_EQ(c.empty_frame, 1u);
  EXPECT_EQ(c.service_frame, 1u);
  EXPECT_EQ(c.anonymous, 1u);
  EXPECT_EQ(c.unknown_type, 1u);
  EXPECT_EQ(c.missing_start, 2u);
  EXPECT_EQ(c.bad_toggle, 2u);
  EXPECT_EQ(c.bad_crc, 2u);
  EXPECT_EQ(c.wrong_length, 2u);
  EXPECT_EQ(c.interrupted, 1u);
  EXPECT_EQ(c.transfer_timeout, 1u);
  EXPECT_EQ(c.transfers, 2u);
}

TEST(Decoder, EncodeAndFeedDoNotAllocate) {
  dc::Decoder dec;
  dc::FrameBatch batch;
  dc::Transfer t;
  const dc::RawCommand cmd = make_cmd(8, 1);
  pendant::testing::AllocationGuard guard;
  for (std::uint8_t tid = 0; tid < 64; ++tid) {
    dc::encode(cmd, {16, 10, tid}, batch);
    for (std::size_t i = 0; i < batch.count; ++i) dec.feed(batch.frames[i], tid * 1000u, t);
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(dec.counters().transfers, 64u);
}

// Incomplete transfers (issue 21): each partial transfer the decoder gives up on is reported once,
// with its reason, source, transfer id and frame count, and counted like any malformed input.
TEST(Decoder, LastFrameNeverArrivesIsIncompleteAtTheEnd) {
  dc::Decoder dec;
  dc::Transfer t;
  dc::FrameBatch eight;  // 3 frames
  ASSERT_TRUE(dc::encode(make_cmd(8, 10), {16, 10, 7}, eight));
  EXPECT_EQ(dec.feed(eight.frames[0], 0, t).outcome, dc::FeedResult::kIncomplete);
  EXPECT_EQ(dec.feed(eight.frames[1], 0, t).outcome, dc::FeedResult::kIncomplete);
  EXPECT_EQ(dec.partial_transfers(), 1u);
  std::vector<dc::DroppedTransfer> dropped;
  EXPECT_EQ(dec.flush([&](const dc::DroppedTransfer& d) { dropped.push_back(d); }), 1u);
  ASSERT_EQ(dropped.size(), 1u);
  EXPECT_EQ(dropped[0].reason, dc::DecodeError::kIncomplete);
  EXPECT_EQ(dropped[0].kind, dc::MessageKind::kRawCommand);
  EXPECT_EQ(dropped[0].source_node, 10);
  EXPECT_EQ(dropped[0].transfer_id, 7);
  EXPECT_EQ(dropped[0].frames, 2);
  EXPECT_EQ(dec.counters().incomplete, 1u);
  EXPECT_EQ(dec.counters().malformed(), 1u);
  EXPECT_EQ(dec.partial_transfers(), 0u);
  EXPECT_EQ(dec.flush([](const dc::DroppedTransfer&) { FAIL() << "reported twice"; }), 0u);
  // The lone end frame that follows is a continuation without a start.
  EXPECT_EQ(dec.feed(eight.frames[2], 0, t).error, dc::DecodeError::kMissingStart);
}

TEST(Decoder, InterruptedTransferIsReportedWithTheFrameThatEndedIt) {
  dc::Decoder dec;
  dc::Transfer t;
  dc::FrameBatch eight, six, four;
  ASSERT_TRUE(dc::encode(make_cmd(8, 10), {16, 10, 3}, eight));
  ASSERT_TRUE(dc::encode(make_cmd(6, 20), {16, 10, 4}, six));
  ASSERT_TRUE(dc::encode(make_cmd(4, 30), {16, 10, 5}, four));  // single frame
  dec.feed(eight.frames[0], 0, t);
  // A new multi-frame start from the same node: the old one is dropped, the new one goes on.
  auto r = dec.feed(six.frames[0], 0, t);
  EXPECT_EQ(r.outcome, dc::FeedResult::kIncomplete);
  EXPECT_EQ(r.dropped.reason, dc::DecodeError::kInterrupted);
  EXPECT_EQ(r.dropped.transfer_id, 3);
  EXPECT_EQ(r.dropped.frames, 1);
  // A single-frame transfer interrupts the six-ESC one and is itself complete.
  r = dec.feed(four.frames[0], 0, t);
  EXPECT_EQ(r.outcome, dc::FeedResult::kComplete);
  EXPECT_EQ(t.raw_command.count, 4);
  EXPECT_EQ(r.dropped.reason, dc::DecodeError::kInterrupted);
  EXPECT_EQ(r.dropped.transfer_id, 4);
  // Another source's transfer interrupts nothing.
  dc::FrameBatch other;
  ASSERT_TRUE(dc::encode(make_cmd(8, 1), {16, 11, 3}, other));
  dec.feed(eight.frames[0], 0, t);
  EXPECT_EQ(dec.feed(other.frames[0], 0, t).dropped.reason, dc::DecodeError::kNone);
  EXPECT_EQ(dec.counters().interrupted, 2u);
  EXPECT_EQ(dec.counters().malformed(), 2u);
  EXPECT_EQ(dec.partial_transfers(), 2u);
}

TEST(Decoder, StalePartialTransferTimesOutWithoutAnotherFrame) {
  dc::Decoder dec(1'000'000);  // 1 ms
  dc::Transfer t;
  dc::FrameBatch eight;
  ASSERT_TRUE(dc::encode(make_cmd(8, 10), {16, 10, 9}, eight));
  dec.feed(eight.frames[0], 10'000'000, t);
  dec.feed(eight.frames[1], 10'500'000, t);
  std::vector<dc::DroppedTransfer> dropped;
  auto collect = [&](const dc::DroppedTransfer& d) { dropped.push_back(d); };
  EXPECT_EQ(dec.expire(11'000'000, collect), 0u);  // exactly the timeout: not yet
  EXPECT_EQ(dec.expire(11'000'001, collect), 1u);
  ASSERT_EQ(dropped.size(), 1u);
  EXPECT_EQ(dropped[0].reason, dc::DecodeError::kTransferTimeout);
  EXPECT_EQ(dropped[0].source_node, 10);
  EXPECT_EQ(dropped[0].transfer_id, 9);
  EXPECT_EQ(dropped[0].frames, 2);
  EXPECT_EQ(dropped[0].start_ns, 10'000'000u);
  EXPECT_EQ(dec.counters().transfer_timeout, 1u);
  EXPECT_EQ(dec.partial_transfers(), 0u);
  // The late end frame: a continuation without a start, not a second timeout.
  EXPECT_EQ(dec.feed(eight.frames[2], 11'100'000, t).error, dc::DecodeError::kMissingStart);
  EXPECT_EQ(dec.counters().transfer_timeout, 1u);
  // Without expire(), the late continuation itself reports the timed-out transfer.
  dec.feed(eight.frames[0], 20'000'000, t);
  const auto r = dec.feed(eight.frames[1], 22'000'000, t);
  EXPECT_EQ(r.error, dc::DecodeError::kMissingStart);
  EXPECT_EQ(r.dropped.reason, dc::DecodeError::kTransferTimeout);
  EXPECT_EQ(r.dropped.frames, 1);
  EXPECT_EQ(dec.counters().transfer_timeout, 2u);
}

TEST(Decoder, ExpireAndFlushDoNotAllocate) {
  dc::Decoder dec(1000);
  dc::Transfer t;
  dc::FrameBatch eight;
  ASSERT_TRUE(dc::encode(make_cmd(8, 10), {16, 10, 9}, eight));
  pendant::testing::AllocationGuard guard;
  std::size_t n = 0;
  for (std::uint8_t node = 1; node <= 127; ++node) {
    dc::CanFrame f = eight.frames[0];
    f.id = dc::make_message_id(16, 1030, node);
    dec.feed(f, 0, t);
  }
  n += dec.expire(5000);
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(n, 127u);
}
