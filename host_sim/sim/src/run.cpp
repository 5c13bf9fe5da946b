#include "cella/sim/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include <filesystem>
#include <fstream>

#include "cella/drivers/capture.hpp"
#include "cella/drivers/car_actuation.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "cella/port/capture_tap.hpp"
#include "cella/port/sim/sim_can_bus.hpp"
#include "cella/port/sim/sim_serial_link.hpp"
#include "cella/port/sim/virtual_clock.hpp"
#include "cella/scheduler.hpp"
#include "cella/sim/companion.hpp"
#include "cella/sim/fault_hooks.hpp"
#include "cella/sim/local_planner.hpp"
#include "cella/sim/sensors.hpp"
#include "cella/sim/sim_ardupilot.hpp"
#include "cella/sim/sim_car_can.hpp"
#include "cella/sim/sim_px4.hpp"
#include "cella/sim/vehicles.hpp"

namespace cella::sim {
namespace {

std::uint32_t period_us(double rate_hz, std::uint32_t tick_us) {
  const double p = 1e6 / rate_hz;
  const auto ticks = std::max<long>(1, std::lround(p / tick_us));
  return static_cast<std::uint32_t>(ticks) * tick_us;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

// Capture records into a file (host side of drivers::RecordSink).
class FileRecords final : public drivers::RecordSink {
 public:
  explicit FileRecords(const std::string& path) : f_(open(path)) {
    if (!f_) throw std::runtime_error(path + ": cannot write the capture");
  }
  void write_record(const std::uint8_t* data, std::size_t n) override {
    f_.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n));
  }

 private:
  static std::ofstream open(const std::string& path) {
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    return std::ofstream(path, std::ios::binary);
  }
  std::ofstream f_;
};

// The scenario's flight controller on the autopilot's end of the serial link: SimPx4, or
// SimArduPilot as ArduCopter (a UAV) or ArduRover (a car on car.link: mavlink); on the
// ground and disarmed when the scenario starts on the ground.
std::unique_ptr<SimAutopilot> make_autopilot(const Scenario& s, port::SerialStream& serial) {
  if (s.autopilot == "ardupilot") {
    const auto frame =
        s.vehicle == VehicleKind::Uav ? SimArduPilot::Frame::Copter : SimArduPilot::Frame::Rover;
    auto ap = std::make_unique<SimArduPilot>(serial, frame, s.uav, s.car);
    if (s.start_on_ground) ap->start_landed();
    return ap;
  }
  auto px4 = std::make_unique<SimPx4>(serial);
  if (s.start_on_ground) px4->start_landed();
  return px4;
}

// A linked run's companion and its MAVLink path: the companion (VehicleRuntime's OffboardLink)
// -> (tap -> .tlog) -> serial link -> the simulated autopilot, which reports the pose (and
// flies a UAV, drives a car on MAVLink); the sensor's frames reach the companion as a point
// source, a car's commands on CAN go out on `can`.
struct MavlinkPath {
  port::sim::SimSerialLink<16384> link;
  std::unique_ptr<FileRecords> records;
  std::unique_ptr<drivers::TlogRecorder> tlog;
  std::unique_ptr<port::SerialTap> tap;
  SensorPoints sensor_points;
  std::unique_ptr<Companion> companion;
  std::unique_ptr<SimAutopilot> autopilot;
  std::uint64_t periods_seen = 0;
  MavlinkPath(const Scenario& s, port::Clock& clock, std::uint64_t seed, const std::string& tlog_path,
              port::CanBus* can, const CompanionFactory& factory)
      : link(clock, seed), autopilot(make_autopilot(s, link.b())) {
    port::SerialStream* companion_side = &link.a();
    if (!tlog_path.empty()) {
      records = std::make_unique<FileRecords>(tlog_path);
      tlog = std::make_unique<drivers::TlogRecorder>(*records);
      tap = std::make_unique<port::SerialTap>(link.a(), clock, *tlog);
      companion_side = tap.get();
    }
    // mission_source autopilot: the waypoints and the goal are the autopilot's mission, as a
    // ground station uploads it (PX4: local NED; ArduPilot: home, then global waypoints), for
    // the companion to download.
    if (s.mission_source == "autopilot") {
      std::vector<Vec3> mission;
      for (const Vec3d& w : s.waypoints) mission.push_back(w.cast<float>());
      mission.push_back(s.goal.cast<float>());
      SimMission& m = autopilot->mission;
      m.items = s.autopilot == "ardupilot" ? m.ardupilot_waypoints(mission)
                                           : SimMission::local_ned_waypoints(mission);
    }
    const CompanionLinks links{clock, *companion_side, sensor_points, can};
    companion = factory ? factory(s, links) : make_companion(s, links);
  }
  bool goto_sent = false;
  std::uint8_t ground_station_seq = 0;
};

// The car's CAN path: the companion's CarActuation -> (tap -> candump -L) -> bus -> SimCarCan
// (the VESC's RPM mode, kSimVescErpmAtMaxSpeed; duty 0.3 would be car.max_speed too).
struct CanPath {
  static constexpr float kDutyAtMaxSpeed = 0.3f;
  port::sim::SimCanBus<2, 64> bus;
  std::unique_ptr<FileRecords> records;
  std::unique_ptr<drivers::CandumpRecorder> candump;
  std::unique_ptr<port::CanTap> tap;
  port::CanBus* companion_side = nullptr;
  SimCarCan actuators;
  CanPath(port::Clock& clock, std::uint64_t seed, const CarConfig& car, const std::string& log_path)
      : bus(clock, seed), actuators(bus.node(1), car, kSimVescErpmAtMaxSpeed, kDutyAtMaxSpeed) {
    companion_side = &bus.node(0);
    if (!log_path.empty()) {
      records = std::make_unique<FileRecords>(log_path);
      candump = std::make_unique<drivers::CandumpRecorder>(*records, "can0");
      tap = std::make_unique<port::CanTap>(bus.node(0), clock, *candump);
      companion_side = tap.get();
    }
  }
};

// Everything one run holds; the scheduler's tasks get it as their context.
struct Loop {
  const Scenario& s;
  const RunOptions& opt;
  Rng rng;
  port::sim::VirtualClock clock;
  std::unique_ptr<LocalPlanner> planner;
  std::unique_ptr<UavModel> uav;
  std::unique_ptr<CarModel> car;
  std::unique_ptr<DepthCamera> camera;
  std::unique_ptr<RangeScanner> scanner;
  std::unique_ptr<MavlinkPath> mavlink;
  std::unique_ptr<CanPath> can;
  PoseEstimate estimate;
  Vec3d est = Vec3d::Zero();
  PlanReply last;
  UavSetpoint uav_sp;
  CarCommand car_cmd;
  bool done = false;
  std::vector<double> plan_times;
  PointBatch batch;
  RunResult r;
  bool touching = false;
  double radius;

  Loop(const Scenario& sc, std::uint64_t seed, const RunOptions& o)
      : s(sc), opt(o), rng(seed), estimate(sc.estimate) {
    // A UAV on MAVLink or a car on CAN flies the companion (the shared runtime, as cella_node,
    // with the pose from the autopilot); a baseline or the no-avoidance reference is handed the
    // pose and flies the model in-process.
    const bool linked = s.vehicle == VehicleKind::Uav ? s.uav.link == "mavlink" : s.car.link != "direct";
    const bool companion_flies = linked && !o.planner && s.planner.kind == "cell_astar";
    if (!companion_flies) planner = o.planner ? o.planner(s) : make_planner(s);
    radius = s.vehicle == VehicleKind::Uav ? s.uav.radius : s.car.radius;
    if (s.vehicle == VehicleKind::Uav) {
      uav = std::make_unique<UavModel>(s.uav, s.start, s.start_yaw);
      camera = std::make_unique<DepthCamera>(s.camera);
      uav_sp.position = s.start;
      uav_sp.yaw = s.start_yaw;
      if (companion_flies) {
        if (!o.capture_dir.empty()) r.mavlink_capture = o.capture_dir + "/mavlink.tlog";
        mavlink =
            std::make_unique<MavlinkPath>(s, clock, seed ^ 0x5EED, r.mavlink_capture, nullptr, o.companion);
      }
    } else {
      car = std::make_unique<CarModel>(s.car, s.start, s.start_yaw);
      if (companion_flies && s.car.link == "mavlink") {
        if (!o.capture_dir.empty()) r.mavlink_capture = o.capture_dir + "/mavlink.tlog";
        mavlink =
            std::make_unique<MavlinkPath>(s, clock, seed ^ 0x5EED, r.mavlink_capture, nullptr, o.companion);
      } else if (companion_flies) {
        if (!o.capture_dir.empty()) r.can_capture = o.capture_dir + "/can.log";
        can = std::make_unique<CanPath>(clock, seed ^ 0xCA11, s.car, r.can_capture);
        mavlink = std::make_unique<MavlinkPath>(s, clock, seed ^ 0x5EED, std::string(), can->companion_side,
                                                o.companion);
      }
      scanner = std::make_unique<RangeScanner>(s.scanner);
    }
    est = s.start;
    last.setpoint = s.start;
    last.yaw = s.start_yaw;
  }

  [[nodiscard]] Vec3d truth() const { return uav ? uav->position() : car->position(); }
  [[nodiscard]] double yaw() const { return uav ? uav->yaw() : car->yaw(); }
  [[nodiscard]] double now_s() { return static_cast<double>(clock.now_us()) * 1e-6; }

  // --- firmware side (scheduler tasks) -----------------------------------------------------
  void sense() {
    // The sensor sees the world from the true pose; the firmware places it with its estimate.
    const SensorPose truth_pose{truth(), yaw()};
    const SensorPose believed{est, yaw()};
    if (camera) {
      camera->capture(s.world, truth_pose, believed, rng, batch);
    } else {
      scanner->capture(s.world, truth_pose, believed, rng, batch);
    }
    batch.time_s = now_s();
    if (opt.faults) opt.faults->on_batch(batch);
    ++r.sensor_batches;
    r.rays += batch.end.size();
    if (mavlink) {
      mavlink->sensor_points.push(batch);  // to the companion, as its depth feed
    } else {
      planner->insert(batch);
    }
  }

  // A linked run's companion up to `end_us`; each plan period it ran is logged as the
  // in-process planner's are. The run ends at the goal, or (mission_end land / rtl) once the
  // autopilot has landed the vehicle and disarmed, or (a car, disarm) once it is at rest (and
  // on MAVLink disarmed).
  void run_companion(port::Micros end_us) {
    Companion& c = *mavlink->companion;
    if (s.goto_time_s >= 0.0 && !mavlink->goto_sent && now_s() >= s.goto_time_s) {
      SimMission::send_as_ground_station(mavlink->link.b(), mavlink->ground_station_seq,
                                         SimMission::goto_command(1, 191, s.goto_position.cast<float>()));
      mavlink->goto_sent = true;
    }
    c.run_until_us(end_us);
    if (c.plan_periods() == mavlink->periods_seen) return;
    mavlink->periods_seen = c.plan_periods();
    const drivers::PlanReport& p = c.last_plan();
    if (p.following) {
      ++r.plan_steps;
      if (p.planned) r.nodes_evaluated += p.nodes_evaluated;
      last.setpoint = p.target.cast<double>();
      last.state = plan_state_text(p.state, p.planned, p.mode);
      if (p.state == MissionState::Arrived && p.final_waypoint && r.outcome != "arrived") {
        r.outcome = "arrived";
        r.mission_time_s = now_s();
      }
    } else {
      last.state = std::string("link:") + drivers::to_string(p.link);  // the autopilot flies itself
    }
    // The autopilot ends it: a UAV lands and disarms, a car on MAVLink disarms and rolls to a stop.
    const bool autopilot_ends = s.mission_end == "land" || s.mission_end == "rtl" ||
                                (car != nullptr && can == nullptr && s.mission_end == "disarm");
    const bool stops = car != nullptr && s.mission_end == "disarm";
    const bool at_rest = car == nullptr || std::abs(car->speed()) < 0.01;
    if (r.outcome == "arrived" && (!autopilot_ends || !mavlink->autopilot->armed()) && (!stops || at_rest)) {
      done = true;
      // Two more link ticks, so what the last period queued (MISSION_ITEM_REACHED) goes out.
      c.run_until_us(clock.now_us() + 2 * drivers::VehicleRuntime<profile::Tx2Uav>::kMaxTickUs);
    }
    log_sample();
  }

  void plan() {
    PlanRequest req{est, yaw(), now_s()};
    if (opt.faults) opt.faults->on_plan_request(req);
    const auto t0 = std::chrono::steady_clock::now();
    last = planner->plan(req);
    const auto t1 = std::chrono::steady_clock::now();
    plan_times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++r.plan_steps;
    r.nodes_evaluated += last.nodes;
    if (last.arrived) {
      r.outcome = "arrived";
      r.mission_time_s = now_s();
      done = true;
    } else if (last.gave_up) {
      r.outcome = "gave_up";
      r.mission_time_s = now_s();
      done = true;
    }
    log_sample();
  }

  void send_setpoint() {
    ++r.setpoints_sent;
    if (uav) {
      uav_sp.position = last.setpoint;
      uav_sp.velocity = last.velocity;
      uav_sp.acceleration = last.acceleration;
      uav_sp.yaw = last.yaw;
    } else if (last.has_car_command) {
      car_cmd = CarCommand{last.car_speed, last.car_steer};
    } else {
      const double speed = s.car.max_speed;
      car_cmd = pursue(s.car, est, yaw(), last.setpoint, speed);
      if (last.arrived) car_cmd = CarCommand{};
    }
  }

  // --- simulated side -----------------------------------------------------------------------
  void physics(double dt) {
    const Vec3d before = truth();
    if (mavlink) {
      // What the autopilot reports: its estimate, unless a fault takes the pose or the clock.
      PlanRequest reported{est, yaw(), now_s()};
      if (opt.faults) opt.faults->on_plan_request(reported);
      SimAutopilot& ap = *mavlink->autopilot;
      ap.set_clock_offset_us(std::llround((reported.time_s - now_s()) * 1e6));
      const Vec3d velocity =
          uav ? uav->velocity() : Vec3d(std::cos(car->yaw()), std::sin(car->yaw()), 0.0) * car->speed();
      ap.poll(clock.now_us(), reported.position, velocity, yaw());
      if (uav) uav_sp = ap.setpoint();
      if (car && !can) car_cmd = ap.car_command();
    }
    if (can) {
      can->actuators.poll(clock.now_us());
      car_cmd = can->actuators.command();
    }
    if (uav) {
      if (!mavlink || mavlink->autopilot->motors_driving()) {
        uav->step(uav_sp, est, dt);
        if (s.world.ground_z) uav->ground_contact(*s.world.ground_z);
      } else {
        uav->rest();  // on the ground with its motors idle
      }
    } else {
      car->step(car_cmd, dt);
    }
    r.path_length_m += (truth() - before).norm();
    est = estimate.update(truth(), dt, rng, car != nullptr);
  }

  double body_clearance() const {
    Vec3d p = truth();
    if (car) p.z() = s.scanner.mount_height;
    // The ground is an obstacle except where the autopilot keeps the vehicle on it, takes it
    // off or lands it.
    const bool with_ground = uav != nullptr && !(mavlink && mavlink->autopilot->ground_expected());
    return s.world.clearance(p, radius + opt.clearance_cap, with_ground) - radius;
  }

  void check_contact() {
    const double c = body_clearance();
    r.min_clearance_m = std::min(r.min_clearance_m, c);
    const bool now_touching = c <= 0.0;
    if (now_touching && !touching) ++r.collisions;
    touching = now_touching;
  }

  [[nodiscard]] FaultTargets fault_targets() {
    return {mavlink ? &mavlink->link : nullptr, can ? &can->bus : nullptr};
  }

  void log_sample() {
    TrajectorySample t;
    t.t = now_s();
    t.truth = truth();
    t.estimate = est;
    t.setpoint = last.setpoint;
    t.yaw = yaw();
    t.speed = uav ? uav->velocity().norm() : std::abs(car->speed());
    t.clearance = body_clearance();
    t.state = last.state;
    r.trajectory.push_back(t);
  }
};

template <void (Loop::*Fn)()>
void task(void* ctx) {
  (static_cast<Loop*>(ctx)->*Fn)();
}

}  // namespace

RunResult run_scenario(const Scenario& s, std::uint64_t seed, const RunOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  Loop loop(s, seed, opt);
  auto& r = loop.r;
  r.name = s.name;
  r.vehicle = s.vehicle == VehicleKind::Uav ? "uav" : "car";
  r.planner = s.planner.kind;
  r.straight_line_m = (s.goal - s.start).norm();
  r.min_clearance_m = opt.clearance_cap;
  r.outcome = "timeout";

  const auto tick_us = static_cast<std::uint32_t>(std::lround(1e6 / s.physics_hz));
  const double sensor_hz = s.vehicle == VehicleKind::Uav ? s.camera.rate_hz : s.scanner.rate_hz;
  // The firmware's task table, as on the targets: sense, plan, stream setpoints (50 Hz).
  // A linked run's companion runs its own table (VehicleRuntime) and only the camera is here.
  const SchedulerTask table[] = {
      {"sense", period_us(sensor_hz, tick_us), tick_us, &task<&Loop::sense>, &loop},
      {"setpoint", period_us(50.0, tick_us), tick_us, &task<&Loop::send_setpoint>, &loop},
      {"plan", period_us(s.planner.rate_hz, tick_us), tick_us, &task<&Loop::plan>, &loop},
  };
  const std::size_t tasks = loop.mavlink ? 1u : 3u;
  Scheduler<3> scheduler;
  if (scheduler.configure(table, tasks, tick_us) != SchedulerError::None) {
    throw std::runtime_error(s.file + ": cannot build the task table (physics_hz / rates)");
  }
  const double dt = tick_us * 1e-6;
  const auto contact_every = std::max<long>(1, std::lround(0.02 / dt));  // 50 Hz contact checks
  const auto end_us = static_cast<port::Micros>(s.time_limit * 1e6);
  long step = 0;
  port::Micros t = 0;
  while (!loop.done && t < end_us) {
    // The firmware's tick at time t, then the world moves on to t + tick.
    if (opt.faults) opt.faults->on_tick(static_cast<double>(t) * 1e-6, loop.fault_targets());
    scheduler.run_until_us(loop.clock, t + tick_us);
    if (loop.mavlink) loop.run_companion(t + tick_us);
    if (loop.done) break;
    loop.physics(dt);
    if (++step % contact_every == 0) loop.check_contact();
    t += tick_us;
    loop.clock.sleep_until_us(t);
  }
  if (r.outcome == "timeout") {
    r.mission_time_s = loop.now_s();
    r.refused_why = loop.mavlink ? loop.mavlink->companion->goal_refused() : loop.last.goal_refused;
    if (!r.refused_why.empty()) r.outcome = "refused";
  }
  loop.check_contact();
  loop.log_sample();
  r.final_error_m = (loop.truth() - s.goal).norm();
  r.success = r.outcome == "arrived" && r.collisions == 0;
  const std::vector<double>& times = loop.mavlink ? loop.mavlink->companion->plan_us : loop.plan_times;
  r.plan_step_us = {percentile(times, 0.5), percentile(times, 0.99), percentile(times, 1.0)};
  if (loop.can) {
    r.setpoints_sent = loop.can->actuators.counters().vesc_commands;
    r.setpoint_hash = loop.can->actuators.frame_hash();
  } else if (loop.mavlink) {
    const SimAutopilot& ap = *loop.mavlink->autopilot;
    r.setpoints_sent = ap.setpoints_received();
    r.setpoint_hash = ap.setpoint_hash().value();
  }
  if (loop.mavlink) {
    r.learned_occupied = loop.mavlink->companion->learned_occupied();
    r.learned_resolution = loop.mavlink->companion->learned_resolution();
  } else {
    r.learned_occupied = loop.planner->learned_occupied();
    r.learned_resolution = loop.planner->learned_resolution();
  }
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

}  // namespace cella::sim
