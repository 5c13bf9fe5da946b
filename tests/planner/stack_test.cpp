// VehicleStack (vehicle_stack.hpp), the composition every entry point flies: a goal requested
// before there is a pose is retried until accepted, the body's volume and (once) the start spot
// are marked free, a car's points, pose and goal are projected onto its plane, and a refused
// configuration is reported by kind.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <utility>

#include "cella/cell_cost.hpp"
#include "cella/profiles.hpp"
#include "cella/vehicle_stack.hpp"

namespace {

using cella::GoalError;
using cella::MissionState;
using cella::Occupancy;
using cella::StackError;
using cella::Vec3;
using UavStack = cella::VehicleStack<cella::profile::McuUav>;
using CarStack = cella::VehicleStack<cella::profile::Tx2Car>;

cella::PoseEstimate pose_at(const Vec3& p, std::uint64_t now) {
  cella::PoseEstimate pose;
  pose.position = p;
  pose.stamp_us = now;
  return pose;
}

TEST(VehicleStack, AGoalRequestedBeforeAPoseIsRetriedUntilAccepted) {
  auto stack = std::make_unique<UavStack>();
  const Vec3 p(0.0f, 0.0f, 1.0f);
  ASSERT_EQ(stack->configure(UavStack::Config{}, p), StackError::None);
  stack->request_goal(Vec3(4.0f, 0.0f, 1.0f));
  std::uint64_t now = 1000000;
  cella::PoseEstimate broken = pose_at(p, now);
  broken.position.x() = std::nanf("");
  for (int i = 0; i < 3; ++i) {
    now += 50000;
    broken.stamp_us = now;
    const auto u = stack->update(broken, now);
    EXPECT_FALSE(u.goal_accepted);
    EXPECT_EQ(u.goal_error, GoalError::NoPose);
    EXPECT_TRUE(stack->goal_pending());
    EXPECT_EQ(stack->navigator().state(), MissionState::Idle);
  }
  now += 50000;
  const auto u = stack->update(pose_at(p, now), now);
  EXPECT_TRUE(u.goal_accepted);
  EXPECT_EQ(u.goal_error, GoalError::None);
  EXPECT_FALSE(stack->goal_pending());
  EXPECT_EQ(stack->navigator().state(), MissionState::Navigate);
  EXPECT_TRUE(u.step.planned);  // the goal's first plan is this period's
  EXPECT_EQ(stack->navigator().goal(), Vec3(4.0f, 0.0f, 1.0f));
}

TEST(VehicleStack, TheStartSpotOnceAndTheBodyEveryPeriodAreMarkedFree) {
  auto stack = std::make_unique<UavStack>();
  const Vec3 p0(0.0f, 0.0f, 1.0f), p1(3.0f, 0.0f, 1.0f);
  UavStack::Config cfg;
  ASSERT_EQ(stack->configure(cfg, p0), StackError::None);
  const float body = stack->body_free_radius();
  EXPECT_GT(body, cfg.body_radius);
  const Vec3 beside(0.0f, body + 0.2f, 0.0f);  // beyond the body, inside the start spot
  ASSERT_EQ(stack->map().at(p0), Occupancy::Unknown);
  std::uint64_t now = 1000000;
  (void)stack->update(pose_at(p0, now), now);
  EXPECT_EQ(stack->map().at(p0), Occupancy::Free);
  EXPECT_EQ(stack->map().at(p0 + beside), Occupancy::Free);
  EXPECT_EQ(stack->map().at(p1), Occupancy::Unknown);
  now += 50000;
  (void)stack->update(pose_at(p1, now), now);
  EXPECT_EQ(stack->map().at(p1), Occupancy::Free);
  EXPECT_EQ(stack->map().at(p1 + beside), Occupancy::Unknown);  // the start spot is cleared once
}

// The start spot is a column: clear beside the body, but above and below the body's height it
// stays unknown, so a climb or descent from the start goes only where the camera has looked.
// A UAV on the ground gets its take-off column up to the take-off altitude.
TEST(VehicleStack, TheStartSpotIsAColumnOfTheBodysHeightOrUpToTheTakeOffAltitude) {
  using TallStack = cella::VehicleStack<cella::profile::Tx2Uav>;  // a window 12.8 m tall
  const Vec3 p0(0.0f, 0.0f, 1.5f);
  TallStack::Config cfg;
  auto hover = std::make_unique<TallStack>();
  ASSERT_EQ(hover->configure(cfg, p0), StackError::None);
  const float body = hover->body_free_radius();
  const float across = 2.0f * cfg.body_radius;  // the default radius
  std::uint64_t now = 1000000;
  (void)hover->update(pose_at(p0, now), now);
  const TallStack::Map& m = hover->map();
  EXPECT_EQ(m.at(p0 + Vec3(across - 0.15f, 0.0f, 0.0f)), Occupancy::Free);
  EXPECT_EQ(m.at(p0 + Vec3(across + 0.4f, 0.0f, 0.0f)), Occupancy::Unknown);  // beyond the radius
  EXPECT_EQ(m.at(p0 + Vec3(0.0f, 0.0f, body - 0.15f)), Occupancy::Free);
  EXPECT_EQ(m.at(p0 + Vec3(0.0f, 0.0f, body + 0.25f)), Occupancy::Unknown);
  EXPECT_EQ(m.at(p0 - Vec3(0.0f, 0.0f, body + 0.25f)), Occupancy::Unknown);
  EXPECT_EQ(m.at(p0 + Vec3(0.5f, 0.0f, -(body + 0.25f))), Occupancy::Unknown);

  const Vec3 ground(0.0f, 0.0f, 0.1f);
  cfg.navigator.takeoff_altitude = 2.0f;
  auto landed = std::make_unique<TallStack>();
  ASSERT_EQ(landed->configure(cfg, ground), StackError::None);
  (void)landed->update(pose_at(ground, now), now);
  const TallStack::Map& g = landed->map();
  EXPECT_EQ(g.at(Vec3(0.5f, 0.0f, 2.0f + body - 0.15f)), Occupancy::Free);  // the whole climb
  EXPECT_EQ(g.at(Vec3(0.0f, 0.0f, 2.0f + body + 0.25f)), Occupancy::Unknown);
  EXPECT_EQ(g.at(Vec3(0.0f, 0.0f, 1.0f)), Occupancy::Free);
}

TEST(VehicleStack, ACarsPointsPoseAndGoalAreProjectedOntoItsPlane) {
  auto stack = std::make_unique<CarStack>();
  CarStack::Config cfg;
  cfg.plane_z = 0.5f;
  ASSERT_EQ(stack->configure(cfg, Vec3(0.0f, 0.0f, 3.0f)), StackError::None);
  Vec3 points[2] = {Vec3(2.0f, 0.0f, 3.0f), Vec3(2.0f, 0.2f, -1.0f)};
  ASSERT_TRUE(stack->sense(Vec3(0.0f, 0.0f, 2.0f), points, 2).has_value());
  EXPECT_EQ(points[0].z(), 0.5f);
  EXPECT_EQ(points[1].z(), 0.5f);
  EXPECT_EQ(stack->map().at(Vec3(2.0f, 0.0f, 0.5f)), Occupancy::Occupied);
  EXPECT_EQ(stack->map().at(Vec3(1.0f, 0.0f, 0.5f)), Occupancy::Free);  // the ray's way
  stack->request_goal(Vec3(4.0f, -2.0f, 7.0f));
  const std::uint64_t now = 1000000;
  const auto u = stack->update(pose_at(Vec3(0.0f, 0.0f, 2.0f), now), now);
  EXPECT_TRUE(u.goal_accepted);
  EXPECT_EQ(stack->navigator().goal(), Vec3(4.0f, -2.0f, 0.5f));
  EXPECT_EQ(stack->map().at(Vec3(0.0f, 0.0f, 0.5f)), Occupancy::Free);  // the body, on the plane
}

TEST(VehicleStack, ARefusedConfigurationSaysWhichPartRefused) {
  auto stack = std::make_unique<UavStack>();
  const Vec3 c(0.0f, 0.0f, 1.0f);
  UavStack::Config cfg;
  cfg.body_radius = -0.1f;
  EXPECT_EQ(stack->configure(cfg, c), StackError::BadGeometry);
  cfg = UavStack::Config{};
  cfg.plane_z = std::nanf("");
  EXPECT_EQ(stack->configure(cfg, c), StackError::BadGeometry);
  EXPECT_EQ(stack->configure(UavStack::Config{}, Vec3(std::nanf(""), 0.0f, 1.0f)), StackError::BadGeometry);
  cfg = UavStack::Config{};
  cfg.map_resolution = 0.0f;
  EXPECT_EQ(stack->configure(cfg, c), StackError::BadMap);
  cfg = UavStack::Config{};
  cfg.navigator.max_yaw_rate = 0.0f;
  EXPECT_EQ(stack->configure(cfg, c), StackError::BadNavigator);
  EXPECT_EQ(stack->configure(UavStack::Config{}, c), StackError::None);
}

// A refused configuration (its geometry, its map or its navigator limits) is refused before
// anything is touched: the stack keeps its configuration, map and mission, and flies on as a
// twin that was never reconfigured does, bit for bit.
TEST(VehicleStack, ARefusedConfigurationLeavesTheRunningMissionAsItWas) {
  UavStack::Config bad_geometry;
  bad_geometry.body_radius = 0.5f;
  bad_geometry.safety_margin = -0.2f;
  UavStack::Config bad_map;
  bad_map.body_radius = 0.5f;
  bad_map.map_resolution = 0.0f;
  UavStack::Config bad_navigator;
  bad_navigator.body_radius = 0.5f;
  bad_navigator.navigator.max_yaw_rate = 0.0f;
  const std::pair<UavStack::Config, StackError> cases[] = {{bad_geometry, StackError::BadGeometry},
                                                           {bad_map, StackError::BadMap},
                                                           {bad_navigator, StackError::BadNavigator}};
  for (const auto& [bad, why] : cases) {
    auto stack = std::make_unique<UavStack>();
    auto twin = std::make_unique<UavStack>();
    const Vec3 p(0.0f, 0.0f, 1.0f), goal(4.0f, 0.0f, 1.0f);
    for (UavStack* s : {stack.get(), twin.get()}) {
      ASSERT_EQ(s->configure(UavStack::Config{}, p), StackError::None);
      s->request_goal(goal);
    }
    std::uint64_t now = 1000000;
    ASSERT_TRUE(stack->update(pose_at(p, now), now).goal_accepted);
    ASSERT_TRUE(twin->update(pose_at(p, now), now).goal_accepted);
    EXPECT_EQ(stack->configure(bad, Vec3(9.0f, 9.0f, 9.0f)), why);
    EXPECT_EQ(stack->config().body_radius, UavStack::Config{}.body_radius);
    EXPECT_EQ(stack->config().safety_margin, UavStack::Config{}.safety_margin);
    EXPECT_EQ(stack->map().window_origin(), twin->map().window_origin());
    for (int i = 0; i < 20; ++i) {
      now += 50000;
      const Vec3 at = p + Vec3(0.05f * static_cast<float>(i), 0.0f, 0.0f);
      const auto a = stack->update(pose_at(at, now), now);
      const auto b = twin->update(pose_at(at, now), now);
      EXPECT_EQ(a.step.state, MissionState::Navigate);
      EXPECT_EQ(a.step.state, b.step.state);
      EXPECT_EQ(a.step.setpoint.position, b.step.setpoint.position) << i;
      EXPECT_EQ(a.step.setpoint.velocity, b.step.setpoint.velocity) << i;
    }
  }
}

// paper_uav flies the planner as published: its stack turns every addition beyond the paper
// off whatever the configuration asks, and tx2_uav, with the same configuration, keeps them.
TEST(VehicleStack, ThePaperProfileFliesThePublishedPlanner) {
  using PaperStack = cella::VehicleStack<cella::profile::PaperUav>;
  using Tx2Stack = cella::VehicleStack<cella::profile::Tx2Uav>;
  PaperStack::Config cfg;
  cfg.navigator.search.visit_weight = 0.5f;  // asked for, and refused by the paper's rules
  auto paper = std::make_unique<PaperStack>();
  ASSERT_EQ(paper->configure(cfg, Vec3(0.0f, 0.0f, 1.0f)), StackError::None);
  const cella::CellSearchConfig& p = paper->navigator().config().search;
  EXPECT_FALSE(p.escape_enabled);
  EXPECT_FALSE(p.keep_side);
  EXPECT_FALSE(p.approach_goal);
  EXPECT_LE(p.clear_steps_to_restore, 1);
  EXPECT_EQ(p.visit_weight, 0.0f);
  EXPECT_EQ(p.known_radius, cfg.body_radius);  // what keeps the body out of obstacles stays
  auto tx2 = std::make_unique<Tx2Stack>();
  Tx2Stack::Config same;
  same.navigator.search.visit_weight = 0.5f;
  ASSERT_EQ(tx2->configure(same, Vec3(0.0f, 0.0f, 1.0f)), StackError::None);
  const cella::CellSearchConfig& t = tx2->navigator().config().search;
  EXPECT_TRUE(t.escape_enabled);
  EXPECT_TRUE(t.keep_side);
  EXPECT_TRUE(t.approach_goal);
  EXPECT_EQ(t.visit_weight, 0.5f);
}

// paper_car drives the car planner as published; tx2_car, with the same configuration, keeps
// its additions.
TEST(VehicleStack, ThePaperCarProfileDrivesThePublishedPlanner) {
  using PaperStack = cella::VehicleStack<cella::profile::PaperCar>;
  using Tx2Stack = cella::VehicleStack<cella::profile::Tx2Car>;
  PaperStack::Config cfg;
  cfg.navigator.search.visit_weight = 0.5f;
  cfg.navigator.search.clear_steps_to_restore = 5;
  auto paper = std::make_unique<PaperStack>();
  ASSERT_EQ(paper->configure(cfg, Vec3::Zero()), StackError::None);
  const cella::CarSearchConfig& p = paper->navigator().config().search;
  EXPECT_EQ(p.visit_weight, 0.0f);
  EXPECT_LE(p.clear_steps_to_restore, 1);
  EXPECT_EQ(p.vehicle_radius, cfg.body_radius + cfg.safety_margin);  // the inflation stays
  auto tx2 = std::make_unique<Tx2Stack>();
  Tx2Stack::Config same;
  same.navigator.search.visit_weight = 0.5f;
  same.navigator.search.clear_steps_to_restore = 5;
  ASSERT_EQ(tx2->configure(same, Vec3::Zero()), StackError::None);
  const cella::CarSearchConfig& t = tx2->navigator().config().search;
  EXPECT_EQ(t.visit_weight, 0.5f);
  EXPECT_EQ(t.clear_steps_to_restore, 5);
}

// Without keep_side (the paper's rule) L stays unsigned while s = -1: two points mirrored
// across the start-goal line cost the same after a pick off the line, where with keep_side
// the side of that pick is cheaper.
TEST(CellCost, WithoutKeepSideLStaysUnsignedWhileBlocked) {
  const Vec3 start(0.0f, 0.0f, 0.0f), goal(10.0f, 0.0f, 0.0f);
  const Vec3 left(3.0f, 1.0f, 0.0f), right(3.0f, -1.0f, 0.0f);
  for (const bool keep : {false, true}) {
    cella::CellCost cost;
    cost.reset(start, goal, 1.0f, 0.6f, 5, keep);
    cost.observe(true);  // blocked: s = -1
    cost.choose_side(left);
    if (keep) {
      EXPECT_LT(cost(left), cost(right));
    } else {
      EXPECT_EQ(cost(left), cost(right));
      EXPECT_FLOAT_EQ(cost(left), (left - goal).norm() - 0.6f * 1.0f);
    }
  }
}

}  // namespace
