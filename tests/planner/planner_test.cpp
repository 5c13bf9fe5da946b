// Cell A*, the car variant, the dead-end escape and the navigators, on GridMap worlds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "alloc_guard.hpp"
#include "cella/car_search.hpp"
#include "cella/cell_search.hpp"
#include "cella/float_math.hpp"
#include "cella/navigator.hpp"
#include "expected_hash.hpp"
#include "grid_map.hpp"
#include "scenario.hpp"

namespace {

using cella::GoalError;
using cella::MissionState;
using cella::Occupancy;
using cella::PlanMode;
using cella::TransitionReason;
using cella::Vec3;
using cella::test::WallWorld;

using Search = cella::CellSearch<7, 2048, 48>;
using UavNav = cella::UavNavigator<Search>;
using CarNav = cella::CarNavigator<cella::CarSearch<5, 7>>;

// Big objects live on the heap of the test (not of the code under test), created before any guard.
template <class T>
std::unique_ptr<T> make_world() {
  return std::make_unique<T>(cella::test::wall_world_origin(), 0.2f);
}

cella::UavNavigatorConfig uav_config() {
  cella::UavNavigatorConfig c;
  c.search.vehicle_radius = 0.35f;
  c.search.grid = 0.3f;
  c.search.big_step = 0.6f;
  c.max_speed = 1.0f;
  c.max_accel = 1.5f;
  c.max_yaw_rate = 1.0f;
  return c;
}

TEST(FloatMath, AgreesWithLibmToSinglePrecision) {
  double worst_sin = 0.0, worst_cos = 0.0, worst_atan = 0.0;
  for (int i = -20000; i <= 20000; ++i) {
    const float a = static_cast<float>(i) * 0.001f;
    const double ad = static_cast<double>(a);
    worst_sin = std::max(worst_sin, std::fabs(static_cast<double>(cella::fmath::sin(a)) - std::sin(ad)));
    worst_cos = std::max(worst_cos, std::fabs(static_cast<double>(cella::fmath::cos(a)) - std::cos(ad)));
    const float y = std::sin(a * 1.3f) * 3.0f, x = std::cos(a * 0.7f) * 2.0f - 0.5f;
    const double at = std::atan2(static_cast<double>(y), static_cast<double>(x));
    worst_atan = std::max(worst_atan, std::fabs(static_cast<double>(cella::fmath::atan2(y, x)) - at));
  }
  EXPECT_LT(worst_sin, 3e-7);
  EXPECT_LT(worst_cos, 3e-7);
  EXPECT_LT(worst_atan, 5e-7);
  EXPECT_EQ(cella::fmath::atan2(0.0f, 0.0f), 0.0f);
  EXPECT_NEAR(static_cast<double>(cella::fmath::wrap_angle(7.0f)), 7.0 - 2.0 * M_PI, 1e-6);
  EXPECT_NEAR(static_cast<double>(cella::fmath::atan2(-1.0f, -1.0f)), -0.75 * M_PI, 3e-7);
}

TEST(CellSearch, OpenSpaceFliesTheStraightLineAndArrives) {
  auto map = make_world<WallWorld>();
  UavNav nav;
  ASSERT_TRUE(nav.configure(uav_config()));
  const Vec3 start(0.0f, 0.0f, 2.5f), goal(7.0f, 0.0f, 2.5f);
  const auto run = cella::test::fly(nav, *map, start, goal, 400, 0.0f);
  std::printf("open: steps %d fast %d avoid %d len %.2f\n", run.steps, run.fast_steps, run.avoid_steps,
              static_cast<double>(run.path_length));
  EXPECT_TRUE(run.arrived);
  EXPECT_EQ(run.avoid_steps, 0);
}

TEST(CellSearch, PaperWallTestGoesRoundAndArrives) {
  auto map = make_world<WallWorld>();
  cella::test::add_paper_wall(*map);
  UavNav nav;
  ASSERT_TRUE(nav.configure(uav_config()));
  const Vec3 start(0.0f, 0.0f, 2.5f), goal(7.0f, 0.0f, 2.5f);
  const auto run = cella::test::fly(nav, *map, start, goal, 1200, 4.0f);
  std::printf(
      "wall: steps %d fast %d avoid %d escape %d nopath %d len %.2f clear %.3f rev %d nodes %u hash 0x%08x\n",
      run.steps, run.fast_steps, run.avoid_steps, run.escape_steps, run.nopath_steps,
      static_cast<double>(run.path_length), static_cast<double>(run.min_clearance), run.heading_reversals,
      run.max_nodes, run.hash);
  EXPECT_TRUE(run.arrived);
  EXPECT_GE(run.min_clearance, 0.3f);
  EXPECT_GT(run.avoid_steps, 0);
}

TEST(Scenario, FixedScenariosGiveTheSharedSetpointHash) {
  auto map = make_world<WallWorld>();
  auto uav = std::make_unique<cella::UavNavigator<cella::test::ScenarioSearch>>();
  const auto run = cella::test::run_wall_scenario(*uav, *map);
  std::printf("wall scenario: arrived %d steps %d hash 0x%08x\n", run.arrived, run.steps, run.hash);
  EXPECT_TRUE(run.arrived);
  EXPECT_EQ(run.hash, cella::test::kWallScenarioSetpointHash);
  auto car = std::make_unique<cella::CarNavigator<cella::test::ScenarioCarSearch>>();
  const auto crun = cella::test::run_car_scenario(*car, *map);
  std::printf("car scenario: arrived %d steps %d hash 0x%08x steer %.3f rev %d clear %.3f\n", crun.arrived,
              crun.steps, crun.hash, static_cast<double>(crun.max_abs_steer), crun.reverse_steps,
              static_cast<double>(crun.min_clearance));
  EXPECT_TRUE(crun.arrived);
  EXPECT_EQ(crun.hash, cella::test::kCarScenarioSetpointHash);
}

// A U-shaped trap opening toward the start: greedy Cell A* runs into the cup; the escape
// search must get it out and the mission must still arrive.
template <class Map>
void add_u_trap(Map& map) {
  map.add_box(Vec3(4.0f, -2.0f, -1.0f), Vec3(4.4f, 2.0f, 6.0f));  // bottom of the cup
  map.add_box(Vec3(1.6f, 1.8f, -1.0f), Vec3(4.4f, 2.2f, 6.0f));   // arms
  map.add_box(Vec3(1.6f, -2.2f, -1.0f), Vec3(4.4f, -1.8f, 6.0f));
}

TEST(DeadEnd, UShapedTrapEscapesAndArrives) {
  auto map = make_world<WallWorld>();
  add_u_trap(*map);
  UavNav nav;
  auto cfg = uav_config();
  cfg.search.stall_steps = 40;
  ASSERT_TRUE(nav.configure(cfg));
  const auto run = cella::test::fly(nav, *map, Vec3(0.0f, 0.0f, 2.5f), Vec3(7.5f, 0.0f, 2.5f), 3000, 4.0f);
  std::printf(
      "u-trap: arrived %d steps %d fast %d avoid %d escape %d nopath %d escapes %u len %.2f clear %.3f\n",
      run.arrived, run.steps, run.fast_steps, run.avoid_steps, run.escape_steps, run.nopath_steps,
      nav.search().escapes_started(), static_cast<double>(run.path_length),
      static_cast<double>(run.min_clearance));
  EXPECT_TRUE(run.arrived);
  EXPECT_GE(nav.search().escapes_started(), 1u);
  EXPECT_GT(run.escape_steps, 0);
  EXPECT_GE(run.min_clearance, 0.3f);
}

TEST(DeadEnd, WithoutEscapeTheSameTrapStalls) {
  // The control experiment: the escape is what gets the vehicle out.
  auto map = make_world<WallWorld>();
  add_u_trap(*map);
  UavNav nav;
  auto cfg = uav_config();
  cfg.search.escape_enabled = false;
  ASSERT_TRUE(nav.configure(cfg));
  const auto run = cella::test::fly(nav, *map, Vec3(0.0f, 0.0f, 2.5f), Vec3(7.5f, 0.0f, 2.5f), 3000, 4.0f);
  EXPECT_FALSE(run.arrived);
  EXPECT_EQ(nav.search().escapes_started(), 0u);
}

}  // namespace
