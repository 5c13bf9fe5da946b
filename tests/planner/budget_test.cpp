// Work bounds of one planning step (the maximum work per step is a compile-time bound; a
// planning step takes at most 50,000 instructions on the M4), and the tabulated car arcs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "alloc_guard.hpp"
#include "cella/car_search.hpp"
#include "cella/cell_search.hpp"
#include "cella/float_math.hpp"
#include "cella/navigator.hpp"
#include "cella/profiles.hpp"
#include "grid_map.hpp"
#include "scenario.hpp"
#include "test_world.hpp"

namespace {

using cella::CarNode;
using cella::PlanMode;
using cella::Vec3;
using cella::test::WallWorld;
using Car = cella::CarSearch<>;
using cella::test::make_world;

// The bicycle model's exact arc in double precision (an independent oracle of the
// tabulated-chord-and-rotation form the planner uses): the rear axle turns about the centre
// at 1 / kappa, kappa = tan(steer) / wheelbase.
void oracle_arc(double x, double y, double theta, double steer, int d, double l, double wheelbase, double& xo,
                double& yo, double& to) {
  const double kappa = std::tan(steer) / wheelbase;
  const double dl = d * l;
  to = theta + dl * kappa;
  if (std::fabs(kappa) < 1e-9) {
    xo = x + dl * std::cos(theta);
    yo = y + dl * std::sin(theta);
  } else {
    xo = x + (std::sin(to) - std::sin(theta)) / kappa;
    yo = y - (std::cos(to) - std::cos(theta)) / kappa;
  }
}

double angle_diff(double a, double b) {
  return std::fabs(std::remainder(a - b, 2.0 * M_PI));
}

TEST(CarArcs, TabulatedChordsAgreeWithTheExactBicycleArc) {
  auto search = std::make_unique<Car>();
  cella::CarSearchConfig cfg;
  ASSERT_EQ(search->reset(Vec3(0.0f, 0.0f, 1.0f), Vec3(5.0f, 0.0f, 1.0f), cfg), cella::PlanError::None);
  double worst_pos = 0.0, worst_theta = 0.0;
  for (int t = -40; t <= 40; ++t) {
    CarNode from;
    from.position = Vec3(1.5f, -2.25f, 1.0f);
    from.theta = cella::fmath::wrap_angle(static_cast<float>(t) * 0.0797f);
    for (std::size_t i = 0; i < Car::kSteerSamples; ++i) {
      for (const int d : {1, -1}) {
        for (const float l : {cfg.step_length, cfg.fast_length}) {
          const float steer = search->steer_sample(i);
          const CarNode n = search->primitive(from, steer, static_cast<std::int8_t>(d), l);
          double xo = 0.0, yo = 0.0, to = 0.0;
          oracle_arc(1.5, -2.25, static_cast<double>(from.theta), static_cast<double>(steer), d,
                     static_cast<double>(l), static_cast<double>(cfg.wheelbase), xo, yo, to);
          worst_pos = std::max(worst_pos, std::hypot(static_cast<double>(n.position.x()) - xo,
                                                     static_cast<double>(n.position.y()) - yo));
          worst_theta = std::max(worst_theta, angle_diff(static_cast<double>(n.theta), to));
          EXPECT_EQ(n.position.z(), 1.0f);
          EXPECT_EQ(n.direction, d);
          EXPECT_EQ(n.steer, steer);
        }
      }
    }
  }
  std::printf("car arcs: worst position error %.3g m, heading error %.3g rad\n", worst_pos, worst_theta);
  EXPECT_LT(worst_pos, 2e-6);
  EXPECT_LT(worst_theta, 2e-6);
}

// Every committed primitive of a step is the public primitive() from the previous node, so the
// tables filled by reset() match the configuration (fast_length in fast mode, step_length
// forward and reverse in avoidance), and no step evaluates more than kMaxNodesPerStep.
TEST(CarArcs, CommittedPathsAreChainsOfPrimitivesWithinTheNodeBound) {
  auto map = make_world<WallWorld>();
  auto search = std::make_unique<Car>();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> ux(1.5f, 8.0f), uy(-3.0f, 3.0f), us(0.1f, 0.6f);
  int steps = 0, fast = 0, avoid = 0, reverse = 0;
  std::size_t max_nodes = 0;
  for (int world = 0; world < 40; ++world) {
    map->clear();
    for (int b = 0; b < 8; ++b) {
      const Vec3 c(ux(rng), uy(rng), 1.0f), h(us(rng), us(rng), 3.0f);
      map->add_box(c - h, c + h);
    }
    map->add_box(Vec3(-0.8f, -0.8f, -1.0f), Vec3(0.8f, 0.8f, 6.0f), cella::Occupancy::Free);
    map->fill_known();
    cella::CarSearchConfig cfg;
    cfg.commit_unknown = true;
    ASSERT_EQ(search->reset(Vec3(0.0f, 0.0f, 1.0f), Vec3(9.0f, uy(rng), 1.0f), cfg), cella::PlanError::None);
    CarNode at;
    at.position = Vec3(0.0f, 0.0f, 1.0f);
    cella::test::AllocationGuard guard("CarSearch::step in random worlds");
    for (int i = 0; i < 120; ++i) {
      const auto plan = search->step(*map, at.position, at.theta);
      ++steps;
      ASSERT_LE(plan.nodes_evaluated, Car::kMaxNodesPerStep);
      max_nodes = std::max<std::size_t>(max_nodes, plan.nodes_evaluated);
      if (plan.mode == PlanMode::Arrived || plan.path.empty()) break;
      const float l = plan.mode == PlanMode::Fast ? cfg.fast_length : cfg.step_length;
      fast += plan.mode == PlanMode::Fast ? 1 : 0;
      avoid += plan.mode == PlanMode::Avoid ? 1 : 0;
      CarNode prev = at;
      prev.theta = cella::fmath::wrap_angle(at.theta);
      for (const CarNode& n : plan.path) {
        reverse += n.direction < 0 ? 1 : 0;
        const CarNode want = search->primitive(prev, n.steer, n.direction, l);
        ASSERT_EQ(want.position, n.position) << "world " << world << " step " << i;
        ASSERT_EQ(want.theta, n.theta);
        prev = n;
      }
      at = plan.path[0];
    }
  }
  std::printf("car steps %d (fast %d, avoid %d, reverse primitives %d), nodes max %zu of bound %zu\n", steps,
              fast, avoid, reverse, max_nodes, Car::kMaxNodesPerStep);
  EXPECT_GT(fast, 100);
  EXPECT_GT(avoid, 100);
}

// --- CellSearch's StepNodeBudget ---

// The Cortex-M firmware's planner (port/cortex_m/firmware wall_flight.hpp): 3 escape
// expansions per step and at most 24 nodes per step; the same without the budget.
using Budgeted = cella::profile::McuUav::Search;  // the firmware's
struct UnbudgetedCapacity : cella::CellSearchCapacity {
  static constexpr std::size_t escape_nodes = 256;
  static constexpr std::size_t escape_step_expansions = 16;
};
using Unbudgeted = cella::CellSearch<UnbudgetedCapacity>;
static_assert(Budgeted::kMaxNodesPerStep == 24, "the budget is the bound");
static_assert(Budgeted::max_nodes_per_step() == 24, "and so is the function");
static_assert(Unbudgeted::kMaxNodesPerStep == Unbudgeted::kFullStepNodes, "no budget: the full bound");

using cella::test::add_u_trap;  // the dead end of escape_test.cpp

cella::UavNavigatorConfig planar_config() {
  cella::UavNavigatorConfig c = cella::test::scenario_uav_config();
  c.search.planar = true;
  c.search.stall_steps = 40;
  return c;
}

template <class Search>
cella::test::UavRun fly_u_trap(cella::UavNavigator<Search>& nav, WallWorld& map) {
  map.clear();
  add_u_trap(map);
  EXPECT_TRUE(nav.configure(planar_config()));
  return cella::test::fly(nav, map, Vec3(0.0f, 0.0f, 2.5f), Vec3(7.5f, 0.0f, 2.5f), 4000, 4.0f);
}

TEST(StepBudget, TheBudgetBoundsEveryStepAndTheUTrapIsStillEscaped) {
  auto map = make_world<WallWorld>();
  auto free_nav = std::make_unique<cella::UavNavigator<Unbudgeted>>();
  const auto free_run = fly_u_trap(*free_nav, *map);
  auto nav = std::make_unique<cella::UavNavigator<Budgeted>>();
  cella::test::UavRun run;
  {
    cella::test::AllocationGuard guard("budgeted navigator in the U-trap");
    run = fly_u_trap(*nav, *map);
  }
  std::printf(
      "u-trap planar: unbudgeted arrived %d steps %d max nodes %u; budgeted arrived %d steps %d max "
      "nodes %u (bound %zu), escape steps %d nopath %d\n",
      free_run.arrived, free_run.steps, free_run.max_nodes, run.arrived, run.steps, run.max_nodes,
      Budgeted::kMaxNodesPerStep, run.escape_steps, run.nopath_steps);
  EXPECT_GT(free_run.max_nodes, Budgeted::kMaxNodesPerStep);  // without it, steps do more
  EXPECT_LE(run.max_nodes, Budgeted::kMaxNodesPerStep);
  EXPECT_TRUE(run.arrived);
  EXPECT_GE(nav->search().escapes_started(), 1u);
  EXPECT_GE(run.min_clearance, 0.3f);
}

// Step by step on random planar worlds: the budget holds in every mode, and what a budgeted
// step commits is still clear of the inflated obstacles (a cut cell commits only Free picks).
TEST(StepBudget, RandomPlanarWorldsStayWithinTheBudgetAndClear) {
  auto map = make_world<WallWorld>();
  auto search = std::make_unique<Budgeted>();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> ux(1.0f, 8.0f), uy(-3.5f, 3.5f), us(0.1f, 0.8f);
  int steps = 0, near = 0;
  for (int world = 0; world < 60; ++world) {
    map->clear();
    for (int b = 0; b < 10; ++b) {
      const Vec3 c(ux(rng), uy(rng), 2.5f), h(us(rng), us(rng), 4.0f);
      map->add_box(c - h, c + h);
    }
    map->add_box(Vec3(-1.0f, -0.8f, -1.0f), Vec3(0.6f, 0.8f, 6.0f), cella::Occupancy::Free);
    cella::CellSearchConfig cfg;
    cfg.planar = true;
    cfg.stall_steps = 30;
    ASSERT_EQ(search->reset(Vec3(0.0f, 0.0f, 2.5f), Vec3(8.5f, uy(rng), 2.5f), cfg), cella::PlanError::None);
    Vec3 p(0.0f, 0.0f, 2.5f);
    cella::test::AllocationGuard guard("budgeted CellSearch::step in random worlds");
    for (int i = 0; i < 200; ++i) {
      (void)map->reveal(p, 3.0f);
      const auto plan = search->step(*map, p);
      ++steps;
      ASSERT_LE(plan.nodes_evaluated, Budgeted::kMaxNodesPerStep) << "world " << world << " step " << i;
      ASSERT_LE(plan.map_queries, 3u * plan.nodes_evaluated + 7u);
      near +=
          plan.nodes_evaluated + 8u > Budgeted::kMaxNodesPerStep ? 1 : 0;  // another expansion would not fit
      if (plan.mode == PlanMode::Arrived) break;
      Vec3 from = p;
      for (const Vec3& node : plan.path) {
        const int n = 1 + static_cast<int>((node - from).norm() / 0.02f);
        for (int k = 0; k <= n; ++k) {
          const Vec3 q = from + (node - from) * (static_cast<float>(k) / static_cast<float>(n));
          ASSERT_GE(map->clearance(q, 1.0f), cfg.vehicle_radius) << "world " << world << " step " << i;
        }
        from = node;
      }
      if (!plan.path.empty()) p = plan.path[0];
    }
  }
  std::printf("budgeted random worlds: %d steps, %d within one expansion of the budget of %zu\n", steps, near,
              Budgeted::kMaxNodesPerStep);
  EXPECT_GT(near, 0);  // steps came up against the budget, so the bound was exercised
}

TEST(StepBudget, ABudgetTooSmallForAFastLayerIsRefused) {
  auto search = std::make_unique<Budgeted>();
  cella::CellSearchConfig cfg;
  cfg.planar = false;  // 26 neighbours + the goal do not fit in 24
  EXPECT_EQ(search->reset(Vec3::Zero(), Vec3(5.0f, 0.0f, 0.0f), cfg), cella::PlanError::BadConfig);
  cfg.planar = true;
  EXPECT_EQ(search->reset(Vec3::Zero(), Vec3(5.0f, 0.0f, 0.0f), cfg), cella::PlanError::None);
}

}  // namespace
