// The navigators (navigator.hpp): goals, pose faults, limits, the stopping check, whole
// missions; and the fixed scenarios' setpoint hashes every target shares (expected_hash.hpp).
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
#include "cella/navigator.hpp"
#include "expected_hash.hpp"
#include "grid_map.hpp"
#include "scenario.hpp"
#include "test_world.hpp"

namespace {

using cella::GoalError;
using cella::MissionState;
using cella::Occupancy;
using cella::PlanMode;
using cella::TransitionReason;
using cella::Vec3;
using cella::test::add_u_trap;
using cella::test::make_world;
using cella::test::uav_config;
using cella::test::WallWorld;

using Search = cella::CellSearch<>;
using UavNav = cella::UavNavigator<Search>;
using CarNav = cella::CarNavigator<cella::CarSearch<>>;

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

// A goal needs room for the body only: 0.7 m from the wall's first voxel centre (0.2 m voxels)
// it is clear of the 0.35 m body but not of the 0.65 m inflation. With the body radius set it is
// taken; without one the inflation is the measure and it is refused.
TEST(Navigator, AGoalNeedsRoomForTheBodyNotForTheSafetyMargin) {
  for (const float body : {0.35f, 0.0f}) {
    auto cfg = uav_config();
    cfg.search.vehicle_radius = 0.65f;
    cfg.body_radius = body;
    NavRig rig(cfg);
    cella::test::add_paper_wall(*rig.map);
    rig.map->fill_known();
    (void)rig.tick();
    const Vec3 near_wall(3.3f - 0.7f, 0.0f, 2.5f);
    ASSERT_EQ(rig.map->around(near_wall, 0.35f), Occupancy::Free);
    ASSERT_EQ(rig.map->around(near_wall, 0.65f), Occupancy::Occupied);
    EXPECT_EQ(rig.nav->set_goal(near_wall, *rig.map, rig.now),
              body > 0.0f ? GoalError::None : GoalError::InsideObstacle)
        << "body_radius " << body;
    EXPECT_EQ(rig.nav->set_goal(Vec3(3.3f - 0.4f, 0.0f, 2.5f), *rig.map, rig.now), GoalError::InsideObstacle);
  }
  auto map = make_world<WallWorld>();
  map->add_box(Vec3(3.0f, -1.0f, -1.0f), Vec3(3.6f, 1.0f, 6.0f));
  map->fill_known();
  for (const float body : {0.3f, 0.0f}) {
    auto cfg = cella::test::scenario_car_config();
    cfg.search.vehicle_radius = 0.6f;
    cfg.body_radius = body;
    auto nav = std::make_unique<CarNav>();
    ASSERT_TRUE(nav->configure(cfg));
    cella::PoseEstimate pose;
    pose.position = Vec3(0.0f, 0.0f, 1.0f);
    pose.stamp_us = 1000000;
    (void)nav->update(pose, *map, pose.stamp_us);
    EXPECT_EQ(nav->set_goal(Vec3(3.1f - 0.6f, 0.0f, 1.0f), *map, pose.stamp_us),
              body > 0.0f ? GoalError::None : GoalError::InsideObstacle)
        << "car body_radius " << body;
  }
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

TEST(Navigator, TheCarHoldsBrakingAndItsStepsReportWork) {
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

// The car's goal checks, as the UAV's: no pose, NaN, out of reach and inside an obstacle are
// refused and change nothing; a goal's z is the car's plane.
TEST(Navigator, TheCarRefusesBadGoalsAndKeepsItsState) {
  auto map = make_world<WallWorld>();
  map->add_box(Vec3(3.0f, -1.0f, -1.0f), Vec3(3.6f, 1.0f, 6.0f));
  map->fill_known();
  auto nav = std::make_unique<CarNav>();
  ASSERT_TRUE(nav->configure(cella::test::scenario_car_config()));
  std::uint64_t now = 1000000;
  cella::PoseEstimate pose;
  pose.position = Vec3(0.0f, 0.0f, 1.0f);
  pose.stamp_us = now;
  EXPECT_EQ(nav->set_goal(Vec3(6.0f, 0.0f, 1.0f), *map, now), GoalError::NoPose);
  (void)nav->update(pose, *map, now);
  EXPECT_EQ(nav->set_goal(Vec3(std::nanf(""), 0.0f, 1.0f), *map, now), GoalError::NotFinite);
  EXPECT_EQ(nav->set_goal(Vec3(3.3f, 0.0f, 1.0f), *map, now), GoalError::InsideObstacle);
  EXPECT_EQ(nav->set_goal(Vec3(900.0f, 0.0f, 1.0f), *map, now), GoalError::OutOfReach);
  EXPECT_EQ(nav->state(), MissionState::Idle);
  EXPECT_EQ(nav->set_goal(Vec3(6.0f, 0.0f, 4.0f), *map, now), GoalError::None);
  EXPECT_EQ(nav->state(), MissionState::Navigate);
  EXPECT_EQ(nav->goal(), Vec3(6.0f, 0.0f, 1.0f));  // on the car's plane
  EXPECT_EQ(nav->set_goal(Vec3(3.3f, 0.2f, 1.0f), *map, now), GoalError::InsideObstacle);
  EXPECT_EQ(nav->goal(), Vec3(6.0f, 0.0f, 1.0f));  // the refused goal changed nothing
  EXPECT_EQ(nav->state(), MissionState::Navigate);
}

}  // namespace
