#include "cella/drivers/crc16.hpp"

namespace cella::drivers {

std::uint16_t crc16_mcrf4xx(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  for (std::size_t i = 0; i < n; ++i) crc = crc16_mcrf4xx_step(crc, data[i]);
  return crc;
}

namespace {
std::uint16_t crc16_msb_first(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint16_t>(crc ^ (static_cast<unsigned>(data[i]) << 8));
    for (int b = 0; b < 8; ++b) {
      const unsigned c = crc;
      crc = static_cast<std::uint16_t>((c & 0x8000u) ? (c << 1) ^ 0x1021u : c << 1);
    }
  }
  return crc;
}
}  // namespace

std::uint16_t crc16_ccitt_false(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  return crc16_msb_first(data, n, crc);
}

std::uint16_t crc16_xmodem(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  return crc16_msb_first(data, n, crc);
}

}  // namespace cella::drivers
