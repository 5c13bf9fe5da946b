// A minimal test harness for bare-metal images: checks report on UART0, and the image's exit
// status (through semihosting) tells run-mcu whether the suite passed. No heap, no printf.
#pragma once

#include "board.hpp"

namespace cella::mcu_test {

struct Tally {
  unsigned checks = 0;
  unsigned failures = 0;
};

inline Tally& tally() {
  static Tally t;
  return t;
}

inline void check(bool ok, const char* expr, const char* file, int line) {
  ++tally().checks;
  if (ok) return;
  ++tally().failures;
  board::uart_write("CHECK FAILED: ");
  board::uart_write(expr);
  board::uart_write(" at ");
  board::uart_write(file);
  board::uart_write(":");
  board::uart_write_u32(static_cast<std::uint32_t>(line));
  board::uart_write("\r\n");
}

/// Prints the tally and "RESULT PASS" or "RESULT FAIL"; returns the exit status for main.
inline int finish(const char* suite) {
  board::uart_write(suite);
  board::uart_write(": ");
  board::uart_write_u32(tally().checks);
  board::uart_write(" checks, ");
  board::uart_write_u32(tally().failures);
  board::uart_write(" failed\r\n");
  const bool pass = tally().failures == 0 && tally().checks > 0;
  board::uart_write(pass ? "RESULT PASS\r\n" : "RESULT FAIL\r\n");
  return pass ? 0 : 1;
}

}  // namespace cella::mcu_test

#define MCU_CHECK(cond) ::cella::mcu_test::check((cond), #cond, __FILE__, __LINE__)
