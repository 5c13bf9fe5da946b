#include "board.hpp"

#include "cella/port/cortex_m/cmsdk_uart.hpp"
#include "cella/port/cortex_m/systick_clock.hpp"

namespace {

using cella::port::cortex_m::CmsdkUart;
using cella::port::cortex_m::SysTickClock;

constexpr std::uintptr_t kScb = 0xE000ED00u;

volatile std::uint32_t& reg(std::uintptr_t addr) {
  return *reinterpret_cast<volatile std::uint32_t*>(addr);
}

CmsdkUart g_console;  // constant-initialised: usable by a fault before any constructor ran

void start_console() {
  (void)g_console.start(SysTickClock::kMps2CoreHz, SysTickClock::kMps2CoreHz / 16u);  // BAUDDIV 16
}

// Semihosting call: operation in r0, argument in r1; QEMU traps `bkpt 0xab`.
std::uint32_t semihost(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

namespace cella::board {

void console_init(std::uintptr_t base) {
  g_console = CmsdkUart(base);
  start_console();
}

void uart_init() {
  console_init(CmsdkUart::kUart0);
}

void uart_write(const char* data, std::size_t n) {
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(data);
  std::size_t done = 0;
  while (done < n) done += g_console.write(bytes + done, n - done).bytes;  // the UART holds one byte
}

void uart_write(const char* text) {
  std::size_t n = 0;
  while (text[n] != '\0') ++n;
  uart_write(text, n);
}

void uart_write_u32(std::uint32_t value) {
  char buf[10];
  std::size_t n = 0;
  do {
    buf[n++] = static_cast<char>('0' + value % 10u);
    value /= 10u;
  } while (value != 0u);
  char out[10];
  for (std::size_t i = 0; i < n; ++i) out[i] = buf[n - 1u - i];
  uart_write(out, n);
}

void uart_write_hex(std::uint32_t value) {
  char out[10] = {'0', 'x'};
  for (int i = 0; i < 8; ++i) {
    const std::uint32_t nib = (value >> (28 - 4 * i)) & 0xFu;
    out[2 + i] = static_cast<char>(nib < 10u ? '0' + nib : 'a' + (nib - 10u));
  }
  uart_write(out, sizeof out);
}

void exit(int status) {
  // SYS_EXIT_EXTENDED (0x20) with {ADP_Stopped_ApplicationExit, code}: QEMU exits with code.
  const std::uint32_t block[2] = {0x20026u, static_cast<std::uint32_t>(status)};
  semihost(0x20u, block);
  for (;;) {
  }
}

}  // namespace cella::board

extern "C" void cella_board_exit(int status) {
  cella::board::exit(status);
}

extern "C" void cella_board_fault(std::uint32_t* stacked, std::uint32_t exc_return, int kind) {
  using namespace cella::board;
  static const char* const kNames[] = {"HardFault", "MemManage", "BusFault", "UsageFault", "unexpected IRQ"};
  start_console();
  uart_write("\r\nFAULT ");
  uart_write(kNames[kind >= 0 && kind <= 4 ? kind : 4]);
  uart_write(" CFSR=");
  uart_write_hex(reg(kScb + 0x28u));
  uart_write(" HFSR=");
  uart_write_hex(reg(kScb + 0x2Cu));
  uart_write(" MMFAR=");
  uart_write_hex(reg(kScb + 0x34u));
  uart_write(" BFAR=");
  uart_write_hex(reg(kScb + 0x38u));
  if (stacked != nullptr) {
    uart_write(" PC=");
    uart_write_hex(stacked[6]);
    uart_write(" LR=");
    uart_write_hex(stacked[5]);
  }
  uart_write(" EXC_RETURN=");
  uart_write_hex(exc_return);
  uart_write("\r\nRESULT FAULT\r\n");
  cella::board::exit(99);
}

// Pure virtual calls cannot happen in correct code; if one does, report it as a fault.
extern "C" void __cxa_pure_virtual() {
  cella_board_fault(nullptr, 0u, 4);
}
