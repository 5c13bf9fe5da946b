#include "cella/sim/local_planner.hpp"

#include <cmath>

namespace cella::sim {

PlanReply DirectPlanner::plan(const PlanRequest& r) {
  PlanReply out;
  const Vec3d to_goal = goal_ - r.position;
  const double dist = to_goal.norm();
  out.arrived = dist < tol_;
  out.setpoint = dist <= step_ ? goal_ : Vec3d(r.position + to_goal * (step_ / dist));
  out.yaw = dist > 1e-6 ? std::atan2(to_goal.y(), to_goal.x()) : r.yaw;
  out.state = out.arrived ? "arrived" : "direct";
  return out;
}

std::unique_ptr<LocalPlanner> make_planner(const Scenario& s) {
  if (s.planner.kind == "direct") return std::make_unique<DirectPlanner>(s);
  return make_cell_astar(s);
}

}  // namespace cella::sim
