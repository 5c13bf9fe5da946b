// Work bounds of one planning step (issue 4 "maximum work per step is a compile-time bound",
// issue 9 "a planning step <= 50,000 instructions on the M4"), and the tabulated car arcs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "alloc_guard.hpp"
#include "cella/car_search.hpp"
#include "cella/float_math.hpp"
#include "grid_map.hpp"
#include "scenario.hpp"

namespace {

using cella::CarNode;
using cella::PlanMode;
using cella::Vec3;
using cella::test::WallWorld;
using Car = cella::CarSearch<5, 7>;

template <class T>
std::unique_ptr<T> make_world() {
  return std::make_unique<T>(cella::test::wall_world_origin(), 0.2f);
}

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

}  // namespace
