// The CAN frame shared by the DroneCAN codec, the SocketCAN adapter and the simulated ESCs.
#pragma once

#include <cstdint>

namespace pendant::dronecan {

/// Classic CAN 2.0B data frame with a 29-bit extended identifier (DroneCAN uses only those).
/// `id` holds the 29 identifier bits only (no flag bits); `len` is the data length, 0..8.
struct CanFrame {
  std::uint32_t id = 0;
  std::uint8_t len = 0;
  std::uint8_t data[8] = {};
};

inline constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFFu;

}  // namespace pendant::dronecan
