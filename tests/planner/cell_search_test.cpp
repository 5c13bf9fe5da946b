// CellSearch (cell_search.hpp): the paper's fast and avoidance modes, the unknown-space policy,
// the sign flip, bad input, and the visit memory. The dead-end escape: escape_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <type_traits>

#include "alloc_guard.hpp"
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
    max_l = std::max(max_l, cella::distance_to_segment(p, start, goal));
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

// --- Visit memory ---

struct VisitCapacity : cella::CellSearchCapacity {
  static constexpr std::size_t visit_slots = 8192;
};
using VisitSearch = cella::CellSearch<VisitCapacity>;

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
