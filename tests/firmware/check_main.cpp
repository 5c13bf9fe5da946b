// firmware_check: judges one run of the built-in wall scenario from what the target sent.
//   firmware_check STREAM.bin SUMMARY.txt
// STREAM.bin: the raw bytes of the firmware's UART0 (or firmware_scenario's stream file on the
// host and the TX2); SUMMARY.txt: its text output (UART1 / stdout) with the SUMMARY line.
//
// It decodes the bytes with the project's MAVLink parser (drivers/mavlink) and checks:
//   - the stream is pure MAVLink 2: no garbage, no CRC error, no unknown message, no gap in
//     the sequence numbers; at least one HEARTBEAT;
//   - every SET_POSITION_TARGET_LOCAL_NED is finite, LOCAL_NED with the position + velocity
//     + yaw mask, 50 ms after the previous one, within the speed limit, at the flight's
//     altitude, and keeps the vehicle radius from the wall (the compiled-in world, rebuilt here);
//   - the last setpoint is at the goal (within the planner's goal tolerance);
//   - same numbers: the hash of the decoded setpoints equals the hash of this program's own
//     native run of the same scenario code (built for this host, in this test run), and the
//     hash and step count the target printed agree with both.
// Host only (heap and stdio allowed). Exit status 0 when everything holds.
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "cella/firmware/setpoint_stream.hpp"
#include "cella/firmware/wall_flight.hpp"

namespace {

namespace mav = cella::drivers::mavlink;
using cella::firmware::WallFlight;

int g_failures = 0;

void expect(bool ok, const std::string& what) {
  if (ok) return;
  ++g_failures;
  std::fprintf(stderr, "firmware_check: FAILED: %s\n", what.c_str());
}

std::vector<std::uint8_t> read_file(const char* path) {
  std::vector<std::uint8_t> bytes;
  std::FILE* f = std::fopen(path, "rb");
  if (f == nullptr) return bytes;
  std::uint8_t buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.insert(bytes.end(), buf, buf + n);
  std::fclose(f);
  return bytes;
}

// The value of `key=` on the SUMMARY line, or "" when absent.
std::string summary_value(const std::string& text, const std::string& key) {
  const std::size_t line = text.rfind("SUMMARY ");
  if (line == std::string::npos) return "";
  const std::size_t end = text.find('\n', line);
  const std::string s = text.substr(line, end == std::string::npos ? std::string::npos : end - line);
  const std::size_t at = s.find(" " + key + "=");
  if (at == std::string::npos) return "";
  const std::size_t from = at + key.size() + 2;
  const std::size_t to = s.find_first_of(" \r\n", from);
  return s.substr(from, to == std::string::npos ? std::string::npos : to - from);
}

// The scenario run natively, encoded exactly as the targets do.
cella::firmware::SetpointHash native_run(std::uint32_t& steps, bool& arrived) {
  auto flight = std::make_unique<WallFlight>();
  cella::firmware::SetpointStream stream;
  steps = 0;
  arrived = false;
  if (!flight->begin()) return stream.hash();
  std::uint8_t frame[cella::firmware::SetpointStream::kMaxFrame];
  while (!flight->finished()) {
    const cella::firmware::FlightStep s = flight->step();
    (void)stream.encode_setpoint(s.setpoint, s.time_ms, frame, sizeof frame);
  }
  steps = flight->steps();
  arrived = flight->arrived();
  return stream.hash();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: firmware_check STREAM.bin SUMMARY.txt\n");
    return 2;
  }
  const std::vector<std::uint8_t> bytes = read_file(argv[1]);
  const std::vector<std::uint8_t> text_bytes = read_file(argv[2]);
  const std::string text(text_bytes.begin(), text_bytes.end());
  expect(!bytes.empty(), std::string("the stream ") + argv[1] + " is empty or missing");

  // --- decode ---
  mav::Parser parser;
  std::vector<mav::SetPositionTargetLocalNed> setpoints;
  unsigned heartbeats = 0, seq_gaps = 0, frames = 0;
  int last_seq = -1;
  parser.push(bytes.data(), bytes.size(), [&](const mav::Frame& f, mav::ParseResult) {
    ++frames;
    if (last_seq >= 0 && f.seq != static_cast<std::uint8_t>(last_seq + 1)) ++seq_gaps;
    last_seq = f.seq;
    mav::SetPositionTargetLocalNed sp;
    mav::Heartbeat hb;
    if (mav::decode_message(f, sp)) setpoints.push_back(sp);
    if (mav::decode_message(f, hb)) ++heartbeats;
  });
  const mav::ParserCounters& pc = parser.counters();
  expect(pc.crc_errors == 0 && pc.discarded_bytes == 0 && pc.unknown_msgid == 0 && parser.buffered() == 0,
         "UART0 carries nothing but whole MAVLink 2 frames (crc errors " + std::to_string(pc.crc_errors) +
             ", discarded bytes " + std::to_string(pc.discarded_bytes) + ", unknown ids " +
             std::to_string(pc.unknown_msgid) + ", left over " + std::to_string(parser.buffered()) + ")");
  expect(seq_gaps == 0, "no sequence gaps (" + std::to_string(seq_gaps) + ")");
  expect(heartbeats >= 1, "at least one HEARTBEAT");
  expect(!setpoints.empty(), "at least one setpoint");

  // --- every setpoint: finite, shaped, clear of the wall ---
  WallFlight::World world;
  WallFlight::build_world(world);
  const cella::UavNavigatorConfig cfg = WallFlight::stack_config().navigator;
  const cella::Vec3 goal_ned = cella::drivers::enu_to_ned(WallFlight::goal());
  float min_clearance = 1e9f, max_speed = 0.0f;
  unsigned bad = 0;
  for (std::size_t i = 0; i < setpoints.size(); ++i) {
    const auto& m = setpoints[i];
    const float f[7] = {m.x, m.y, m.z, m.vx, m.vy, m.vz, m.yaw};
    bool ok = true;
    for (float x : f) ok = ok && std::isfinite(x);
    // POSITION_TARGET_TYPEMASK 0x0800: only the yaw rate is ignored (position, velocity and
    // acceleration feed-forward and yaw are sent, as cella_node sends them).
    ok = ok && m.type_mask == 0x0800u && m.coordinate_frame == mav::kFrameLocalNed && m.yaw >= -3.1416f &&
         m.yaw <= 3.1416f;
    if (i > 0) ok = ok && m.time_boot_ms == setpoints[i - 1].time_boot_ms + 50u;
    const float speed = std::sqrt(m.vx * m.vx + m.vy * m.vy + m.vz * m.vz);
    ok = ok && speed <= cfg.max_speed * 1.001f && std::fabs(m.z - goal_ned.z()) < 1e-3f;
    max_speed = std::fmax(max_speed, speed);
    const cella::Vec3 enu = cella::drivers::ned_to_enu(cella::Vec3(m.x, m.y, m.z));
    min_clearance = std::fmin(min_clearance, world.clearance(enu, 2.0f));
    if (!ok && bad++ < 5)
      std::fprintf(stderr, "firmware_check: setpoint %zu is malformed or out of limits\n", i);
  }
  expect(bad == 0, std::to_string(bad) + " setpoints malformed or out of limits");
  expect(min_clearance >= cfg.search.vehicle_radius - 0.05f,
         "setpoints keep the vehicle radius from the wall (closest " + std::to_string(min_clearance) + " m)");
  float goal_dist = 1e9f;
  if (!setpoints.empty()) {
    const auto& last = setpoints.back();
    goal_dist = (cella::Vec3(last.x, last.y, last.z) - goal_ned).norm();
  }
  expect(goal_dist <= WallFlight::kGoalTolerance + 0.1f,
         "the last setpoint is at the goal (" + std::to_string(goal_dist) + " m from it)");

  // --- same numbers: decoded vs this host's own run vs what the target printed ---
  cella::firmware::SetpointHash decoded;
  for (const auto& m : setpoints) decoded.add(m);
  std::uint32_t native_steps = 0;
  bool native_arrived = false;
  const cella::firmware::SetpointHash native = native_run(native_steps, native_arrived);
  expect(native_arrived, "the native host run arrives");
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%08" PRIx32, decoded.value());
  expect(decoded.value() == native.value() && decoded.count() == native.count(),
         "decoded setpoints hash like the host's own run (" + std::string(hex) + " over " +
             std::to_string(decoded.count()) + " vs host " + std::to_string(native.count()) + ")");
  const std::string target = summary_value(text, "target");
  expect(!target.empty(), std::string("a SUMMARY line in ") + argv[2]);
  expect(summary_value(text, "hash") == hex,
         "the target's own hash " + summary_value(text, "hash") + " equals the decoded one " + hex);
  expect(summary_value(text, "steps") == std::to_string(setpoints.size()), "the target's step count matches");
  expect(summary_value(text, "arrived") == "1", "the target says it arrived");

  std::printf(
      "firmware_check: %s: %zu setpoints + %u heartbeats decoded, hash %s (host %s: 0x%08" PRIx32
      "), last setpoint %.3f m from the goal, max speed %.3f m/s, closest setpoint to the wall %.3f m: %s\n",
      target.c_str(), setpoints.size(), heartbeats, hex,
      native.value() == decoded.value() ? "same" : "DIFFERENT", native.value(),
      static_cast<double>(goal_dist), static_cast<double>(max_speed), static_cast<double>(min_clearance),
      g_failures == 0 ? "PASS" : "FAIL");
  return g_failures == 0 ? 0 : 1;
}
