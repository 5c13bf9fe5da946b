// The firmware's built-in scenario (cella/firmware/wall_flight.hpp) as a Linux program, for the
// host and the TX2 (under qemu-aarch64): writes the same binary MAVLink stream the firmware
// sends on UART0 to a file and the same SUMMARY line the firmware prints on UART1 to stdout,
// so tests/firmware/firmware_check judges every target with one decoder.
//   firmware_scenario STREAM.bin
#include <cstdio>

#include "cella/firmware/setpoint_stream.hpp"
#include "cella/firmware/wall_flight.hpp"

namespace {
cella::firmware::WallFlight g_flight;  // ~70 KB: static, as on the MCU
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: firmware_scenario STREAM.bin\n");
    return 2;
  }
  std::FILE* out = std::fopen(argv[1], "wb");
  if (out == nullptr) {
    std::perror(argv[1]);
    return 2;
  }
  cella::firmware::SetpointStream stream;
  std::uint8_t frame[cella::firmware::SetpointStream::kMaxFrame];
  std::fwrite(frame, 1, stream.encode_heartbeat(frame, sizeof frame), out);
  if (!g_flight.begin()) {
    std::fprintf(stderr, "firmware_scenario: the scenario refused to start\n");
    return 1;
  }
  while (!g_flight.finished()) {
    const cella::firmware::FlightStep s = g_flight.step();
    std::fwrite(frame, 1, stream.encode_setpoint(s.setpoint, s.time_ms, frame, sizeof frame), out);
  }
  std::fclose(out);
#if defined(__aarch64__)
  const char* target = "aarch64";
#else
  const char* target = "host";
#endif
  std::printf("SUMMARY target=%s steps=%u arrived=%d setpoints=%u hash=0x%08x clearance_mm=%d\n", target,
              g_flight.steps(), g_flight.arrived() ? 1 : 0, stream.hash().count(), stream.hash().value(),
              static_cast<int>(g_flight.min_clearance() * 1000.0f));
  return g_flight.arrived() ? 0 : 1;
}
