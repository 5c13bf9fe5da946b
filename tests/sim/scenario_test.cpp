// Scenario files: a complete file reads back every field; each kind of mistake names the file,
// the line and the field; a goal inside an obstacle is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "cella/sim/scenario.hpp"

using cella::sim::parse_scenario;
using cella::sim::ScenarioError;

namespace {
const char* kGood = R"(name: wall test
vehicle: uav
seed: 42
start: [0, 0, 2.5]
goal: [7, 0, 2.5]
goal_tolerance: 0.4
time_limit: 90
world:
  ground: 0
  primitives:
    - wall: {from: [3.5, -3], to: [3.5, 3], thickness: 0.3, z: [0, 5]}
    - box: {min: [10, 10, 0], max: [11, 12, 3], yaw_deg: 30}
    - cylinder: {center: [-5, 2], radius: 0.4, z: [0, 6]}
sensor: {type: depth_camera, fov_deg: [90, 60], resolution: [32, 24], range: 6, rate_hz: 10,
         noise_std: 0.005, dropout: 0.01}
estimate: {noise_std: 0.01, drift_std: 0.02}
planner: {grid: 0.3, cell_size: 9, w1: 1, w2: 0.5, visit_weight: 0.4}
uav: {radius: 0.3, max_speed_xy: 1.5}
)";

// Parses `text`, expects a ScenarioError, returns it.
ScenarioError error_of(const std::string& text) {
  try {
    parse_scenario(text, "bad.yaml");
  } catch (const ScenarioError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return ScenarioError("", 0, "", "");
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}
}  // namespace

TEST(Scenario, CompleteFileReadsEveryField) {
  const auto s = parse_scenario(kGood, "dir/good.yaml");
  EXPECT_EQ(s.name, "wall test");
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.goal, cella::sim::Vec3d(7, 0, 2.5));
  EXPECT_DOUBLE_EQ(s.goal_tolerance, 0.4);
  ASSERT_EQ(s.world.boxes.size(), 2u);  // the wall is a turned box
  EXPECT_NEAR(s.world.boxes[1].yaw, M_PI / 6, 1e-12);
  ASSERT_EQ(s.world.cylinders.size(), 1u);
  EXPECT_EQ(s.camera.width, 32);
  EXPECT_DOUBLE_EQ(s.camera.fov_h_deg, 90);
  EXPECT_DOUBLE_EQ(s.camera.dropout, 0.01);
  EXPECT_DOUBLE_EQ(s.estimate.drift_std, 0.02);
  EXPECT_EQ(s.planner.cell_size, 9);
  EXPECT_DOUBLE_EQ(s.planner.w2, 0.5);
  EXPECT_DOUBLE_EQ(s.planner.visit_weight, 0.4);
  EXPECT_TRUE(s.planner.route_guidance);  // the profile's guidance unless turned off
  EXPECT_FALSE(
      parse_scenario(replace(kGood, "visit_weight: 0.4}", "visit_weight: 0.4, route_guidance: false}"),
                     "off.yaml")
          .planner.route_guidance);
  EXPECT_DOUBLE_EQ(s.uav.max_speed_xy, 1.5);
  EXPECT_NEAR(*s.world.raycast(s.start, cella::sim::Vec3d(1, 0, 0), 10), 3.35, 1e-12);
}

TEST(Scenario, MistakesNameFileLineAndField) {
  struct Case {
    std::string from, to, field;
    int line;
    std::string words;
  };
  const Case cases[] = {
      {"vehicle: uav", "vehicle: boat", "vehicle", 2, "uav' or 'car"},
      {"seed: 42\n", "seed: 42\nspeed: 3\n", "speed", 4, "unknown key"},
      {"goal: [7, 0, 2.5]", "goal: [7, 0]", "goal", 5, "list of 3"},
      {"goal_tolerance: 0.4", "goal_tolerance: -1", "goal_tolerance", 6, "> 0"},
      {"range: 6", "range: six", "sensor.range", 14, "expected a number"},
      {"radius: 0.4", "radius: 0", "world.primitives[2].cylinder.radius", 13, "> 0"},
      {"z: [0, 5]", "z: [5, 0]", "world.primitives[0].wall.z", 11, "z_max > z_min"},
      {"- box:", "- sphere:", "world.primitives[1]", 12, "unknown primitive"},
      {"dropout: 0.01", "dropout: 1.5", "sensor.dropout", 15, "[0, 1)"},
      {"cell_size: 9", "cell_size: 2.5", "planner.cell_size", 17, "whole number"},
      {"max_speed_xy: 1.5", "max_speed: 1.5", "uav.max_speed", 18, "unknown key"},
      {"time_limit: 90\n", "time_limit: 90\nmission_end: disarm\n", "mission_end", 8,
       "'hold', 'land' or 'rtl'"},
      {"time_limit: 90\n", "time_limit: 90\nwaypoints: [[1, 2]]\n", "waypoints[0]", 8, "list of 3"},
      {"time_limit: 90\n", "time_limit: 90\nstart_on_ground: yes please\n", "start_on_ground", 8,
       "true or false"},
      {"time_limit: 90\n", "time_limit: 90\nautopilot: inav\n", "autopilot", 8, "'px4' or 'ardupilot'"},
      {"visit_weight: 0.4}", "visit_weight: 0.4, route_guidance: off}", "planner.route_guidance", 17,
       "true or false"},
  };
  for (const auto& c : cases) {
    const auto e = error_of(replace(kGood, c.from, c.to));
    EXPECT_EQ(e.file, "bad.yaml");
    EXPECT_EQ(e.field, c.field) << e.what();
    EXPECT_EQ(e.line, c.line) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.words), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.yaml:" + std::to_string(c.line) + ":"), std::string::npos);
  }
}

TEST(Scenario, MissingFieldsAndBrokenYamlAreNamed) {
  auto e = error_of(replace(kGood, "goal: [7, 0, 2.5]\n", ""));
  EXPECT_EQ(e.field, "goal");
  EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos);
  e = error_of(replace(kGood, "start: [0, 0, 2.5]", "start: [0, 0, 2.5"));
  EXPECT_GE(e.line, 4);
  EXPECT_NE(std::string(e.what()).find("YAML"), std::string::npos) << e.what();
  e = error_of(replace(kGood, "world:\n  ground: 0\n", "world:\n  grid: {file: nowhere.map}\n  ground: 0\n"));
  EXPECT_EQ(e.field, "world.grid.file");
  EXPECT_NE(std::string(e.what()).find("nowhere.map"), std::string::npos) << e.what();
}

TEST(Scenario, GoalOrStartInsideAnObstacleIsRefused) {
  auto e = error_of(replace(kGood, "goal: [7, 0, 2.5]", "goal: [3.5, 0, 2.5]"));
  EXPECT_EQ(e.field, "goal");
  EXPECT_EQ(e.line, 5);
  EXPECT_NE(std::string(e.what()).find("inside an obstacle"), std::string::npos);
  // Inside the inflation (0.3 radius) but outside the wall itself: refused too.
  e = error_of(replace(kGood, "goal: [7, 0, 2.5]", "goal: [3.85, 0, 2.5]"));
  EXPECT_EQ(e.field, "goal");
  e = error_of(replace(kGood, "start: [0, 0, 2.5]", "start: [0, 0, 0.1]"));  // in the ground
  EXPECT_EQ(e.field, "start");
  EXPECT_NO_THROW(parse_scenario(replace(kGood, "goal: [7, 0, 2.5]", "goal: [3.5, 0, 5.5]"), "ok.yaml"));
}

TEST(Scenario, WaypointsAndTheMissionEndAreRead) {
  const auto s =
      parse_scenario(replace(kGood, "time_limit: 90\n",
                             "time_limit: 90\nwaypoints: [[1, 2, 3], [4, 5, 6]]\nmission_end: land\n"),
                     "w.yaml");
  ASSERT_EQ(s.waypoints.size(), 2u);
  EXPECT_EQ(s.waypoints[1], cella::sim::Vec3d(4, 5, 6));
  EXPECT_EQ(s.mission_end, "land");
}

TEST(Scenario, AUavStartsOnTheGroundWithItsAutopilot) {
  const auto s = parse_scenario(
      replace(kGood, "time_limit: 90\n", "time_limit: 90\nstart_on_ground: true\nautopilot: ardupilot\n"),
      "g.yaml");
  EXPECT_TRUE(s.start_on_ground);
  EXPECT_EQ(s.start.z(), 0.0) << "on the ground, which is then no obstacle at the start";
  EXPECT_EQ(s.autopilot, "ardupilot");
  EXPECT_EQ(parse_scenario(kGood, "a.yaml").autopilot, "px4");
  EXPECT_FALSE(parse_scenario(kGood, "a.yaml").start_on_ground);
}

TEST(Scenario, TheReadmeExampleIsAValidScenario) {
  std::ifstream f(std::string(CELLA_SOURCE_DIR) + "/host_sim/README.md");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string readme = ss.str();
  const auto section = readme.find("## Scenario format");
  ASSERT_NE(section, std::string::npos);
  const auto begin = readme.find("```yaml\n", section);
  ASSERT_NE(begin, std::string::npos);
  const auto end = readme.find("```", begin + 8);
  const std::string text = readme.substr(begin + 8, end - begin - 8);
  // Relative paths in the example are written as from host_sim/scenarios/.
  const auto s =
      parse_scenario(text, std::string(CELLA_SOURCE_DIR) + "/host_sim/scenarios/readme-example.yaml");
  EXPECT_EQ(s.name, "wall");
  EXPECT_TRUE(s.world.grid != nullptr);
  EXPECT_TRUE(s.world.octree != nullptr);
  EXPECT_EQ(s.world.boxes.size(), 6u);  // wall, box, beam and the door frame's two posts and lintel
  EXPECT_EQ(s.camera.width, 320);
  EXPECT_FALSE(s.planner.unknown_is_free);  // the documented default: only known-free space is committed
  EXPECT_EQ(s.planner.escape_z_levels, 0);
}
