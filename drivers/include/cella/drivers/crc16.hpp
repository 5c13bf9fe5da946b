// The three 16-bit CRCs the protocols use, all on polynomial 0x1021. One place for each.
#pragma once

#include <cstddef>
#include <cstdint>

namespace cella::drivers {

/// CRC-16/MCRF4XX (MAVLink's "X.25"): reflected 0x1021, init 0xFFFF, no xorout. One byte,
/// O(1), no tables (8-bit MCUs and Cortex-M alike).
constexpr std::uint16_t crc16_mcrf4xx_step(std::uint16_t crc, std::uint8_t byte) {
  std::uint8_t tmp = static_cast<std::uint8_t>(byte ^ static_cast<std::uint8_t>(crc & 0xFFu));
  tmp = static_cast<std::uint8_t>(tmp ^ static_cast<std::uint8_t>(tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (static_cast<std::uint16_t>(tmp) << 8) ^
                                    (static_cast<std::uint16_t>(tmp) << 3) ^ (tmp >> 4));
}

/// CRC-16/MCRF4XX over n bytes, continuing from `crc` (0xFFFF starts one). O(n).
std::uint16_t crc16_mcrf4xx(const std::uint8_t* data, std::size_t n, std::uint16_t crc = 0xFFFFu);

/// CRC-16/CCITT-FALSE (DroneCAN transfer CRC): 0x1021 MSB-first, init 0xFFFF. O(n).
std::uint16_t crc16_ccitt_false(const std::uint8_t* data, std::size_t n, std::uint16_t crc = 0xFFFFu);

/// CRC-16/XMODEM (VESC UART packets): 0x1021 MSB-first, init 0x0000. O(n).
std::uint16_t crc16_xmodem(const std::uint8_t* data, std::size_t n, std::uint16_t crc = 0x0000u);

}  // namespace cella::drivers
