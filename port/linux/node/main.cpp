// cella_node: the TX2 daemon. Reads the configuration, opens the devices, runs the schedule
// in real time until SIGINT / SIGTERM, then sends neutral setpoints and exits 0. The
// composition lives in node_loop.hpp, the bring-up check (--check) in bring_up_check.hpp; this
// file is the command line and the signals only.
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

#include "bring_up_check.hpp"
#include "node_config.hpp"
#include "node_loop.hpp"
#include "realtime.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;

void on_signal(int) {
  g_stop = 1;
}

const char* const kUsage =
    "usage: cella_node CONFIG_FILE\n"
    "       cella_node --check CONFIG_FILE\n"
    "       cella_node --help\n"
    "Runs the Cell A* local planner against a flight controller (MAVLink on a serial port)\n"
    "and/or a car's ESC and steering servo (SocketCAN), with depth points from UDP (CPF1).\n"
    "--check opens the same devices but never engages (no mode change, no arming, no\n"
    "setpoint), listens 5 s and prints one line per finding: the autopilot's HEARTBEAT, its\n"
    "kind, vehicle type and system id against [mavlink] autopilot, [vehicle] type and\n"
    "[mavlink] system_id, the pose and attitude streams, and for a car on CAN the VESC's\n"
    "status frames; each failure says what to set.\n"
    "Every configuration key is documented in port/linux/node/example.conf.\n"
    "Exit status: 0 stopped by SIGINT/SIGTERM (neutral setpoints sent) or --check found\n"
    "everything needed, 1 start-up failure, 2 bad command line or configuration (the message\n"
    "names the key) or --check found something missing or wrong, 3 a device or socket could\n"
    "not be opened.\n";

int code(cella::node::ExitCode c) {
  return static_cast<int>(c);
}

}  // namespace

int main(int argc, char** argv) {
  using cella::node::ExitCode;
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::fputs(kUsage, stdout);
    return code(ExitCode::Ok);
  }
  const bool check = argc == 3 && std::strcmp(argv[1], "--check") == 0;
  if (!check && (argc != 2 || argv[1][0] == '-')) {
    std::fputs(kUsage, stderr);
    return code(ExitCode::BadConfig);
  }
  const char* const path = argv[check ? 2 : 1];
  cella::node::ConfigError cerr;
  const auto config = cella::node::load_node_config(path, cerr);
  if (!config) {
    std::fprintf(stderr, "cella_node: %s\n", cerr.message.c_str());
    return code(ExitCode::BadConfig);
  }
  if (check) return cella::node::run_bring_up_check(*config, path);
  // Handlers before the devices open, so a signal during start-up still stops cleanly.
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  cella::node::OpenError oerr;
  auto loop = cella::node::NodeLoop::open(*config, oerr);
  if (!loop) {
    std::fprintf(stderr, "cella_node: %s: %s\n", path, oerr.message.c_str());
    return code(oerr.code);
  }
  cella::node::log_line("%s", cella::node::raise_priority(config->fifo_priority).c_str());
  loop->run(g_stop);
  loop->shutdown();
  return code(ExitCode::Ok);
}
