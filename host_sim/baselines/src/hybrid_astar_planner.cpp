#include "cella/baselines/hybrid_astar_planner.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace cella::baselines {

namespace {

Cell cell_at(const Pose2& p) {
  return Cell{int(std::floor(p.x)), int(std::floor(p.y)), 0};
}

const Move* move_between(const Cell& a, const Cell& b) {
  for (const Move& m : moves(false))
    if (a.x + m.dx == b.x && a.y + m.dy == b.y) return &m;
  return nullptr;
}

}  // namespace

HybridAStarConfig HybridAStarPlanner::grid_config(std::size_t budget) {
  HybridAStarConfig c;
  c.step = 1.0;
  c.wheelbase = 1.0;
  c.max_steer = 0.6;  // 34 deg: turning radius 1.46 cells, 39 deg of heading per primitive
  c.steer_samples = 5;
  c.xy_bin = 1.0;
  c.heading_bins = 16;
  c.budget = budget;
  c.goal_tolerance = 0.5;
  c.collision_step = 0.25;
  return c;
}

HybridAStarPlanner::HybridAStarPlanner(const KnownGrid&, std::size_t budget) : search_(grid_config(budget)) {}

void HybridAStarPlanner::reset(const KnownGrid&, const Cell& start, const Cell& goal) {
  goal_ = goal;
  theta_ = std::atan2(double(goal.y - start.y), double(goal.x - start.x));
  pose_ = Pose2{start.x + 0.5, start.y + 0.5, theta_};
  bytes_ = 0;
}

StepOutcome HybridAStarPlanner::step(const KnownGrid& known, const Cell& current, const std::vector<Cell>&) {
  StepOutcome out;
  const Grid& assumed = known.assumed();
  const HybridAStar::SegmentFree free = [&](const Pose2& a, const Pose2& b) {
    const Cell ca = cell_at(a), cb = cell_at(b);
    if (assumed.is_blocked(cb)) return false;
    if (ca == cb) return true;
    const Move* m = move_between(ca, cb);
    return m != nullptr && move_allowed(assumed, ca, *m);
  };
  if (cell_at(pose_) != current) pose_ = Pose2{current.x + 0.5, current.y + 0.5, theta_};
  const Pose2 start = pose_;
  const HybridPlan plan = search_.plan(start, goal_.x + 0.5, goal_.y + 0.5, free);
  out.nodes = plan.generated;  // nodes whose cost was computed, as Cell A*'s nodes_evaluated
  bytes_ = std::max(bytes_, plan.bytes);
  for (const Pose2& p : plan.samples) {
    const Cell c = cell_at(p);
    if (c == current) continue;
    const Move* m = move_between(current, c);
    if (m == nullptr || known.state(c) != Occupancy::Free || !move_allowed(assumed, current, *m)) break;
    out.has_move = true;
    out.next = c;
    theta_ = p.theta;
    pose_ = p;
    return out;
  }
  // No successor at all (boxed in with this heading): the search gives up.
  if (std::getenv("CELLA_BENCH_DEBUG")) {
    std::fprintf(stderr,
                 "hybrid_astar: no move at (%d,%d) pose (%.2f,%.2f,%.2f), %zu samples, %zu expanded\n",
                 current.x, current.y, pose_.x, pose_.y, pose_.theta, plan.samples.size(), plan.expanded);
    for (const Pose2& p : plan.samples) std::fprintf(stderr, "  sample (%.2f,%.2f)\n", p.x, p.y);
  }
  return out;
}

}  // namespace cella::baselines
