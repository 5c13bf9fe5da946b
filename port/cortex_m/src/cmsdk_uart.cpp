#include "cella/port/cortex_m/cmsdk_uart.hpp"

namespace cella::port::cortex_m {
namespace {

constexpr std::uintptr_t kData = 0x00u;
constexpr std::uintptr_t kState = 0x04u;
constexpr std::uintptr_t kCtrl = 0x08u;
constexpr std::uintptr_t kBaudDiv = 0x10u;
constexpr std::uint32_t kStateTxFull = 1u << 0;
constexpr std::uint32_t kStateRxFull = 1u << 1;
constexpr std::uint32_t kStateOverruns = (1u << 2) | (1u << 3);
constexpr std::uint32_t kCtrlTxEnable = 1u << 0;
constexpr std::uint32_t kCtrlRxEnable = 1u << 1;

volatile std::uint32_t& reg(std::uintptr_t addr) {
  return *reinterpret_cast<volatile std::uint32_t*>(addr);
}

}  // namespace

bool CmsdkUart::start(std::uint32_t core_hz, std::uint32_t baud) {
  if (baud == 0u || core_hz / baud < 16u) return false;
  reg(base_ + kBaudDiv) = core_hz / baud;
  reg(base_ + kCtrl) = kCtrlTxEnable | kCtrlRxEnable;
  return true;
}

SerialIo CmsdkUart::write(const std::uint8_t* data, std::size_t n) {
  SerialIo io;
  while (io.bytes < n && (reg(base_ + kState) & kStateTxFull) == 0u) reg(base_ + kData) = data[io.bytes++];
  counters_.bytes_written += io.bytes;
  if (io.bytes < n) ++counters_.partial_writes;
  return io;
}

SerialIo CmsdkUart::read(std::uint8_t* out, std::size_t capacity) {
  SerialIo io;
  const std::uint32_t state = reg(base_ + kState);
  if ((state & kStateOverruns) != 0u) {
    ++counters_.errors;
    reg(base_ + kState) = state & kStateOverruns;  // write 1 to clear
  }
  while (io.bytes < capacity && (reg(base_ + kState) & kStateRxFull) != 0u)
    out[io.bytes++] = static_cast<std::uint8_t>(reg(base_ + kData) & 0xFFu);
  counters_.bytes_read += io.bytes;
  return io;
}

}  // namespace cella::port::cortex_m
