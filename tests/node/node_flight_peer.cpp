// node_flight_peer: runs a real cella_node process (optionally under an emulator such as
// qemu-aarch64-static) against the simulated PX4 of host_sim on a real pty pair, with depth
// points from the scenario's world over UDP (CPF1), and checks what a user would check:
//   - the node takes OFFBOARD and arms, and flies the vehicle to the goal without contact;
//   - after SIGTERM / SIGINT (at the goal, or mid-flight) every setpoint it sends is a
//     position-only hold at the vehicle's current position, and it exits with status 0;
//   - its log says which scheduling policy it got and that the mission arrived;
//   - a datagram from a source not allowed (a wall across the route), a malformed and an
//     oversized one are dropped and counted (and the flight goes on as if they never came).
// Exit 0 when every check passes; the node's log is printed either way.
//
// node_flight_peer --node PATH [--emulator EXE [--emulator-arg ARG]...] --scenario YAML
//                  --workdir DIR [--stop-when arrived|moving] [--signal term|int]
//                  [--fifo-priority N] [--time-limit S] [--baud B]
#include <fcntl.h>
#include <netinet/in.h>
#include <pty.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cella/drivers/point_feed.hpp"
#include "cella/port/linux/posix_clock.hpp"
#include "flight_peer.hpp"

namespace {

using cella::sim::Vec3d;

struct Args {
  std::string node, scenario, workdir, stop_when = "arrived", signal = "term";
  std::vector<std::string> emulator;
  int fifo_priority = 10;
  unsigned baud = 921600;
  double time_limit_s = 90;
};

int failures = 0;
void check(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "PASS" : "FAIL", what.c_str());
  if (!ok) ++failures;
}

std::uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--node")
      a.node = v;
    else if (k == "--emulator")
      a.emulator.insert(a.emulator.begin(), v);
    else if (k == "--emulator-arg")
      a.emulator.push_back(v);
    else if (k == "--scenario")
      a.scenario = v;
    else if (k == "--workdir")
      a.workdir = v;
    else if (k == "--stop-when")
      a.stop_when = v;
    else if (k == "--signal")
      a.signal = v;
    else if (k == "--fifo-priority")
      a.fifo_priority = std::stoi(v);
    else if (k == "--time-limit")
      a.time_limit_s = std::stod(v);
    else if (k == "--baud")
      a.baud = static_cast<unsigned>(std::stoul(v));
    else {
      std::fprintf(stderr, "node_flight_peer: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  if (a.node.empty() || a.scenario.empty() || a.workdir.empty()) {
    std::fprintf(stderr, "usage: node_flight_peer --node PATH --scenario YAML --workdir DIR [...]\n");
    return 2;
  }
  const cella::sim::Scenario s = cella::sim::load_scenario(a.scenario);

  // The pty pair: the node opens the slave by name, as it would /dev/ttyTHS2.
  int master = -1, slave = -1;
  char slave_name[128] = {};
  if (openpty(&master, &slave, slave_name, nullptr, nullptr) != 0) {
    std::perror("openpty");
    return 1;
  }
  termios raw{};
  tcgetattr(slave, &raw);
  cfmakeraw(&raw);  // no echo of the PX4's bytes before the node sets raw mode itself
  tcsetattr(slave, TCSANOW, &raw);
  fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);

  const std::uint16_t port = free_udp_port();
  const std::string conf = a.workdir + "/node.conf", log = a.workdir + "/node.log";
  {
    std::ofstream c(conf);
    c << "[node]\nrate_hz = " << s.planner.rate_hz << "\nfifo_priority = " << a.fifo_priority << "\n"
      << "[mavlink]\ndevice = " << slave_name << "\nbaud = " << a.baud << "\nautopilot = px4\n"
      << "[points]\nport = " << port << "\n"
      << "[vehicle]\ntype = uav\nradius = " << s.uav.radius << "\nmax_speed = " << s.uav.max_speed_xy
      << "\nmax_accel = " << s.planner.max_accel << "\n"
      << "[map]\nresolution = " << s.planner.map_resolution << "\nmax_range = " << s.camera.range << "\n"
      << "[planner]\nw1 = " << s.planner.w1 << "\nw2 = " << s.planner.w2
      << "\nbig_step = " << s.planner.big_step << "\ngrid = " << s.planner.grid
      << "\navoidance_range = " << s.planner.avoidance_range
      << "\nsafety_margin = " << s.planner.safety_margin << "\ncell_size = " << s.planner.cell_size
      << "\ngoal_tolerance = " << s.goal_tolerance
      << "\nroute_guidance = " << (s.planner.route_guidance ? "on" : "off") << "\n"
      << "[goal]\nx = " << s.goal.x() << "\ny = " << s.goal.y() << "\nz = " << s.goal.z() << "\n";
  }

  std::vector<std::string> cmd = a.emulator;
  cmd.push_back(a.node);
  cmd.push_back(conf);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    ::close(master);
    ::close(slave);
    std::vector<char*> av;
    for (auto& c : cmd) av.push_back(c.data());
    av.push_back(nullptr);
    execvp(av[0], av.data());
    std::perror("execvp");
    _exit(127);
  }

  cella::port::linux_port::PosixClock clock;
  cella::test::FlightPeer peer(s, master, port);
  const double t0 = static_cast<double>(clock.now_us()) * 1e-6;
  const double dt = 1.0 / s.physics_hz;
  cella::port::Micros next = clock.now_us();
  int status = 0;
  bool exited = false, signalled = false, arrived = false, injected = false;
  double signal_t = 0, arrived_since = -1, offboard_t = -1;
  Vec3d signal_pos = Vec3d::Zero();
  std::size_t setpoints_before_signal = 0;
  auto elapsed = [&] { return static_cast<double>(clock.now_us()) * 1e-6 - t0; };
  while (true) {
    next += static_cast<cella::port::Micros>(dt * 1e6);
    clock.sleep_until_us(next);
    peer.step(clock.now_us(), dt);
    if (!exited && waitpid(pid, &status, WNOHANG) == pid) exited = true;
    if (exited) break;
    if (offboard_t < 0 && peer.offboard()) {
      offboard_t = elapsed();
      // Three datagrams the node must drop and count: a well-formed batch (a wall of points
      // across the route) from a source that is not allowed, a bad magic, an oversized one.
      std::vector<cella::Vec3> wall;
      for (int i = 0; i < 40; ++i) wall.emplace_back(2.0f, -2.0f + 0.1f * static_cast<float>(i), 2.5f);
      cella::drivers::PointBatchHeader h;
      h.origin = cella::Vec3(0.0f, 0.0f, 2.5f);
      std::vector<std::uint8_t> d(cella::drivers::PointFeed::kMaxDatagramBytes);
      d.resize(cella::drivers::encode_point_feed(h, wall.data(), wall.size(), d.data(), d.size()));
      injected = peer.send_raw(d, "127.0.0.2");
      d[0] = 'X';
      injected = peer.send_raw(d) && injected;
      injected =
          peer.send_raw(std::vector<std::uint8_t>(cella::drivers::PointFeed::kMaxDatagramBytes + 12, 0)) &&
          injected;
    }
    const double to_goal = (peer.position() - s.goal).norm();
    if (to_goal <= s.goal_tolerance + 0.1) {
      if (arrived_since < 0) arrived_since = elapsed();
      if (elapsed() - arrived_since > 1.0) arrived = true;
    } else {
      arrived_since = -1;
    }
    const bool stop_now = a.stop_when == "arrived"
                              ? arrived
                              : offboard_t >= 0 && elapsed() - offboard_t > 3.0 && peer.speed() > 0.4;
    if (!signalled && stop_now) {
      signalled = true;
      signal_t = static_cast<double>(clock.now_us()) * 1e-6;
      signal_pos = peer.position();
      setpoints_before_signal = peer.setpoints().size();
      std::printf("sending SIG%s at t = %.1f s, vehicle at (%.2f, %.2f, %.2f), speed %.2f m/s\n",
                  a.signal == "int" ? "INT" : "TERM", elapsed(), signal_pos.x(), signal_pos.y(),
                  signal_pos.z(), peer.speed());
      kill(pid, a.signal == "int" ? SIGINT : SIGTERM);
    }
    if (signalled && elapsed() > signal_t - t0 + 5.0) break;  // it did not exit
    if (!signalled && elapsed() > a.time_limit_s) break;
  }
  if (!exited) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  std::printf("---- node log (%s) ----\n%s---- end of node log ----\n", log.c_str(), read_file(log).c_str());
  std::printf("mission: %.1f s, %zu setpoints received, %zu depth frames sent, min clearance %.2f m\n",
              elapsed(), peer.setpoints().size(), peer.frames_sent(), peer.min_clearance());

  check(offboard_t >= 0, "the node took OFFBOARD and armed the simulated PX4");
  check(peer.min_clearance() > 0.0, "no contact with the world (min clearance > 0)");
  if (a.stop_when == "arrived") check(arrived, "the vehicle reached the goal and stayed there for 1 s");
  check(signalled, "the stop signal was sent");
  check(exited && WIFEXITED(status) && WEXITSTATUS(status) == 0,
        "the node exited with status 0 after the signal (status " + std::to_string(status) + ")");
  // After the signal: once the node's first hold arrives, every later setpoint is a
  // position-only hold (velocity and yaw ignored) at the vehicle's position at the signal.
  const auto& sps = peer.setpoints();
  std::size_t first_hold = sps.size(), holds = 0;
  bool all_holds = true;
  double worst = 0;
  for (std::size_t i = setpoints_before_signal; i < sps.size(); ++i) {
    const bool hold = sps[i].position_only() && sps[i].yaw_ignored();
    if (first_hold == sps.size()) {
      if (!hold) continue;  // in flight before the node saw the signal
      first_hold = i;
    }
    all_holds = all_holds && hold;
    worst = std::max(worst, (sps[i].position - signal_pos).norm());
    ++holds;
  }
  std::printf("after the signal: %zu setpoints, %zu holds, farthest from the stop position %.2f m\n",
              sps.size() - setpoints_before_signal, holds, worst);
  check(holds >= 3, "at least 3 neutral (hold) setpoints after the signal");
  check(all_holds, "nothing but holds after the first hold");
  check(worst < 0.35, "the holds are at the vehicle's position when the signal came (within 0.35 m)");
  if (a.stop_when == "moving" && setpoints_before_signal > 0) {
    const auto& last = sps[setpoints_before_signal - 1];
    check(!last.yaw_ignored(), "before the signal the node was flying (position + yaw setpoints)");
  }
  const std::string text = read_file(log);
  check(text.find("scheduling: ") != std::string::npos, "the log says which scheduling policy the node got");
  if (a.stop_when == "arrived")
    check(text.find("-> Arrived (GoalReached)") != std::string::npos, "the log reports the mission arrived");
  check(text.find("stopping: holding position") != std::string::npos, "the log reports the neutral stop");
  check(injected, "sent the foreign, malformed and oversized datagrams");
  const std::size_t last_status = text.rfind("status: ");
  check(last_status != std::string::npos &&
            text.find("foreign 1 oversized 1 malformed 1", last_status) != std::string::npos,
        "the node dropped and counted them (last status line: foreign 1 oversized 1 malformed 1)");
  ::close(master);
  ::close(slave);
  std::printf("%s: %d check(s) failed\n", failures == 0 ? "OK" : "FAILED", failures);
  return failures == 0 ? 0 : 1;
}
