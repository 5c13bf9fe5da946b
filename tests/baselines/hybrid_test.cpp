// Local hybrid A* (bicycle model, node budget): the search itself and its grid adapter in the
// online harness; and the harness's failure classification.
#include <gtest/gtest.h>

#include <cmath>

#include "cella/baselines/hybrid_astar.hpp"
#include "cella/baselines/hybrid_astar_planner.hpp"
#include "cella/baselines/online.hpp"

namespace {

using namespace cella::baselines;

// Every primitive end lies one arc length from its predecessor along a circle of radius
// wheelbase / tan(steer): chord = 2 R sin(step / (2 R)), independent of the code's integrator.
TEST(HybridAStar, PrimitivesFollowTheBicycleModel) {
  HybridAStarConfig c;
  c.max_steer = 0.5;
  c.wheelbase = 1.0;
  c.step = 1.0;
  c.collision_step = 0.01;
  HybridAStar h(c);
  Pose2 end;
  ASSERT_TRUE(h.simulate(
      Pose2{0, 0, 0}, 0.5, 1, [](const Pose2&, const Pose2&) { return true; }, end, nullptr));
  const double radius = 1.0 / std::tan(0.5);
  EXPECT_NEAR(std::hypot(end.x, end.y), 2.0 * radius * std::sin(0.5 / radius), 1e-4);
  EXPECT_NEAR(end.theta, 1.0 / radius, 1e-9);  // heading change = step / R
  EXPECT_GT(end.y, 0.0);                       // positive steer turns left
  ASSERT_TRUE(h.simulate(
      Pose2{0, 0, 0}, 0.0, -1, [](const Pose2&, const Pose2&) { return true; }, end, nullptr));
  EXPECT_NEAR(end.x, -1.0, 1e-12);  // reverse
}

TEST(HybridAStar, ReachesAGoalInFreeSpaceWithinItsBudget) {
  HybridAStarConfig c;
  c.budget = 500;
  HybridAStar h(c);
  const HybridPlan p = h.plan(Pose2{0, 0, 0}, 8.0, 3.0, [](const Pose2&, const Pose2&) { return true; });
  ASSERT_TRUE(p.reached_goal);
  EXPECT_LE(p.expanded, 500u);
  EXPECT_LE(std::hypot(p.path.back().x - 8.0, p.path.back().y - 3.0), c.goal_tolerance);
  EXPECT_EQ(p.path.size(), p.steer.size());
  EXPECT_GE(double(p.path.size()) * c.step, std::hypot(8.0, 3.0) - c.goal_tolerance);
}

TEST(HybridAStar, NeverCrossesARejectedSegmentAndHonoursTheBudget) {
  HybridAStarConfig c;
  c.budget = 300;
  HybridAStar h(c);
  // A wall x in [3, 3.5] for y < 4: the path must go round its end.
  auto free = [](const Pose2& a, const Pose2& b) {
    auto in_wall = [](const Pose2& p) { return p.x >= 3.0 && p.x <= 3.5 && p.y < 4.0; };
    return !in_wall(a) && !in_wall(b);
  };
  const HybridPlan p = h.plan(Pose2{0, 0, 0}, 7.0, 0.0, free);
  EXPECT_LE(p.expanded, 300u);
  ASSERT_FALSE(p.samples.empty());
  bool passed_above = false;
  for (const Pose2& s : p.samples) {
    EXPECT_FALSE(s.x >= 3.0 && s.x <= 3.5 && s.y < 4.0) << s.x << " " << s.y;
    passed_above |= s.x >= 3.0 && s.x <= 3.5;
  }
  if (p.reached_goal) EXPECT_TRUE(passed_above);
  HybridAStarConfig small = c;
  small.budget = 5;
  EXPECT_EQ(HybridAStar(small).plan(Pose2{0, 0, 0}, 7.0, 0.0, free).expanded, 5u);
}

TEST(HybridAStarInHarness, ReachesGoalsWithoutIllegalMoves) {
  std::size_t reached = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    Grid g;
    g.resize(50, 50, 1);
    // A few walls with gaps.
    for (int y = 0; y < 50; ++y)
      if (y < 20 + int(seed) || y > 26 + int(seed)) g.blocked[g.index({25, y, 0})] = 1;
    KnownGrid known(g);
    GridAStar oracle(g);
    auto planner = make_grid_planner("hybrid_astar", known);
    ASSERT_NE(planner, nullptr);
    const OnlineRun r = run_online(*planner, known, oracle, {3, 25, 0}, {46, 25, 0}, OnlineOptions{});
    EXPECT_FALSE(r.collided) << seed;
    EXPECT_EQ(r.failure == FailureKind::None, r.success);
    if (r.success) EXPECT_GE(r.walked, r.optimal - 1e-9);
    reached += r.success;
  }
  EXPECT_GE(reached, 5u);  // one wide gap: a car with a 64-expansion budget gets through
  Grid three;
  three.resize(8, 8, 8);
  KnownGrid known3(three);
  EXPECT_EQ(make_grid_planner("hybrid_astar", known3), nullptr);  // a car: 2-D only
}

TEST(FailureKind, ClassifiesByWhatTheVehicleDidLate) {
  OnlineRun r;
  r.success = true;
  EXPECT_EQ(classify_failure(r), FailureKind::None);
  r.success = false;
  r.collided = true;
  EXPECT_EQ(classify_failure(r), FailureKind::Collision);
  r.collided = false;
  r.no_path_claimed = true;
  EXPECT_EQ(classify_failure(r), FailureKind::FalseNoPath);
  r.reachable = false;
  EXPECT_EQ(classify_failure(r), FailureKind::LegitNoPath);
  r.reachable = true;
  r.no_path_claimed = false;
  r.late_moves = 100, r.late_holds = 300, r.late_distinct = 50;
  EXPECT_EQ(classify_failure(r), FailureKind::Stall);
  r.late_holds = 10, r.late_distinct = 4;
  EXPECT_EQ(classify_failure(r), FailureKind::Oscillation);
  r.late_distinct = 60;
  EXPECT_EQ(classify_failure(r), FailureKind::Timeout);
}

// A planner that walks back and forth between two cells is classified as oscillating by the
// real harness (not only by classify_failure on hand-made numbers).
class PingPong final : public OnlinePlanner {
 public:
  const char* name() const override { return "ping_pong"; }
  void reset(const KnownGrid&, const Cell& start, const Cell&) override { home_ = start; }
  StepOutcome step(const KnownGrid&, const Cell& current, const std::vector<Cell>&) override {
    StepOutcome o;
    o.has_move = true;
    o.next = current == home_ ? Cell{home_.x + 1, home_.y, 0} : home_;
    return o;
  }
  std::size_t memory_bytes() const override { return 0; }

 private:
  Cell home_;
};

TEST(FailureKind, HarnessSeesAnOscillation) {
  Grid g;
  g.resize(20, 20, 1);
  KnownGrid known(g);
  GridAStar oracle(g);
  PingPong p;
  const OnlineRun r = run_online(p, known, oracle, {2, 2, 0}, {2, 15, 0}, OnlineOptions{});
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.steps, 130u);  // 10 x 13 optimal moves
  EXPECT_EQ(r.distinct_cells, 2u);
  EXPECT_EQ(r.failure, FailureKind::Oscillation);
  EXPECT_NEAR(r.closest_to_goal, 13.0, 1e-9);
}

}  // namespace
