#include <gtest/gtest.h>

#include "node_config.hpp"

namespace {

using namespace cella::node;

std::optional<NodeConfig> parse(const std::string& text, ConfigError& e) {
  auto ini = IniFile::parse(text, "t.conf", e);
  if (!ini) return std::nullopt;
  return load_node_config(*ini, e);
}

const char* kMinimal = "[mavlink]\ndevice = /dev/ttyUSB0\n[goal]\nx = 1\ny = 2\nz = 3\n";

TEST(NodeConfig, TheShippedExampleLoads) {
  ConfigError e;
  const auto c = load_node_config(CELLA_NODE_EXAMPLE_CONF, e);
  ASSERT_TRUE(c) << e.message;
  EXPECT_EQ(c->mavlink_device, "/dev/ttyTHS2");
  EXPECT_EQ(c->mavlink_baud, 921600u);
  EXPECT_EQ(c->component_id, 191);
  EXPECT_EQ(c->vehicle, VehicleType::Uav);
  EXPECT_DOUBLE_EQ(c->goal_x, 7.0);
  EXPECT_DOUBLE_EQ(c->goal_z, 2.5);
  EXPECT_EQ(c->fifo_priority, 50);
  EXPECT_DOUBLE_EQ(c->map_resolution_m, 0.1);
  EXPECT_DOUBLE_EQ(c->map_max_range_m, 8.0);
  EXPECT_EQ(c->cell_size, 7);
  EXPECT_DOUBLE_EQ(c->view_half_angle_rad, 0.75);
  EXPECT_DOUBLE_EQ(c->visit_weight, 0.2);
  EXPECT_TRUE(c->route_guidance);
  const auto unguided = parse(std::string(kMinimal) + "[planner]\nroute_guidance = off\n", e);
  ASSERT_TRUE(unguided) << e.message;
  EXPECT_FALSE(unguided->route_guidance);
  EXPECT_EQ(c->points_bind, "127.0.0.1");
  ASSERT_EQ(c->points_allow_from.size(), 1u);
}

TEST(NodeConfig, DefaultsFillWhatIsLeftOut) {
  ConfigError e;
  const auto c = parse(kMinimal, e);
  ASSERT_TRUE(c) << e.message;
  EXPECT_EQ(c->points_bind, "127.0.0.1");  // loopback unless configured
  EXPECT_EQ(c->autopilot, AutopilotProfile::Px4);
  EXPECT_DOUBLE_EQ(c->goal_y, 2.0);
  // Values other than the defaults reach the config (the shipped example uses the defaults).
  const auto set =
      parse(std::string(kMinimal) + "[vehicle]\nview_half_angle = 1.2\n[planner]\nvisit_weight = 0.5\n", e);
  ASSERT_TRUE(set) << e.message;
  EXPECT_DOUBLE_EQ(set->view_half_angle_rad, 1.2);
  EXPECT_DOUBLE_EQ(set->visit_weight, 0.5);
  EXPECT_DOUBLE_EQ(c->view_half_angle_rad, 0.75);
  EXPECT_DOUBLE_EQ(c->visit_weight, 0.2);
  // A section may be opened again later in the file.
  EXPECT_TRUE(parse(std::string(kMinimal) + "[mavlink]\nbaud = 57600\n", e)) << e.message;
}

void expect_error(const std::string& text, const std::string& want) {
  ConfigError e;
  EXPECT_FALSE(parse(text, e)) << text;
  EXPECT_NE(e.message.find(want), std::string::npos) << "got: " << e.message << "\nwanted: " << want;
}

TEST(NodeConfig, ErrorsNameFileLineAndKey) {
  expect_error(std::string(kMinimal) + "[vehicle]\nradius = -1\n",
               "t.conf:8: [vehicle] radius: -1 is out of range");
  expect_error(std::string(kMinimal) + "[vehicle]\nradius = wide\n",
               "t.conf:8: [vehicle] radius: 'wide' is not a number");
  expect_error(std::string(kMinimal) + "[vehicle]\nradius = nan\n",
               "t.conf:8: [vehicle] radius: 'nan' is not a number");
  expect_error(std::string(kMinimal) + "[vehicle]\nradus = 1\n", "t.conf:8: [vehicle] radus: unknown key");
  expect_error(std::string(kMinimal) + "[vehicle]\ntype = boat\n",
               "[vehicle] type: 'boat' is not one of car, uav");
  expect_error(std::string(kMinimal) + "[mavlink]\nbaud = 12\n", "[mavlink] baud: 12 is out of range");
  expect_error(std::string(kMinimal) + "[goal]\nx = 5\n", "t.conf:8: [goal] x: duplicate (first on line 4)");
  expect_error("[mavlink]\ndevice = /dev/x\n[goal]\nx = 1\ny = 2\n", "[goal] x, y and z are required");
  expect_error("[goal]\nx = 1\ny = 2\nz = 3\n", "nothing to drive");
  expect_error("x = 1\n", "t.conf:1: key outside any [section]");
  expect_error("[goal\n", "t.conf:1: malformed section header");
  expect_error("[goal]\njunk\n", "t.conf:2: expected 'key = value'");
  expect_error("[can]\ninterface = can0\n[vehicle]\ntype = car\n[goal]\nx = 1\ny = 2\nz = 3\n",
               "[mavlink] device: required for the vehicle's pose (type car)");
  expect_error(std::string(kMinimal) + "[map]\nresolution = 2\n",
               "t.conf:8: [map] resolution: 2 is out of range");
  expect_error(std::string(kMinimal) + "[node]\nfifo_priority = 100\n",
               "[node] fifo_priority: 100 is out of range");
  expect_error(std::string(kMinimal) + "[vehicle]\nview_half_angle = 0\n",
               "[vehicle] view_half_angle: 0 is out of range");
  expect_error(std::string(kMinimal) + "[planner]\ncell_size = 1\n",
               "[planner] cell_size: 1 is out of range");
  expect_error(std::string(kMinimal) + "[planner]\nroute_guidance = maybe\n",
               "[planner] route_guidance: 'maybe' is not one of off, on");
  expect_error(std::string(kMinimal) + "[mavlink]\nsigning_key = 1234\n",
               "signing_key: must be 64 hex digits");
}

TEST(NodeConfig, MissingFileIsAClearError) {
  ConfigError e;
  EXPECT_FALSE(load_node_config("/nonexistent/cella.conf", e));
  EXPECT_EQ(e.message, "/nonexistent/cella.conf: cannot open the configuration file");
}

TEST(NodeConfig, AllowListIsParsed) {
  ConfigError e;
  const auto c =
      parse(std::string(kMinimal) + "[points]\nbind = 0.0.0.0\nallow_from = 127.0.0.1, 10.0.0.7\n", e);
  ASSERT_TRUE(c) << e.message;
  ASSERT_EQ(c->points_allow_from.size(), 2u);
  EXPECT_EQ(c->points_allow_from[1], "10.0.0.7");
}

TEST(NodeConfig, MissionWaypointsAndEndAreParsed) {
  ConfigError e;
  const auto c = parse(std::string(kMinimal) + "[mission]\nwaypoints = 1, 2, 3; -4.5, 0, 2\nend = land\n", e);
  ASSERT_TRUE(c) << e.message;
  ASSERT_EQ(c->waypoints.size(), 2u);
  EXPECT_DOUBLE_EQ(c->waypoints[1][0], -4.5);
  EXPECT_DOUBLE_EQ(c->waypoints[1][2], 2.0);
  EXPECT_EQ(c->mission_end, cella::drivers::MissionEnd::Land);
  expect_error(std::string(kMinimal) + "[mission]\nwaypoints = 1, 2; 3, 4, 5\n",
               "t.conf:8: [mission] waypoints: '1, 2' is not 'x, y, z'");
  expect_error(std::string(kMinimal) + "[mission]\nwaypoints = 1, 2, nan\n",
               "[mission] waypoints: '1, 2, nan'");
  std::string many = "[mission]\nwaypoints = ";
  for (int i = 0; i < 16; ++i) many += "1, 1, 1; ";
  expect_error(std::string(kMinimal) + many + "\n", "[mission] waypoints: at most 15");
  expect_error(std::string(kMinimal) + "[mission]\nend = disarm\n",
               "[mission] end: a uav ends with hold, land or rtl");
  expect_error(std::string(kMinimal) + "[vehicle]\ntype = car\n[mission]\nend = land\n",
               "[mission] end: a car ends with hold or disarm");
  expect_error(std::string(kMinimal) + "[mission]\nend = crash\n", "[mission] end: 'crash' is not one of");
}

TEST(NodeConfig, GiveUpIsNeverOrAtLeastASecond) {
  ConfigError e;
  EXPECT_DOUBLE_EQ(parse(kMinimal, e)->give_up_after_s, 0.0) << "keeps trying by default";
  const auto c = parse(std::string(kMinimal) + "[mission]\ngive_up_after = 30\n", e);
  ASSERT_TRUE(c) << e.message;
  EXPECT_DOUBLE_EQ(c->give_up_after_s, 30.0);
  expect_error(std::string(kMinimal) + "[mission]\ngive_up_after = 0.5\n",
               "t.conf:8: [mission] give_up_after: 0 (never) or 1 .. 3600 s");
  expect_error(std::string(kMinimal) + "[mission]\ngive_up_after = 4000\n", "[mission] give_up_after: 4000");
}

TEST(NodeConfig, TheAutopilotsMissionNeedsNoGoal) {
  ConfigError e;
  EXPECT_EQ(parse(kMinimal, e)->mission_source, NodeConfig::MissionSource::Config);
  const auto c = parse("[mavlink]\ndevice = /dev/ttyUSB0\n[mission]\nsource = autopilot\nend = land\n", e);
  ASSERT_TRUE(c) << e.message;
  EXPECT_EQ(c->mission_source, NodeConfig::MissionSource::Autopilot);
  EXPECT_FALSE(c->goal_set);
  expect_error("[mavlink]\ndevice = /dev/ttyUSB0\n",
               "[goal] x, y and z are required (or [mission] source = autopilot)");
  expect_error(std::string(kMinimal) + "[mission]\nsource = autopilot\nwaypoints = 1, 2, 3\n",
               "t.conf:9: [mission] waypoints: not with source = autopilot");
  expect_error(std::string(kMinimal) + "[mission]\nsource = gcs\n", "[mission] source: 'gcs' is not one of");
}

TEST(NodeConfig, TakeoffAltitudeIsAUavsAndNotNegative) {
  ConfigError e;
  const auto c = parse(std::string(kMinimal) + "[mission]\ntakeoff_altitude = 2.5\n", e);
  ASSERT_TRUE(c) << e.message;
  EXPECT_DOUBLE_EQ(c->takeoff_altitude_m, 2.5);
  EXPECT_DOUBLE_EQ(parse(kMinimal, e)->takeoff_altitude_m, 0.0) << "starts in the air by default";
  expect_error(std::string(kMinimal) + "[mission]\ntakeoff_altitude = -1\n",
               "[mission] takeoff_altitude: -1");
  expect_error(std::string(kMinimal) + "[vehicle]\ntype = car\n[mission]\ntakeoff_altitude = 1\n",
               "[mission] takeoff_altitude: only a uav takes off");
}

}  // namespace
