// Executes an undefined instruction: the UsageFault handler must report the fault registers
// and exit 99, so a crashed image can never pass for a passing one.
#include "board.hpp"

int main() {
  cella::board::uart_init();
  cella::board::uart_write("about to execute an undefined instruction\r\n");
  __asm volatile("udf #0");
  cella::board::uart_write("RESULT PASS\r\n");  // must not be reached
  return 0;
}
