// The closed loop and the cella-sim command line: shipped scenarios arrive without
// collisions, a seed reproduces a run bit for bit, bad files exit 2 and are not flown.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cella/drivers/mavlink.hpp"
#include "cella/sim/output.hpp"
#include "cella/sim/run.hpp"
#include "cella/sim/scenario.hpp"

using namespace cella::sim;

namespace {
std::string scenario_path(const std::string& name) {
  return std::string(CELLA_SOURCE_DIR) + "/host_sim/scenarios/" + name + ".yaml";
}
std::string tmp_dir(const std::string& name) {
  const auto d =
      std::filesystem::temp_directory_path() / ("cella_sim_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}
std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
// Runs cella-sim with `args`; returns the exit status, stderr in `err`.
int cella_sim(const std::string& args, std::string& err) {
  const std::string errfile = tmp_dir("stderr") + "/err.txt";
  const std::string cmd = std::string(CELLA_SIM_EXE) + " " + args + " 2>" + errfile + " >/dev/null";
  const int raw = std::system(cmd.c_str());
  err = slurp(errfile);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}
}  // namespace

class ShippedScenario : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedScenario, ArrivesWithZeroCollisions) {
  const auto s = load_scenario(scenario_path(GetParam()));
  const auto r = run_scenario(s, s.seed, RunOptions{});
  EXPECT_EQ(r.outcome, "arrived") << GetParam();
  EXPECT_EQ(r.collisions, 0) << GetParam();
  EXPECT_TRUE(r.success);
  EXPECT_GT(r.min_clearance_m, 0.0);
  EXPECT_LT(r.final_error_m, s.goal_tolerance + 0.3);  // the estimate's drift is the rest
  EXPECT_GE(r.path_length_m, r.straight_line_m * 0.95);
  EXPECT_GT(r.nodes_evaluated, 0u);
  EXPECT_GT(r.sensor_batches, 0u);
  // The opening scenarios: the wall (x = 4, 0.3 m thick) is crossed through its door or window
  // (the bounds in door_wall.yaml and window_wall.yaml), not flown round at its end.
  struct Opening {
    const char* name;
    double y_lo, y_hi, z_lo, z_hi;
  };
  for (const Opening& o :
       {Opening{"door_wall", 2.0, 4.6, 0.0, 4.0}, Opening{"window_wall", 0.7, 3.3, 1.3, 3.7}}) {
    if (std::string(GetParam()) != o.name) continue;
    const TrajectorySample* crossing = nullptr;
    for (const auto& sample : r.trajectory) {
      if (sample.truth.x() >= 4.0) {
        crossing = &sample;
        break;
      }
    }
    ASSERT_NE(crossing, nullptr) << o.name;
    EXPECT_GT(crossing->truth.y(), o.y_lo) << o.name << " crosses the wall at t " << crossing->t;
    EXPECT_LT(crossing->truth.y(), o.y_hi) << o.name << " crosses the wall at t " << crossing->t;
    EXPECT_GT(crossing->truth.z(), o.z_lo) << o.name;
    EXPECT_LT(crossing->truth.z(), o.z_hi) << o.name;
  }
}

INSTANTIATE_TEST_SUITE_P(Paper, ShippedScenario,
                         ::testing::Values("wall", "long_distance", "car_goal_6_60", "car_goal_15_50",
                                           "car_goal_30_43", "campus_scan", "u_trap", "door_wall",
                                           "window_wall"));

TEST(ClosedLoop, ShippedScenariosUseTheKnownFreePolicy) {
  // The documented unknown-space policy is the default: no shipped scenario opts out of it.
  for (const char* name : {"wall", "long_distance", "car_goal_6_60", "car_goal_15_50", "car_goal_30_43",
                           "campus_scan", "u_trap", "door_wall", "window_wall"}) {
    EXPECT_FALSE(load_scenario(scenario_path(name)).planner.unknown_is_free) << name;
  }
}

TEST(ClosedLoop, UTrapDeadEndIsDetectedAndLeftThroughTheMouth) {
  // The cup spans x 4..7.2, |y| <= 2.4 (walls 12 m tall); the goal (11, 0) lies behind its
  // closed end. Measured: when the vehicle enters the cup, when the escape starts (stall
  // detection), when it is out of the cup again (back through the mouth, x < 4) and arrival.
  // The escape's own test: tx2_uav's route guidance leads out of the cup before the stall watch
  // fires (ShippedScenario flies that), so this run flies without it.
  // The coarse camera (24 x 18 rays): with the dense one the unguided escape descends to ~0.7 m in
  // the cup (the ground it sees is known free, the space above is not) and alternates escape and
  // avoidance for minutes (arrives at 284 s with seed 3).
  auto s = load_scenario(scenario_path("u_trap"));
  s.planner.route_guidance = false;
  s.camera.width = 24;
  s.camera.height = 18;
  s.camera.noise_std = 0.005;
  const auto r = run_scenario(s, s.seed, RunOptions{});
  ASSERT_EQ(r.outcome, "arrived");
  double t_enter = -1, t_escape = -1, t_out = -1;
  for (const auto& sample : r.trajectory) {
    if (t_enter < 0 && sample.truth.x() > 4.0 && std::abs(sample.truth.y()) < 2.0) t_enter = sample.t;
    if (t_escape < 0 && sample.state.find("escape") != std::string::npos) t_escape = sample.t;
    if (t_escape >= 0 && t_out < 0 && (sample.truth.x() < 4.0 || std::abs(sample.truth.y()) > 2.4)) {
      t_out = sample.t;
    }
  }
  ASSERT_GE(t_enter, 0.0) << "the vehicle never went into the cup";
  ASSERT_GE(t_escape, t_enter) << "no dead-end escape";
  ASSERT_GE(t_out, t_escape) << "never left the cup";
  const double detect_steps = (t_escape - t_enter) * s.planner.rate_hz;
  const double leave_steps = (t_out - t_escape) * s.planner.rate_hz;
  std::printf(
      "u_trap: entered the cup at %.1f s, escape after %.0f steps, out of the cup %.0f steps later, "
      "arrived at %.1f s\n",
      t_enter, detect_steps, leave_steps, r.mission_time_s);
  // Detection is the stall watch (stall_steps without progress) plus the approach to the end wall.
  EXPECT_GE(detect_steps, s.planner.stall_steps);
  EXPECT_LE(detect_steps, s.planner.stall_steps + 200);
  EXPECT_LE(leave_steps, 300);  // measured 35 (3.5 s) with seed 3 over MAVLink
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GT(r.min_clearance_m, 0.0);
  // The same seed flies the same escape.
  const auto again = run_scenario(s, s.seed, RunOptions{});
  EXPECT_EQ(summary_json(r, false), summary_json(again, false));
  ASSERT_EQ(r.trajectory.size(), again.trajectory.size());
  for (std::size_t i = 0; i < r.trajectory.size(); ++i)
    ASSERT_EQ(r.trajectory[i].truth, again.trajectory[i].truth) << i;
}

TEST(ClosedLoop, SameSeedSameSummaryAndTrajectoryOtherSeedDiffers) {
  const auto s = load_scenario(scenario_path("wall"));
  const auto a = run_scenario(s, 11, RunOptions{});
  const auto b = run_scenario(s, 11, RunOptions{});
  const auto c = run_scenario(s, 12, RunOptions{});
  EXPECT_EQ(summary_json(a, false), summary_json(b, false));
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (std::size_t i = 0; i < a.trajectory.size(); ++i) {
    ASSERT_EQ(a.trajectory[i].truth, b.trajectory[i].truth) << i;
    ASSERT_EQ(a.trajectory[i].estimate, b.trajectory[i].estimate) << i;
    ASSERT_EQ(a.trajectory[i].setpoint, b.trajectory[i].setpoint) << i;
  }
  EXPECT_NE(summary_json(a, false), summary_json(c, false)) << "the seed must reach noise and drift";
}

TEST(ClosedLoop, WithoutAvoidanceTheWallIsHitAndCounted) {
  // The collision counter against a known crash: the direct reference flies through the wall.
  auto s = load_scenario(scenario_path("wall"));
  s.planner.kind = "direct";
  const auto r = run_scenario(s, 1, RunOptions{});
  EXPECT_GE(r.collisions, 1);
  EXPECT_FALSE(r.success);
  EXPECT_LT(r.min_clearance_m, 0.0);
}

// A goal the map holds inside the wall (0.37 m from its face: clear of the body in the world,
// but within a voxel of it) is offered again every period, as the vehicle's runtime does, and
// the run ends "refused" with the reason, not "timeout" and not an exception.
TEST(ClosedLoop, AGoalTheNavigatorKeepsRefusingEndsTheRunRefused) {
  auto s = load_scenario(scenario_path("wall"));
  s.goal = Vec3d(3.35 - 0.37, 0.0, 2.5);
  s.time_limit = 5.0;
  const auto r = run_scenario(s, 1, RunOptions{});
  EXPECT_EQ(r.outcome, "refused");
  EXPECT_EQ(r.refused_why, "inside an obstacle");
  // summary.json says why, so a refused run reads as one without the trajectory.
  EXPECT_NE(summary_json(r).find("\"refused_why\": \"inside an obstacle\""), std::string::npos)
      << summary_json(r);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_LT(r.path_length_m, 0.5) << "a refused goal is not flown to";
}

TEST(Cli, RunWritesSummaryTrajectoryAndPlots) {
  const auto out = tmp_dir("cli_run");
  std::string err;
  ASSERT_EQ(
      cella_sim("run " + scenario_path("wall") + " " + scenario_path("car_goal_30_43") + " --out " + out,
                err),
      0)
      << err;
  const auto summary = slurp(out + "/summary.json");
  for (const char* key :
       {"\"scenarios\"", "\"name\"", "\"vehicle\"", "\"success\"", "\"collisions\"", "\"min_clearance_m\"",
        "\"path_length_m\"", "\"straight_line_m\"", "\"mission_time_s\"", "\"nodes_evaluated\"",
        "\"plan_step_us\"", "\"p50\"", "\"p99\"", "\"max\"", "\"setpoints_sent\"", "\"mavlink_capture\"",
        "\"can_capture\""}) {
    EXPECT_NE(summary.find(key), std::string::npos) << key;
  }
  EXPECT_NE(summary.find("\"name\": \"car_goal_30_43\""), std::string::npos);
  for (const char* f : {"trajectory.csv", "world.json", "map.csv", "top.png", "side.png"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/wall/" + f)) << f;
    EXPECT_GT(std::filesystem::file_size(out + "/wall/" + f), 10u) << f;
  }
  EXPECT_NE(slurp(out + "/wall/trajectory.csv").find("t,x,y,z,"), std::string::npos);
}

TEST(Cli, MalformedScenarioExitsTwoNamingFileLineAndField) {
  const auto dir = tmp_dir("cli_bad");
  const std::string bad = dir + "/bad.yaml";
  std::string text = slurp(scenario_path("wall"));
  text.replace(text.find("range: 5"), 8, "range: -5");
  std::ofstream(bad) << text;
  std::string err;
  EXPECT_EQ(cella_sim("run " + bad + " --out " + dir + "/out --no-plots", err), 2);
  EXPECT_NE(err.find("bad.yaml:"), std::string::npos) << err;
  EXPECT_NE(err.find("sensor.range"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/summary.json")) << "nothing may be run";
  EXPECT_EQ(cella_sim("check " + bad, err), 2);
  EXPECT_EQ(cella_sim("run --out " + dir, err), 2) << "missing scenario argument";
  EXPECT_EQ(cella_sim("check " + scenario_path("wall"), err), 0) << err;
}

TEST(Cli, GoalInsideAnObstacleIsRefusedNotFlown) {
  const auto dir = tmp_dir("cli_goal");
  const std::string bad = dir + "/goal_in_wall.yaml";
  std::string text = slurp(scenario_path("wall"));
  text.replace(text.find("goal: [7, 0, 2.5]"), 17, "goal: [3.5, 0, 2.5]");
  std::ofstream(bad) << text;
  std::string err;
  EXPECT_EQ(cella_sim("run " + bad + " --out " + dir + "/out --no-plots", err), 2);
  EXPECT_NE(err.find("inside an obstacle"), std::string::npos) << err;
  EXPECT_NE(err.find("field 'goal'"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/summary.json"));
}

TEST(ClosedLoop, LongDistanceFliesThroughOffboardLinkAndSimulatedPx4WithATlog) {
  const auto s = load_scenario(scenario_path("long_distance"));
  ASSERT_EQ(s.uav.link, "mavlink");
  RunOptions opt;
  opt.capture_dir = tmp_dir("tlog");
  const auto r = run_scenario(s, s.seed, opt);
  EXPECT_TRUE(r.success);
  ASSERT_EQ(r.mavlink_capture, opt.capture_dir + "/mavlink.tlog");
  // Read the .tlog back: records of an 8-byte big-endian microsecond stamp and one frame.
  std::ifstream f(r.mavlink_capture, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  cella::drivers::mavlink::Parser parser;
  std::uint32_t heartbeats = 0, setpoints = 0, positions = 0, acks = 0;
  std::size_t at = 0;
  std::uint64_t last_stamp = 0;
  while (at + 8 + 12 <= bytes.size()) {
    std::uint64_t stamp = 0;
    for (int i = 0; i < 8; ++i) stamp = (stamp << 8) | static_cast<std::uint8_t>(bytes[at + i]);
    EXPECT_GE(stamp, last_stamp);
    last_stamp = stamp;
    const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data() + at + 8);
    ASSERT_EQ(p[0], 0xFD) << "record at " << at;
    const std::size_t len = 10u + p[1] + 2u + ((p[2] & 1u) ? 13u : 0u);
    parser.push(p, len, [&](const cella::drivers::mavlink::Frame& fr, cella::drivers::mavlink::ParseResult) {
      heartbeats += fr.msgid == 0;
      positions += fr.msgid == 32;
      acks += fr.msgid == 77;
      setpoints += fr.msgid == 84;
    });
    at += 8 + len;
  }
  EXPECT_EQ(at, bytes.size());
  EXPECT_EQ(parser.counters().crc_errors, 0u);
  EXPECT_GE(acks, 2u);                                                          // mode and arm
  EXPECT_GT(heartbeats, 2 * static_cast<std::uint32_t>(r.mission_time_s) - 4);  // both sides at 1 Hz
  EXPECT_GT(positions, 25 * static_cast<std::uint32_t>(r.mission_time_s));
  // setpoints_sent counts what the simulated PX4 received: the last frame may still be on the
  // line when the run ends.
  EXPECT_LE(r.setpoints_sent, setpoints);
  EXPECT_GE(r.setpoints_sent + 1u, setpoints);
}

TEST(ClosedLoop, CarDrivesThroughCarActuationOnTheCanBusWithACandumpLog) {
  const auto s = load_scenario(scenario_path("car_goal_30_43"));
  ASSERT_EQ(s.car.link, "can");
  RunOptions opt;
  opt.capture_dir = tmp_dir("candump");
  const auto r = run_scenario(s, s.seed, opt);
  EXPECT_TRUE(r.success);
  ASSERT_EQ(r.can_capture, opt.capture_dir + "/can.log");
  std::ifstream f(r.can_capture);
  std::string line;
  int rpm_frames = 0, rpm_moving = 0, reverse = 0, lines = 0, drive_frames = 0;
  while (std::getline(f, line)) {
    ++lines;
    // "(0000000000.020000) can0 00000301#00000000"
    ASSERT_EQ(line[0], '(') << line;
    const auto hash = line.find('#');
    ASSERT_NE(hash, std::string::npos) << line;
    const std::string id = line.substr(line.find("can0 ") + 5, hash - line.find("can0 ") - 5);
    // VESC SET_DUTY, SET_CURRENT, SET_RPM to controller 1: what the simulated VESC drives on.
    drive_frames += id == "00000001" || id == "00000101" || id == "00000301";
    if (id == "00000301") {  // VESC SET_RPM to controller 1
      ++rpm_frames;
      const auto erpm = static_cast<std::int32_t>(std::stoul(line.substr(hash + 1, 8), nullptr, 16));
      rpm_moving += erpm > 1000;
      reverse += erpm < 0;
    }
  }
  EXPECT_GT(lines, 1000);
  // 50 Hz drive commands over the mission, most of them moving forward.
  EXPECT_GT(rpm_frames, static_cast<int>(40 * r.mission_time_s));
  EXPECT_GT(rpm_moving, rpm_frames / 2);
  // setpoints_sent counts the drive commands the simulated VESC received: every one sent but
  // the last few, still on the bus when the car arrives.
  EXPECT_LE(static_cast<long>(r.setpoints_sent), drive_frames);
  EXPECT_GE(static_cast<long>(r.setpoints_sent) + 6L, drive_frames);
  (void)reverse;
}
