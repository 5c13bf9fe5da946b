// What the Cell A* planners share (CellSearch, cell_search.hpp, and CarSearch, car_search.hpp):
// the step's outcome and work counters (PlanStats), the configuration checks common to both,
// and the step prologue every planning step starts with:
//
//   1. a pose with NaN/Inf plans nothing (NoPath: the vehicle holds);
//   2. within goal_tolerance of the goal: Arrived;
//   3. inside the inflated obstacles already (tracking overshoot, a jump of the estimate)? Then
//      the segments leaving the vehicle are checked with the largest radius its own spot still
//      clears (recovery_radius, map_query.hpp), so it can back out;
//
// and, once the planner has asked the map about the way ahead, the sign flip with hysteresis
// (CellCost::observe). Plain members and free functions: no virtual calls.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/cell_cost.hpp"
#include "cella/geometry.hpp"
#include "cella/map_query.hpp"
#include "cella/visit_memory.hpp"

namespace cella {

/// What a planning step did.
enum class PlanMode : std::uint8_t {
  Fast = 0,     ///< one layer at big_step, the way ahead is clear
  Avoid = 1,    ///< layered cell, the way ahead is blocked (or hysteresis still holds)
  Escape = 2,   ///< dead-end escape: searching (empty path: hold) or following its path
  Arrived = 3,  ///< within goal_tolerance; empty path
  NoPath = 4,   ///< no valid committed node this step; empty path (hold and retry)
};

/// Why reset() refused a start/goal.
enum class PlanError : std::uint8_t {
  None = 0,
  NotFinite = 1,  ///< start or goal has NaN/Inf
  BadConfig = 2,  ///< a config value is out of range (non-positive step, cell_size > MaxCellSize, ...)
};

/// What one planning step did and the work it took (CellPlan and CarPlan add their path).
struct PlanStats {
  PlanMode mode = PlanMode::NoPath;
  bool way_blocked = false;           ///< the way-ahead query hit an obstacle this step
  std::int8_t sign = 1;               ///< s used in J this step (+1 or -1)
  std::uint16_t nodes_evaluated = 0;  ///< nodes (primitives) whose J or validity was computed
  std::uint16_t map_queries = 0;      ///< queries into the map (along, around)
  /// The vehicle was inside the inflated obstacles (overshoot, estimate drift): the segments
  /// leaving it were checked with a shrunken radius, their end nodes one level further out.
  bool recovering = false;
};

/// Adds n to a saturating 16-bit work counter. O(1).
inline void bump(std::uint16_t& counter, std::size_t n) {
  const std::size_t v = counter + n;
  counter = static_cast<std::uint16_t>(v > 0xFFFFu ? 0xFFFFu : v);
}

/// The checks both planners make of their config: non-negative radius, range and weights, a
/// positive goal tolerance, a visit weight in [0, 1e6] that needs a visit table, a visit cap of
/// at least 1. NaN fails every check. O(1).
[[nodiscard]] inline bool common_config_ok(float vehicle_radius, float avoidance_range, float goal_tolerance,
                                           float w1, float w2, float visit_weight, std::uint8_t visit_cap,
                                           bool has_visit_table) {
  return vehicle_radius >= 0.0f && avoidance_range >= 0.0f && goal_tolerance > 0.0f && w1 >= 0.0f &&
         w2 >= 0.0f && visit_weight >= 0.0f && visit_weight <= 1.0e6f &&
         (has_visit_table || !(visit_weight > 0.0f)) && visit_cap != 0;
}

/// The state every planning step starts from: the goal, the node cost J with its sign
/// hysteresis, the visit memory (VisitSlots one-byte slots; 0: none), and this step's position
/// with the radius the segments leaving it are swept by.
template <std::size_t VisitSlots>
class PlannerBase {
 public:
  /// The goal (on the plane for a planar vehicle). O(1).
  [[nodiscard]] const Vec3& goal() const { return goal_; }
  /// The point H and the line L aim at: the goal, or the sub-goal of a route (aim()). O(1).
  [[nodiscard]] const Vec3& target() const { return target_; }
  /// s of J (+1, or -1 while the way ahead is blocked or the hysteresis holds). O(1).
  [[nodiscard]] std::int8_t sign() const { return cost_.sign(); }

 protected:
  /// The prologue for the vehicle at `p` (already projected to the plane where the planner is
  /// planar; `finite`: the measured pose had no NaN/Inf): records the entry into p's visit
  /// cell (of edge `cell`), then Arrived, then the recovery radius. Returns false when the step
  /// ends here (plan.mode says NoPath or Arrived). h: the distance to the goal. Cost: one O(1)
  /// visit update and at most 4 map queries (recovery_radius).
  template <class Map>
  bool begin_step(const Map& map, bool finite, const Vec3& p, float cell, float vehicle_radius,
                  float goal_tolerance, PlanStats& plan, float& h) {
    plan.sign = cost_.sign();
    if (!finite) return false;
    visits_.visit(p, cell);
    h = (p - goal_).norm();
    if (h <= goal_tolerance) {
      plan.mode = PlanMode::Arrived;
      return false;
    }
    from_ = p;
    from_radius_ = recovery_radius(map, p, vehicle_radius, plan.map_queries);
    plan.recovering = from_radius_ < vehicle_radius;
    return true;
  }

  /// Feeds the way-ahead answer into the sign hysteresis and records both in the plan. O(1).
  void observe_way(bool blocked, PlanStats& plan) {
    plan.way_blocked = blocked;
    cost_.observe(blocked);
    plan.sign = cost_.sign();
  }

  /// Whether a segment from `a` leaves this step's position while the vehicle recovers (then
  /// it is swept by from_radius_ and must end one level further out). O(1).
  [[nodiscard]] bool leaves_recovering(const Vec3& a, float vehicle_radius) const {
    return from_radius_ < vehicle_radius && a == from_;
  }

  /// Moves the target (a route's sub-goal; the goal decides arrival): the line L now runs from
  /// `line_start` to it; nothing changes when it stays where it was. O(1).
  void aim_at(const Vec3& line_start, const Vec3& target) {
    if (target == target_) return;
    target_ = target;
    cost_.aim(line_start, target);
  }
  /// The target if it is not where the vehicle is (`p`), else the goal. O(1).
  [[nodiscard]] const Vec3& heading_point(const Vec3& p) const {
    return (target_ - p).squaredNorm() > 1.0e-6f ? target_ : goal_;
  }

  Vec3 goal_ = Vec3::Zero();
  Vec3 target_ = Vec3::Zero();
  CellCost cost_{};
  Vec3 from_ = Vec3::Zero();
  float from_radius_ = 0.0f;
  VisitMemory<VisitSlots> visits_{};  // empty (fits in padding) when VisitSlots is 0
};

}  // namespace cella
