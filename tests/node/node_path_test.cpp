// One stack: cella_node's own loop (NodeLoop, configured from an INI file) flown through a
// shipped scenario with the simulator's serial link, CAN bus, sensor and simulated PX4 / VESC in
// place of its devices sends the vehicle the same stream, bit for bit, as `cella-sim run` of
// that scenario (whose companion is the shared VehicleRuntime of the tx2_uav / tx2_car
// profile). The hash is the vehicle's: the simulated PX4's over every
// SET_POSITION_TARGET_LOCAL_NED it received, the simulated VESC and servo's over every CAN
// frame. The vehicles also start on the ground and take off by each autopilot's own rules
// (the simulated PX4 and ArduCopter, FromTheGround), checked from the run's .tlog.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cella/drivers/mavlink.hpp"
#include "cella/drivers/mavlink_messages.hpp"
#include "cella/sim/companion.hpp"
#include "cella/sim/run.hpp"
#include "cella/sim/scenario.hpp"
#include "node_config.hpp"
#include "node_loop.hpp"

namespace {

using namespace cella;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A shipped scenario (host_sim/scenarios/NAME.yaml) and its vehicle in cella_node's keys
// (tests/node/NAME.conf), kept alike: flown with `autopilot` (both files name px4), a car on
// MAVLink (ArduRover drives it, no CAN bus) with `car_on_mavlink`; mission() adds one [mission]
// key to the file.
struct NodeFlight {
  sim::Scenario s;
  std::string conf;
  void mission(const std::string& key, const std::string& value) {
    conf += "\n[mission]\n" + key + " = " + value + "\n";
  }
  void end(const std::string& how) {
    s.mission_end = how;
    mission("end", how);
  }
};

NodeFlight shipped(const std::string& name, const std::string& autopilot = "px4",
                   bool car_on_mavlink = false) {
  NodeFlight x{sim::load_scenario(std::string(CELLA_SCENARIOS) + "/" + name + ".yaml"),
               read_text(std::string(CELLA_NODE_CONFS) + "/" + name + ".conf")};
  x.s.autopilot = autopilot;
  const std::string px4_line = "autopilot = px4";
  x.conf.replace(x.conf.find(px4_line), px4_line.size(), "autopilot = " + autopilot);
  if (car_on_mavlink) {
    x.s.car.link = "mavlink";
    const auto can_at = x.conf.find("[can]");
    x.conf.erase(can_at, x.conf.find("[vehicle]") - can_at);
  }
  return x;
}

// cella_node's loop as the simulator's companion. With `stop_at_us` the node is stopped then
// as a signal stops it (NodeLoop::shutdown's steps on the simulator's clock); after that the
// process has exited, and each step only reports a plan period with nobody following, so the
// run keeps logging the vehicle.
class NodeCompanion final : public sim::Companion {
 public:
  NodeCompanion(const std::string& conf_text, const sim::CompanionLinks& links, port::Micros stop_at_us = 0)
      : clock_(links.clock), stop_at_us_(stop_at_us) {
    node::ConfigError ce;
    auto ini = node::IniFile::parse(conf_text, "node.conf", ce);
    if (!ini) throw std::runtime_error(ce.message);
    auto config = node::load_node_config(*ini, ce);
    if (!config) throw std::runtime_error(ce.message);
    node::NodeDevices d;
    d.clock = &links.clock;
    d.serial = &links.mavlink;
    d.points = &links.points;
    d.can = links.can;
    node::OpenError oe;
    loop_ = node::NodeLoop::open(*config, oe, d);
    if (!loop_) throw std::runtime_error(oe.message);
  }
  void run_until_us(port::Micros end_us) override {
    if (stop_at_us_ == 0 || (!stopping_ && end_us <= stop_at_us_)) {
      loop_->run_until_us(end_us);
      return;
    }
    if (!stopping_) {
      loop_->run_until_us(stop_at_us_);
      loop_->begin_shutdown();
      stopping_ = true;
      running_ = true;
    }
    while (running_ && clock_.now_us() < end_us) {
      running_ = loop_->shutdown_step();
      clock_.sleep_until_us(std::min(clock_.now_us() + node::NodeLoop::kShutdownStepUs, end_us));
    }
    if (clock_.now_us() < end_us) clock_.sleep_until_us(end_us);
    stopped_plan_ = loop_->last_plan();
    stopped_plan_.following = false;
    ++steps_after_stop_;
  }
  std::uint64_t plan_periods() const override { return loop_->plan_periods() + steps_after_stop_; }
  const drivers::PlanReport& last_plan() const override {
    return stopping_ ? stopped_plan_ : loop_->last_plan();
  }

 private:
  port::Clock& clock_;
  port::Micros stop_at_us_;
  bool stopping_ = false, running_ = false;
  std::uint64_t steps_after_stop_ = 0;
  drivers::PlanReport stopped_plan_{};
  std::unique_ptr<node::NodeLoop> loop_;
};

sim::RunResult fly_node(const sim::Scenario& s, std::uint64_t seed, const std::string& conf_text,
                        const std::string& capture_dir = std::string(), port::Micros stop_at_us = 0) {
  sim::RunOptions o;
  o.capture_dir = capture_dir;
  o.companion = [&](const sim::Scenario&, const sim::CompanionLinks& l) {
    return std::make_unique<NodeCompanion>(conf_text, l, stop_at_us);
  };
  return sim::run_scenario(s, seed, o);
}

struct Flights {
  sim::Scenario scenario;
  std::string conf;
  sim::RunResult sim_run, node_run;
};

// The shipped scenario and its vehicle in cella_node's keys, flown both ways once.
const Flights& flights(const std::string& scenario) {
  static std::map<std::string, Flights> cache;
  auto it = cache.find(scenario);
  if (it != cache.end()) return it->second;
  Flights x;
  NodeFlight setup = shipped(scenario);
  x.scenario = std::move(setup.s);
  x.conf = std::move(setup.conf);
  x.sim_run = sim::run_scenario(x.scenario, x.scenario.seed, sim::RunOptions{});
  x.node_run = fly_node(x.scenario, x.scenario.seed, x.conf);
  return cache.emplace(scenario, std::move(x)).first->second;
}

struct Case {
  const char* scenario;
  const char* changed_key;  ///< a line of the file and its replacement
  const char* changed_to;
};

class NodePath : public ::testing::TestWithParam<Case> {};

TEST_P(NodePath, ShippedScenarioArrivesThroughCellaNodesLoop) {
  const auto& f = flights(GetParam().scenario);
  EXPECT_EQ(f.node_run.outcome, "arrived");
  EXPECT_EQ(f.node_run.collisions, 0);
  EXPECT_GT(f.node_run.setpoints_sent, 100u);
}

TEST_P(NodePath, StreamEqualsTheSimulatorsBitForBit) {
  const auto& f = flights(GetParam().scenario);
  ASSERT_EQ(f.sim_run.outcome, "arrived");
  EXPECT_NE(f.sim_run.setpoint_hash, 0u);
  EXPECT_EQ(f.node_run.setpoints_sent, f.sim_run.setpoints_sent);
  EXPECT_EQ(f.node_run.setpoint_hash, f.sim_run.setpoint_hash)
      << "cella_node's loop and cella-sim's companion sent different streams";
  EXPECT_EQ(f.node_run.plan_steps, f.sim_run.plan_steps);
}

// The comparison sees a one-key difference in the file.
TEST_P(NodePath, OneChangedKeyChangesTheStream) {
  const auto& f = flights(GetParam().scenario);
  std::string conf = f.conf;
  const std::string key = GetParam().changed_key;
  const auto at = conf.find(key);
  ASSERT_NE(at, std::string::npos);
  conf.replace(at, key.size(), GetParam().changed_to);
  const sim::RunResult changed = fly_node(f.scenario, f.scenario.seed, conf);
  EXPECT_NE(changed.setpoint_hash, f.sim_run.setpoint_hash);
}

INSTANTIATE_TEST_SUITE_P(
    Shipped, NodePath,
    ::testing::Values(Case{"wall", "safety_margin = 0.3", "safety_margin = 0.4"},
                      Case{"car_goal_30_43", "safety_margin = 0.3", "safety_margin = 0.4"}),
    [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.scenario); });

// --- the end of the mission, through cella_node's loop ---------------------------------------

std::string capture_dir(const std::string& name) {
  const auto d =
      std::filesystem::temp_directory_path() / ("cella_node_path_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

// What the companion sent, read back from the run's .tlog (8-byte stamp + frame records), and
// the altitude the autopilot reported around it.
struct Sent {
  int setpoints = 0, setpoints_after_end = 0, non_finite = 0, end_commands = 0;
  std::uint16_t end_command = 0;
  int takeoff_commands = 0;
  float takeoff_altitude = 0;
  /// Setpoints sent after the first NAV_TAKEOFF before the reported altitude first came within
  /// 0.3 m of the take-off altitude (ArduCopter would end its climb for them).
  int setpoints_during_climb = 0;
  bool climbed = false;
  float max_reported_altitude = 0;  ///< m, ENU z from LOCAL_POSITION_NED
};

// Each frame of a run's .tlog (8-byte stamp + frame records), in order.
template <class F>
void for_each_frame(const std::string& path, F&& f) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
  drivers::mavlink::Parser parser;
  std::size_t at = 0;
  while (at + 8 + 12 <= bytes.size()) {
    const std::uint8_t* p = bytes.data() + at + 8;
    const std::size_t n = 10u + p[1] + 2u + ((p[2] & 1u) ? 13u : 0u);
    if (p[0] != 0xFD || at + 8 + n > bytes.size()) break;
    parser.push(p, n, [&](const drivers::mavlink::Frame& fr, drivers::mavlink::ParseResult r) {
      if (r == drivers::mavlink::ParseResult::Frame) f(fr);
    });
    at += 8 + n;
  }
}

Sent read_tlog(const std::string& path, std::uint16_t end_command) {
  namespace mav = drivers::mavlink;
  Sent out;
  float altitude = 0;
  for_each_frame(path, [&](const mav::Frame& fr) {
    mav::LocalPositionNed lp;
    if (fr.compid == 1 && mav::decode_message(fr, lp)) {
      altitude = -lp.z;
      if (out.takeoff_commands > 0 && altitude >= out.takeoff_altitude - 0.3f) out.climbed = true;
      out.max_reported_altitude = std::max(out.max_reported_altitude, altitude);
    }
    if (fr.compid != 191) return;  // the companion's frames
    mav::SetPositionTargetLocalNed sp;
    mav::CommandLong cmd;
    if (mav::decode_message(fr, sp)) {
      ++out.setpoints;
      if (out.end_commands > 0) ++out.setpoints_after_end;
      if (out.takeoff_commands > 0 && !out.climbed) ++out.setpoints_during_climb;
      for (float v : {sp.x, sp.y, sp.z, sp.vx, sp.vy, sp.vz, sp.afx, sp.afy, sp.afz, sp.yaw})
        if (!std::isfinite(v)) ++out.non_finite;
    } else if (mav::decode_message(fr, cmd) && cmd.command == end_command &&
               !(end_command == mav::kCmdComponentArmDisarm && cmd.param[0] != 0.0f)) {  // a disarm
      ++out.end_commands;
    } else if (mav::decode_message(fr, cmd) && cmd.command == mav::kCmdNavTakeoff) {
      ++out.takeoff_commands;
      out.takeoff_altitude = cmd.param[6];
    }
  });
  return out;
}

struct EndCase {
  const char* end;
  std::uint16_t command;
};

class MissionEnd : public ::testing::TestWithParam<EndCase> {};

// The shipped wall scenario with the mission's end set in both files: cella_node's loop and
// cella-sim's companion send the same stream, the autopilot takes the vehicle down and
// disarms, and after the end command no setpoint goes out.
TEST_P(MissionEnd, TheAutopilotEndsTheMissionAsConfigured) {
  NodeFlight w = shipped("wall");
  w.end(GetParam().end);
  sim::Scenario& s = w.s;
  const std::string& conf = w.conf;
  s.time_limit = 300.0;  // rtl climbs to PX4's RTL_RETURN_ALT (60 m) first
  sim::RunOptions o;
  o.capture_dir = capture_dir(std::string("sim_") + GetParam().end);
  const sim::RunResult sim_run = sim::run_scenario(s, s.seed, o);
  const sim::RunResult node_run =
      fly_node(s, s.seed, conf, capture_dir(std::string("node_") + GetParam().end));
  EXPECT_EQ(node_run.outcome, "arrived");
  EXPECT_EQ(node_run.collisions, 0);
  EXPECT_EQ(node_run.setpoint_hash, sim_run.setpoint_hash);
  ASSERT_FALSE(node_run.trajectory.empty());
  const auto& last = node_run.trajectory.back();
  EXPECT_LT(last.truth.z(), 0.1) << "on the ground";
  EXPECT_LT(last.speed, 0.1);
  if (std::string(GetParam().end) == "rtl") {
    EXPECT_LT((last.truth - s.start).head<2>().norm(), 0.5) << "back at the launch point";
  } else {
    EXPECT_LT((last.truth - s.goal).head<2>().norm(), 0.6) << "down at the goal";
  }
  const Sent sent = read_tlog(node_run.mavlink_capture, GetParam().command);
  EXPECT_GT(sent.setpoints, 100);
  EXPECT_GE(sent.end_commands, 1);
  EXPECT_EQ(sent.setpoints_after_end, 0);
  EXPECT_EQ(sent.non_finite, 0);
}

INSTANTIATE_TEST_SUITE_P(Px4, MissionEnd,
                         ::testing::Values(EndCase{"land", drivers::mavlink::kCmdNavLand},
                                           EndCase{"rtl", drivers::mavlink::kCmdNavReturnToLaunch}),
                         [](const ::testing::TestParamInfo<EndCase>& i) { return std::string(i.param.end); });

// A mission of three waypoints (two, then the goal) in both files: cella_node's loop flies them
// in order past the wall and sends the same stream as cella-sim's companion.
TEST(Mission, WaypointsAreFlownInOrderThroughCellaNodesLoop) {
  NodeFlight w = shipped("wall");
  w.s.waypoints = {sim::Vec3d(2.0, -3.5, 2.5), sim::Vec3d(5.0, -3.5, 2.5)};  // around the wall's end
  w.mission("waypoints", "2, -3.5, 2.5; 5, -3.5, 2.5");
  const sim::Scenario& s = w.s;
  const std::string& conf = w.conf;
  const sim::RunResult sim_run = sim::run_scenario(s, s.seed, sim::RunOptions{});
  const sim::RunResult node_run = fly_node(s, s.seed, conf);
  EXPECT_EQ(node_run.outcome, "arrived");
  EXPECT_EQ(node_run.collisions, 0);
  EXPECT_NE(node_run.setpoint_hash, 0u);
  EXPECT_EQ(node_run.setpoint_hash, sim_run.setpoint_hash);
  // Each waypoint is passed within the goal tolerance (plus the 10 Hz log's spacing), in order.
  std::size_t next = 0;
  for (const auto& t : node_run.trajectory) {
    if (next < s.waypoints.size() && (t.truth - s.waypoints[next]).norm() < s.goal_tolerance + 0.2) ++next;
  }
  EXPECT_EQ(next, s.waypoints.size()) << "waypoints reached in order: " << next;
  EXPECT_LT((node_run.trajectory.back().truth - s.goal).norm(), s.goal_tolerance + 0.1);
  // It flew the legs: no shorter than the polyline start -> waypoints -> goal.
  double legs = 0.0;
  sim::Vec3d from = s.start;
  for (const sim::Vec3d& w : s.waypoints) legs += (w - from).norm(), from = w;
  legs += (s.goal - from).norm();
  EXPECT_GE(node_run.path_length_m, legs - 2.0 * s.goal_tolerance);
}

// --- from the ground, with each autopilot's own rules --------------------------------------

struct GroundCase {
  const char* name;
  const char* autopilot;  ///< the scenario's and [mavlink] autopilot
};

class FromTheGround : public ::testing::TestWithParam<GroundCase> {};

// The wall scenario from the ground, disarmed: cella_node's loop gets the autopilot to take
// off (ArduCopter: NAV_TAKEOFF in GUIDED, no setpoint while it climbs; PX4: OFFBOARD and the
// navigator's TakeOff climb), flies past the wall to the goal and lands there
// ([mission] end = land); the autopilot disarms on the ground.
TEST_P(FromTheGround, TakesOffArrivesAndLandsThroughCellaNodesLoop) {
  const std::string ap = GetParam().autopilot;
  NodeFlight w = shipped("wall", ap);
  w.s.start_on_ground = true;
  w.s.start.z() = 0.0;
  w.s.time_limit = 200.0;
  w.end("land");
  w.mission("takeoff_altitude", "2.5");
  const sim::Scenario& s = w.s;
  const std::string& conf = w.conf;
  const sim::RunResult sim_run = sim::run_scenario(s, s.seed, sim::RunOptions{});
  const sim::RunResult run = fly_node(s, s.seed, conf, capture_dir(std::string("ground_") + GetParam().name));
  EXPECT_EQ(run.outcome, "arrived");
  EXPECT_EQ(run.collisions, 0);
  EXPECT_EQ(run.setpoint_hash, sim_run.setpoint_hash) << "cella_node's loop and cella-sim's companion differ";
  ASSERT_FALSE(run.trajectory.empty());
  EXPECT_LT(run.trajectory.front().truth.z(), 0.05) << "starts on the ground";
  const auto& last = run.trajectory.back();
  EXPECT_LT(last.truth.z(), 0.1) << "landed";
  EXPECT_LT(last.speed, 0.1);
  EXPECT_LT((last.truth - s.goal).head<2>().norm(), 0.6) << "down at the goal";
  const Sent sent = read_tlog(run.mavlink_capture, drivers::mavlink::kCmdNavLand);
  EXPECT_GT(sent.setpoints, 100);
  EXPECT_GE(sent.end_commands, 1);
  EXPECT_EQ(sent.setpoints_after_end, 0);
  EXPECT_EQ(sent.non_finite, 0);
  EXPECT_GT(sent.max_reported_altitude, 2.2f) << "it climbed to the mission's altitude";
  if (ap == "ardupilot") {
    EXPECT_GE(sent.takeoff_commands, 1);
    EXPECT_FLOAT_EQ(sent.takeoff_altitude, 2.5f);
    EXPECT_EQ(sent.setpoints_during_climb, 0) << "a GUIDED target would end ArduCopter's climb";
  } else {
    EXPECT_EQ(sent.takeoff_commands, 0) << "PX4 takes off in OFFBOARD from the climb setpoint";
  }
  std::printf("[ measured ] %s from the ground: mission %.1f s, path %.1f m, %d setpoints, top %.2f m\n",
              GetParam().name, run.mission_time_s, run.path_length_m, sent.setpoints,
              static_cast<double>(sent.max_reported_altitude));
}

INSTANTIATE_TEST_SUITE_P(Autopilots, FromTheGround,
                         ::testing::Values(GroundCase{"px4", "px4"}, GroundCase{"arducopter", "ardupilot"}),
                         [](const ::testing::TestParamInfo<GroundCase>& i) {
                           return std::string(i.param.name);
                         });

// The shipped car scenario driven by ArduRover over MAVLink instead of its own VESC and servo:
// cella_node's loop takes Rover to GUIDED, arms it, streams body-frame speed and heading
// targets, and at the goal ([mission] end = disarm) stops streaming and disarms it; Rover's
// output goes neutral and the car rolls to a stop there.
TEST(ArduRover, DrivesToTheGoalStopsAndDisarmsThroughCellaNodesLoop) {
  NodeFlight c = shipped("car_goal_30_43", "ardupilot", /*car_on_mavlink=*/true);
  c.end("disarm");
  const sim::Scenario& s = c.s;
  const std::string& conf = c.conf;
  const sim::RunResult sim_run = sim::run_scenario(s, s.seed, sim::RunOptions{});
  const sim::RunResult run = fly_node(s, s.seed, conf, capture_dir("ardurover"));
  EXPECT_EQ(run.outcome, "arrived");
  EXPECT_EQ(run.collisions, 0);
  EXPECT_GT(run.setpoints_sent, 100u);
  EXPECT_EQ(run.setpoint_hash, sim_run.setpoint_hash) << "cella_node's loop and cella-sim's companion differ";
  ASSERT_FALSE(run.trajectory.empty());
  EXPECT_LT(run.trajectory.front().speed, 0.01) << "starts at rest";
  const auto& last = run.trajectory.back();
  EXPECT_LT(last.speed, 0.01) << "stopped";
  EXPECT_LT((last.truth - s.goal).head<2>().norm(), s.goal_tolerance + 1.0) << "at the goal";
  const Sent sent = read_tlog(run.mavlink_capture, drivers::mavlink::kCmdComponentArmDisarm);
  EXPECT_GT(sent.setpoints, 100);
  EXPECT_GE(sent.end_commands, 1) << "the disarm";
  EXPECT_EQ(sent.setpoints_after_end, 0);
  EXPECT_EQ(sent.non_finite, 0);
  std::printf(
      "[ measured ] ArduRover: mission %.1f s, path %.1f m, %d setpoints, stopped %.2f m from the goal\n",
      run.mission_time_s, run.path_length_m, sent.setpoints, (last.truth - s.goal).head<2>().norm());
}

// The shipped car on its own VESC and servo with the VESC firmware's defaults: its status
// frames are off (SimCarCan sends none), so cella_node warns once in its log; the car still
// arrives, and at the goal ([mission] end = disarm) every drive command is a stop (RPM 0)
// until the car is at rest. Read back from the run's candump log.
TEST(VescDefaults, CellaWarnsOfTheSilentVescAndTheCarStopsAtTheGoal) {
  NodeFlight c = shipped("car_goal_30_43");
  c.end("disarm");
  const sim::Scenario& s = c.s;
  const std::string& conf = c.conf;
  ::testing::internal::CaptureStderr();
  const sim::RunResult run = fly_node(s, s.seed, conf, capture_dir("vesc_defaults"));
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(run.outcome, "arrived");
  EXPECT_EQ(run.collisions, 0);
  const std::string warning = "warning: no VESC status from controller 1";
  const auto first = log.find(warning);
  EXPECT_NE(first, std::string::npos) << "cella_node says the VESC's status is off";
  EXPECT_EQ(log.find(warning, first + 1), std::string::npos) << "once, not every status period";
  ASSERT_FALSE(run.trajectory.empty());
  EXPECT_LT(run.trajectory.back().speed, 0.01) << "at rest";
  // candump -L lines: "(seconds) can0 ID#DATA"; the VESC's SET_RPM is extended id 0x301.
  std::ifstream in(run.can_capture);
  std::string line;
  int drive = 0, moving_after_end = 0, beyond_limit = 0;
  while (std::getline(in, line)) {
    double t = 0;
    char id[16] = {}, data[32] = {};
    if (std::sscanf(line.c_str(), "(%lf) can0 %15[0-9A-F]#%31[0-9A-F]", &t, id, data) != 3) continue;
    if (std::string(id) != "00000301" || std::string(data).size() != 8) continue;
    ++drive;
    const auto erpm = static_cast<std::int32_t>(std::stoul(data, nullptr, 16));
    if (std::abs(erpm) > 20000) ++beyond_limit;
    if (t > run.mission_time_s + 0.25 && erpm != 0) ++moving_after_end;
  }
  EXPECT_GT(drive, 100);
  EXPECT_EQ(beyond_limit, 0) << "every RPM within vesc_max_erpm";
  EXPECT_EQ(moving_after_end, 0) << "after the goal only stops";
  std::printf("[ measured ] VESC defaults: mission %.1f s, %d SET_RPM frames, stopped at %.1f s\n",
              run.mission_time_s, drive, run.trajectory.back().t);
}

}  // namespace

namespace {

// The companion's mission-protocol frames in a run's .tlog, in order.
struct MissionFrames {
  int list_requests = 0, item_requests = 0, acks_accepted = 0, goto_acks_accepted = 0;
  std::vector<std::uint16_t> reached;
};

MissionFrames read_mission_frames(const std::string& path) {
  namespace mav = drivers::mavlink;
  MissionFrames out;
  for_each_frame(path, [&](const mav::Frame& fr) {
    if (fr.compid != 191) return;
    mav::MissionRequestList list;
    mav::MissionRequestInt req;
    mav::MissionAck ack;
    mav::MissionItemReached reached;
    mav::CommandAck cack;
    if (mav::decode_message(fr, list)) ++out.list_requests;
    if (mav::decode_message(fr, req)) ++out.item_requests;
    if (mav::decode_message(fr, ack) && ack.type == 0) ++out.acks_accepted;
    if (mav::decode_message(fr, reached)) out.reached.push_back(reached.seq);
    if (mav::decode_message(fr, cack) && cack.command == mav::kCmdDoReposition && cack.result == 0)
      ++out.goto_acks_accepted;
  });
  return out;
}

// The wall scenario's mission of three waypoints as the simulated autopilot's own (uploaded
// as a ground station does: PX4 in the local NED frame; ArduPilot with home as item 0 and the
// waypoints in latitude, longitude and altitude above home): cella_node's loop with
// [mission] source = autopilot downloads it, flies it in order, reports each item reached by
// the autopilot's numbering, and sends the same stream as cella-sim's companion.
struct MissionCase {
  const char* autopilot;
  int items;                           ///< MISSION_REQUEST_INTs: the mission's items
  std::vector<std::uint16_t> reached;  ///< the waypoints' item numbers
};

class AutopilotMission : public ::testing::TestWithParam<MissionCase> {};

TEST_P(AutopilotMission, IsDownloadedAndFlownInOrder) {
  const std::string ap = GetParam().autopilot;
  NodeFlight w = shipped("wall", ap);
  w.s.waypoints = {sim::Vec3d(2.0, -3.5, 2.5), sim::Vec3d(5.0, -3.5, 2.5)};
  w.s.mission_source = "autopilot";
  w.mission("source", "autopilot");
  const sim::Scenario& s = w.s;
  const std::string& conf = w.conf;
  const sim::RunResult sim_run = sim::run_scenario(s, s.seed, sim::RunOptions{});
  const sim::RunResult node_run = fly_node(s, s.seed, conf, capture_dir("autopilot_mission_" + ap));
  EXPECT_EQ(node_run.outcome, "arrived");
  EXPECT_EQ(node_run.collisions, 0);
  EXPECT_NE(node_run.setpoint_hash, 0u);
  EXPECT_EQ(node_run.setpoint_hash, sim_run.setpoint_hash);
  std::size_t next = 0;
  for (const auto& t : node_run.trajectory) {
    if (next < s.waypoints.size() && (t.truth - s.waypoints[next]).norm() < s.goal_tolerance + 0.2) ++next;
  }
  EXPECT_EQ(next, s.waypoints.size()) << "waypoints reached in order: " << next;
  EXPECT_LT((node_run.trajectory.back().truth - s.goal).norm(), s.goal_tolerance + 0.1);
  const MissionFrames m = read_mission_frames(node_run.mavlink_capture);
  EXPECT_EQ(m.list_requests, 1);
  EXPECT_EQ(m.item_requests, GetParam().items);
  EXPECT_EQ(m.acks_accepted, 1);
  EXPECT_EQ(m.reached, GetParam().reached);
}

INSTANTIATE_TEST_SUITE_P(Autopilots, AutopilotMission,
                         ::testing::Values(MissionCase{"px4", 3, {0, 1, 2}},
                                           MissionCase{"ardupilot", 4, {1, 2, 3}}),
                         [](const ::testing::TestParamInfo<MissionCase>& i) {
                           return std::string(i.param.autopilot);
                         });

// A ground station's go-to in flight (COMMAND_INT DO_REPOSITION, routed by the autopilot) sends
// the vehicle to a new destination on this side of the wall instead of the goal behind it;
// cella_node's loop and cella-sim's companion answer and fly it alike.
TEST(Mission, AGroundStationsGoToChangesTheDestinationInFlight) {
  NodeFlight w = shipped("wall");
  w.s.goto_time_s = 8.0;
  w.s.goto_position = sim::Vec3d(1.0, 3.5, 2.0);
  const sim::Scenario& s = w.s;
  const std::string& conf = w.conf;
  const sim::RunResult sim_run = sim::run_scenario(s, s.seed, sim::RunOptions{});
  const sim::RunResult node_run = fly_node(s, s.seed, conf, capture_dir("goto"));
  EXPECT_EQ(node_run.outcome, "arrived");
  EXPECT_EQ(node_run.collisions, 0);
  EXPECT_EQ(node_run.setpoint_hash, sim_run.setpoint_hash);
  ASSERT_FALSE(node_run.trajectory.empty());
  EXPECT_LT((node_run.trajectory.back().truth - s.goto_position).norm(), s.goal_tolerance + 0.1);
  double max_x = -1e9;
  bool moved_before = false;
  for (const auto& t : node_run.trajectory) {
    max_x = std::max(max_x, t.truth.x());
    if (t.t < s.goto_time_s && t.truth.x() > 0.5) moved_before = true;
  }
  EXPECT_TRUE(moved_before) << "it was flying toward the goal when the go-to came";
  EXPECT_LT(max_x, 3.5 - 0.35) << "it never went past the wall to the old goal";
  EXPECT_EQ(read_mission_frames(node_run.mavlink_capture).goto_acks_accepted, 1);
}

}  // namespace

namespace {

// --- stopping cella_node in flight (SIGINT / SIGTERM), per autopilot ------------------------

struct StopCase {
  const char* name;
  const char* scenario;
  const char* autopilot;  ///< scenario and [mavlink] autopilot
  bool car_on_mavlink;    ///< ArduRover drives the car (no CAN)
  const char* end;        ///< [mission] end
  std::uint16_t end_command;
};

class StopInFlight : public ::testing::TestWithParam<StopCase> {};

// cella_node is stopped 12 s into the shipped flight or drive, as a signal stops it: it ends
// the mission as configured (a UAV lands, a car stops and is disarmed), nothing non-finite
// goes out, no setpoint follows the end command, and the vehicle comes to rest.
TEST_P(StopInFlight, EndsTheMissionAndTheVehicleStops) {
  const StopCase& k = GetParam();
  NodeFlight x = shipped(k.scenario, k.autopilot, k.car_on_mavlink);
  x.s.time_limit = 40.0;
  x.end(k.end);
  const sim::Scenario& s = x.s;
  const std::string& conf = x.conf;
  const port::Micros stop_at = 12000000;
  const sim::RunResult run = fly_node(s, s.seed, conf, capture_dir(std::string("stop_") + k.name), stop_at);
  EXPECT_EQ(run.collisions, 0);
  ASSERT_FALSE(run.trajectory.empty());
  double speed_at_stop = 0.0;
  for (const auto& t : run.trajectory)
    if (t.t <= 12.0) speed_at_stop = t.speed;
  EXPECT_GT(speed_at_stop, 0.2) << "it was moving when it was stopped";
  const auto& last = run.trajectory.back();
  EXPECT_GT(last.t, 30.0);
  EXPECT_LT(last.speed, 0.05) << "at rest";
  if (s.vehicle == sim::VehicleKind::Uav) EXPECT_LT(last.truth.z(), 0.1) << "landed";
  if (!run.mavlink_capture.empty() && (s.vehicle == sim::VehicleKind::Uav || k.car_on_mavlink)) {
    const Sent sent = read_tlog(run.mavlink_capture, k.end_command);
    EXPECT_GT(sent.setpoints, 50);
    EXPECT_GE(sent.end_commands, 1);
    EXPECT_EQ(sent.setpoints_after_end, 0);
    EXPECT_EQ(sent.non_finite, 0);
  }
  if (!k.car_on_mavlink && s.vehicle == sim::VehicleKind::Car) {
    std::ifstream in(run.can_capture);  // candump -L: after the stop only SET_RPM 0
    std::string line;
    int drive = 0, moving_after_stop = 0;
    while (std::getline(in, line)) {
      double t = 0;
      char id[16] = {}, data[32] = {};
      if (std::sscanf(line.c_str(), "(%lf) can0 %15[0-9A-F]#%31[0-9A-F]", &t, id, data) != 3) continue;
      if (std::string(id) != "00000301" || std::string(data).size() != 8) continue;
      ++drive;
      if (t > 12.0 + 0.05 && std::stoul(data, nullptr, 16) != 0) ++moving_after_stop;
    }
    EXPECT_GT(drive, 100);
    EXPECT_EQ(moving_after_stop, 0);
  }
  std::printf("[ measured ] %s stopped at 12 s moving at %.2f m/s: at rest by %.1f s at z %.2f m\n", k.name,
              speed_at_stop, last.t, last.truth.z());
}

INSTANTIATE_TEST_SUITE_P(
    Autopilots, StopInFlight,
    ::testing::Values(
        StopCase{"px4", "wall", "px4", false, "land", drivers::mavlink::kCmdNavLand},
        StopCase{"arducopter", "wall", "ardupilot", false, "land", drivers::mavlink::kCmdNavLand},
        StopCase{"ardurover", "car_goal_30_43", "ardupilot", true, "disarm",
                 drivers::mavlink::kCmdComponentArmDisarm},
        StopCase{"vesc", "car_goal_30_43", "px4", false, "disarm", drivers::mavlink::kCmdComponentArmDisarm}),
    [](const ::testing::TestParamInfo<StopCase>& i) { return std::string(i.param.name); });

}  // namespace

namespace {

// A goal it cannot reach: the UAV starts inside a closed room (walls far taller than it may
// climb). With [mission] give_up_after = 20 the planner gives up once 20 s pass without the
// distance to the goal shrinking by 0.5 m, and the mission ends as configured: PX4 lands it in
// the room. Without give_up_after it keeps trying until the run's time limit.
TEST(GiveUp, ABoxedInUavEndsTheMissionAsConfigured) {
  const std::string room = R"(name: room
vehicle: uav
seed: 3
start: [0, 0, 2.5]
goal: [7, 0, 2.5]
time_limit: 90
give_up_after: 20
mission_end: land
world:
  ground: 0
  primitives:
    - box: {min: [2.0, -2.3, 0], max: [2.3, 2.3, 30]}
    - box: {min: [-2.3, -2.3, 0], max: [-2.0, 2.3, 30]}
    - box: {min: [-2.3, 2.0, 0], max: [2.3, 2.3, 30]}
    - box: {min: [-2.3, -2.3, 0], max: [2.3, -2.0, 30]}
sensor: {type: depth_camera, fov_deg: [87, 58], resolution: [24, 18], range: 5, rate_hz: 10,
         noise_std: 0.005, dropout: 0.01}
planner: {kind: cell_astar, rate_hz: 10, grid: 0.25, big_step: 1.0, cell_size: 7, avoidance_range: 3.0}
uav: {radius: 0.35, max_speed_xy: 1.0}
)";
  const sim::Scenario s = sim::parse_scenario(room, std::string(CELLA_SCENARIOS) + "/room.yaml");
  const std::string conf = read_text(std::string(CELLA_NODE_CONFS) + "/wall.conf") +
                           "\n[mission]\nend = land\ngive_up_after = 20\n";
  ::testing::internal::CaptureStderr();
  const sim::RunResult run = fly_node(s, s.seed, conf, capture_dir("give_up"));
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(run.outcome, "arrived");
  EXPECT_EQ(run.collisions, 0);
  EXPECT_NE(log.find("giving up on (7.00, 0.00, 2.50): no progress"), std::string::npos) << log;
  const Sent sent = read_tlog(run.mavlink_capture, drivers::mavlink::kCmdNavLand);
  EXPECT_GE(sent.end_commands, 1);
  EXPECT_EQ(sent.setpoints_after_end, 0);
  EXPECT_EQ(sent.non_finite, 0);
  ASSERT_FALSE(run.trajectory.empty());
  const auto& last = run.trajectory.back();
  EXPECT_LT(last.truth.z(), 0.1) << "landed in the room";
  EXPECT_LT(last.truth.head<2>().norm(), 2.0);
  // The same scenario without give-up keeps trying to the end: no end command at all.
  sim::Scenario keep = s;
  keep.give_up_after = 0.0;
  const std::string keep_conf =
      read_text(std::string(CELLA_NODE_CONFS) + "/wall.conf") + "\n[mission]\nend = land\n";
  const sim::RunResult kept = fly_node(keep, keep.seed, keep_conf, capture_dir("keep_trying"));
  EXPECT_EQ(read_tlog(kept.mavlink_capture, drivers::mavlink::kCmdNavLand).end_commands, 0);
  EXPECT_GT(kept.trajectory.back().truth.z(), 1.0) << "still in the air, trying";
  // cella-sim's companion gives up alike.
  const sim::RunResult sim_run = sim::run_scenario(s, s.seed, sim::RunOptions{});
  EXPECT_EQ(sim_run.setpoint_hash, run.setpoint_hash);
}

}  // namespace
