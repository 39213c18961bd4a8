#include "pendant/dronecan/codec.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
#include <type_traits>

namespace pendant::dronecan {
namespace {

// DSDL bit layout (spec 3.x, "Bit and byte ordering"): fields are packed back to back, most
// significant bit of each byte first. A scalar wider than 8 bits is split into its little-endian
// bytes; every whole byte is written as is, and the remaining (bit_length % 8) bits are the low
// bits of the next byte. E.g. int14 1000 = 0x3E8 -> 8 bits 0xE8, then 6 bits 0b000011.
class BitWriter {
 public:
  explicit BitWriter(std::span<std::uint8_t> out) noexcept : out_(out) {
    std::fill(out_.begin(), out_.end(), std::uint8_t{0});
  }
  bool write(std::uint64_t value, unsigned bits) noexcept {
    if (bit_ + bits > out_.size() * 8) return false;
    for (unsigned done = 0; done < bits; done += 8) {
      const unsigned n = std::min(8u, bits - done);
      const auto chunk = static_cast<unsigned>((value >> done) & ((1u << n) - 1u));
      for (unsigned b = n; b-- > 0;) put_bit((chunk >> b) & 1u);
    }
    return true;
  }
  std::size_t bytes() const noexcept { return (bit_ + 7) / 8; }

 private:
  void put_bit(unsigned v) noexcept {
    if (v) out_[bit_ / 8] = static_cast<std::uint8_t>(out_[bit_ / 8] | (0x80u >> (bit_ % 8)));
    ++bit_;
  }
  std::span<std::uint8_t> out_;
  std::size_t bit_ = 0;
};

class BitReader {
 public:
  explicit BitReader(std::span<const std::uint8_t> in) noexcept : in_(in) {}
  std::size_t remaining() const noexcept { return in_.size() * 8 - bit_; }
  std::uint64_t read_unsigned(unsigned bits) noexcept {
    std::uint64_t value = 0;
    for (unsigned done = 0; done < bits; done += 8) {
      const unsigned n = std::min(8u, bits - done);
      std::uint64_t chunk = 0;
      for (unsigned b = 0; b < n; ++b) chunk = chunk << 1 | get_bit();
      value |= chunk << done;
    }
    return value;
  }
  std::int64_t read_signed(unsigned bits) noexcept {
    const std::uint64_t u = read_unsigned(bits);
    const std::uint64_t sign = std::uint64_t{1} << (bits - 1);
    return static_cast<std::int64_t>(u ^ sign) - static_cast<std::int64_t>(sign);
  }

 private:
  unsigned get_bit() noexcept {
    const unsigned v = (in_[bit_ / 8] >> (7 - bit_ % 8)) & 1u;
    ++bit_;
    return v;
  }
  std::span<const std::uint8_t> in_;
  std::size_t bit_ = 0;
};

std::uint64_t to_field(std::int64_t v, unsigned bits) noexcept {
  return static_cast<std::uint64_t>(v) & ((std::uint64_t{1} << bits) - 1u);
}

template <typename T>
T saturate(std::int64_t v, std::int64_t lo, std::int64_t hi) noexcept {
  return static_cast<T>(std::clamp(v, lo, hi));
}

constexpr unsigned kRawCommandBits = 14;
constexpr std::size_t kEscStatusBytes = 14;  // 110 bits
constexpr std::size_t kNodeStatusBytes = 7;  // 56 bits

}  // namespace

const DataTypeInfo* find_data_type(std::uint16_t type_id) noexcept {
  switch (type_id) {
    case kRawCommandType.id:
      return &kRawCommandType;
    case kEscStatusType.id:
      return &kEscStatusType;
    case kNodeStatusType.id:
      return &kNodeStatusType;
    default:
      return nullptr;
  }
}

// ---- float16 ----
std::uint16_t float16_from_float(float value) noexcept {
  const auto f = std::bit_cast<std::uint32_t>(value);
  const auto sign = static_cast<std::uint16_t>((f >> 16) & 0x8000u);
  const std::uint32_t exp = (f >> 23) & 0xFFu;
  std::uint32_t mant = f & 0x7FFFFFu;
  if (exp == 0xFF) {  // inf / NaN stay what they are (keep a quiet NaN)
    return static_cast<std::uint16_t>(sign | 0x7C00u | (mant ? 0x200u : 0u));
  }
  // DSDL's default cast mode is saturated (spec 3.x "Cast mode"; libuavcan's FloatSpec::saturate
  // applies it to finite values only): a finite value beyond the float16 range becomes +-65504.
  if ((f & 0x7FFFFFFFu) > std::bit_cast<std::uint32_t>(kFloat16Max)) {
    return static_cast<std::uint16_t>(sign | kFloat16MaxBits);
  }
  const int e = static_cast<int>(exp) - 127 + 15;
  if (e <= 0) {  // subnormal or zero
    if (e < -10) return sign;
    mant |= 0x800000u;
    const auto shift = static_cast<unsigned>(14 - e);
    std::uint32_t half = mant >> shift;
    const std::uint32_t rem = mant & ((1u << shift) - 1u);
    const std::uint32_t halfway = 1u << (shift - 1);
    if (rem > halfway || (rem == halfway && (half & 1u))) ++half;
    return static_cast<std::uint16_t>(sign | half);
  }
  std::uint32_t half = (static_cast<std::uint32_t>(e) << 10) | (mant >> 13);
  const std::uint32_t rem = mant & 0x1FFFu;
  // Round to nearest even; |value| <= 65504 here, so the carry never reaches the exponent 31.
  if (rem > 0x1000u || (rem == 0x1000u && (half & 1u))) ++half;
  return static_cast<std::uint16_t>(sign | half);
}

float float_from_float16(std::uint16_t h) noexcept {
  const std::uint32_t sign = (std::uint32_t{h} & 0x8000u) << 16;
  const std::uint32_t exp = (h >> 10) & 0x1Fu;
  std::uint32_t mant = h & 0x3FFu;
  std::uint32_t f;
  if (exp == 0) {
    if (mant == 0) {
      f = sign;
    } else {  // subnormal: normalise
      int e = -1;
      do {
        ++e;
        mant <<= 1;
      } while ((mant & 0x400u) == 0);
      f = sign | (static_cast<std::uint32_t>(127 - 15 - e) << 23) | ((mant & 0x3FFu) << 13);
    }
  } else if (exp == 31) {
    f = sign | 0x7F800000u | (mant << 13);
  } else {
    f = sign | ((exp + 127 - 15) << 23) | (mant << 13);
  }
  return std::bit_cast<float>(f);
}

// ---- serialisation ----
std::size_t serialize(const RawCommand& msg, std::span<std::uint8_t> out) noexcept {
  if (msg.count > kMaxRawCommands) return 0;
  BitWriter w(out);
  // Tail array optimisation (spec 3.x): the array is the last field of the top-level type, so no
  // length prefix; the receiver infers the count from the payload length.
  for (std::size_t i = 0; i < msg.count; ++i) {
    const auto v = saturate<std::int16_t>(msg.cmd[i], kRawCommandMin, kRawCommandMax);
    if (!w.write(to_field(v, kRawCommandBits), kRawCommandBits)) return 0;
  }
  return w.bytes();
}

bool deserialize(std::span<const std::uint8_t> payload, RawCommand& out) noexcept {
  if (payload.size() > kRawCommandType.max_payload_bytes) return false;
  const std::size_t bits = payload.size() * 8;
  const std::size_t n = bits / kRawCommandBits;
  // Only padding to the next byte may follow the last element.
  if (bits - n * kRawCommandBits >= 8) return false;
  BitReader r(payload);
  out.count = static_cast<std::uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.cmd[i] = static_cast<std::int16_t>(r.read_signed(kRawCommandBits));
  }
  return true;
}

std::size_t serialize(const EscStatus& msg, std::span<std::uint8_t> out) noexcept {
  BitWriter w(out);
  const bool ok = w.write(msg.error_count, 32) && w.write(float16_from_float(msg.voltage_v), 16) &&
                  w.write(float16_from_float(msg.current_a), 16) &&
                  w.write(float16_from_float(msg.temperature_k), 16) &&
                  w.write(to_field(saturate<std::int32_t>(msg.rpm, -131072, 131071), 18), 18) &&
                  w.write(std::min<unsigned>(msg.power_rating_pct, 127u), 7) &&
                  w.write(std::min<unsigned>(msg.esc_index, 31u), 5);
  return ok ? w.bytes() : 0;
}

bool deserialize(std::span<const std::uint8_t> payload, EscStatus& out) noexcept {
  if (payload.size() != kEscStatusBytes) return false;
  BitReader r(payload);
  out.error_count = static_cast<std::uint32_t>(r.read_unsigned(32));
  out.voltage_v = float_from_float16(static_cast<std::uint16_t>(r.read_unsigned(16)));
  out.current_a = float_from_float16(static_cast<std::uint16_t>(r.read_unsigned(16)));
  out.temperature_k = float_from_float16(static_cast<std::uint16_t>(r.read_unsigned(16)));
  out.rpm = static_cast<std::int32_t>(r.read_signed(18));
  out.power_rating_pct = static_cast<std::uint8_t>(r.read_unsigned(7));
  out.esc_index = static_cast<std::uint8_t>(r.read_unsigned(5));
  return true;
}

std::size_t serialize(const NodeStatus& msg, std::span<std::uint8_t> out) noexcept {
  BitWriter w(out);
  const bool ok = w.write(msg.uptime_sec, 32) && w.write(msg.health & 0x3u, 2) &&
                  w.write(msg.mode & 0x7u, 3) && w.write(msg.sub_mode & 0x7u, 3) &&
                  w.write(msg.vendor_specific_status_code, 16);
  return ok ? w.bytes() : 0;
}

bool deserialize(std::span<const std::uint8_t> payload, NodeStatus& out) noexcept {
  if (payload.size() != kNodeStatusBytes) return false;
  BitReader r(payload);
  out.uptime_sec = static_cast<std::uint32_t>(r.read_unsigned(32));
  out.health = static_cast<std::uint8_t>(r.read_unsigned(2));
  out.mode = static_cast<std::uint8_t>(r.read_unsigned(3));
  out.sub_mode = static_cast<std::uint8_t>(r.read_unsigned(3));
  out.vendor_specific_status_code = static_cast<std::uint16_t>(r.read_unsigned(16));
  return true;
}

// ---- framing ----
bool frame_transfer(const DataTypeInfo& type, const TransferHeader& header,
                    std::span<const std::uint8_t> payload, FrameBatch& out) noexcept {
  out.count = 0;
  if (header.source_node == 0 || header.source_node > kMaxNodeId ||
      header.priority > kPriorityLowest || payload.size() > type.max_payload_bytes) {
    return false;
  }
  const std::uint32_t id = make_message_id(header.priority, type.id, header.source_node);
  const std::uint8_t tid = header.transfer_id % kTransferIdModulo;
  if (payload.size() <= 7) {
    CanFrame& f = out.frames[0];
    f.id = id;
    std::copy(payload.begin(), payload.end(), f.data);
    f.data[payload.size()] = make_tail(true, true, false, tid);
    f.len = static_cast<std::uint8_t>(payload.size() + 1);
    out.count = 1;
    return true;
  }
  // Multi-frame: the CRC (little-endian) precedes the payload in the first frame.
  const std::uint16_t crc = crc16_ccitt_false(type.crc_seed, payload);
  std::array<std::uint8_t, 2 + 64> buffer{};
  buffer[0] = static_cast<std::uint8_t>(crc & 0xFFu);
  buffer[1] = static_cast<std::uint8_t>(crc >> 8);
  std::copy(payload.begin(), payload.end(), buffer.begin() + 2);
  const std::size_t total = payload.size() + 2;
  bool toggle = false;
  for (std::size_t offset = 0; offset < total; offset += 7) {
    const std::size_t n = std::min<std::size_t>(7, total - offset);
    CanFrame& f = out.frames[out.count++];
    f.id = id;
    std::memcpy(f.data, buffer.data() + offset, n);
    f.data[n] = make_tail(offset == 0, offset + n == total, toggle, tid);
    f.len = static_cast<std::uint8_t>(n + 1);
    toggle = !toggle;
  }
  return true;
}

namespace {
template <typename Msg>
bool encode_message(const Msg& msg, const DataTypeInfo& type, const TransferHeader& header,
                    FrameBatch& out) noexcept {
  std::array<std::uint8_t, 64> payload{};
  const std::size_t n =
      serialize(msg, std::span<std::uint8_t>(payload.data(), type.max_payload_bytes));
  const bool empty_ok = std::is_same_v<Msg, RawCommand>;  // zero ESCs is a valid (empty) command
  if (n == 0 && !empty_ok) {
    out.count = 0;
    return false;
  }
  if constexpr (std::is_same_v<Msg, RawCommand>) {
    if (msg.count > kMaxRawCommands) {
      out.count = 0;
      return false;
    }
  }
  return frame_transfer(type, header, std::span<const std::uint8_t>(payload.data(), n), out);
}
}  // namespace

bool encode(const RawCommand& msg, const TransferHeader& header, FrameBatch& out) noexcept {
  return encode_message(msg, kRawCommandType, header, out);
}
bool encode(const EscStatus& msg, const TransferHeader& header, FrameBatch& out) noexcept {
  return encode_message(msg, kEscStatusType, header, out);
}
bool encode(const NodeStatus& msg, const TransferHeader& header, FrameBatch& out) noexcept {
  return encode_message(msg, kNodeStatusType, header, out);
}

}  // namespace pendant::dronecan
