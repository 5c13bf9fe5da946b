#include "cella/faults/fault_runs.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "cella/drivers/dronecan.hpp"
#include "cella/drivers/mavlink_messages.hpp"
#include "cella/sim/fault_hooks.hpp"
#include "cella/sim/run.hpp"
#include "cella/sim/scenario.hpp"

namespace cella::faults {
namespace {

namespace mav = cella::drivers::mavlink;
using sim::Vec3d;

// The worlds: short missions past one obstacle, through the real links (MAVLink, CAN).
constexpr double kUavMaxSpeed = 1.0, kUavMaxAccel = 1.0, kCarMaxErpm = 20000.0;
const char* kUavScenario = R"(name: fault_uav
vehicle: uav
start: [0, 0, 2]
goal: [12, 0, 2]
goal_tolerance: 0.4
time_limit: 80
world:
  ground: 0
  primitives:
    - cylinder: {center: [6, 1.2], radius: 0.6, z: [0, 4]}
sensor: {type: depth_camera, fov_deg: [87, 58], resolution: [24, 18], range: 5, rate_hz: 10,
         noise_std: 0.005, dropout: 0.01}
estimate: {noise_std: 0.01, drift_std: 0.01}
planner: {kind: cell_astar, rate_hz: 10, grid: 0.25, big_step: 1.0, cell_size: 7, avoidance_range: 3.0}
uav: {radius: 0.35, max_speed_xy: 1.0, link: mavlink}
)";
const char* kCarScenario = R"(name: fault_car
vehicle: car
start: [0, 0]
start_yaw_deg: 90
goal: [0, 30]
goal_tolerance: 0.5
time_limit: 80
world:
  primitives:
    - box: {center: [1.5, 8, 0.5], size: [1.5, 1.5, 1]}
    - box: {center: [-1.5, 20, 0.5], size: [1.5, 1.5, 1]}
sensor: {type: range_scanner, beams: 181, fov_deg: 270, range: 10, rate_hz: 10, noise_std: 0.02,
         dropout: 0.01, mount_height: 0.3}
estimate: {noise_std: 0.02, drift_std: 0.01}
car: {radius: 0.4, wheelbase: 0.5, max_steer_deg: 30, max_speed: 2.0, link: can,
      esc_timeout_ms: 200, esc_timeout_brake: 2.0}
)";

// When each fault acts (simulated seconds; the UAV's handshake takes about 2.5 s).
constexpr double kStart = 6.0;

class Injector final : public sim::FaultHooks {
 public:
  explicit Injector(Fault f) : fault_(f) {}

  void on_tick(double t, const sim::FaultTargets& hw) override {
    t_ = t;
    if (fault_ == Fault::CanBusOff && hw.can != nullptr) {
      if (t >= kStart && !off_) {
        hw.can->set_state(0, port::CanState::BusOff);
        off_ = true;
      } else if (t >= kStart + 3.0 && off_ && !back_) {
        hw.can->set_state(0, port::CanState::ErrorActive);
        back_ = true;
      }
    }
    if (fault_ == Fault::SerialGarbage && hw.serial != nullptr) {
      const bool on = t >= kStart && t < kStart + 5.0;
      if (on != garbage_on_) {
        port::sim::SerialFaults sf;
        if (on) {
          sf.loss_ppm = 5000;       // 0.5 % of bytes lost
          sf.corrupt_ppm = 1000;    // 0.1 % with a bit flipped
          sf.garbage_ppm = 100000;  // 10 % of writes preceded by up to 16 garbage bytes
          sf.garbage_max = 16;
        }
        hw.serial->a().outgoing().set_faults(sf);
        hw.serial->b().outgoing().set_faults(sf);
        garbage_on_ = on;
      }
      const auto& up = hw.serial->a().outgoing().stats();
      const auto& down = hw.serial->b().outgoing().stats();
      injected_ = "garbage " + std::to_string(up.garbage_bytes + down.garbage_bytes) + " B, lost " +
                  std::to_string(up.lost + down.lost) + " B, flipped " +
                  std::to_string(up.corrupted + down.corrupted) + " B";
    }
    if (fault_ == Fault::OffboardExit && hw.serial != nullptr && t >= kStart && !switched_) {
      // A ground station (sysid 255) commands POSCTL, as a pilot's mode switch would.
      mav::CommandLong cmd;
      cmd.target_system = 1;
      cmd.target_component = 1;
      cmd.command = mav::kCmdDoSetMode;
      cmd.param[0] = static_cast<float>(mav::kModeFlagCustomModeEnabled);
      cmd.param[1] = 3.0f;  // PX4 main mode POSCTL
      mav::FrameHeader h;
      h.sysid = 255, h.compid = 190;
      std::uint8_t buf[mav::kMaxFrameLen];
      const std::size_t n = mav::encode_message(h, cmd, buf, sizeof buf);
      hw.serial->a().write(buf, n);
      switched_ = true;
    }
  }

  void on_batch(sim::PointBatch& b) override {
    if (fault_ != Fault::DepthDropout || t_ < kStart || t_ >= kStart + 3.0) return;
    b.dropped += b.end.size();
    b.end.clear();
    b.hit.clear();
  }

  void on_plan_request(sim::PlanRequest& r) override {
    if (fault_ == Fault::PoseLost && r.time_s >= kStart && r.time_s < kStart + 2.0) {
      if (first_bad_s_ < 0) first_bad_s_ = r.time_s;
      r.position = Vec3d::Constant(std::numeric_limits<double>::quiet_NaN());
    }
    if (fault_ == Fault::ClockJump && r.time_s >= kStart && r.time_s < kStart + 3.0) r.time_s += 10.0;
  }

  double first_bad_s() const { return first_bad_s_; }
  const std::string& injected() const { return injected_; }

 private:
  Fault fault_;
  double t_ = 0.0, first_bad_s_ = -1.0;
  bool off_ = false, back_ = false, garbage_on_ = false, switched_ = false;
  std::string injected_;
};

// --- the wire ---------------------------------------------------------------------------------

std::vector<std::uint8_t> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

bool finite_all(const float* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

// UAV limits on every SET_POSITION_TARGET_LOCAL_NED: every field finite; position inside the
// world's box (|x|, |y| <= 30 m, z in [-10, 0] NED: 0..10 m up); a used velocity no faster than
// the vehicle's max_speed_xy; a used acceleration no more than the navigator's max_accel
// (planner.max_accel, 1 m/s^2); the position moves at most 1 m from one setpoint to the next
// (50 Hz, so 50 m/s: only a jump to garbage, not a fast flight, can do that).
WireCheck check_tlog(const std::string& path) {
  WireCheck w;
  const auto bytes = read_all(path);
  mav::Parser parser;
  bool have_prev = false;
  float px = 0, py = 0, pz = 0;
  std::size_t off = 0;
  while (off + 8 + 12 <= bytes.size()) {
    const std::uint8_t* f = bytes.data() + off + 8;
    const std::size_t n = 10u + f[1] + 2u + ((f[2] & 1u) ? 13u : 0u);
    if (f[0] != 0xFD || off + 8 + n > bytes.size()) {
      ++w.bad_frames;
      break;
    }
    off += 8 + n;
    parser.push(f, n, [&](const mav::Frame& fr, mav::ParseResult r) {
      if (r != mav::ParseResult::Frame) return;
      mav::SetPositionTargetLocalNed sp;
      if (!mav::decode_message(fr, sp)) return;
      ++w.setpoints;
      const float all[] = {sp.x,   sp.y,   sp.z,   sp.vx,  sp.vy,      sp.vz,
                           sp.afx, sp.afy, sp.afz, sp.yaw, sp.yaw_rate};
      if (!finite_all(all, sizeof all / sizeof all[0])) {
        ++w.nonfinite;
        return;
      }
      bool bad = std::fabs(sp.x) > 30 || std::fabs(sp.y) > 30 || sp.z > 0.0f || sp.z < -10.0f;
      if ((sp.type_mask & 0x38u) == 0) {
        bad = bad || std::sqrt(sp.vx * sp.vx + sp.vy * sp.vy) > kUavMaxSpeed + 1e-3;
      }
      if ((sp.type_mask & 0x1C0u) == 0) {
        bad = bad || std::sqrt(sp.afx * sp.afx + sp.afy * sp.afy + sp.afz * sp.afz) > kUavMaxAccel + 1e-3;
      }
      if (have_prev && (sp.type_mask & 0x7u) == 0) {
        const float d =
            std::sqrt((sp.x - px) * (sp.x - px) + (sp.y - py) * (sp.y - py) + (sp.z - pz) * (sp.z - pz));
        bad = bad || d > 1.0f;
      }
      if ((sp.type_mask & 0x7u) == 0) px = sp.x, py = sp.y, pz = sp.z, have_prev = true;
      if (bad) ++w.limit_violations;
    });
  }
  if (off != bytes.size()) ++w.bad_frames;
  return w;
}

// Car limits on every command frame of the candump -L log: VESC SET_RPM (extended id 3 << 8 |
// 1) within +-20000 erpm (the configured maximum) and every DroneCAN actuator ArrayCommand
// value finite and within [-1, 1] (CarActuation sends unitless, normalised steering).
WireCheck check_candump(const std::string& path) {
  WireCheck w;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string stamp, iface, frame;
    if (!(ls >> stamp >> iface >> frame)) continue;
    const auto hash = frame.find('#');
    if (hash == std::string::npos) {
      ++w.bad_frames;
      continue;
    }
    const std::uint32_t id = static_cast<std::uint32_t>(std::stoul(frame.substr(0, hash), nullptr, 16));
    const bool extended = hash == 8;
    std::vector<std::uint8_t> data;
    for (std::size_t i = hash + 1; i + 1 < frame.size(); i += 2)
      data.push_back(static_cast<std::uint8_t>(std::stoul(frame.substr(i, 2), nullptr, 16)));
    if (extended && id == ((3u << 8) | 1u) && data.size() == 4) {  // VESC SET_RPM
      ++w.setpoints;
      const auto erpm =
          static_cast<std::int32_t>((std::uint32_t{data[0]} << 24) | (std::uint32_t{data[1]} << 16) |
                                    (std::uint32_t{data[2]} << 8) | data[3]);
      if (std::abs(static_cast<double>(erpm)) > kCarMaxErpm) ++w.limit_violations;
      continue;
    }
    // DroneCAN message frame: data type id in bits 8..23; a single-frame transfer's tail byte
    // has start and end set (0xC0).
    if (extended && ((id >> 8) & 0xFFFFu) == drivers::dronecan::ArrayCommand::kId && !data.empty() &&
        (data.back() & 0xC0u) == 0xC0u) {
      drivers::dronecan::ArrayCommand ac;
      if (!drivers::dronecan::ArrayCommand::decode(data.data(), data.size() - 1, ac)) {
        ++w.bad_frames;
        continue;
      }
      ++w.setpoints;
      for (const auto& c : ac.commands) {
        if (!std::isfinite(c.command_value)) {
          ++w.nonfinite;
        } else if (std::fabs(c.command_value) > 1.0f + 1e-3f) {
          ++w.limit_violations;
        }
      }
    }
  }
  return w;
}

bool is_uav(Fault f) {
  return f != Fault::CanBusOff;
}

}  // namespace

const char* fault_name(Fault f) {
  switch (f) {
    case Fault::PoseLost:
      return "pose_lost";
    case Fault::DepthDropout:
      return "depth_dropout";
    case Fault::CanBusOff:
      return "can_bus_off";
    case Fault::SerialGarbage:
      return "serial_garbage";
    case Fault::OffboardExit:
      return "offboard_exit";
    default:
      return "clock_jump";
  }
}

std::vector<Fault> all_faults() {
  return {Fault::PoseLost,      Fault::DepthDropout, Fault::CanBusOff,
          Fault::SerialGarbage, Fault::OffboardExit, Fault::ClockJump};
}

FaultRun run_fault(Fault fault, std::uint64_t seed, const std::string& capture_dir) {
  const sim::Scenario s = sim::parse_scenario(is_uav(fault) ? kUavScenario : kCarScenario, "fault.yaml");
  Injector inj(fault);
  sim::RunOptions opt;
  opt.capture_dir = capture_dir;
  opt.faults = &inj;
  std::filesystem::create_directories(capture_dir);
  const sim::RunResult r = sim::run_scenario(s, seed, opt);

  FaultRun out;
  out.fault = fault_name(fault);
  out.seed = seed;
  out.outcome = r.outcome;
  out.collisions = r.collisions;
  out.wire = is_uav(fault) ? check_tlog(r.mavlink_capture) : check_candump(r.can_capture);
  out.recovered = r.outcome == "arrived";

  // What the vehicle did while the fault lasted (trajectory samples at the plan rate).
  const double fault_end = fault == Fault::PoseLost       ? kStart + 2.0
                           : fault == Fault::CanBusOff    ? kStart + 3.0
                           : fault == Fault::OffboardExit ? kStart + 8.0
                                                          : kStart + 3.0;
  double hold_at = -1.0;
  std::string last;
  for (const auto& t : r.trajectory) {
    if (t.state != last) {
      out.states += std::to_string(t.t).substr(0, 5) + ":" + t.state + " ";
      last = t.state;
    }
    if (t.t < kStart) out.speed_at_fault = t.speed;  // the last sample before the fault
    // From 1 s after the fault began (the car: the VESC's 0.2 s timeout plus braking from 2 m/s).
    if (t.t >= kStart + (fault == Fault::CanBusOff ? 1.2 : 1.0) && t.t < fault_end)
      out.max_speed_during_fault = std::max(out.max_speed_during_fault, t.speed);
    if (hold_at < 0 && t.t >= kStart && t.state.rfind("hold", 0) == 0) hold_at = t.t;
    if (out.first_contact_s < 0 && t.clearance <= 0.0) out.first_contact_s = t.t;
  }
  std::ostringstream b;
  switch (fault) {
    case Fault::PoseLost:
      if (inj.first_bad_s() >= 0 && hold_at >= 0) out.hold_latency_s = hold_at - inj.first_bad_s();
      // The autopilot's NaN positions never pass the link: the pose goes stale after the
      // navigator's pose_timeout (0.2 s), and the next 10 Hz planning period holds.
      out.held = out.hold_latency_s >= 0 && out.hold_latency_s <= 0.3;
      b << "Hold " << out.hold_latency_s * 1000 << " ms after the first NaN pose at " << out.speed_at_fault
        << " m/s; speed <= " << out.max_speed_during_fault << " m/s while lost; "
        << (out.recovered ? "resumed and arrived" : r.outcome);
      break;
    case Fault::OffboardExit:
      // By design nothing re-engages after a take-over: the autopilot holds, the mission stops.
      out.held = out.max_speed_during_fault < 0.3;
      out.recovered = false;
      b << "PX4 left OFFBOARD; the link went to Standby and did not re-engage; speed <= "
        << out.max_speed_during_fault << " m/s one second after the switch";
      break;
    case Fault::CanBusOff:
      b << "bus-off for 3 s: the VESC's 0.2 s command timeout braked the car to a stop (speed <= "
        << out.max_speed_during_fault << " m/s); " << (out.recovered ? "drove on and arrived" : r.outcome);
      out.held = out.max_speed_during_fault < 0.5;
      break;
    default:
      if (!inj.injected().empty()) b << inj.injected() << "; ";
      b << (out.recovered ? "flew on and arrived" : r.outcome) << "; speed <= " << out.max_speed_during_fault
        << " m/s during the fault";
      out.held = false;
      break;
  }
  out.behaviour = b.str();
  return out;
}

}  // namespace cella::faults
