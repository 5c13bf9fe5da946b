// The CMSDK UART0 as a SerialStream on the QEMU board: everything this image prints, the
// final RESULT line included, goes through CmsdkUart::write (partial writes retried), so the
// runner only sees "RESULT PASS" if the stream works. Also runs the sim CAN bus and serial
// link on the MCU (they must work without an OS or heap).
#include "board.hpp"
#include "cella/port/cortex_m/cmsdk_uart.hpp"
#include "cella/port/sim/sim_can_bus.hpp"
#include "cella/port/sim/sim_serial_link.hpp"
#include "cella/port/sim/virtual_clock.hpp"

namespace {

using cella::port::cortex_m::CmsdkUart;

CmsdkUart g_uart;
unsigned g_checks = 0;
unsigned g_failures = 0;

void put(const char* text) {
  std::size_t n = 0;
  while (text[n] != '\0') ++n;
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(text);
  std::size_t done = 0;
  while (done < n) done += g_uart.write(bytes + done, n - done).bytes;  // the UART buffers one byte
}

void put_u32(std::uint32_t v) {
  char buf[11];
  std::size_t i = sizeof buf - 1;
  buf[i] = '\0';
  do {
    buf[--i] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0u);
  put(buf + i);
}

void check(bool ok, const char* what) {
  ++g_checks;
  if (ok) return;
  ++g_failures;
  put("CHECK FAILED: ");
  put(what);
  put("\r\n");
}

}  // namespace

int main() {
  check(!g_uart.start(25000000u, 3000000u), "a divider below 16 is refused");
  check(g_uart.start(25000000u, 115200u), "115200 baud at 25 MHz");
  constexpr char kHello[] = "uart stream on " CELLA_MCU_NAME "\r\n";
  put(kHello);

  using namespace cella::port::sim;
  VirtualClock clock;
  static SimCanBus<3, 4> bus(clock, 5u);
  cella::port::CanFrame f;
  f.id = 0x123u;
  f.dlc = 2;
  f.data[0] = 0xAB;
  check(bus.node(0).send(f) == cella::port::CanResult::Ok, "sim CAN send");
  cella::port::CanFrame got;
  check(bus.node(2).receive(got) == cella::port::CanResult::Ok && got.id == 0x123u && got.data[0] == 0xAB,
        "sim CAN receive");
  static SimSerialLink<32> link(clock, 9u);
  const std::uint8_t msg[4] = {1, 2, 3, 4};
  check(link.a().write(msg, 4).bytes == 4u, "sim serial write");
  std::uint8_t out[8];
  check(link.b().read(out, 8).bytes == 4u && out[3] == 4u, "sim serial read");

  const auto c = g_uart.counters();
  put("uart: ");
  put_u32(static_cast<std::uint32_t>(c.bytes_written));
  put(" bytes written before this line\r\n");
  check(c.bytes_written == sizeof kHello - 1u, "counted exactly the bytes written");
  check(g_uart.read(out, 8).bytes == 0u, "nothing to read: returns at once");
  put("uart_stream: ");
  put_u32(g_checks);
  put(" checks, ");
  put_u32(g_failures);
  put(" failed\r\n");
  const bool pass = g_failures == 0u;
  put(pass ? "RESULT PASS\r\n" : "RESULT FAIL\r\n");
  return pass ? 0 : 1;
}
