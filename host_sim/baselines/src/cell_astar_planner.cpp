#include "cella/baselines/cell_astar_planner.hpp"

#include <cstdlib>
#include <cstring>

#include "cella/vehicle_stack.hpp"

namespace cella::baselines {

CellSearchConfig CellAStarPlanner::grid_config(float resolution, bool planar) {
  CellSearchConfig c;
  c.grid = resolution;
  c.big_step = resolution;
  c.vehicle_radius = 0.0f;  // a cell is free or not; the segment rule handles corners
  c.avoidance_range = 3.0f * resolution;
  c.goal_tolerance = 0.5f * resolution;
  c.planar = planar;
  c.cell_size = 7;  // the paper's benchmark cell size (the profile holds up to 15)
  c.escape_grid = resolution;
  c.progress_min = 0.5f * resolution;
  c.stall_steps = 12;
  float w = kVisitWeightCells;
  if (const char* env = std::getenv("CELLA_BENCH_VISIT_WEIGHT")) w = std::strtof(env, nullptr);
  c.visit_weight = w > 0.0f ? w * resolution : 0.0f;
  if (const char* env = std::getenv("CELLA_BENCH_ESCAPE")) {
    c.escape_through_unknown = std::strcmp(env, "frontier") != 0;
    c.escape_enabled = std::strcmp(env, "off") != 0;
  }
  return c;
}

CellSearchConfig CellAStarPlanner::paper_grid_config(float resolution, bool planar) {
  CellSearchConfig c = grid_config(resolution, planar);
  apply_paper_rules(c);
  return c;
}

RouteGuidanceConfig CellAStarPlanner::guidance_config(float resolution, bool planar) {
  RouteGuidanceConfig g;
  g.cell = resolution;
  g.vehicle_radius = 0.0f;
  g.refresh_radius = 6.0f * resolution;
  g.levels = planar ? 1 : 3;
  g.level_step = resolution;
  if (const char* env = std::getenv("CELLA_BENCH_GUIDANCE")) g.enabled = std::strcmp(env, "off") != 0;
  return g;
}

CellAStarPlanner::CellAStarPlanner(const KnownGrid& known, bool paper)
    : config_(paper ? paper_grid_config(known.resolution(), !known.truth().three_d())
                    : grid_config(known.resolution(), !known.truth().three_d())),
      paper_(paper) {
  const RouteGuidanceConfig g = guidance_config(known.resolution(), !known.truth().three_d());
  guided_ = !paper && g.enabled && guidance_.configure(g) == GuidanceError::None;
}

CellAStarPlanner::CellAStarPlanner(const KnownGrid&, const CellSearchConfig& config) : config_(config) {}

void CellAStarPlanner::reset(const KnownGrid& known, const Cell& start, const Cell& goal) {
  search_.reset(known.centre(start), known.centre(goal), config_);
  // Each problem starts knowing only its start's surroundings (known.reset()): the guidance
  // forgets the last problem's grid too, as D* Lite and the others forget their maps.
  if (guided_) (void)guidance_.configure(guidance_.config());
  if (guided_) (void)guidance_.set_goal(search_.goal());
}

StepOutcome CellAStarPlanner::step(const KnownGrid& known, const Cell& current, const std::vector<Cell>&) {
  StepOutcome out;
  if (guided_) (void)guide(guidance_, search_, known, known.centre(current));
  const Search::Plan plan = search_.step(known, known.centre(current));
  out.nodes = plan.nodes_evaluated;
  last_mode_ = plan.mode;
  if (plan.path.empty()) {
    // Arrived never happens away from the goal cell (tolerance half a cell); the rest hold.
    out.hold = plan.mode == PlanMode::Escape || plan.mode == PlanMode::NoPath;
    return out;
  }
  const Cell target = known.cell_of(plan.path[0]);
  const int dx = target.x - current.x, dy = target.y - current.y, dz = target.z - current.z;
  if (std::abs(dx) <= 1 && std::abs(dy) <= 1 && std::abs(dz) <= 1) {
    out.has_move = true;
    out.next = target;
    return out;
  }
  // An escape path's waypoints can be several cells apart (its segments are checked free):
  // the vehicle drives toward the waypoint one cell per step, over known-free cells only.
  double best = 1e300;
  for (const Move& m : moves(known.truth().three_d())) {
    const Cell v{current.x + m.dx, current.y + m.dy, current.z + m.dz};
    if (known.state(v) != Occupancy::Free || !move_allowed(known.assumed(), current, m)) continue;
    const double ex = target.x - v.x, ey = target.y - v.y, ez = target.z - v.z;
    const double d = ex * ex + ey * ey + ez * ez;
    if (d < best) best = d, out.next = v, out.has_move = true;
  }
  out.hold = !out.has_move;
  return out;
}

}  // namespace cella::baselines
