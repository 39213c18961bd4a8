// Codec tests against facts independent of the code: the published RawCommand frame, the
// CRC-16-CCITT-FALSE check value, the bit-layout rule of the DSDL specification (re-implemented
// here as a string of '0'/'1' characters), and IEEE 754 binary16 encodings.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "pendant/dronecan/codec.hpp"

namespace dc = pendant::dronecan;

namespace {

std::vector<std::uint8_t> bytes_of(const dc::CanFrame& f) {
  return {f.data, f.data + f.len};
}

// Spec bit layout, written independently: a scalar is cut into its little-endian bytes; each whole
// byte is appended MSB first; the last (bits % 8) bits are the low bits of the next byte, MSB
// first.
void append_field(std::string& bits, std::uint64_t value, unsigned width) {
  for (unsigned done = 0; done < width; done += 8) {
    const unsigned n = std::min(8u, width - done);
    const std::uint64_t chunk = (value >> done) & ((1u << n) - 1u);
    for (unsigned b = n; b-- > 0;) bits += ((chunk >> b) & 1u) ? '1' : '0';
  }
}
std::vector<std::uint8_t> pack(std::string bits) {
  while (bits.size() % 8) bits += '0';
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < bits.size(); i += 8) {
    out.push_back(static_cast<std::uint8_t>(std::stoul(bits.substr(i, 8), nullptr, 2)));
  }
  return out;
}
// Bitwise CRC-16-CCITT-FALSE, independent of the table-free loop in the codec only in spelling;
// anchored by the standard check value below.
std::uint16_t ref_crc(std::uint16_t crc, const std::vector<std::uint8_t>& data) {
  for (std::uint8_t byte : data) {
    for (int i = 7; i >= 0; --i) {
      const bool in = (byte >> i) & 1;
      const bool top = crc & 0x8000;
      crc = static_cast<std::uint16_t>(crc << 1);
      if (in != top) crc ^= 0x1021;
    }
  }
  return crc;
}

}  // namespace

TEST(DroneCanId, SpecExampleIdFields) {
  // Issue 5: RawCommand from node 10, priority 16 -> 0x1004060A.
  EXPECT_EQ(dc::make_message_id(16, 1030, 10), 0x1004060Au);
  const dc::ParsedId p = dc::parse_id(0x1004060Au);
  EXPECT_EQ(p.priority, 16);
  EXPECT_FALSE(p.service);
  EXPECT_EQ(p.type_id, 1030);
  EXPECT_EQ(p.source_node, 10);
}

TEST(DroneCanTail, BitsAsSpecified) {
  EXPECT_EQ(dc::make_tail(true, true, false, 0), 0xC0);
  EXPECT_EQ(dc::make_tail(true, false, false, 31), 0x9F);
  EXPECT_EQ(dc::make_tail(false, true, true, 5), 0x65);
  const dc::TailByte t = dc::parse_tail(0x65);
  EXPECT_FALSE(t.start);
  EXPECT_TRUE(t.end);
  EXPECT_TRUE(t.toggle);
  EXPECT_EQ(t.transfer_id, 5);
}

TEST(DroneCanCrc, CheckValueOfCrc16CcittFalse) {
  const std::string s = "123456789";
  const std::vector<std::uint8_t> v(s.begin(), s.end());
  EXPECT_EQ(dc::crc16_ccitt_false(0xFFFF, v), 0x29B1);  // catalogue check value
  EXPECT_EQ(ref_crc(0xFFFF, v), 0x29B1);
}

TEST(DroneCanCrc, SignatureSeedsMatchPublishedTable) {
  // Seeds (CRC of the 8 little-endian signature bytes) as listed in public DroneCAN firmware
  // tables of {signature, crc}: RawCommand -> 0xE4B8, esc.Status -> 0x1591.
  EXPECT_EQ(dc::transfer_crc_seed(dc::kRawCommandType.signature), 0xE4B8);
  EXPECT_EQ(dc::transfer_crc_seed(dc::kEscStatusType.signature), 0x1591);
  EXPECT_EQ(dc::kRawCommandType.crc_seed, 0xE4B8);
  EXPECT_EQ(dc::kEscStatusType.crc_seed, 0x1591);
}

TEST(DroneCanEncode, RawCommandSpecExampleExactFrame) {
  dc::RawCommand cmd;
  cmd.count = 4;
  cmd.cmd[0] = 0;
  cmd.cmd[1] = 1000;
  cmd.cmd[2] = 8191;
  cmd.cmd[3] = -8192;
  dc::FrameBatch batch;
  ASSERT_TRUE(dc::encode(cmd, {16, 10, 0}, batch));
  ASSERT_EQ(batch.count, 1u);
  EXPECT_EQ(batch.frames[0].id, 0x1004060Au);
  EXPECT_EQ(bytes_of(batch.frames[0]),
            (std::vector<std::uint8_t>{0x00, 0x03, 0xa0, 0x3f, 0xf7, 0xc0, 0x20, 0xc0}));
}

namespace {
// Expected frames of a RawCommand from the spec rules: payload by the bit rule, CRC seeded by the
// signature seed (0xE4B8, checked above), then CRC (LE) + payload in 7-byte chunks with tails.
std::vector<std::vector<std::uint8_t>> expected_rawcommand_frames(const std::vector<int>& values,
                                                                  std::uint8_t tid) {
  std::string bits;
  for (int v : values) append_field(bits, static_cast<std::uint64_t>(v) & 0x3FFF, 14);
  const std::vector<std::uint8_t> payload = pack(bits);
  std::vector<std::vector<std::uint8_t>> frames;
  if (payload.size() <= 7) {
    frames.push_back(payload);
    frames.back().push_back(static_cast<std::uint8_t>(0xC0 | tid));
    return frames;
  }
  const std::uint16_t crc = ref_crc(0xE4B8, payload);
  std::vector<std::uint8_t> stream{static_cast<std::uint8_t>(crc & 0xFF),
                                   static_cast<std::uint8_t>(crc >> 8)};
  stream.insert(stream.end(), payload.begin(), payload.end());
  bool toggle = false;
  for (std::size_t off = 0; off < stream.size(); off += 7) {
    const std::size_t n = std::min<std::size_t>(7, stream.size() - off);
    std::vector<std::uint8_t> f(stream.begin() + static_cast<long>(off),
                                stream.begin() + static_cast<long>(off + n));
    f.push_back(static_cast<std::uint8_t>(
        (off == 0 ? 0x80 : 0) | (off + n == stream.size() ? 0x40 : 0) | (toggle ? 0x20 : 0) | tid));
    frames.push_back(f);
    toggle = !toggle;
  }
  return frames;
}

void expect_rawcommand_frames(const std::vector<int>& values, std::size_t frame_count) {
  dc::RawCommand cmd;
  cmd.count = static_cast<std::uint8_t>(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) cmd.cmd[i] = static_cast<std::int16_t>(values[i]);
  dc::FrameBatch batch;
  ASSERT_TRUE(dc::encode(cmd, {16, 10, 7}, batch));
  const auto expected = expected_rawcommand_frames(values, 7);
  ASSERT_EQ(expected.size(), frame_count);
  ASSERT_EQ(batch.count, frame_count);
  for (std::size_t i = 0; i < frame_count; ++i) {
    EXPECT_EQ(batch.frames[i].id, 0x1004060Au);
    EXPECT_EQ(bytes_of(batch.frames[i]), expected[i]) << "frame " << i;
  }
}
}  // namespace

TEST(DroneCanEncode, RawCommandSixEscsIsTwoFrames) {
  // 6 x 14 = 84 bits -> 11 bytes + 2 CRC = 13 -> frames of 7 + 6 bytes.
  expect_rawcommand_frames({0, 1000, 8191, -8192, 4095, -1}, 2);
}

TEST(DroneCanEncode, RawCommandEightEscsIsThreeFrames) {
  // 8 x 14 = 112 bits -> 14 bytes + 2 CRC = 16 -> 7 + 7 + 2.
  expect_rawcommand_frames({8191, 1, 2, 3, 4096, 7000, -100, 0}, 3);
}

TEST(DroneCanEncode, RawCommandTwentyEscsIsSixFrames) {
  std::vector<int> v;
  for (int i = 0; i < 20; ++i) v.push_back(i * 400 - 4000);
  expect_rawcommand_frames(v, 6);  // 35 + 2 bytes
}

TEST(DroneCanEncode, RawCommandSaturatesOutOfRangeValues) {
  dc::RawCommand cmd;
  cmd.count = 2;
  cmd.cmd[0] = 12000;
  cmd.cmd[1] = -12000;
  dc::FrameBatch batch;
  ASSERT_TRUE(dc::encode(cmd, {16, 10, 0}, batch));
  dc::RawCommand back;
  ASSERT_TRUE(dc::deserialize(std::span<const std::uint8_t>(batch.frames[0].data, 4), back));
  EXPECT_EQ(back.cmd[0], 8191);
  EXPECT_EQ(back.cmd[1], -8192);
}

TEST(DroneCanEncode, RejectsInvalidHeaderOrCount) {
  dc::RawCommand cmd;
  cmd.count = 21;
  dc::FrameBatch batch;
  EXPECT_FALSE(dc::encode(cmd, {16, 10, 0}, batch));
  cmd.count = 1;
  EXPECT_FALSE(dc::encode(cmd, {16, 0, 0}, batch));    // anonymous source
  EXPECT_FALSE(dc::encode(cmd, {16, 128, 0}, batch));  // node id > 127
  EXPECT_FALSE(dc::encode(cmd, {32, 10, 0}, batch));   // priority > 31
  EXPECT_EQ(batch.count, 0u);
}

TEST(DroneCanEncode, EscStatusLayoutFromDsdl) {
  dc::EscStatus st;
  st.error_count = 0x01020304;
  st.voltage_v = 16.0f;       // binary16 0x4C00
  st.current_a = -2.0f;       // 0xC000
  st.temperature_k = 300.0f;  // 0x5CB0
  st.rpm = -5000;
  st.power_rating_pct = 50;
  st.esc_index = 3;
  std::string bits;
  append_field(bits, 0x01020304, 32);
  append_field(bits, 0x4C00, 16);
  append_field(bits, 0xC000, 16);
  append_field(bits, 0x5CB0, 16);
  append_field(bits, static_cast<std::uint64_t>(-5000) & 0x3FFFF, 18);
  append_field(bits, 50, 7);
  append_field(bits, 3, 5);
  ASSERT_EQ(bits.size(), 110u);
  const auto payload = pack(bits);
  ASSERT_EQ(payload.size(), 14u);

  dc::FrameBatch batch;
  ASSERT_TRUE(dc::encode(st, {20, 42, 3}, batch));
  ASSERT_EQ(batch.count, 3u);  // 14 + 2 CRC = 16 bytes
  EXPECT_EQ(batch.frames[0].id, dc::make_message_id(20, 1034, 42));
  const std::uint16_t crc = ref_crc(0x1591, payload);
  std::vector<std::uint8_t> stream{static_cast<std::uint8_t>(crc & 0xFF),
                                   static_cast<std::uint8_t>(crc >> 8)};
  stream.insert(stream.end(), payload.begin(), payload.end());
  std::vector<std::uint8_t> got;
  for (std::size_t i = 0; i < batch.count; ++i) {
    const auto& f = batch.frames[i];
    got.insert(got.end(), f.data, f.data + f.len - 1);
  }
  EXPECT_EQ(got, stream);
  EXPECT_EQ(batch.frames[0].data[7], 0x83);                        // start, toggle 0, tid 3
  EXPECT_EQ(batch.frames[1].data[7], 0x23);                        // toggle 1
  EXPECT_EQ(batch.frames[2].data[batch.frames[2].len - 1], 0x43);  // end, toggle 0
}

TEST(DroneCanEncode, NodeStatusIsSingleFrame) {
  dc::NodeStatus ns;
  ns.uptime_sec = 0x00010203;
  ns.health = dc::NodeStatus::kWarning;
  ns.mode = dc::NodeStatus::kMaintenance;
  ns.sub_mode = 5;
  ns.vendor_specific_status_code = 0xBEEF;
  std::string bits;
  append_field(bits, 0x00010203, 32);
  append_field(bits, 1, 2);
  append_field(bits, 2, 3);
  append_field(bits, 5, 3);
  append_field(bits, 0xBEEF, 16);
  auto expected = pack(bits);
  expected.push_back(0xC0 | 9);
  dc::FrameBatch batch;
  ASSERT_TRUE(dc::encode(ns, {24, 11, 9}, batch));
  ASSERT_EQ(batch.count, 1u);
  EXPECT_EQ(batch.frames[0].id, dc::make_message_id(24, 341, 11));
  EXPECT_EQ(bytes_of(batch.frames[0]), expected);
}

TEST(Float16, KnownEncodings) {
  EXPECT_EQ(dc::float16_from_float(1.0f), 0x3C00);
  EXPECT_EQ(dc::float16_from_float(-2.0f), 0xC000);
  EXPECT_EQ(dc::float16_from_float(65504.0f), 0x7BFF);          // largest finite
  EXPECT_EQ(dc::float16_from_float(6.103515625e-05f), 0x0400);  // smallest normal
  EXPECT_EQ(dc::float16_from_float(5.9604645e-08f), 0x0001);    // smallest subnormal
  EXPECT_EQ(dc::float16_from_float(0.0f), 0x0000);
  EXPECT_EQ(dc::float16_from_float(1.0009765625f), 0x3C01);
  EXPECT_EQ(dc::float_from_float16(0x3555), 0.333251953125f);
  EXPECT_EQ(dc::float_from_float16(0x0001), 5.9604644775390625e-08f);
  EXPECT_TRUE(std::isinf(dc::float_from_float16(0xFC00)));
  EXPECT_TRUE(std::isnan(dc::float_from_float16(0x7E00)));
  for (std::uint32_t h = 0; h < 0x10000; ++h) {  // every non-NaN half round-trips
    const auto half = static_cast<std::uint16_t>(h);
    if ((half & 0x7C00) == 0x7C00 && (half & 0x3FF)) continue;
    EXPECT_EQ(dc::float16_from_float(dc::float_from_float16(half)), half);
  }
}

// DSDL's saturated cast (the default cast mode; libuavcan's FloatSpec<16, CastModeSaturate> clamps
// finite values to +-65504 and leaves infinity and NaN alone): beyond the range is +-max, not inf.
TEST(Float16, SaturatedCastBeyondTheRange) {
  for (const float v :
       {65504.0f, 65519.0f, 65520.0f, 65536.0f, 1e6f, 3e38f, std::numeric_limits<float>::max()}) {
    EXPECT_EQ(dc::float16_from_float(v), 0x7BFF) << v;
    EXPECT_EQ(dc::float16_from_float(-v), 0xFBFF) << -v;
  }
  // 65520 is the IEEE midpoint between 65504 and 65536 (which would be infinity): still 65504.
  EXPECT_EQ(dc::float_from_float16(dc::float16_from_float(65520.0f)), 65504.0f);
  EXPECT_EQ(dc::float16_from_float(std::numeric_limits<float>::infinity()), 0x7C00);
  EXPECT_EQ(dc::float16_from_float(-std::numeric_limits<float>::infinity()), 0xFC00);
  const std::uint16_t nan = dc::float16_from_float(std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(nan & 0x7C00, 0x7C00);
  EXPECT_NE(nan & 0x03FF, 0);
  EXPECT_TRUE(std::isnan(dc::float_from_float16(nan)));
}

TEST(Float16, RoundToNearestEvenTies) {
  EXPECT_EQ(dc::float16_from_float(1.0f + 0x1p-11f), 0x3C00);      // 1 | 1+2^-10: even is 1
  EXPECT_EQ(dc::float16_from_float(1.0f + 3 * 0x1p-11f), 0x3C02);  // 1+2^-10 | 1+2^-9: even up
  EXPECT_EQ(dc::float16_from_float(2049.0f), 0x6800);              // 2048 | 2050: 2048
  EXPECT_EQ(dc::float16_from_float(2051.0f), 0x6802);              // 2050 | 2052: 2052
  EXPECT_EQ(dc::float16_from_float(65488.0f), 0x7BFE);             // 65472 | 65504: 65472
  EXPECT_EQ(dc::float16_from_float(-65488.0f), 0xFBFE);
  EXPECT_EQ(dc::float16_from_float(65489.0f), 0x7BFF);      // just above the tie
  EXPECT_EQ(dc::float16_from_float(0x1p-25f), 0x0000);      // 0 | smallest subnormal: 0
  EXPECT_EQ(dc::float16_from_float(3 * 0x1p-25f), 0x0002);  // subnormal 1 | 2: 2
  EXPECT_EQ(dc::float16_from_float(-3 * 0x1p-25f), 0x8002);
}

// Against a brute-force oracle: between every two adjacent finite halves a < b, the midpoint goes
// to the one with the even encoding, and the floats just below / above it to a / b.
TEST(Float16, EveryMidpointRoundsToNearestEven) {
  for (std::uint32_t h = 0; h < 0x7BFF; ++h) {
    const auto lo = static_cast<std::uint16_t>(h);
    const auto hi = static_cast<std::uint16_t>(h + 1);
    const float a = dc::float_from_float16(lo);
    const float b = dc::float_from_float16(hi);
    const float mid = a + (b - a) / 2;  // exact: a half's 11-bit significand plus one bit
    ASSERT_EQ(dc::float16_from_float(mid), (lo & 1u) ? hi : lo) << mid;
    ASSERT_EQ(dc::float16_from_float(std::nextafter(mid, 0.0f)), lo) << mid;
    ASSERT_EQ(dc::float16_from_float(std::nextafter(mid, b)), hi) << mid;
    ASSERT_EQ(dc::float16_from_float(-mid), ((lo & 1u) ? hi : lo) | 0x8000u) << -mid;
  }
  // Past the last half: everything finite saturates.
  for (float v = 65504.0f; v < 1e38f; v *= 1.5f) ASSERT_EQ(dc::float16_from_float(v), 0x7BFF) << v;
}

// The example: a Status with voltage 65536 carries 0x7BFF (bytes FF 7B), not 0x7C00.
TEST(Float16, StatusVoltageBeyondTheRangeOnTheWire) {
  dc::EscStatus st;
  st.voltage_v = 65536.0f;
  st.current_a = -1e6f;
  st.temperature_k = std::numeric_limits<float>::infinity();
  std::array<std::uint8_t, 14> out{};
  ASSERT_EQ(dc::serialize(st, out), 14u);
  EXPECT_EQ(out[4], 0xFF);  // voltage follows the 32-bit error_count, little-endian
  EXPECT_EQ(out[5], 0x7B);
  EXPECT_EQ(out[6], 0xFF);  // current -65504
  EXPECT_EQ(out[7], 0xFB);
  EXPECT_EQ(out[8], 0x00);  // temperature +inf stays inf
  EXPECT_EQ(out[9], 0x7C);
  dc::EscStatus back;
  ASSERT_TRUE(dc::deserialize(out, back));
  EXPECT_EQ(back.voltage_v, 65504.0f);
  EXPECT_EQ(back.current_a, -65504.0f);
  EXPECT_TRUE(std::isinf(back.temperature_k));
}
