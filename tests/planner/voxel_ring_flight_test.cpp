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

// VoxelRing::mark_free: exactly the unknown voxels whose centre is within the radius become
// free; occupied and already-known voxels are untouched.
TEST(BodyVolume, MarkFreeTurnsOnlyUnknownVoxelsFree) {
  auto map = std::make_unique<Ring>();
  ASSERT_EQ(map->configure(0.2f, cella::MapParams{}, Vec3::Zero()), cella::MapError::None);
  const Vec3 o(0.05f, 0.05f, 0.05f);
  const Vec3 hit(0.45f, 0.05f, 0.05f);  // one occupied voxel 0.4 m away, free voxels before it
  ASSERT_TRUE(map->insert(o, &hit, 1).has_value());
  ASSERT_EQ(map->at(hit), cella::Occupancy::Occupied);
  const float r = 0.5f;
  // Brute force over the keys: which voxels should change.
  std::uint32_t expect = 0;
  for (int z = -4; z <= 4; ++z)
    for (int y = -4; y <= 4; ++y)
      for (int x = -4; x <= 4; ++x) {
        const cella::VoxelKey k{x, y, z};
        const Vec3 c((x + 0.5f) * 0.2f, (y + 0.5f) * 0.2f, (z + 0.5f) * 0.2f);
        if ((c - o).squaredNorm() <= r * r && map->at_key(k) == cella::Occupancy::Unknown) ++expect;
      }
  ASSERT_GT(expect, 10u);
  std::uint32_t changed = 0;
  {
    cella::test::AllocationGuard guard("mark_free");
    changed = map->mark_free(o, r);
  }
  EXPECT_EQ(changed, expect);
  EXPECT_EQ(map->at(hit), cella::Occupancy::Occupied);  // evidence is never overwritten
  EXPECT_EQ(map->around(o, 0.25f), cella::Occupancy::Free);
  EXPECT_EQ(map->at(Vec3(0.05f, 0.05f, 0.75f)), cella::Occupancy::Unknown);  // beyond the radius
  EXPECT_EQ(map->mark_free(o, r), 0u);                                       // idempotent
  EXPECT_EQ(map->mark_free(Vec3(NAN, 0.0f, 0.0f), r), 0u);
  EXPECT_EQ(map->mark_free(o, -1.0f), 0u);
}

// The column: voxels whose centre lies within the radius of the vertical and between the two
// heights, counted against brute force over the keys; occupied evidence stays.
TEST(BodyVolume, MarkFreeColumnClearsAVerticalCylinderOfUnknownVoxels) {
  auto map = std::make_unique<Ring>();
  const Vec3 o(0.05f, 0.05f, 0.05f);
  ASSERT_EQ(map->configure(0.2f, cella::MapParams{}, o), cella::MapError::None);
  const Vec3 hit(0.5f, 0.1f, 0.3f);
  ASSERT_TRUE(map->insert(Vec3(0.5f, 0.1f, 1.5f), &hit, 1).has_value());
  ASSERT_EQ(map->at(hit), cella::Occupancy::Occupied);
  const float r = 0.7f, below = 0.3f, above = 0.9f;
  std::uint32_t expect = 0;
  for (int z = -6; z <= 8; ++z)
    for (int y = -6; y <= 6; ++y)
      for (int x = -6; x <= 6; ++x) {
        const cella::VoxelKey k{x, y, z};
        const Vec3 c((x + 0.5f) * 0.2f, (y + 0.5f) * 0.2f, (z + 0.5f) * 0.2f);
        const float dx = c.x() - o.x(), dy = c.y() - o.y();
        if (dx * dx + dy * dy <= r * r && c.z() >= o.z() - below && c.z() <= o.z() + above &&
            map->at_key(k) == cella::Occupancy::Unknown)
          ++expect;
      }
  ASSERT_GT(expect, 100u);
  std::uint32_t changed = 0;
  {
    cella::test::AllocationGuard guard("mark_free_column");
    changed = map->mark_free_column(o, r, below, above);
  }
  EXPECT_EQ(changed, expect);
  EXPECT_EQ(map->at(hit), cella::Occupancy::Occupied);
  EXPECT_EQ(map->at(Vec3(0.6f, 0.05f, 0.85f)), cella::Occupancy::Free);       // at the rim, near the top
  EXPECT_EQ(map->at(Vec3(0.05f, 0.05f, 1.15f)), cella::Occupancy::Unknown);   // above it
  EXPECT_EQ(map->at(Vec3(0.05f, 0.05f, -0.35f)), cella::Occupancy::Unknown);  // below it
  EXPECT_EQ(map->at(Vec3(0.85f, 0.05f, 0.05f)), cella::Occupancy::Unknown);   // beyond the radius
  EXPECT_EQ(map->mark_free_column(o, r, below, above), 0u);
  EXPECT_EQ(map->mark_free_column(o, r, -0.1f, above), 0u);
  EXPECT_EQ(map->mark_free_column(Vec3(0.0f, NAN, 0.0f), r, below, above), 0u);
}

// PlanarSlice: a 2-D scan leaves the layers above and below its plane unknown, so the 3-D
// capsule query can never answer Free; the slice query does, and still sees obstacles.
TEST(BodyVolume, PlanarSliceSeesTheScanPlaneOnly) {
  auto map = std::make_unique<Ring>();
  const Vec3 o(0.05f, 0.05f, 0.3f);
  ASSERT_EQ(map->configure(0.2f, cella::MapParams{}, o), cella::MapError::None);
  std::vector<Vec3> pts;
  for (int i = 0; i < 720; ++i) {  // a full circle of free rays, 4 m, in the plane
    const float a = static_cast<float>(i) * 0.00872665f;
    pts.emplace_back(o + Vec3(std::cos(a), std::sin(a), 0.0f) * 4.0f);
  }
  pts.emplace_back(o + Vec3(0.0f, 2.0f, 0.0f));  // one obstacle 2 m north
  ASSERT_TRUE(map->insert(o, pts.data(), pts.size()).has_value());
  const cella::PlanarSlice<Ring> slice(*map);
  const Vec3 east = o + Vec3(2.0f, 0.0f, 0.0f), north = o + Vec3(0.0f, 2.5f, 0.0f);
  EXPECT_EQ(map->along(o, east, 0.5f), cella::Occupancy::Unknown);
  {
    cella::test::AllocationGuard guard("PlanarSlice::along");
    EXPECT_EQ(slice.along(o, east, 0.5f), cella::Occupancy::Free);
    EXPECT_EQ(slice.along(o, north, 0.5f), cella::Occupancy::Occupied);
    EXPECT_EQ(slice.around(o + Vec3(0.4f, 2.0f, 0.0f), 0.5f), cella::Occupancy::Occupied);
    EXPECT_EQ(slice.around(o + Vec3(1.0f, 2.0f, 0.0f), 0.5f), cella::Occupancy::Free);
    EXPECT_EQ(slice.along(o, o + Vec3(100.0f, 0.0f, 0.0f), 0.5f), cella::Occupancy::Unknown);  // too wide
  }
}

// The recovery tests' world: a ring at `resolution` with a wall of points at x = 1.05 m
// (|y| <= half_width, |z| <= 1.5 m) seen from the origin; nullptr if the map refuses it.
std::unique_ptr<Ring> wall_at_one_metre(float resolution, float half_width) {
  auto map = std::make_unique<Ring>();
  if (map->configure(resolution, cella::MapParams{}, Vec3::Zero()) != cella::MapError::None) return nullptr;
  std::vector<Vec3> wall;
  for (float y = -half_width; y <= half_width; y += 0.05f)
    for (float z = -1.5f; z <= 1.5f; z += 0.05f) wall.emplace_back(1.05f, y, z);
  if (!map->insert(Vec3(0.01f, 0.01f, 0.01f), wall.data(), wall.size()).has_value()) return nullptr;
  return map;
}

cella::CellSearchConfig recovery_config(float vehicle_radius) {
  cella::CellSearchConfig cfg;
  cfg.vehicle_radius = vehicle_radius;
  cfg.grid = 0.25f;
  cfg.commit_unknown = true;
  return cfg;
}

// Recovery: a vehicle already inside the inflated obstacle (overshoot) gets a path that backs
// out, every committed node clear at the full radius here, instead of NoPath for ever.
TEST(BodyVolume, InsideTheInflationTheSearchBacksOut) {
  auto map = wall_at_one_metre(0.2f, 1.5f);
  ASSERT_TRUE(map);
  const cella::CellSearchConfig cfg = recovery_config(0.5f);
  auto search = std::make_unique<cella::CellSearch<>>();
  const Vec3 p(0.7f, 0.0f, 0.0f);  // 0.3 m from the wall's voxels
  ASSERT_EQ(search->reset(Vec3(-2.0f, 0.0f, 0.0f), Vec3(3.0f, 0.0f, 0.0f), cfg), cella::PlanError::None);
  ASSERT_EQ(map->around(p, cfg.vehicle_radius), cella::Occupancy::Occupied);
  cella::CellSearch<>::Plan plan;
  {
    cella::test::AllocationGuard guard("CellSearch::step");
    plan = search->step(*map, p);
  }
  EXPECT_TRUE(plan.recovering);
  ASSERT_FALSE(plan.path.empty()) << "mode " << static_cast<int>(plan.mode);
  for (const Vec3& n : plan.path) EXPECT_NE(map->around(n, cfg.vehicle_radius), cella::Occupancy::Occupied);
  EXPECT_LT(plan.path[0].x(), p.x());  // away from the wall
  // Out of the inflation, the normal check applies again.
  const auto next = search->step(*map, plan.path.back());
  EXPECT_FALSE(next.recovering);
}

// Deep inside (a side seen late: 0.2 m from the wall with a 0.65 m radius, one lattice step
// 0.25 m) no single step reaches the full radius; each step backs out one level instead, so the
// vehicle leaves the inflation in a few steps and never comes closer to the wall.
TEST(BodyVolume, DeepInsideTheInflationItBacksOutALevelPerStep) {
  auto map = wall_at_one_metre(0.1f, 2.0f);
  ASSERT_TRUE(map);
  const cella::CellSearchConfig cfg = recovery_config(0.65f);
  auto search = std::make_unique<cella::CellSearch<>>();
  Vec3 p(0.8f, 0.0f, 0.0f);  // 0.2 m from the wall's voxels (x >= 1.0)
  ASSERT_EQ(search->reset(Vec3(-2.0f, 0.0f, 0.0f), Vec3(3.0f, 0.0f, 0.0f), cfg), cella::PlanError::None);
  ASSERT_EQ(map->around(p, 0.25f * cfg.vehicle_radius * 2.0f), cella::Occupancy::Occupied);
  int steps = 0;
  for (; steps < 10; ++steps) {
    const auto plan = search->step(*map, p);
    if (!plan.recovering) break;
    ASSERT_FALSE(plan.path.empty()) << "step " << steps << " mode " << static_cast<int>(plan.mode);
    EXPECT_LE(plan.path[0].x(), p.x() + 1e-4f) << "step " << steps;  // never toward the wall
    p = plan.path[0];
  }
  EXPECT_LT(steps, 6);
  EXPECT_NE(map->around(p, cfg.vehicle_radius), cella::Occupancy::Occupied);
}

}  // namespace
