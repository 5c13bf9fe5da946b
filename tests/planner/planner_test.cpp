// Cell A*, the car variant, the dead-end escape and the navigators, on GridMap worlds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <type_traits>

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

using Search = cella::CellSearch<>;
using UavNav = cella::UavNavigator<Search>;
using CarNav = cella::CarNavigator<cella::CarSearch<>>;
struct EightLayers : cella::CarSearchCapacity {
  static constexpr std::size_t max_layers = 8;
};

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

// Above a goal whose own surroundings were never seen (the wedge below a forward camera): the
// segment to the goal is not known free, but the near side of the tolerance sphere is, and
// reaching it arrives. Without that the UAV circles above the goal at big_step.
TEST(CellSearch, AnUnseenGoalIsReachedAtTheNearSideOfItsTolerance) {
  auto map = make_world<WallWorld>();
  map->fill_known();
  map->forget_box(Vec3(-3.0f, -6.0f, -1.0f), Vec3(10.0f, 6.0f, 1.75f));  // every voxel below z = 1.8
  cella::CellSearchConfig cfg;
  cfg.vehicle_radius = 0.35f;
  cfg.grid = 0.25f;
  cfg.big_step = 1.0f;
  cfg.goal_tolerance = 0.4f;
  const Vec3 goal(5.0f, 0.0f, 2.0f);
  Vec3 p(5.05f, 0.0f, 2.7f);
  Search search;
  ASSERT_EQ(search.reset(Vec3(0.0f, 0.0f, 2.7f), goal, cfg), cella::PlanError::None);
  ASSERT_EQ(map->along(p, goal, cfg.vehicle_radius), Occupancy::Unknown);
  const auto plan = search.step(*map, p);
  ASSERT_EQ(plan.mode, PlanMode::Fast);
  ASSERT_EQ(plan.path.size(), 1u);
  EXPECT_LE((plan.path[0] - goal).norm(), cfg.goal_tolerance);
  EXPECT_EQ(map->along(p, plan.path[0], cfg.vehicle_radius), Occupancy::Free);
  p = plan.path[0];
  EXPECT_EQ(search.step(*map, p).mode, PlanMode::Arrived);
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

// Truth-oracle check of a committed segment: every point on it keeps the vehicle radius from
// every occupied voxel cube of the *true* world (which the planner only partly knows).
template <class Map>
float segment_clearance(const Map& map, const Vec3& a, const Vec3& b, float limit) {
  float worst = limit;
  const int n = 1 + static_cast<int>((b - a).norm() / 0.02f);
  for (int i = 0; i <= n; ++i) {
    const Vec3 q = a + (b - a) * (static_cast<float>(i) / static_cast<float>(n));
    worst = std::min(worst, map.clearance(q, limit));
  }
  return worst;
}

TEST(CellSearch, RandomWorldsNeverCommitIntoInflatedObstacles) {
  // Thousands of planning steps in random box worlds seen through a 3 m sensor; the vehicle
  // jumps to the first committed node each step. Unknown space is truth-occupied in places,
  // so this also checks the unknown-space policy.
  auto map = make_world<WallWorld>();
  std::mt19937 rng(1234);
  std::uniform_real_distribution<float> ux(0.5f, 8.0f), uy(-4.0f, 4.0f), uz(0.5f, 4.5f), us(0.2f, 1.2f);
  const float radius = 0.35f;
  int steps = 0, committed = 0, arrived = 0, worlds = 0;
  float worst = 1.0f;
  auto search = std::make_unique<Search>();
  while (steps < 6000 && worlds < 200) {
    ++worlds;
    map->clear();
    for (int b = 0; b < 14; ++b) {
      const Vec3 c(ux(rng), uy(rng), uz(rng)), h(us(rng), us(rng), us(rng));
      map->add_box(c - h, c + h);
    }
    map->add_box(Vec3(-1.0f, -0.6f, 2.0f), Vec3(-0.2f, 0.6f, 3.0f), Occupancy::Free);
    map->add_box(Vec3(-2.0f, -5.0f, -1.0f), Vec3(-0.6f, 5.0f, 6.0f), Occupancy::Free);
    const Vec3 start(-1.0f, 0.0f, 2.5f);
    if (map->clearance(start, 1.0f) < radius) continue;
    const Vec3 goal(8.5f, uy(rng), uz(rng));
    cella::CellSearchConfig cfg;
    cfg.vehicle_radius = radius;
    ASSERT_EQ(search->reset(start, goal, cfg), cella::PlanError::None);
    Vec3 p = start;
    cella::test::AllocationGuard guard("CellSearch::step in random worlds");
    for (int i = 0; i < 150; ++i) {
      (void)map->reveal(p, 3.0f);
      const auto plan = search->step(*map, p);
      ++steps;
      ASSERT_LE(plan.nodes_evaluated, Search::kMaxNodesPerStep);
      if (plan.mode == PlanMode::Arrived) {
        ++arrived;
        break;
      }
      Vec3 from = p;
      for (const Vec3& node : plan.path) {
        const float c = segment_clearance(*map, from, node, 1.0f);
        worst = std::min(worst, c);
        ASSERT_GE(c, radius) << "committed segment " << from.transpose() << " -> " << node.transpose()
                             << " in world " << worlds << " step " << i;
        ++committed;
        from = node;
      }
      if (!plan.path.empty()) p = plan.path[0];
    }
  }
  std::printf("random worlds: %d worlds, %d steps, %d committed segments, %d arrived, worst clearance %.3f\n",
              worlds, steps, committed, arrived, static_cast<double>(worst));
  EXPECT_GE(steps, 3000);
  EXPECT_GT(committed, steps / 2);
  EXPECT_GT(arrived, worlds / 4);
}

TEST(CellSearch, OpenSpaceStaysOnTheStartGoalLine) {
  auto map = make_world<WallWorld>();
  map->fill_known();
  Search search;
  const Vec3 start(0.0f, -1.0f, 1.5f), goal(7.5f, 2.0f, 3.5f);
  ASSERT_EQ(search.reset(start, goal), cella::PlanError::None);
  Vec3 p = start;
  float max_l = 0.0f;
  bool arrived = false;
  for (int i = 0; i < 100 && !arrived; ++i) {
    const auto plan = search.step(*map, p);
    if (plan.mode == PlanMode::Arrived) {
      arrived = true;
      break;
    }
    ASSERT_EQ(plan.mode, PlanMode::Fast) << "step " << i << " at " << p.transpose();
    ASSERT_EQ(plan.path.size(), 1u);
    p = plan.path[0];
    max_l = std::max(max_l, cella::distance_to_line(p, start, goal));
  }
  EXPECT_TRUE(arrived);
  // The 26 lattice directions cannot follow an oblique line exactly; L keeps it within a step.
  EXPECT_LT(max_l, search.config().big_step * 0.6f);
}

TEST(CellSearch, DegenerateLineAndBadInputAreSafe) {
  auto map = make_world<WallWorld>();
  map->fill_known();
  Search search;
  const Vec3 p(1.0f, 1.0f, 2.0f);
  ASSERT_EQ(search.reset(p, p), cella::PlanError::None);  // start == goal: L = 0, no NaN
  EXPECT_EQ(search.step(*map, p).mode, PlanMode::Arrived);
  EXPECT_TRUE(std::isfinite(search.cost(Vec3(2.0f, 3.0f, 1.0f))));
  const Vec3 nan(std::nanf(""), 0.0f, 0.0f);
  EXPECT_EQ(search.reset(nan, p), cella::PlanError::NotFinite);
  cella::CellSearchConfig bad;
  bad.grid = -1.0f;
  EXPECT_EQ(search.reset(p, Vec3(5.0f, 1.0f, 2.0f), bad), cella::PlanError::BadConfig);
  bad = cella::CellSearchConfig{};
  bad.cell_size = 9;  // above MaxCellSize 7
  EXPECT_EQ(search.reset(p, Vec3(5.0f, 1.0f, 2.0f), bad), cella::PlanError::BadConfig);
  // The previous mission (start == goal at p) is intact.
  EXPECT_EQ(search.goal(), p);
  const auto plan = search.step(*map, nan);
  EXPECT_EQ(plan.mode, PlanMode::NoPath);
  EXPECT_TRUE(plan.path.empty());
}

TEST(CellSearch, AvoidanceCommitsCellSizeMinusOneConnectedPicks) {
  auto map = make_world<WallWorld>();
  cella::test::add_paper_wall(*map);
  map->fill_known();
  Search search;
  cella::CellSearchConfig cfg;
  cfg.cell_size = 5;
  ASSERT_EQ(search.reset(Vec3(1.5f, 0.0f, 2.5f), Vec3(7.0f, 0.0f, 2.5f), cfg), cella::PlanError::None);
  const Vec3 p(1.5f, 0.0f, 2.5f);
  const auto plan = search.step(*map, p);
  EXPECT_TRUE(plan.way_blocked);
  EXPECT_EQ(plan.sign, -1);
  ASSERT_EQ(plan.mode, PlanMode::Avoid);
  ASSERT_EQ(plan.path.size(), 4u);
  Vec3 prev = p;
  for (std::size_t k = 0; k < plan.path.size(); ++k) {
    const Vec3 step = (plan.path[k] - prev) / cfg.grid;
    // Lattice neighbour of the previous pick, on layer k + 1 around p.
    EXPECT_LE(step.cwiseAbs().maxCoeff(), 1.0f + 1e-4f);
    EXPECT_NEAR(((plan.path[k] - p) / cfg.grid).cwiseAbs().maxCoeff(), static_cast<float>(k + 1), 1e-4f);
    prev = plan.path[k];
  }
  EXPECT_LE(plan.nodes_evaluated, 26u * 5u);
}

TEST(CellSearch, PassingAWallDoesNotOscillate) {
  // Heading reversals (sign changes of the lateral velocity) while going round the wall: with
  // the hysteresis and the kept side there is at most one (out, then back to the line).
  auto map = make_world<WallWorld>();
  cella::test::add_paper_wall(*map);
  UavNav nav;
  ASSERT_TRUE(nav.configure(uav_config()));
  const auto run = cella::test::fly(nav, *map, Vec3(0.0f, 0.0f, 2.5f), Vec3(7.0f, 0.0f, 2.5f), 1200, 4.0f);
  EXPECT_TRUE(run.arrived);
  EXPECT_LE(run.heading_reversals, 2);
}

// --- Navigator ---

struct NavRig {
  std::unique_ptr<WallWorld> map = make_world<WallWorld>();
  std::unique_ptr<UavNav> nav = std::make_unique<UavNav>();
  std::uint64_t now = 1000000;
  cella::PoseEstimate pose;
  explicit NavRig(cella::UavNavigatorConfig cfg = uav_config()) {
    map->fill_known();
    EXPECT_TRUE(nav->configure(cfg));
    pose.position = Vec3(0.0f, 0.0f, 2.5f);
    pose.stamp_us = now;
  }
  UavNav::Step tick(bool fresh = true) {
    now += 50000;
    if (fresh) pose.stamp_us = now;
    return nav->update(pose, *map, now);
  }
};

TEST(Navigator, RefusesBadGoalsAndKeepsItsState) {
  NavRig rig;
  cella::test::add_paper_wall(*rig.map);
  rig.map->fill_known();
  EXPECT_EQ(rig.nav->set_goal(Vec3(5.0f, 0.0f, 2.5f), *rig.map, rig.now), GoalError::NoPose);
  (void)rig.tick();
  EXPECT_EQ(rig.nav->set_goal(Vec3(std::nanf(""), 0.0f, 2.5f), *rig.map, rig.now), GoalError::NotFinite);
  EXPECT_EQ(rig.nav->set_goal(Vec3(3.5f, 0.0f, 2.5f), *rig.map, rig.now), GoalError::InsideObstacle);
  EXPECT_EQ(rig.nav->set_goal(Vec3(3.5f, 0.0f, 2.5f + 0.0f), *rig.map, rig.now), GoalError::InsideObstacle);
  EXPECT_EQ(rig.nav->set_goal(Vec3(900.0f, 0.0f, 2.5f), *rig.map, rig.now), GoalError::OutOfReach);
  EXPECT_EQ(rig.nav->state(), MissionState::Idle);
  EXPECT_EQ(rig.nav->set_goal(Vec3(7.0f, 0.0f, 2.5f), *rig.map, rig.now), GoalError::None);
  EXPECT_EQ(rig.nav->state(), MissionState::Navigate);
  EXPECT_EQ(rig.nav->last_transition().reason, TransitionReason::GoalAccepted);
  EXPECT_EQ(rig.nav->set_goal(Vec3(3.5f, 0.1f, 2.5f), *rig.map, rig.now), GoalError::InsideObstacle);
  EXPECT_EQ(rig.nav->goal(), Vec3(7.0f, 0.0f, 2.5f));  // the refused goal changed nothing
}

TEST(Navigator, AltitudeBandIsOutOfReach) {
  auto cfg = uav_config();
  cfg.goal.min_z = 0.5f;
  cfg.goal.max_z = 4.0f;
  NavRig rig(cfg);
  (void)rig.tick();
  EXPECT_EQ(rig.nav->set_goal(Vec3(3.0f, 0.0f, 4.5f), *rig.map, rig.now), GoalError::OutOfReach);
  EXPECT_EQ(rig.nav->set_goal(Vec3(3.0f, 0.0f, 0.2f), *rig.map, rig.now), GoalError::OutOfReach);
  EXPECT_EQ(rig.nav->set_goal(Vec3(3.0f, 0.0f, 3.0f), *rig.map, rig.now), GoalError::None);
}

void follow(NavRig& rig, const UavNav::Step& s) {
  rig.pose.position += (s.setpoint.position - rig.pose.position) * 0.35f;
}

TEST(Navigator, NanStaleAndJumpingPoseHoldAndResume) {
  NavRig rig;
  (void)rig.tick();
  ASSERT_EQ(rig.nav->set_goal(Vec3(7.0f, 0.0f, 2.5f), *rig.map, rig.now), GoalError::None);
  for (int i = 0; i < 20; ++i) follow(rig, rig.tick());
  (void)rig.tick();
  const Vec3 good = rig.pose.position;  // the last estimate the navigator saw
  const cella::UavSetpoint cruising = rig.nav->setpoint();
  const float accel = rig.nav->config().max_accel;
  ASSERT_GT(cruising.velocity.norm(), 0.3f);  // moving, so the brake is visible

  // NaN: Hold in the same update, say why, and brake at once: the feed-forward falls by
  // max_accel * dt per update and the setpoint moves on along its course to where it stops,
  // never back toward an older position.
  rig.pose.position.x() = std::nanf("");
  auto s = rig.tick();
  EXPECT_EQ(s.state, MissionState::Hold);
  EXPECT_EQ(s.reason, TransitionReason::PoseNotFinite);
  EXPECT_TRUE(s.transitioned);
  EXPECT_TRUE(cella::all_finite(s.setpoint.position));
  EXPECT_NEAR(s.setpoint.velocity.norm(), cruising.velocity.norm() - accel * 0.05f, 1e-4f);
  cella::UavSetpoint prev = s.setpoint;
  for (int i = 0; i < 40; ++i) {
    s = rig.tick();
    EXPECT_EQ(s.state, MissionState::Hold);
    EXPECT_GE((s.setpoint.position - prev.position).dot(cruising.velocity), 0.0f) << i;
    EXPECT_LE(s.setpoint.velocity.norm(), prev.velocity.norm() + 1e-6f) << i;
    prev = s.setpoint;
  }
  EXPECT_EQ(s.setpoint.velocity.norm(), 0.0f);
  // Stopped where braking at max_accel from the cruise ends (one update of travel per step).
  const float v0 = cruising.velocity.norm();
  const float travelled = (s.setpoint.position - cruising.position).norm();
  EXPECT_NEAR(travelled, v0 * v0 / (2.0f * accel), 0.05f * v0 + 0.01f);
  const Vec3 stopped = s.setpoint.position;
  s = rig.tick();
  EXPECT_EQ(s.setpoint.position, stopped);  // and holds there
  rig.pose.position = good;
  s = rig.tick();
  EXPECT_EQ(s.state, MissionState::Hold);  // one good pose is not enough
  (void)rig.tick();
  s = rig.tick();
  EXPECT_EQ(s.state, MissionState::Navigate);
  EXPECT_EQ(s.reason, TransitionReason::PoseRecovered);
  EXPECT_EQ(s.setpoint.position, good);  // resumes from the estimate it has again

  // Stale: the estimate stops updating.
  for (int i = 0; i < 6; ++i) s = rig.tick(false);
  EXPECT_EQ(s.state, MissionState::Hold);
  EXPECT_EQ(s.reason, TransitionReason::PoseStale);
  EXPECT_EQ(rig.nav->hold_reason(), TransitionReason::PoseStale);
  for (int i = 0; i < 3; ++i) s = rig.tick();
  EXPECT_EQ(s.state, MissionState::Navigate);

  // Jump: 3 m in 50 ms.
  for (int i = 0; i < 5; ++i) follow(rig, rig.tick());
  rig.pose.position.y() += 3.0f;
  s = rig.tick();
  EXPECT_EQ(s.state, MissionState::Hold);
  EXPECT_EQ(s.reason, TransitionReason::PoseJump);
  for (int i = 0; i < 3; ++i) s = rig.tick();  // the relocalised estimate is consistent again
  EXPECT_EQ(s.state, MissionState::Navigate);
  EXPECT_EQ(s.reason, TransitionReason::PoseRecovered);
}

TEST(Navigator, SetpointsRespectSpeedAccelerationAndYawRate) {
  auto cfg = uav_config();
  cfg.max_speed = 0.8f;
  cfg.max_accel = 0.7f;
  cfg.max_yaw_rate = 0.5f;
  NavRig rig(cfg);
  cella::test::add_paper_wall(*rig.map);
  rig.map->fill_known();
  rig.pose.yaw = 3.0f;  // facing away: the yaw must turn, rate-limited
  (void)rig.tick();
  ASSERT_EQ(rig.nav->set_goal(Vec3(7.0f, 0.0f, 2.5f), *rig.map, rig.now), GoalError::None);
  cella::UavSetpoint prev = rig.nav->setpoint();
  bool arrived = false;
  float max_v = 0.0f, max_a = 0.0f, max_yaw_rate = 0.0f;
  for (int i = 0; i < 1500 && !arrived; ++i) {
    const auto s = rig.tick();
    follow(rig, s);
    max_v = std::max(max_v, s.setpoint.velocity.norm());
    max_a = std::max(max_a, (s.setpoint.velocity - prev.velocity).norm() / 0.05f);
    // The acceleration feed-forward is this update's change of velocity over its dt.
    EXPECT_LE((s.setpoint.acceleration - (s.setpoint.velocity - prev.velocity) / 0.05f).norm(), 1e-3f) << i;
    max_yaw_rate =
        std::max(max_yaw_rate, std::fabs(cella::fmath::wrap_angle(s.setpoint.yaw - prev.yaw)) / 0.05f);
    const float moved = (s.setpoint.position - prev.position).norm();
    EXPECT_LE(moved, cfg.max_speed * 0.05f + 1e-4f)
        << "step " << i << " state " << cella::to_string(s.state) << " mode " << static_cast<int>(s.plan.mode)
        << " lead " << (prev.position - rig.pose.position).norm();
    prev = s.setpoint;
    arrived = s.state == MissionState::Arrived;
  }
  EXPECT_TRUE(arrived);
  EXPECT_LE(max_v, cfg.max_speed + 1e-5f);
  EXPECT_LE(max_a, cfg.max_accel + 1e-3f);
  EXPECT_LE(max_yaw_rate, cfg.max_yaw_rate + 1e-3f);
  EXPECT_GT(max_yaw_rate, cfg.max_yaw_rate * 0.9f);  // it did have to turn
}

// Facing away from an open course: until the yaw setpoint has turned to within view_half_angle
// of the course, the camera does not see where the UAV goes, so it moves at blind_speed at most.
// Without the cap (pi) the same start runs faster while it still looks the other way.
float fastest_blind(float view_half_angle, float& blind_speed, bool& arrived) {
  auto cfg = uav_config();
  cfg.max_yaw_rate = 0.5f;
  cfg.view_half_angle = view_half_angle;
  blind_speed = cfg.blind_speed;
  NavRig rig(cfg);
  rig.pose.yaw = 3.0f;
  (void)rig.tick();
  EXPECT_EQ(rig.nav->set_goal(Vec3(7.0f, 0.0f, 2.5f), *rig.map, rig.now), GoalError::None);
  float fastest = 0.0f;
  arrived = false;
  for (int i = 0; i < 1500 && !arrived; ++i) {
    const auto s = rig.tick();
    follow(rig, s);
    const Vec3& v = s.setpoint.velocity;
    const float vxy = std::hypot(v.x(), v.y());
    const float off = std::fabs(cella::fmath::wrap_angle(cella::fmath::atan2(v.y(), v.x()) - s.setpoint.yaw));
    if (vxy > 0.05f && off > 0.75f + 0.05f) fastest = std::max(fastest, vxy);
    arrived = s.state == MissionState::Arrived;
  }
  return fastest;
}

TEST(Navigator, OffTheCameraAxisTheUavMovesAtBlindSpeed) {
  float blind = 0.0f;
  bool arrived = false;
  const float capped = fastest_blind(0.75f, blind, arrived);
  EXPECT_TRUE(arrived);
  EXPECT_GT(capped, 0.0f);  // it did move while turning
  EXPECT_LE(capped, blind + 1e-4f);
  const float uncapped = fastest_blind(cella::fmath::kPi, blind, arrived);
  EXPECT_TRUE(arrived);
  EXPECT_GT(uncapped, 2.0f * blind);
}

// A planner that commits straight ahead (+x) whatever the map says: it stands in for a plan
// that runs into what the map shows (a blend of paths, a look-ahead into the unknown), so the
// navigator's own stopping check is what keeps the vehicle off the wall.
struct StraightAhead : Search {
  template <class Map>
  Plan step(const Map&, const Vec3& p) const {
    Plan plan;
    plan.mode = PlanMode::Avoid;
    for (int k = 1; k <= 6; ++k)
      (void)plan.path.push_back(p + Vec3(0.3f * static_cast<float>(k), 0.0f, 0.0f));
    return plan;
  }
};
struct StraightAheadCar : cella::CarSearch<> {
  template <class Map>
  Plan step(const Map&, const Vec3& p, float yaw) const {
    Plan plan;
    plan.mode = PlanMode::Avoid;
    cella::CarNode at;
    at.position = p;
    at.theta = yaw;
    for (int k = 0; k < 4; ++k) (void)plan.path.push_back(at = primitive(at, 0.0f, 1, 0.4f));
    return plan;
  }
};

// Flies (drives) at the wall x = 3.3..3.7 from x = 0 with the planner above: with the stopping
// check the vehicle ends at least body_radius from the wall, and the check reported braking;
// without it the same vehicle reaches the wall.
// The check's map queries are reported (Step::guard_queries), never more than kMaxGuardQueries.
template <class Nav, class Config, class Follow>
float closest_to_wall(Config cfg, bool guard, Follow follow_setpoint, bool& guarded, unsigned& most_queries) {
  auto map = make_world<WallWorld>();
  map->add_box(Vec3(3.3f, -2.0f, -1.0f), Vec3(3.7f, 2.0f, 6.0f));
  map->fill_known();
  auto nav = std::make_unique<Nav>();
  cfg.stop_guard = guard;
  EXPECT_TRUE(nav->configure(cfg));
  cella::PoseEstimate pose;
  std::uint64_t now = 1000000;
  pose.stamp_us = now;
  pose.position = Vec3(0.0f, 0.0f, 2.5f);
  (void)nav->update(pose, *map, now);
  EXPECT_EQ(nav->set_goal(Vec3(8.0f, 0.0f, 2.5f), *map, now), GoalError::None);
  float closest = 10.0f;
  guarded = false;
  most_queries = 0;
  for (int i = 0; i < 400; ++i) {
    now += 50000;
    pose.stamp_us = now;
    const auto st = nav->update(pose, *map, now);
    guarded = guarded || st.guarded;
    EXPECT_LE(st.guard_queries, Nav::kMaxGuardQueries);
    most_queries = std::max(most_queries, static_cast<unsigned>(st.guard_queries));
    follow_setpoint(pose, st.setpoint);
    closest = std::min(closest, 3.3f - pose.position.x());
  }
  return closest;
}

TEST(Navigator, StoppingCheckKeepsTheUavOffAWallItsPlanRunsInto) {
  auto cfg = uav_config();
  cfg.search.vehicle_radius = 0.65f;
  cfg.body_radius = 0.35f;
  auto follow_uav = [](cella::PoseEstimate& pose, const cella::UavSetpoint& sp) {
    pose.position += (sp.position - pose.position) * 0.35f;
  };
  bool guarded = false;
  unsigned queries = 0;
  const float with =
      closest_to_wall<cella::UavNavigator<StraightAhead>>(cfg, true, follow_uav, guarded, queries);
  EXPECT_TRUE(guarded);
  EXPECT_GE(with, cfg.body_radius);
  EXPECT_GE(queries, 2u);  // the radius level and the stopping segment
  const float without =
      closest_to_wall<cella::UavNavigator<StraightAhead>>(cfg, false, follow_uav, guarded, queries);
  EXPECT_FALSE(guarded);
  EXPECT_EQ(queries, 0u);
  EXPECT_LT(without, 0.0f) << "the stub planner alone does not fly into the wall: the test shows nothing";
}

TEST(Navigator, StoppingCheckKeepsTheCarOffAWallItsPlanRunsInto) {
  auto cfg = cella::test::scenario_car_config();
  cfg.search.vehicle_radius = 0.6f;
  cfg.body_radius = 0.3f;
  auto follow_car = [](cella::PoseEstimate& pose, const cella::CarSetpoint& sp) {
    pose.position.x() += sp.speed * 0.05f;  // heading +x, straight
  };
  bool guarded = false;
  unsigned queries = 0;
  const float with =
      closest_to_wall<cella::CarNavigator<StraightAheadCar>>(cfg, true, follow_car, guarded, queries);
  EXPECT_TRUE(guarded);
  EXPECT_GE(with, cfg.body_radius);
  EXPECT_GE(queries, 3u);  // the radius level and both chords
  const float without =
      closest_to_wall<cella::CarNavigator<StraightAheadCar>>(cfg, false, follow_car, guarded, queries);
  EXPECT_FALSE(guarded);
  EXPECT_EQ(queries, 0u);
  EXPECT_LT(without, 0.0f);
}

TEST(Navigator, TakeOffThenNavigateThenArrive) {
  auto cfg = uav_config();
  cfg.takeoff_altitude = 2.0f;
  NavRig rig(cfg);
  rig.pose.position = Vec3(0.0f, 0.0f, 0.1f);
  (void)rig.tick();
  ASSERT_EQ(rig.nav->set_goal(Vec3(4.0f, 1.0f, 2.0f), *rig.map, rig.now), GoalError::None);
  EXPECT_EQ(rig.nav->state(), MissionState::TakeOff);
  MissionState last = MissionState::TakeOff;
  int transitions = 0;
  for (int i = 0; i < 800 && last != MissionState::Arrived; ++i) {
    const auto s = rig.tick();
    follow(rig, s);
    if (s.transitioned) {
      ++transitions;
      if (s.state == MissionState::Navigate) {
        EXPECT_EQ(s.reason, TransitionReason::TakeOffDone);
        EXPECT_NEAR(rig.pose.position.z(), 2.0f, cfg.takeoff_tolerance + 0.01f);
        EXPECT_NEAR(rig.pose.position.x(), 0.0f, 0.05f);  // straight up
      }
      if (s.state == MissionState::Arrived) {
        EXPECT_EQ(s.reason, TransitionReason::GoalReached);
      }
    }
    last = s.state;
  }
  EXPECT_EQ(last, MissionState::Arrived);
  EXPECT_EQ(transitions, 2);
}

TEST(Navigator, WholeMissionStepsDoNotAllocate) {
  auto map = make_world<WallWorld>();
  cella::test::add_paper_wall(*map);
  auto nav = std::make_unique<UavNav>();
  ASSERT_TRUE(nav->configure(uav_config()));
  cella::test::UavRun run;
  {
    cella::test::AllocationGuard guard("UavNavigator mission (set_goal + update)");
    run = cella::test::fly(*nav, *map, Vec3(0.0f, 0.0f, 2.5f), Vec3(7.0f, 0.0f, 2.5f), 1200, 4.0f);
  }
  EXPECT_TRUE(run.arrived);
  auto car = std::make_unique<CarNav>();
  cella::test::CarRun crun;
  {
    cella::test::AllocationGuard guard("CarNavigator mission");
    crun = cella::test::run_car_scenario(*car, *map);
  }
  EXPECT_TRUE(crun.arrived);
}

// --- Car ---

TEST(Car, ReachesGoalsAroundObstaclesWithinTheSteeringLimit) {
  auto map = make_world<WallWorld>();
  const Vec3 goals[] = {Vec3(7.0f, 0.5f, 1.0f), Vec3(7.5f, -3.0f, 1.0f), Vec3(6.0f, 3.5f, 1.0f),
                        Vec3(8.0f, 1.5f, 1.0f)};
  int arrived = 0;
  for (const Vec3& goal : goals) {
    map->clear();
    cella::test::add_car_block(*map);
    map->add_box(Vec3(5.0f, 1.5f, -1.0f), Vec3(5.6f, 3.0f, 6.0f));
    map->add_box(Vec3(5.0f, -2.5f, -1.0f), Vec3(5.6f, -1.8f, 6.0f));
    auto nav = std::make_unique<CarNav>();
    const auto run = cella::test::drive(*nav, *map, Vec3(0.0f, 0.0f, 1.0f), 0.0f, goal, 1500);
    std::printf("car to (%.1f, %.1f): arrived %d steps %d max steer %.3f reverse steps %d clearance %.3f\n",
                static_cast<double>(goal.x()), static_cast<double>(goal.y()), run.arrived, run.steps,
                static_cast<double>(run.max_abs_steer), run.reverse_steps,
                static_cast<double>(run.min_clearance));
    arrived += run.arrived ? 1 : 0;
    EXPECT_TRUE(run.arrived) << goal.transpose();
    EXPECT_LE(run.max_abs_steer, nav->config().search.max_steer);
    EXPECT_GE(run.min_clearance, 0.2f);
  }
  EXPECT_EQ(arrived, 4);
}

TEST(Car, ReversesOutOfADeadEndAhead) {
  // Facing a wall at 0.6 m: no forward primitive is valid, the car must back up (d = -1).
  auto map = make_world<WallWorld>();
  map->add_box(Vec3(1.0f, -2.0f, -1.0f), Vec3(1.4f, 2.0f, 6.0f));
  auto nav = std::make_unique<CarNav>();
  const auto run = cella::test::drive(*nav, *map, Vec3(0.4f, 0.0f, 1.0f), 0.0f, Vec3(4.0f, 0.0f, 1.0f), 2000);
  std::printf("car reverse: arrived %d steps %d reverse steps %d clearance %.3f\n", run.arrived, run.steps,
              run.reverse_steps, static_cast<double>(run.min_clearance));
  EXPECT_GT(run.reverse_steps, 0);
  EXPECT_TRUE(run.arrived);
  EXPECT_GE(run.min_clearance, 0.2f);
}

TEST(Car, InsideTheInflationItBacksOutInsteadOfHoldingForEver) {
  // A tracking lag can leave the car a few centimetres inside its inflation radius (cella_node's
  // car run under load: 0.57 m from a box with 0.6 m). Every primitive swept at the full radius
  // then starts inside an obstacle's inflation, so without recovery the car holds there for ever.
  auto map = make_world<WallWorld>();
  map->add_box(Vec3(1.0f, -2.0f, -1.0f), Vec3(1.4f, 2.0f, 6.0f));
  map->fill_known();
  cella::CarSearchConfig cfg;
  cfg.vehicle_radius = 0.6f;
  const Vec3 goal(0.5f, 3.0f, 1.0f);
  for (const float yaw : {1.5708f, 0.0f}) {  // along the wall, then facing it
    cella::CarSearch<EightLayers> search;
    const Vec3 p(0.45f, 0.0f, 1.0f);  // 0.55 m from the wall
    ASSERT_EQ(search.reset(p, goal, cfg), cella::PlanError::None);
    ASSERT_EQ(map->around(p, cfg.vehicle_radius), Occupancy::Occupied);
    const auto plan = search.step(*map, p, yaw);
    EXPECT_TRUE(plan.recovering);
    ASSERT_FALSE(plan.path.empty()) << "yaw " << yaw << " mode " << static_cast<int>(plan.mode);
    for (const auto& n : plan.path)
      EXPECT_NE(map->around(n.position, cfg.vehicle_radius), Occupancy::Occupied);
    EXPECT_LT(plan.path[0].position.x(), p.x());             // away from the wall
    if (yaw == 0.0f) EXPECT_EQ(plan.path[0].direction, -1);  // facing it: only backing out leaves
    const auto next = search.step(*map, plan.path.back().position, plan.path.back().theta);
    EXPECT_FALSE(next.recovering);
  }
}

TEST(Car, HoldBrakesAndCarStepReportsWork) {
  auto map = make_world<WallWorld>();
  map->fill_known();
  auto nav = std::make_unique<CarNav>();
  ASSERT_TRUE(nav->configure(cella::test::scenario_car_config()));
  cella::PoseEstimate pose;
  std::uint64_t now = 1000000;
  pose.stamp_us = now;
  pose.position = Vec3(0.0f, 0.0f, 1.0f);
  (void)nav->update(pose, *map, now);
  ASSERT_EQ(nav->set_goal(Vec3(8.0f, 0.0f, 1.0f), *map, now), GoalError::None);
  CarNav::Step s;
  for (int i = 0; i < 30; ++i) {
    now += 50000;
    pose.stamp_us = now;
    s = nav->update(pose, *map, now);
    pose.position.x() += s.setpoint.speed * 0.05f;
    EXPECT_TRUE(s.planned);
    EXPECT_GT(s.plan.nodes_evaluated, 0u);
    EXPECT_LE(s.plan.nodes_evaluated, (cella::CarSearch<>::kMaxNodesPerStep));
  }
  EXPECT_GT(s.setpoint.speed, 0.5f);
  pose.yaw = std::nanf("");
  float prev = s.setpoint.speed;
  for (int i = 0; i < 20; ++i) {
    now += 50000;
    pose.stamp_us = now;
    s = nav->update(pose, *map, now);
    EXPECT_EQ(s.state, MissionState::Hold);
    EXPECT_EQ(s.reason, TransitionReason::PoseNotFinite);
    EXPECT_LE(s.setpoint.speed, prev);
    prev = s.setpoint.speed;
  }
  EXPECT_EQ(s.setpoint.speed, 0.0f);
}

// --- Visit memory ---

struct VisitCapacity : cella::CellSearchCapacity {
  static constexpr std::size_t visit_slots = 8192;
};
using VisitSearch = cella::CellSearch<VisitCapacity>;
struct CarVisitCapacity : cella::CarSearchCapacity {
  static constexpr std::size_t visit_slots = 256;
};

struct PocketRun {
  bool arrived = false;
  int steps = 0;
  int reversals = 0;   // consecutive moves pointing against each other (dot < 0)
  int max_visits = 0;  // most entries into one lattice cell
};

// The vehicle jumps to the first committed node each step (as in the online benchmark), in the
// U-shaped trap of the dead-end tests with the escape off: only the visit memory can get it out.
PocketRun run_pocket(float visit_weight) {
  auto map = make_world<WallWorld>();
  add_u_trap(*map);
  map->fill_known();
  auto search = std::make_unique<VisitSearch>();
  cella::CellSearchConfig cfg;
  cfg.planar = true;
  cfg.escape_enabled = false;
  cfg.visit_weight = visit_weight;
  const Vec3 goal(7.5f, 0.0f, 2.5f);
  Vec3 p(0.0f, 0.0f, 2.5f);
  PocketRun run;
  cella::test::AllocationGuard guard("CellSearch::step with visit memory");
  EXPECT_EQ(search->reset(p, goal, cfg), cella::PlanError::None);
  Vec3 last_move = Vec3::Zero();
  for (; run.steps < 3000; ++run.steps) {
    const auto plan = search->step(*map, p);
    if (plan.mode == PlanMode::Arrived) {
      run.arrived = true;
      break;
    }
    if (plan.path.empty()) continue;
    const Vec3 move = plan.path[0] - p;
    if (move.dot(last_move) < 0.0f) ++run.reversals;
    last_move = move;
    p = plan.path[0];
    run.max_visits = std::max(run.max_visits, static_cast<int>(search->visits(p)));
  }
  return run;
}

TEST(VisitMemory, WithoutItTheVehicleOscillatesInAPocket) {
  const PocketRun run = run_pocket(0.0f);
  std::printf("pocket, no memory: arrived %d steps %d reversals %d\n", run.arrived, run.steps, run.reversals);
  EXPECT_FALSE(run.arrived);
  EXPECT_GE(run.reversals, 500);  // it alternates between two cells for the whole run
}

TEST(VisitMemory, WithItTheVehicleLeavesThePocketAndArrives) {
  const PocketRun run = run_pocket(0.15f);
  std::printf("pocket, memory 0.15 m/visit: arrived %d steps %d reversals %d max visits %d\n", run.arrived,
              run.steps, run.reversals, run.max_visits);
  EXPECT_TRUE(run.arrived);
  EXPECT_LT(run.steps, 3000);
  EXPECT_LT(run.reversals, 200);
}

TEST(VisitMemory, WeightZeroGivesExactlyTheOldSetpoints) {
  // The same fixed scenario as the cross-target hash, with a visit table present but weight 0.
  auto map = make_world<WallWorld>();
  auto uav = std::make_unique<cella::UavNavigator<VisitSearch>>();
  const auto run = cella::test::run_wall_scenario(*uav, *map);
  EXPECT_TRUE(run.arrived);
  EXPECT_EQ(run.hash, cella::test::kWallScenarioSetpointHash);
}

// The car's visit memory: weight 0 plans exactly as without the table (the shared car hash);
// a weight raises J where the car has been; bad weights, or a weight without a table, are refused.
TEST(VisitMemory, TheCarsWeightZeroIsTheOldCarAndBadWeightsAreRefused) {
  using VisitCar = cella::CarSearch<CarVisitCapacity>;
  auto map = make_world<WallWorld>();
  auto car = std::make_unique<cella::CarNavigator<VisitCar>>();
  const auto run = cella::test::run_car_scenario(*car, *map);
  EXPECT_TRUE(run.arrived);
  EXPECT_EQ(run.hash, cella::test::kCarScenarioSetpointHash);
  map->fill_known();
  cella::CarSearchConfig cfg;
  const Vec3 a(0.0f, 0.0f, 1.0f), goal(7.0f, 0.0f, 1.0f);
  VisitCar s;
  ASSERT_EQ(s.reset(a, goal, cfg), cella::PlanError::None);
  const auto plain = s.step(*map, a, 0.0f);
  cfg.visit_weight = 5.0f;
  ASSERT_EQ(s.reset(a, goal, cfg), cella::PlanError::None);
  (void)s.step(*map, a, 0.0f);
  (void)s.step(*map, Vec3(0.8f, 0.0f, 1.0f), 0.0f);  // the cell straight ahead is now dearer
  const auto visited = s.step(*map, a, 0.0f);
  ASSERT_FALSE(plain.path.empty());
  ASSERT_FALSE(visited.path.empty());
  EXPECT_EQ(plain.path[0].steer, 0.0f);
  EXPECT_NE(visited.path[0].steer, 0.0f);
  cfg.visit_weight = -1.0f;
  EXPECT_EQ(s.reset(a, goal, cfg), cella::PlanError::BadConfig);
  cfg.visit_weight = 0.1f;
  cfg.visit_cap = 0;
  EXPECT_EQ(s.reset(a, goal, cfg), cella::PlanError::BadConfig);
  cfg.visit_cap = 255;
  cella::CarSearch<> no_table;
  EXPECT_EQ(no_table.reset(a, goal, cfg), cella::PlanError::BadConfig);
}

TEST(VisitMemory, CountsEntriesNotStepsAndRefusesBadWeights) {
  auto map = make_world<WallWorld>();
  map->fill_known();
  VisitSearch s;
  cella::CellSearchConfig cfg;
  cfg.visit_weight = 0.1f;
  const Vec3 a(0.0f, 0.0f, 2.5f), b(0.3f, 0.0f, 2.5f), goal(7.0f, 0.0f, 2.5f);
  ASSERT_EQ(s.reset(a, goal, cfg), cella::PlanError::None);
  for (int i = 0; i < 5; ++i) (void)s.step(*map, a);  // holding at a: one entry
  (void)s.step(*map, b);
  (void)s.step(*map, a);
  EXPECT_EQ(s.visits(a), 2u);
  EXPECT_EQ(s.visits(b), 1u);
  EXPECT_EQ(s.visits(goal), 0u);
  // Bad weights are refused and leave the mission (and its memory) intact.
  cfg.visit_weight = -1.0f;
  EXPECT_EQ(s.reset(a, goal, cfg), cella::PlanError::BadConfig);
  cfg.visit_weight = std::nanf("");
  EXPECT_EQ(s.reset(a, goal, cfg), cella::PlanError::BadConfig);
  cfg.visit_weight = 0.1f;
  cfg.visit_cap = 0;
  EXPECT_EQ(s.reset(a, goal, cfg), cella::PlanError::BadConfig);
  cfg.visit_cap = 255;
  EXPECT_EQ(s.visits(a), 2u);
  // A weight without a table is a configuration error, not silently ignored.
  Search plain;
  cfg.visit_weight = 0.1f;
  EXPECT_EQ(plain.reset(a, goal, cfg), cella::PlanError::BadConfig);
  // reset() forgets.
  cfg.visit_weight = 0.1f;
  ASSERT_EQ(s.reset(a, goal, cfg), cella::PlanError::None);
  EXPECT_EQ(s.visits(a), 0u);
  static_assert(std::is_empty<cella::VisitMemory<0>>::value, "a disabled visit memory has no storage");
  static_assert(sizeof(VisitSearch) - sizeof(Search) <= sizeof(cella::VisitMemory<8192>),
                "one byte per slot");
}

}  // namespace
