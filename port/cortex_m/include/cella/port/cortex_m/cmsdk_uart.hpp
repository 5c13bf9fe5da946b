// An Arm CMSDK APB UART (UART0 at 0x40004000 on the QEMU MPS2 boards) as a
// cella::port::SerialStream: polled, non-blocking, one byte of buffer each way. No heap.
#pragma once

#include <cstdint>

#include "cella/port/serial_stream.hpp"

namespace cella::port::cortex_m {

class CmsdkUart final : public SerialStream {
 public:
  static constexpr std::uintptr_t kUart0 = 0x40004000u;

  static constexpr std::uintptr_t kUart1 = 0x40005000u;

  explicit constexpr CmsdkUart(std::uintptr_t base = kUart0) : base_(base) {}

  /// Sets BAUDDIV = core_hz / baud (the CMSDK minimum is 16) and enables TX and RX. False,
  /// changing nothing, if the divider would be below 16. O(1).
  bool start(std::uint32_t core_hz, std::uint32_t baud);
  /// Writes bytes while the transmit buffer has room. Never blocks. O(bytes written).
  SerialIo write(const std::uint8_t* data, std::size_t n) override;
  /// Reads bytes while the receive buffer holds one. Never blocks. O(bytes read). An overrun
  /// reported by the UART counts in errors (and is cleared).
  SerialIo read(std::uint8_t* out, std::size_t capacity) override;
  /// O(1).
  SerialCounters counters() const override { return counters_; }

 private:
  std::uintptr_t base_;
  SerialCounters counters_{};
};

}  // namespace cella::port::cortex_m
