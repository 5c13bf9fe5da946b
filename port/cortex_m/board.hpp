// Board support for the QEMU MPS2 Cortex-M boards: a text console on a CMSDK UART (UART0
// unless console_init() picks another; the UART itself is port/cortex_m's CmsdkUart),
// semihosting exit, fault reports. Every write is O(bytes written) busy-waiting on the UART;
// nothing allocates.
#pragma once

#include <cstddef>
#include <cstdint>

namespace cella::board {

/// Makes the CMSDK UART at `base` the console and enables it (BAUDDIV 16, TX and RX on; QEMU
/// drops characters while TX is disabled). Fault reports go to the console too. O(1).
void console_init(std::uintptr_t base);
/// console_init(UART0). O(1).
void uart_init();
/// Writes n bytes to the console, waiting while its TX buffer is full. O(n).
void uart_write(const char* data, std::size_t n);
/// Writes a NUL-terminated string. O(length).
void uart_write(const char* text);
/// Writes an unsigned decimal number. O(digits).
void uart_write_u32(std::uint32_t value);
/// Writes "0x" and eight hex digits. O(1).
void uart_write_hex(std::uint32_t value);
/// Ends the program through semihosting SYS_EXIT_EXTENDED: QEMU exits with `status`.
[[noreturn]] void exit(int status);

}  // namespace cella::board

extern "C" {
/// Called by the reset handler when main returns.
[[noreturn]] void cella_board_exit(int status);
/// Called by the fault handlers: prints CFSR/HFSR/MMFAR/BFAR and the stacked PC, exits 99.
[[noreturn]] void cella_board_fault(std::uint32_t* stacked, std::uint32_t exc_return, int kind);
}
