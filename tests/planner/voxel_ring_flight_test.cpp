// The planner and navigator on the real map, cella::VoxelRing, filled every period by a simple
// range sensor (rays cast against the true GridMap world, which is also the collision oracle).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "alloc_guard.hpp"
#include "cella/navigator.hpp"
#include "cella/voxel_ring.hpp"
#include "grid_map.hpp"
#include "scenario.hpp"

namespace {

using cella::MissionState;
using cella::PlanMode;
using cella::Vec3;
using Ring = cella::VoxelRing<64, 64, 32>;
using Truth = cella::test::WallWorld;
using Nav = cella::UavNavigator<cella::test::ScenarioSearch>;

// Rays on a Fibonacci sphere, marched through the truth at 0.05 m up to 4.5 m.
struct RaySensor {
  std::vector<Vec3> dirs, points;
  explicit RaySensor(int n) {
    for (int i = 0; i < n; ++i) {
      const float z = 1.0f - 2.0f * (static_cast<float>(i) + 0.5f) / static_cast<float>(n);
      const float r = std::sqrt(1.0f - z * z), a = 2.39996323f * static_cast<float>(i);
      dirs.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  }
  void scan(Ring& map, const Truth& truth, const Vec3& o) {
    points.clear();
    for (const Vec3& d : dirs) {
      Vec3 end = o + d * 5.0f;  // beyond max_range: free up to it
      for (float t = 0.0f; t < 4.5f; t += 0.05f) {
        const Vec3 q = o + d * t;
        if (truth.truth_at(q) == cella::Occupancy::Occupied) {
          end = q;
          break;
        }
      }
      points.push_back(end);
    }
    ASSERT_TRUE(map.recentre(o).has_value());
    ASSERT_TRUE(map.insert(o, points.data(), points.size()).has_value());
  }
};

struct Flight {
  bool arrived = false;
  int steps = 0, avoid = 0, escape = 0;
  float min_clearance = 1e9f;
  std::size_t allocations = 0;
};

Flight fly_on_ring(const Truth& truth, const Vec3& start, const Vec3& goal, int max_steps) {
  Flight f;
  auto map = std::make_unique<Ring>();
  auto nav = std::make_unique<Nav>();
  RaySensor sensor(1200);
  EXPECT_EQ(map->configure(0.2f, cella::MapParams{}, start), cella::MapError::None);
  EXPECT_TRUE(nav->configure(cella::test::scenario_uav_config()));
  Vec3 p = start;
  std::uint64_t now = 1000000;
  cella::PoseEstimate pose;
  pose.stamp_us = now;
  pose.position = p;
  sensor.scan(*map, truth, p);
  (void)nav->update(pose, *map, now);
  EXPECT_EQ(nav->set_goal(goal, *map, now), cella::GoalError::None);
  for (int i = 0; i < max_steps; ++i) {
    now += 50000;
    pose.stamp_us = now;
    pose.position = p;
    sensor.scan(*map, truth, p);
    cella::test::AllocationCounter counter;
    const auto s = nav->update(pose, *map, now);
    f.allocations += counter.allocations();
    ++f.steps;
    if (s.planned && s.plan.mode == PlanMode::Avoid) ++f.avoid;
    if (s.planned && s.plan.mode == PlanMode::Escape) ++f.escape;
    p += (s.setpoint.position - p) * 0.35f;
    f.min_clearance = std::min(f.min_clearance, truth.clearance(p, 1.0f));
    if (s.state == MissionState::Arrived) {
      f.arrived = true;
      break;
    }
  }
  return f;
}

TEST(VoxelRingFlight, PaperWallTestArrives) {
  auto truth = std::make_unique<Truth>(cella::test::wall_world_origin(), 0.2f);
  cella::test::add_paper_wall(*truth);
  const Flight f = fly_on_ring(*truth, Vec3(0.0f, 0.0f, 2.5f), Vec3(7.0f, 0.0f, 2.5f), 1500);
  std::printf("VoxelRing wall: arrived %d steps %d avoid %d escape %d clearance %.3f\n", f.arrived, f.steps,
              f.avoid, f.escape, static_cast<double>(f.min_clearance));
  EXPECT_TRUE(f.arrived);
  EXPECT_GT(f.avoid, 0);
  EXPECT_GE(f.min_clearance, 0.3f);
  EXPECT_EQ(f.allocations, 0u);
}

TEST(VoxelRingFlight, UShapedTrapEscapesAndArrives) {
  auto truth = std::make_unique<Truth>(cella::test::wall_world_origin(), 0.2f);
  truth->add_box(Vec3(4.0f, -2.0f, -1.0f), Vec3(4.4f, 2.0f, 6.0f));
  truth->add_box(Vec3(1.6f, 1.8f, -1.0f), Vec3(4.4f, 2.2f, 6.0f));
  truth->add_box(Vec3(1.6f, -2.2f, -1.0f), Vec3(4.4f, -1.8f, 6.0f));
  const Flight f = fly_on_ring(*truth, Vec3(0.0f, 0.0f, 2.5f), Vec3(7.5f, 0.0f, 2.5f), 4000);
  std::printf("VoxelRing u-trap: arrived %d steps %d avoid %d escape %d clearance %.3f\n", f.arrived, f.steps,
              f.avoid, f.escape, static_cast<double>(f.min_clearance));
  EXPECT_TRUE(f.arrived);
  EXPECT_GT(f.escape, 0);
  EXPECT_GE(f.min_clearance, 0.3f);
  EXPECT_EQ(f.allocations, 0u);
}

}  // namespace
