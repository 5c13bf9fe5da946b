// CarSearch (car_search.hpp): primitives within the steering limit, reverse where forward is
// blocked, recovery from inside the inflation, the unknown-space policy, the node bound, bad
// input, the visit memory; and cella::fmath, which its arcs use.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <type_traits>
#include <vector>

#include "alloc_guard.hpp"
#include "cella/car_search.hpp"
#include "cella/float_math.hpp"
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

using CarNav = cella::CarNavigator<cella::CarSearch<>>;
struct EightLayers : cella::CarSearchCapacity {
  static constexpr std::size_t max_layers = 8;
};
struct CarVisitCapacity : cella::CarSearchCapacity {
  static constexpr std::size_t visit_slots = 256;
};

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

TEST(CarSearch, ReachesGoalsAroundObstaclesWithinTheSteeringLimit) {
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

TEST(CarSearch, ReversesOutOfADeadEndAhead) {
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

TEST(CarSearch, InsideTheInflationItBacksOutInsteadOfHoldingForEver) {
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

// The car's visit memory: weight 0 plans exactly as without the table (the shared car hash);
// a weight raises J where the car has been; bad weights, or a weight without a table, are refused.
TEST(CarSearch, VisitWeightZeroIsThePlainCarAndBadWeightsAreRefused) {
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

// --- Parity with CellSearch's tests: reverse, unknown space, bad input, random worlds ---

using Car = cella::CarSearch<>;

// Facing a wall 0.6 m ahead (0.3 m beyond the inflation): a forward chain cannot reach the
// full depth (the turning radius is 0.68 m), so the chain starting in reverse is deeper and
// its first primitive is committed. With the wall gone the same pose drives forward.
TEST(CarSearch, ReversePicksAreMadeWhereNoForwardChainGetsDeepAndOnlyThere) {
  auto map = make_world<WallWorld>();
  map->add_box(Vec3(1.0f, -2.0f, -1.0f), Vec3(1.4f, 2.0f, 6.0f));
  map->fill_known();
  const Vec3 p(0.4f, 0.0f, 1.0f), goal(4.0f, 0.0f, 1.0f);
  Car search;
  ASSERT_EQ(search.reset(p, goal), cella::PlanError::None);
  const auto blocked = search.step(*map, p, 0.0f);
  EXPECT_FALSE(blocked.recovering);
  EXPECT_EQ(blocked.mode, PlanMode::Avoid);
  ASSERT_FALSE(blocked.path.empty());
  EXPECT_EQ(blocked.path[0].direction, -1);
  EXPECT_LT(blocked.path[0].position.x(), p.x());
  map->clear();
  map->fill_known();
  ASSERT_EQ(search.reset(p, goal), cella::PlanError::None);
  const auto open = search.step(*map, p, 0.0f);
  ASSERT_FALSE(open.path.empty());
  for (const auto& n : open.path) EXPECT_EQ(n.direction, 1);
}

// The unknown-space policy: a committed primitive is known free; only the outermost, never
// committed one may reach into Unknown; commit_unknown treats Unknown as free.
TEST(CarSearch, CommitsOnlyKnownFreePrimitivesUnlessUnknownCountsAsFree) {
  auto map = make_world<WallWorld>();  // the truth is free, nothing is known
  const Vec3 p(0.0f, 0.0f, 1.0f), goal(7.0f, 0.0f, 1.0f);
  cella::CarSearchConfig cfg;
  Car search;
  ASSERT_EQ(search.reset(p, goal, cfg), cella::PlanError::None);
  const auto blind = search.step(*map, p, 0.0f);
  EXPECT_EQ(blind.mode, PlanMode::NoPath);
  EXPECT_TRUE(blind.path.empty());
  (void)map->reveal(p, 1.0f);  // the fast primitive (0.8 m + 0.3 m) reaches beyond the known
  const auto near = search.step(*map, p, 0.0f);
  EXPECT_EQ(near.mode, PlanMode::Avoid);
  ASSERT_FALSE(near.path.empty());
  EXPECT_LT(near.path.size(), std::size_t{cfg.layers == 0 ? Car::kMaxLayers - 1 : cfg.layers - 1u});
  cella::CarNode prev;
  prev.position = p;
  for (const auto& n : near.path) {
    EXPECT_EQ(map->along(prev.position, n.position, cfg.vehicle_radius), Occupancy::Free);
    prev = n;
  }
  map->clear();
  cfg.commit_unknown = true;
  ASSERT_EQ(search.reset(p, goal, cfg), cella::PlanError::None);
  const auto optimistic = search.step(*map, p, 0.0f);
  EXPECT_EQ(optimistic.mode, PlanMode::Fast);
  EXPECT_EQ(optimistic.path.size(), 1u);
}

// Bad starts, goals and configs are refused and leave the mission as it was; start == goal is
// Arrived at once.
TEST(CarSearch, RefusesBadInputAndKeepsItsMission) {
  auto map = make_world<WallWorld>();
  map->fill_known();
  const Vec3 p(0.0f, 0.0f, 1.0f), goal(7.0f, 1.0f, 1.0f);
  const float nan = std::nanf("");
  Car search;
  ASSERT_EQ(search.reset(p, goal), cella::PlanError::None);
  const auto before = search.step(*map, p, 0.0f);
  ASSERT_FALSE(before.path.empty());
  EXPECT_EQ(search.reset(Vec3(nan, 0.0f, 1.0f), goal), cella::PlanError::NotFinite);
  EXPECT_EQ(search.reset(p, Vec3(7.0f, std::numeric_limits<float>::infinity(), 1.0f)),
            cella::PlanError::NotFinite);
  const cella::CarSearchConfig good;
  std::vector<cella::CarSearchConfig> bad(14, good);
  bad[0].wheelbase = 0.0f;
  bad[1].max_steer = 0.0f;
  bad[2].max_steer = 1.6f;
  bad[3].step_length = -0.4f;
  bad[4].fast_length = nan;
  bad[5].vehicle_radius = -0.1f;
  bad[6].goal_tolerance = 0.0f;
  bad[7].avoidance_range = nan;
  bad[8].layers = 1;
  bad[9].layers = static_cast<std::uint8_t>(Car::kMaxLayers + 1);
  bad[10].w1 = -1.0f;
  bad[11].w2 = nan;
  bad[12].reverse_min_distance = -0.6f;
  bad[13].visit_weight = 0.5f;  // no visit table in this type
  for (std::size_t i = 0; i < bad.size(); ++i) {
    EXPECT_EQ(search.reset(p, Vec3(2.0f, -3.0f, 1.0f), bad[i]), cella::PlanError::BadConfig) << i;
  }
  EXPECT_EQ(search.goal(), goal);
  EXPECT_EQ(search.config().wheelbase, good.wheelbase);
  const auto after = search.step(*map, p, 0.0f);
  ASSERT_FALSE(after.path.empty());
  EXPECT_EQ(after.mode, before.mode);
  EXPECT_EQ(after.path[0].position, before.path[0].position);
  ASSERT_EQ(search.reset(p, p), cella::PlanError::None);
  const auto there = search.step(*map, p, 0.0f);
  EXPECT_EQ(there.mode, PlanMode::Arrived);
  EXPECT_TRUE(there.path.empty());
}

// A NaN/Inf position or heading plans nothing and asks the map nothing; the next good pose
// plans as before.
TEST(CarSearch, ANonFinitePoseIsNoPathWithoutWork) {
  auto map = make_world<WallWorld>();
  map->fill_known();
  const Vec3 p(0.0f, 0.0f, 1.0f), goal(7.0f, 0.0f, 1.0f);
  const float nan = std::nanf(""), inf = std::numeric_limits<float>::infinity();
  Car search;
  ASSERT_EQ(search.reset(p, goal), cella::PlanError::None);
  const struct {
    Vec3 position;
    float theta;
  } poses[] = {{Vec3(nan, 0.0f, 1.0f), 0.0f}, {Vec3(0.0f, inf, 1.0f), 0.0f}, {p, nan}, {p, -inf}};
  for (const auto& pose : poses) {
    const auto plan = search.step(*map, pose.position, pose.theta);
    EXPECT_EQ(plan.mode, PlanMode::NoPath);
    EXPECT_TRUE(plan.path.empty());
    EXPECT_EQ(plan.map_queries, 0u);
    EXPECT_EQ(plan.nodes_evaluated, 0u);
  }
  const auto good = search.step(*map, p, 0.0f);
  EXPECT_EQ(good.mode, PlanMode::Fast);
  ASSERT_FALSE(good.path.empty());
  EXPECT_TRUE(std::isfinite(good.path[0].theta));
}

// Random box worlds seen through a 3 m sensor; the car jumps to the first committed pose each
// step. Every committed arc (sampled along the arc, not the chord) keeps vehicle_radius from
// every truth-occupied voxel, though Unknown space is truth-occupied in places; every step
// stays within kMaxNodesPerStep.
TEST(CarSearch, RandomWorldsNeverCommitIntoTheInflation) {
  auto map = make_world<WallWorld>();
  std::mt19937 rng(4321);
  std::uniform_real_distribution<float> ux(1.0f, 8.0f), uy(-4.0f, 4.0f), us(0.15f, 0.8f);
  auto search = std::make_unique<Car>();
  cella::CarSearchConfig cfg;
  int steps = 0, committed = 0, arrived = 0, reverse = 0, worlds = 0;
  float worst = 1.0f;
  while (steps < 4000 && worlds < 200) {
    ++worlds;
    map->clear();
    for (int b = 0; b < 10; ++b) {
      const Vec3 c(ux(rng), uy(rng), 1.0f), h(us(rng), us(rng), 3.0f);
      map->add_box(c - h, c + h);
    }
    map->add_box(Vec3(-1.2f, -1.0f, -1.0f), Vec3(0.6f, 1.0f, 6.0f), Occupancy::Free);
    const Vec3 start(0.0f, 0.0f, 1.0f);
    ASSERT_EQ(search->reset(start, Vec3(8.5f, uy(rng), 1.0f), cfg), cella::PlanError::None);
    cella::CarNode at;
    at.position = start;
    cella::test::AllocationGuard guard("CarSearch::step in random worlds with unknown space");
    for (int i = 0; i < 150; ++i) {
      (void)map->reveal(at.position, 3.0f);
      const auto plan = search->step(*map, at.position, at.theta);
      ++steps;
      ASSERT_LE(plan.nodes_evaluated, Car::kMaxNodesPerStep);
      if (plan.mode == PlanMode::Arrived) {
        ++arrived;
        break;
      }
      const float l = plan.mode == PlanMode::Fast ? cfg.fast_length : cfg.step_length;
      cella::CarNode prev = at;
      prev.theta = cella::fmath::wrap_angle(at.theta);
      for (const auto& n : plan.path) {
        for (int k = 1; k <= 8; ++k) {
          const cella::CarNode q =
              search->primitive(prev, n.steer, n.direction, l * static_cast<float>(k) / 8.0f);
          const float c = map->clearance(q.position, 1.0f);
          worst = std::min(worst, c);
          ASSERT_GE(c, cfg.vehicle_radius) << "world " << worlds << " step " << i;
        }
        reverse += n.direction < 0 ? 1 : 0;
        ++committed;
        prev = n;
      }
      if (!plan.path.empty()) at = plan.path[0];
    }
  }
  std::printf("car random worlds: %d worlds, %d steps, %d committed, %d reverse, %d arrived, worst %.3f\n",
              worlds, steps, committed, reverse, arrived, static_cast<double>(worst));
  EXPECT_GE(steps, 2000);
  EXPECT_GT(committed, steps / 2);
  EXPECT_GT(arrived, worlds / 4);
}

// A car facing straight away from its goal: with L measured to the whole line through the
// start and the goal, driving on costs no L while every turn leaves the line, and the car
// never turns. L to the segment is the distance to the start there: the car comes round.
TEST(CarSearch, ACarFacingAwayFromItsGoalTurnsRound) {
  auto map = make_world<WallWorld>();
  auto nav = std::make_unique<CarNav>();
  const Vec3 start(5.0f, 0.0f, 1.0f), goal(0.5f, 0.0f, 1.0f);
  const auto run = cella::test::drive(*nav, *map, start, 0.0f, goal, 1500);
  std::printf("car facing away: arrived %d steps %d\n", run.arrived, run.steps);
  EXPECT_TRUE(run.arrived);
}

}  // namespace
