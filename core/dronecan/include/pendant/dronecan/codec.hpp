// DroneCAN (UAVCAN v0) codec: message serialisation, 29-bit identifiers, tail bytes, multi-frame
// transfers with the transfer CRC. Written from the DroneCAN specification
// (dronecan.github.io/Specification: 3. DSDL bit layout, 4.1 CAN bus transport layer). Pure:
// no I/O, no exceptions, no heap.
//
// Data types used (id, signature, max bit length from the DSDL definitions; signatures are the
// CRC-64-WE of the normalised definitions as given by the DroneCAN DSDL tooling and published in
// dronecan/libcanard-generated headers):
//   uavcan.equipment.esc.RawCommand  1030  0x217F5C87D7EC951D  int14[<=20] cmd          (285 bits)
//   uavcan.equipment.esc.Status      1034  0xA9AF28AEA2FBB254  110 bits
//   uavcan.protocol.NodeStatus        341  0x0F0868D0C1A7C6F1  56 bits
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "pendant/dronecan/can_frame.hpp"

namespace pendant::dronecan {

// ---- transfer CRC (spec 4.1.1.4): CRC-16-CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection,
// no final xor), fed first with the 8 bytes of the data type signature, least significant byte
// first, then with the payload. Only multi-frame transfers carry it. ----
constexpr std::uint16_t crc16_ccitt_false(std::uint16_t crc,
                                          std::span<const std::uint8_t> bytes) noexcept {
  for (const std::uint8_t byte : bytes) {
    crc = static_cast<std::uint16_t>(crc ^ (static_cast<unsigned>(byte) << 8u));
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000u)
                ? static_cast<std::uint16_t>((static_cast<unsigned>(crc) << 1u) ^ 0x1021u)
                : static_cast<std::uint16_t>(static_cast<unsigned>(crc) << 1u);
    }
  }
  return crc;
}
constexpr std::uint16_t transfer_crc_seed(std::uint64_t signature) noexcept {
  std::array<std::uint8_t, 8> le{};
  for (std::size_t i = 0; i < le.size(); ++i) {
    le[i] = static_cast<std::uint8_t>(signature >> (8 * i));
  }
  return crc16_ccitt_false(0xFFFFu, le);
}

// ---- data types ----
enum class MessageKind : std::uint8_t { kNone = 0, kRawCommand, kEscStatus, kNodeStatus };

struct DataTypeInfo {
  MessageKind kind;
  std::uint16_t id;
  std::uint64_t signature;
  std::uint16_t max_payload_bytes;  ///< largest valid serialised payload
  std::uint16_t crc_seed;           ///< transfer_crc_seed(signature), precomputed
};

inline constexpr DataTypeInfo kRawCommandType{MessageKind::kRawCommand, 1030, 0x217F5C87D7EC951Dull,
                                              35,  // 20 x 14 bits, tail array optimisation
                                              transfer_crc_seed(0x217F5C87D7EC951Dull)};
inline constexpr DataTypeInfo kEscStatusType{MessageKind::kEscStatus, 1034, 0xA9AF28AEA2FBB254ull,
                                             14,  // 110 bits
                                             transfer_crc_seed(0xA9AF28AEA2FBB254ull)};
inline constexpr DataTypeInfo kNodeStatusType{MessageKind::kNodeStatus, 341, 0x0F0868D0C1A7C6F1ull,
                                              7,  // 56 bits
                                              transfer_crc_seed(0x0F0868D0C1A7C6F1ull)};

/// The data type for a message type id, or nullptr when this codec does not know it.
const DataTypeInfo* find_data_type(std::uint16_t type_id) noexcept;

inline constexpr std::size_t kMaxRawCommands = 20;
inline constexpr int kRawCommandMin = -8192;  ///< int14 range
inline constexpr int kRawCommandMax = 8191;

/// uavcan.equipment.esc.RawCommand: one int14 per ESC index, [-8192, 8191].
struct RawCommand {
  std::uint8_t count = 0;                           ///< number of ESCs, 0..20
  std::array<std::int16_t, kMaxRawCommands> cmd{};  ///< values outside int14 are saturated
};

/// uavcan.equipment.esc.Status.
struct EscStatus {
  std::uint32_t error_count = 0;
  float voltage_v = 0.0f;             ///< float16 on the wire
  float current_a = 0.0f;             ///< float16; negative when regenerating
  float temperature_k = 0.0f;         ///< float16
  std::int32_t rpm = 0;               ///< int18, saturated to [-131072, 131071]
  std::uint8_t power_rating_pct = 0;  ///< uint7, 0..127 (saturated)
  std::uint8_t esc_index = 0;         ///< uint5, 0..31
};

/// uavcan.protocol.NodeStatus.
struct NodeStatus {
  enum Health : std::uint8_t { kOk = 0, kWarning = 1, kError = 2, kCritical = 3 };
  enum Mode : std::uint8_t {
    kOperational = 0,
    kInitialization = 1,
    kMaintenance = 2,
    kSoftwareUpdate = 3,
    kOffline = 7
  };
  std::uint32_t uptime_sec = 0;
  std::uint8_t health = kOk;         ///< uint2
  std::uint8_t mode = kOperational;  ///< uint3
  std::uint8_t sub_mode = 0;         ///< uint3
  std::uint16_t vendor_specific_status_code = 0;
};

// ---- payload (de)serialisation; return bytes written, or 0 / false on invalid input ----
std::size_t serialize(const RawCommand& msg, std::span<std::uint8_t> out) noexcept;
std::size_t serialize(const EscStatus& msg, std::span<std::uint8_t> out) noexcept;
std::size_t serialize(const NodeStatus& msg, std::span<std::uint8_t> out) noexcept;
bool deserialize(std::span<const std::uint8_t> payload, RawCommand& out) noexcept;
bool deserialize(std::span<const std::uint8_t> payload, EscStatus& out) noexcept;
bool deserialize(std::span<const std::uint8_t> payload, NodeStatus& out) noexcept;

/// Largest finite IEEE 754 binary16 value and its encoding (0xFBFF for -65504).
inline constexpr float kFloat16Max = 65504.0f;
inline constexpr std::uint16_t kFloat16MaxBits = 0x7BFF;

/// float -> IEEE 754 binary16 with DSDL's saturated cast: round to nearest even, a finite value
/// beyond +-65504 saturates to +-65504 (0x7BFF / 0xFBFF); infinity and NaN stay infinity and NaN.
std::uint16_t float16_from_float(float value) noexcept;
/// IEEE 754 binary16 -> float (exact).
float float_from_float16(std::uint16_t half) noexcept;

// ---- identifiers and tail byte (spec 4.1.1) ----
inline constexpr std::uint8_t kPriorityHighest = 0;
inline constexpr std::uint8_t kPriorityLowest = 31;
inline constexpr std::uint8_t kMaxNodeId = 127;

/// Message frame id: priority (bits 28..24), message type id (23..8), service flag 0 (bit 7),
/// source node id (6..0).
constexpr std::uint32_t make_message_id(std::uint8_t priority, std::uint16_t type_id,
                                        std::uint8_t source_node) noexcept {
  return (std::uint32_t{priority} & 0x1Fu) << 24 | std::uint32_t{type_id} << 8 |
         (std::uint32_t{source_node} & 0x7Fu);
}

struct ParsedId {
  std::uint8_t priority;
  bool service;              ///< service request/response frame (not handled by this codec)
  std::uint16_t type_id;     ///< message type id (service frames: 8-bit service type id)
  std::uint8_t source_node;  ///< 0 = anonymous message
};
constexpr ParsedId parse_id(std::uint32_t id) noexcept {
  const bool service = (id >> 7) & 1u;
  return ParsedId{static_cast<std::uint8_t>((id >> 24) & 0x1Fu), service,
                  static_cast<std::uint16_t>(service ? (id >> 16) & 0xFFu : (id >> 8) & 0xFFFFu),
                  static_cast<std::uint8_t>(id & 0x7Fu)};
}

/// Tail byte: start of transfer (bit 7), end of transfer (6), toggle (5), transfer id (4..0).
struct TailByte {
  bool start;
  bool end;
  bool toggle;
  std::uint8_t transfer_id;
};
constexpr std::uint8_t make_tail(bool start, bool end, bool toggle, std::uint8_t tid) noexcept {
  return static_cast<std::uint8_t>((start ? 0x80 : 0) | (end ? 0x40 : 0) | (toggle ? 0x20 : 0) |
                                   (tid & 0x1F));
}
constexpr TailByte parse_tail(std::uint8_t b) noexcept {
  return TailByte{(b & 0x80) != 0, (b & 0x40) != 0, (b & 0x20) != 0,
                  static_cast<std::uint8_t>(b & 0x1F)};
}

inline constexpr std::uint8_t kTransferIdModulo = 32;

// ---- framing ----
/// Enough for the largest payload here: 35 + 2 CRC bytes at 7 per frame.
inline constexpr std::size_t kMaxFramesPerTransfer = 6;

struct TransferHeader {
  std::uint8_t priority = 16;
  std::uint8_t source_node = 0;
  std::uint8_t transfer_id = 0;  ///< taken modulo 32
};

struct FrameBatch {
  std::array<CanFrame, kMaxFramesPerTransfer> frames{};
  std::size_t count = 0;
  std::span<const CanFrame> view() const noexcept { return {frames.data(), count}; }
};

/// Splits a serialised payload into frames (single frame up to 7 bytes, else CRC + 7-byte chunks
/// with alternating toggle). Returns false (and an empty batch) if it does not fit.
bool frame_transfer(const DataTypeInfo& type, const TransferHeader& header,
                    std::span<const std::uint8_t> payload, FrameBatch& out) noexcept;

/// Serialise and frame one message. Return false on invalid input (count > 20, bad node id).
bool encode(const RawCommand& msg, const TransferHeader& header, FrameBatch& out) noexcept;
bool encode(const EscStatus& msg, const TransferHeader& header, FrameBatch& out) noexcept;
bool encode(const NodeStatus& msg, const TransferHeader& header, FrameBatch& out) noexcept;

}  // namespace pendant::dronecan
