/// @file
/// CanFrame: the platform-free CAN (and CAN FD) frame every CAN source hands to the core.
/// platform/can converts struct can_frame / canfd_frame into this; the candump reader parses
/// log lines into it. No socket types here.
#pragma once

#include <array>
#include <cstdint>

namespace berann {

struct CanFrame {
  std::uint32_t id = 0;  ///< 11-bit or 29-bit identifier, without flag bits
  std::uint8_t len = 0;  ///< payload bytes: 0..8 (classic), 0..64 (FD)
  bool extended = false;
  bool fd = false;
  bool rtr = false;           ///< remote transmission request (classic only)
  bool error = false;         ///< an error frame (id holds the error class bits)
  std::uint8_t fd_flags = 0;  ///< CAN FD flags nibble (BRS = 1, ESI = 2)
  std::array<std::uint8_t, 64> data{};
};

/// One lookup key for an identifier and its format (an 11-bit 0x123 and a 29-bit 0x123 are
/// different messages).
constexpr std::uint64_t can_id_key(std::uint32_t id, bool extended) {
  return (static_cast<std::uint64_t>(extended) << 32) | id;
}

}  // namespace berann
