// The dead-end escape (dead_end_escape.hpp, run by CellSearch). Through Unknown space with
// learning (escape_through_unknown, LearnedCost) on planar GridMap worlds seen through a
// short-range sensor: a long wall across the way to the goal with a pocket facing the start.
// The vehicle jumps to the first committed node every step (a perfect tracker), so the only
// thing under test is the planner's choice. Then the frontier escape in the navigator's loop,
// in the U-shaped trap.
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <memory>

#include "alloc_guard.hpp"
#include "cella/cell_search.hpp"
#include "cella/navigator.hpp"
#include "cella/visit_memory.hpp"
#include "grid_map.hpp"
#include "scenario.hpp"
#include "test_world.hpp"

namespace {

using cella::Occupancy;
using cella::PlanMode;
using cella::Vec3;

// 40 m x 30 m at 0.5 m, one layer of voxels above and below the plane z = 1.
using TrapWorld = cella::test::GridMap<80, 60, 4>;
// The default capacities with a learned cost-to-go.
struct LearningCapacity : cella::CellSearchCapacity {
  static constexpr std::size_t learn_slots = 4096;
};
using Search = cella::CellSearch<LearningCapacity>;

constexpr float kRes = 0.5f;
constexpr float kSensor = 2.6f;  // about five cells, as in the Moving AI benchmark

std::unique_ptr<TrapWorld> make_trap() {
  auto map = std::make_unique<TrapWorld>(Vec3(0.0f, 0.0f, 0.0f), kRes);
  // A wall across the whole way at x = 20 m, from y = 1 m to y = 27 m: the way round is at its
  // top end, 12 m off the start-goal line (y = 15 m).
  map->add_box(Vec3(19.6f, 1.0f, -1.0f), Vec3(20.4f, 27.0f, 3.0f));
  // A pocket on the start's side of the wall: arms 3 m long at y = 11 m and y = 19 m.
  map->add_box(Vec3(17.0f, 10.6f, -1.0f), Vec3(20.4f, 11.4f, 3.0f));
  map->add_box(Vec3(17.0f, 18.6f, -1.0f), Vec3(20.4f, 19.4f, 3.0f));
  // The border of the world.
  map->add_box(Vec3(0.0f, 0.0f, -1.0f), Vec3(40.0f, 0.4f, 3.0f));
  map->add_box(Vec3(0.0f, 29.6f, -1.0f), Vec3(40.0f, 30.0f, 3.0f));
  return map;
}

cella::CellSearchConfig grid_config(bool through_unknown) {
  cella::CellSearchConfig c;
  c.grid = kRes;
  c.big_step = kRes;
  c.vehicle_radius = 0.2f;
  c.avoidance_range = 3.0f * kRes;
  c.goal_tolerance = 0.5f * kRes;
  c.planar = true;
  c.escape_grid = kRes;
  c.progress_min = 0.5f * kRes;
  c.stall_steps = 12;
  c.escape_through_unknown = through_unknown;
  return c;
}

struct TrapRun {
  bool arrived = false;
  int steps = 0;
  int held = 0;
  float walked = 0.0f;
  std::uint32_t escapes = 0;
  std::uint32_t legs = 0;
  std::uint16_t max_nodes = 0;
  std::uint16_t max_follow_checks = 0;  ///< segments checked in one step following an escape path
  bool committed_into_obstacle = false;
};

// Truth-oracle check of a committed segment: the vehicle radius stays clear of every occupied
// voxel cube of the true world all along it.
bool segment_hits(const TrapWorld& map, const Vec3& a, const Vec3& b, float radius) {
  const int n = 1 + static_cast<int>((b - a).norm() / 0.02f);
  for (int i = 0; i <= n; ++i) {
    const Vec3 q = a + (b - a) * (static_cast<float>(i) / static_cast<float>(n));
    if (map.clearance(q, 1.0f) < radius) return true;
  }
  return false;
}

TrapRun run_trap(TrapWorld& map, Search& search, const cella::CellSearchConfig& cfg, int max_steps) {
  TrapRun run;
  const Vec3 start(4.0f, 15.0f, 1.0f), goal(36.0f, 15.0f, 1.0f);
  map.reveal(start, kSensor);
  EXPECT_EQ(search.reset(start, goal, cfg), cella::PlanError::None);
  Vec3 p = start;
  cella::test::AllocationGuard guard("CellSearch::step in the trap world");
  for (; run.steps < max_steps; ++run.steps) {
    const auto plan = search.step(map, p);
    if (plan.nodes_evaluated > run.max_nodes) run.max_nodes = plan.nodes_evaluated;
    if (plan.mode == PlanMode::Arrived) {
      run.arrived = true;
      break;
    }
    if (plan.path.empty()) {
      ++run.held;
      continue;
    }
    if (plan.mode == PlanMode::Escape && plan.nodes_evaluated > run.max_follow_checks)
      run.max_follow_checks = plan.nodes_evaluated;
    Vec3 from = p;
    for (const Vec3& node : plan.path) {
      if (segment_hits(map, from, node, cfg.vehicle_radius)) run.committed_into_obstacle = true;
      from = node;
    }
    run.walked += (plan.path[0] - p).norm();
    p = plan.path[0];
    map.reveal(p, kSensor);
  }
  run.escapes = search.escapes_started();
  run.legs = search.escape_legs();
  return run;
}

TEST(EscapeThroughUnknown, LongWallWithAPocketArrivesInHalfTheStepsOfTheFrontierEscape) {
  // Shortest way: round the wall's top end, about 42 m. Greedy Cell A* runs into the pocket;
  // the escape must find the end of a wall it cannot see (the sensor reaches 2.6 m).
  auto map = make_trap();
  auto search = std::make_unique<Search>();
  const auto run = run_trap(*map, *search, grid_config(true), 600);
  std::printf("through unknown: arrived %d steps %d held %d walked %.1f m escapes %u legs %u max nodes %u\n",
              run.arrived, run.steps, run.held, static_cast<double>(run.walked), run.escapes, run.legs,
              run.max_nodes);
  EXPECT_TRUE(run.arrived);
  EXPECT_GE(run.escapes, 1u);  // the pocket is a real dead end for Cell A*
  EXPECT_FALSE(run.committed_into_obstacle);
  EXPECT_LE(run.max_nodes, Search::kMaxNodesPerStep);
  EXPECT_LE(run.steps, 250);
  EXPECT_LE(run.held, 80);  // the searches stop at the node budget instead of draining the open list
  EXPECT_LT(run.walked, 100.0f);

  // The control experiment: the escape of the previous planner (known-free lattice, frontier
  // targets, no learning) in the same world. It gets there too, but explores the known region
  // frontier by frontier, holding while each search drains it.
  map = make_trap();
  auto old_search = std::make_unique<Search>();
  const auto old = run_trap(*map, *old_search, grid_config(false), 600);
  std::printf("known-free only: arrived %d steps %d held %d walked %.1f m escapes %u legs %u\n", old.arrived,
              old.steps, old.held, static_cast<double>(old.walked), old.escapes, old.legs);
  EXPECT_FALSE(old.committed_into_obstacle);
  EXPECT_GT(old.steps, 2 * run.steps);
  EXPECT_GT(old.held, 2 * run.held);
}

// A small MCU follows the escape path with a short look-ahead: at most escape_lookahead + 1
// long segment queries per step instead of MaxCellSize + 1, and it still gets out.
TEST(EscapeThroughUnknown, AShortLookAheadBoundsTheFollowingStepsAndStillArrives) {
  auto map = make_trap();
  auto search = std::make_unique<Search>();
  const auto full = run_trap(*map, *search, grid_config(true), 600);
  EXPECT_GT(full.max_follow_checks, 3u);  // the default does look further
  map = make_trap();
  search = std::make_unique<Search>();
  auto cfg = grid_config(true);
  cfg.escape_lookahead = 2;
  const auto run = run_trap(*map, *search, cfg, 600);
  std::printf("look-ahead 2: arrived %d steps %d, most checks per following step %u (default %u)\n",
              run.arrived, run.steps, run.max_follow_checks, full.max_follow_checks);
  EXPECT_TRUE(run.arrived);
  EXPECT_GE(run.escapes, 1u);
  EXPECT_FALSE(run.committed_into_obstacle);
  EXPECT_LE(run.max_follow_checks, 3u);
}

// Guided by a route (aim() with its cost left), progress along the route ends a running
// escape: the route leads on from there, so the escape's own measure (a new least distance to
// the goal) must not keep it in charge.
TEST(EscapeThroughUnknown, ProgressAlongTheRouteEndsTheEscape) {
  auto map = make_trap();
  static Search search;
  const cella::CellSearchConfig cfg = grid_config(true);
  const Vec3 start(4.0f, 15.0f, 1.0f), goal(36.0f, 15.0f, 1.0f);
  map->reveal(start, kSensor);
  ASSERT_EQ(search.reset(start, goal, cfg), cella::PlanError::None);
  Vec3 p = start;
  int steps = 0;
  for (; steps < 400 && !search.escaping(); ++steps) {  // into the pocket, until it stalls
    const auto plan = search.step(*map, p);
    if (!plan.path.empty()) p = plan.path[0];
    map->reveal(p, kSensor);
  }
  ASSERT_TRUE(search.escaping()) << "no dead end after " << steps << " steps";
  // A route round the wall's top end: its cost left drops as the vehicle goes on.
  const Vec3 sub_goal = p + Vec3(-1.0f, 1.0f, 0.0f);
  ASSERT_EQ(search.aim(p, sub_goal, 30.0f, 7u), cella::PlanError::None);
  (void)search.step(*map, p);
  EXPECT_TRUE(search.escaping());  // the route's first cost is no progress yet
  ASSERT_EQ(search.aim(p, sub_goal, 30.0f - 2.0f * cfg.progress_min, 7u), cella::PlanError::None);
  const auto plan = search.step(*map, p);
  EXPECT_FALSE(search.escaping());
  EXPECT_NE(plan.mode, PlanMode::Escape);
}

TEST(EscapeThroughUnknown, ConfigIsChecked) {
  auto search = std::make_unique<Search>();
  cella::CellSearchConfig c = grid_config(true);
  c.escape_heuristic_weight = 0.5f;  // below 1 would search more than plain A*
  EXPECT_EQ(search->reset(Vec3(1.0f, 1.0f, 1.0f), Vec3(5.0f, 1.0f, 1.0f), c), cella::PlanError::BadConfig);
  c.escape_heuristic_weight = 1.5f;
  c.escape_search_nodes = 60000;  // more than EscapeNodes: clamped, not refused
  EXPECT_EQ(search->reset(Vec3(1.0f, 1.0f, 1.0f), Vec3(5.0f, 1.0f, 1.0f), c), cella::PlanError::None);
  c.escape_lookahead = 8;  // beyond MaxCellSize
  EXPECT_EQ(search->reset(Vec3(1.0f, 1.0f, 1.0f), Vec3(5.0f, 1.0f, 1.0f), c), cella::PlanError::BadConfig);
}

TEST(LearnedCost, RaisesNeverLowersAndSaturates) {
  auto table = std::make_unique<cella::LearnedCost<64>>();
  const Vec3 a(1.2f, 3.4f, 0.5f), b(-7.3f, 2.0f, 0.5f);
  const float grid = 0.5f, unit = 0.0625f;
  EXPECT_EQ(table->cost(a, grid, unit), 0.0f);
  table->raise(a, grid, unit, 2.0f);
  EXPECT_FLOAT_EQ(table->cost(a, grid, unit), 2.0f);
  EXPECT_FLOAT_EQ(table->cost(a + Vec3(0.1f, 0.0f, 0.0f), grid, unit), 2.0f);  // same lattice cell
  table->raise(a, grid, unit, 1.0f);                                           // lower: ignored
  EXPECT_FLOAT_EQ(table->cost(a, grid, unit), 2.0f);
  table->raise(a, grid, unit, 2.03f);  // rounds down to the unit: stays a lower bound
  EXPECT_FLOAT_EQ(table->cost(a, grid, unit), 2.0f);
  table->raise(b, grid, unit, 1.0e9f);  // saturates
  EXPECT_FLOAT_EQ(table->cost(b, grid, unit), 65535.0f * unit);
  table->raise(b, grid, unit, std::numeric_limits<float>::quiet_NaN());  // ignored
  EXPECT_FLOAT_EQ(table->cost(b, grid, unit), 65535.0f * unit);
  table->clear();
  EXPECT_EQ(table->cost(a, grid, unit), 0.0f);
  EXPECT_EQ(table->cost(b, grid, unit), 0.0f);
  cella::LearnedCost<0> none;
  none.raise(a, grid, unit, 5.0f);
  EXPECT_EQ(none.cost(a, grid, unit), 0.0f);
  static_assert(sizeof(cella::LearnedCost<64>) == 128, "two bytes per slot");
}

// --- The escape in the navigator's loop (frontier targets, the default capacities) ---

using DefaultNav = cella::UavNavigator<cella::CellSearch<>>;
using cella::test::add_u_trap;
using cella::test::make_world;
using cella::test::uav_config;
using cella::test::WallWorld;

// Greedy Cell A* runs into the cup of the U-shaped trap; the escape search must get it out and
// the mission must still arrive.
TEST(DeadEnd, UShapedTrapEscapesAndArrives) {
  auto map = make_world<WallWorld>();
  add_u_trap(*map);
  DefaultNav nav;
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
  DefaultNav nav;
  auto cfg = uav_config();
  cfg.search.escape_enabled = false;
  ASSERT_TRUE(nav.configure(cfg));
  const auto run = cella::test::fly(nav, *map, Vec3(0.0f, 0.0f, 2.5f), Vec3(7.5f, 0.0f, 2.5f), 3000, 4.0f);
  EXPECT_FALSE(run.arrived);
  EXPECT_EQ(nav.search().escapes_started(), 0u);
}

}  // namespace
