// Runs inside the emulated Debian kernel (run-vm boots it), as /init's test program, with
// vcan0 up and `candump -D -L vcan0` logging in the background. Drives our SocketCan against
// the real kernel and can-utils' cansend as the independent peer:
//   1. frames our driver sends (standard, extended, empty); run-vm checks candump's log;
//   2. frames cansend sends arrive with the right id, format, length and data; a receive
//      filter passes only what it should;
//   3. error frames (bus-off, error-passive, restarted) move the error state;
//   4. vcan0 down: reported as Down on receive and send; up again: the driver re-opens and
//      traffic flows both ways; a socket that slept through the outage recovers too;
//   5. vcan0 deleted and re-created (new ifindex): the driver re-opens on the new interface.
// Prints "PROBE PASS" and exits 0, or "CHECK FAILED ..." lines, "PROBE FAIL" and exits 1.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>

#include "cella/port/linux/socket_can.hpp"

namespace {

using cella::port::CanFilter;
using cella::port::CanFrame;
using cella::port::CanResult;
using cella::port::CanState;
using cella::port::linux_port::CanOpenError;
using cella::port::linux_port::SocketCan;

int g_checks = 0;
int g_failures = 0;

#define CHECK(cond)                                                 \
  do {                                                              \
    ++g_checks;                                                     \
    if (!(cond)) {                                                  \
      ++g_failures;                                                 \
      std::printf("CHECK FAILED: %s (line %d)\n", #cond, __LINE__); \
    }                                                               \
  } while (0)

void sh(const char* command) {
  const int rc = std::system(command);
  if (rc != 0) std::printf("command failed (%d): %s\n", rc, command);
}

CanFrame frame(std::uint32_t id, bool extended, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  for (std::uint8_t b : bytes) f.data[f.dlc++] = b;
  return f;
}

// Polls receive() for up to 2 s; returns the last result.
CanResult wait_receive(SocketCan& bus, CanFrame& out) {
  CanResult r = CanResult::WouldBlock;
  for (int i = 0; i < 2000; ++i) {
    r = bus.receive(out);
    if (r != CanResult::WouldBlock) return r;
    usleep(1000);
  }
  return r;
}

bool same(const CanFrame& got, const CanFrame& want) {
  const bool ok = got.id == want.id && got.extended == want.extended && got.dlc == want.dlc &&
                  std::memcmp(got.data, want.data, want.dlc) == 0;
  if (!ok) {
    std::printf("  got %s id %x dlc %u, want %s id %x dlc %u\n", got.extended ? "ext" : "std", got.id,
                got.dlc, want.extended ? "ext" : "std", want.id, want.dlc);
  }
  return ok;
}

void expect_frame(SocketCan& bus, const CanFrame& want) {
  CanFrame got;
  const CanResult r = wait_receive(bus, got);
  CHECK(r == CanResult::Ok);
  if (r == CanResult::Ok) CHECK(same(got, want));
}

// Drains every error frame waiting (receive() handles them on the way).
void settle(SocketCan& bus) {
  CanFrame got;
  for (int i = 0; i < 50; ++i) {
    if (bus.receive(got) == CanResult::Ok) std::printf("  unexpected frame %x\n", got.id);
    usleep(1000);
  }
}

}  // namespace

int main() {
  std::setvbuf(stdout, nullptr, _IONBF, 0);
  SocketCan a, b;
  CHECK(a.open("vcan0") == CanOpenError::None);
  CHECK(a.state() == CanState::ErrorActive);
  CHECK(a.open("nosuchcan0") == CanOpenError::NoSuchDevice);
  CHECK(!a.is_open());
  CHECK(a.send(frame(0x1u, false, {})) == CanResult::Down);  // nothing open, nothing re-opened
  CHECK(a.open("vcan0") == CanOpenError::None);
  CanFilter only_456;
  only_456.id = 0x456u;
  only_456.mask = 0x7FFu;
  only_456.extended = false;
  only_456.any_format = false;
  CHECK(b.open("vcan0", &only_456, 1) == CanOpenError::None);

  std::printf("1. our frames onto the bus\n");
  CHECK(a.send(frame(0x123u, false, {0xDE, 0xAD, 0xBE, 0xEF})) == CanResult::Ok);
  CHECK(a.send(frame(0x1ABCDEF0u, true, {1, 2, 3, 4, 5, 6, 7, 8})) == CanResult::Ok);
  CHECK(a.send(frame(0x7FFu, false, {})) == CanResult::Ok);
  CHECK(a.send(frame(0x1u, true, {0x11})) == CanResult::Ok);
  CHECK(a.send(frame(0x800u, false, {1})) == CanResult::InvalidFrame);  // never reaches the bus
  CHECK(a.counters().sent == 4u);

  std::printf("2. cansend's frames into our driver\n");
  sh("cansend vcan0 456#0011223344");
  sh("cansend vcan0 457#01");
  sh("cansend vcan0 12345678#AABBCCDDEEFF0011");
  sh("cansend vcan0 00000456#99");
  sh("cansend vcan0 456#");
  expect_frame(a, frame(0x456u, false, {0x00, 0x11, 0x22, 0x33, 0x44}));
  expect_frame(a, frame(0x457u, false, {0x01}));
  expect_frame(a, frame(0x12345678u, true, {0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF, 0x00, 0x11}));
  expect_frame(a, frame(0x456u, true, {0x99}));
  expect_frame(a, frame(0x456u, false, {}));
  CanFrame got;
  CHECK(a.receive(got) == CanResult::WouldBlock);  // not its own frames
  // The filtered socket: only standard 0x456, none of a's frames, not the extended 0x456.
  expect_frame(b, frame(0x456u, false, {0x00, 0x11, 0x22, 0x33, 0x44}));
  expect_frame(b, frame(0x456u, false, {}));
  CHECK(b.receive(got) == CanResult::WouldBlock);
  CHECK(a.counters().received == 5u);
  CHECK(b.counters().received == 2u);

  std::printf("3. error frames\n");
  sh("cansend vcan0 20000004#0010000000000000");  // controller: RX error-passive
  settle(a);
  CHECK(a.state() == CanState::ErrorPassive);
  sh("cansend vcan0 20000040#0000000000000000");  // bus-off
  settle(a);
  CHECK(a.state() == CanState::BusOff);
  CHECK(a.send(frame(0x100u, false, {1})) == CanResult::BusOff);
  sh("cansend vcan0 20000100#0000000000000000");  // controller restarted
  settle(a);
  CHECK(a.state() == CanState::ErrorActive);
  CHECK(a.link_stats().bus_offs == 1u);
  CHECK(a.link_stats().restarts == 1u);
  CHECK(a.link_stats().error_frames == 3u);
  CHECK(a.counters().errors == 3u);
  CHECK(b.state() == CanState::ErrorActive);  // error frames go to every socket, b saw them too
  settle(b);

  std::printf("4. vcan0 down and up\n");
  sh("ip link set vcan0 down");
  CHECK(a.receive(got) == CanResult::Down);
  CHECK(a.state() == CanState::Down);
  CHECK(a.send(frame(0x200u, false, {2})) == CanResult::Down);
  CHECK(a.link_stats().downs == 1u);
  sh("ip link set vcan0 up");
  CHECK(a.receive(got) == CanResult::WouldBlock);  // re-opened, nothing waiting
  CHECK(a.state() == CanState::ErrorActive);
  CHECK(a.link_stats().reopens == 1u);
  CHECK(a.send(frame(0x321u, false, {0xCA, 0xFE})) == CanResult::Ok);
  sh("cansend vcan0 654#0102");
  expect_frame(a, frame(0x654u, false, {0x01, 0x02}));
  // b slept through the outage: its next call reports it, the one after recovers.
  CHECK(b.receive(got) == CanResult::Down);
  CHECK(b.receive(got) == CanResult::WouldBlock);
  CHECK(b.link_stats().reopens == 1u);
  sh("cansend vcan0 456#77");
  expect_frame(b, frame(0x456u, false, {0x77}));

  std::printf("5. vcan0 deleted and re-created\n");
  sh("ip link del vcan0");
  CHECK(a.receive(got) == CanResult::Down);
  CHECK(a.receive(got) == CanResult::Down);  // still gone
  sh("ip link add dev vcan0 type vcan && ip link set up vcan0");
  CHECK(a.receive(got) == CanResult::WouldBlock);
  CHECK(a.state() == CanState::ErrorActive);
  CHECK(a.link_stats().reopens == 2u);
  sh("cansend vcan0 0AB#0A0B");
  expect_frame(a, frame(0x0ABu, false, {0x0A, 0x0B}));

  std::printf("probe: %d checks, %d failed\n", g_checks, g_failures);
  std::printf(g_failures == 0 ? "PROBE PASS\n" : "PROBE FAIL\n");
  return g_failures == 0 ? 0 : 1;
}
