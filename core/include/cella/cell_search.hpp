// Cell A* for a holonomic vehicle (UAV in 3-D, or any vehicle on a plane with `planar`):
// every control period, from the vehicle's *measured* position, pick a short collision-free
// path on a small lattice around it (Hao et al., section II; ../shared/docs/cell-astar.md).
//
//   J(P) = w1 * H(P) + s * w2 * L(P)     H: distance to goal, L: distance to the start-goal line
//
// Fast mode (the way ahead is clear): one layer, the 26 neighbours (8 when planar) at
// `big_step`; the valid one of least J is committed.
// Avoidance mode (the way ahead is blocked, or the sign is still flipped by hysteresis): the
// cell grows layer by layer, layer k being the lattice nodes at Chebyshev distance k (spacing
// `grid`) from the vehicle, up to `cell_size` layers (at most MaxCellSize). Each layer's pick
// is the least-J valid node among the lattice neighbours of the previous pick that lie on
// layer k, connected to it by a collision-free segment. The first cell_size - 1 picks are
// committed; the outermost one never is.
//
// "Way ahead blocked": the segment from the vehicle toward the goal, of length
// min(avoidance_range, H), swept by vehicle_radius, touches an Occupied voxel (map.along).
// Sign flip with hysteresis: blocked sets s = -1 and keeps it until the way has been clear
// for `clear_steps_to_restore` consecutive steps. While s = -1 the L term is signed toward one
// side of the line (the side of the first pick that left it), so the vehicle keeps going
// round the same side instead of hesitating left/right.
//
// Recovery: when the vehicle is already inside the inflated obstacles (tracking overshoot,
// estimate drift, a side seen late), segments leaving it are checked with the largest of 3/4,
// 1/2, 1/4 or 0 of vehicle_radius that its own spot clears, and their end nodes with the next
// level up (recovery_exit_radius; CellPlan::recovering), so the vehicle backs out a level per
// step instead of holding there for ever.
//
// Unknown space: a committed node or segment must be clear of Occupied within vehicle_radius
// and known Free within known_radius (the body itself; default: all of vehicle_radius). Only the
// outermost, never-committed pick may touch Unknown, as a look-ahead into unseen space. With
// `commit_unknown` (known maps, e.g. baselines on a complete grid) Unknown counts as Free.
//
// Dead ends (beyond the paper, dead_end_escape.hpp): when the best distance to the goal has
// not dropped by `progress_min` for `stall_steps` steps, a bounded best-first escape search
// runs (the vehicle holds while it searches, then follows its path). At real progress Cell A*
// takes over again with the start-goal line re-anchored at that node (so L no longer pulls
// back into the trap). Guided by a route (aim() with its cost left), progress along the route
// ends the escape too: the route may have to lead away from the goal for a while, where the
// escape's own measure (a new least distance to the goal) would keep it in charge.
//
// Visit memory (beyond the paper, visit_memory.hpp): with VisitSlots > 0 and visit_weight > 0,
// every candidate's J gets visit_weight * (entries the vehicle made into its lattice cell), so
// the vehicle stops alternating between two cells at a pocket and does not walk straight back
// into a dead end it escaped from. visit_weight 0 (the default) plans exactly as without it.
//
// Memory: everything lives in the object (sizeof grows with EscapeNodes: about 24 bytes per
// escape node, with VisitSlots: one byte per slot, and with LearnSlots: two bytes per slot). No heap, no
// exceptions, no libm transcendentals.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "cella/cell_cost.hpp"
#include "cella/dead_end_escape.hpp"
#include "cella/geometry.hpp"
#include "cella/lattice.hpp"
#include "cella/map_query.hpp"
#include "cella/planner_base.hpp"
#include "cella/static_vector.hpp"
#include "cella/visit_memory.hpp"

namespace cella {

/// Tuning of a CellSearch. Lengths in metres.
struct CellSearchConfig {
  float grid = 0.3f;                        ///< g: avoidance-mode lattice spacing
  float big_step = 0.6f;                    ///< fast-mode step
  float vehicle_radius = 0.35f;             ///< obstacles are inflated by this for nodes and segments
  float avoidance_range = 2.0f;             ///< how far "the way ahead" reaches
  float goal_tolerance = 0.2f;              ///< Arrived when H is below this
  float w1 = 1.0f;                          ///< weight of H
  float w2 = 0.6f;                          ///< weight of L
  std::uint8_t cell_size = 0;               ///< avoidance layers; 0 means MaxCellSize
  std::uint8_t clear_steps_to_restore = 5;  ///< hysteresis of the sign flip, in steps (0/1: none)
  /// Beyond the paper: while s = -1, keep going round the side of the first pick that left the
  /// line (CellCost). false: the paper's unsigned L.
  bool keep_side = true;
  /// Beyond the paper: within one big step of the goal, go straight to it (or to the near side
  /// of its tolerance sphere when the goal's own surroundings are unseen) instead of only the
  /// lattice directions, which can circle it. false: the paper's lattice only.
  bool approach_goal = true;
  bool planar = false;          ///< 2-D: 8 neighbours, z stays at the start's z
  bool commit_unknown = false;  ///< treat Unknown as Free (only for fully known maps)
  /// Radius of the capsule that must be known Free for a committed segment (the body's swept
  /// volume); the shell out to vehicle_radius (the safety margin) only has to be clear of
  /// Occupied, and may reach into Unknown. 0 means vehicle_radius (the whole inflated capsule
  /// must be known free). At most vehicle_radius.
  float known_radius = 0.0f;
  // Dead-end escape.
  bool escape_enabled = true;
  std::uint16_t stall_steps = 60;    ///< steps without progress before the escape starts
  float progress_min = 0.3f;         ///< "progress": best H dropped by at least this
  float escape_grid = 0.0f;          ///< escape lattice spacing; 0 means grid
  std::uint8_t escape_z_levels = 1;  ///< escape lattice layers above and below (3-D only)
  float escape_path_weight = 0.5f;   ///< trade of escape path length against H
  /// The escape search plans through Unknown space too (optimistic, the free-space assumption
  /// of D* Lite), so its path heads round the obstacle toward the goal instead of to the
  /// nearest frontier; only known-free segments of it are ever committed, and it is searched
  /// again when one turns out blocked. false: the known-free lattice only, frontier targets.
  bool escape_through_unknown = true;
  /// Weight of H in the escape search's priority g + weight * H (>= 1: fewer expansions, so
  /// fewer steps held, for a path at most `weight` times longer).
  float escape_heuristic_weight = 1.0f;
  /// Nodes one escape search may create before it settles for its most promising open node
  /// (through Unknown only); 0 means EscapeNodes, more is clamped to it. Smaller: shorter
  /// holds per search, more (learning) searches.
  std::uint16_t escape_search_nodes = 0;
  /// Waypoints ahead that following an escape path tries to reach straight (string pulling),
  /// and segments it checks per step at most, plus one; 0 means MaxCellSize, more is refused.
  /// Each is a long swept query: a small MCU keeps this short (the firmware: 3).
  std::uint8_t escape_lookahead = 0;
  /// Visit memory: J added per recorded entry into a candidate's lattice cell (metres per
  /// visit). 0 = off (plans exactly as without the memory); > 0 needs VisitSlots > 0.
  float visit_weight = 0.0f;
  /// Visits counted in J at most (the penalty saturates), so a doorway the vehicle must cross
  /// again and again does not become a wall. 1..255.
  std::uint8_t visit_cap = 255;
};

/// The result of one CellSearch::step.
template <std::size_t MaxCellSize>
struct CellPlan : PlanStats {
  /// Committed nodes, in order, the first one step from the vehicle (the vehicle's own
  /// position is not included). Empty for Arrived, NoPath and a running escape search.
  StaticVector<Vec3, MaxCellSize> path;
};

/// Marks a capacity whose bound is the whole step (CellSearchCapacity::step_node_budget).
inline constexpr std::size_t kWholeStep = ~std::size_t{0};

/// The compile-time capacities of a CellSearch, named (a profile derives from this and
/// overrides what it changes; profiles.hpp holds the shipped ones). Every count is a capacity:
/// storage and the work bound of a step follow from it.
struct CellSearchCapacity {
  /// Avoidance layers at most (the paper's cell size; 7 in its benchmark). 2..32.
  static constexpr std::size_t max_cell_size = 7;
  /// Nodes of the dead-end escape search (about 24 bytes each). 8..32767.
  static constexpr std::size_t escape_nodes = 2048;
  /// Escape nodes expanded per step (bounds a searching step's work). >= 1.
  static constexpr std::size_t escape_step_expansions = 48;
  /// Slots of the visit memory (a power of two, one byte each); 0: the type has no memory.
  static constexpr std::size_t visit_slots = 0;
  /// Slots of the escape's learned cost-to-go (a power of two, two bytes each); 0: none.
  static constexpr std::size_t learn_slots = 0;
  /// Nodes one step may evaluate; kWholeStep: the whole step's bound (nothing is ever cut).
  /// A smaller budget bounds the step's time on a slow target: the escape slice stops
  /// expanding and the avoidance cell stops growing (committing the picks it has) when the
  /// next expansion or layer would exceed it, and a fast layer that no longer fits is not
  /// tried (NoPath: the vehicle holds one period).
  static constexpr std::size_t step_node_budget = kWholeStep;
};

/// Cell A* planner state, with the capacities of `Capacity` (CellSearchCapacity). Map queries
/// per step: at most 3 per evaluated node, plus 7 (the recovery and way-ahead checks).
template <class Capacity = CellSearchCapacity>
class CellSearch : public PlannerBase<Capacity::visit_slots> {
  static constexpr std::size_t MaxCellSize = Capacity::max_cell_size;
  static constexpr std::size_t EscapeNodes = Capacity::escape_nodes;
  static constexpr std::size_t EscapeStepExpansions = Capacity::escape_step_expansions;
  static constexpr std::size_t VisitSlots = Capacity::visit_slots;
  static constexpr std::size_t LearnSlots = Capacity::learn_slots;
  static constexpr std::size_t StepNodeBudget = Capacity::step_node_budget;
  static_assert(MaxCellSize >= 2 && MaxCellSize <= 32, "max_cell_size must be 2..32");
  static_assert(EscapeNodes >= 8 && EscapeNodes < 32768, "escape_nodes must be 8..32767");
  static_assert(EscapeStepExpansions >= 1, "escape_step_expansions must be positive");
  using Base = PlannerBase<Capacity::visit_slots>;
  using Base::cost_;
  using Base::from_;
  using Base::from_radius_;
  using Base::goal_;
  using Base::visits_;
  static_assert(StepNodeBudget >= 1, "step_node_budget must be positive (kWholeStep: no cut)");

 public:
  using Plan = CellPlan<MaxCellSize>;
  static constexpr std::size_t kMaxCellSize = MaxCellSize;
  static constexpr std::size_t kEscapeNodes = EscapeNodes;
  static constexpr std::size_t kVisitSlots = VisitSlots;
  static constexpr std::size_t kLearnSlots = LearnSlots;
  /// Upper bound of nodes_evaluated in one step (the compile-time work bound): one escape
  /// slice (26 per expansion) or escape-path check (MaxCellSize + 1), then, when the escape
  /// ends in that step, a fast layer (26, plus the goal itself and the near side of its
  /// tolerance within a big step) falling back to the full avoidance cell (26 per layer).
  static constexpr std::size_t kFullStepNodes =
      26 * EscapeStepExpansions + MaxCellSize + 1 + 28 + 26 * MaxCellSize;
  static_assert(StepNodeBudget >= MaxCellSize + 1 + 8,
                "step_node_budget must hold an escape-path check and a planar lattice layer");
  /// The compile-time work bound of step(): nodes_evaluated never exceeds it.
  static constexpr std::size_t kMaxNodesPerStep =
      StepNodeBudget > kFullStepNodes ? kFullStepNodes : StepNodeBudget;
  /// kMaxNodesPerStep as a function (for generic code). O(1).
  static constexpr std::size_t max_nodes_per_step() { return kMaxNodesPerStep; }

  CellSearch() = default;

  /// Starts a mission from `start` to `goal` with `config`: clears the hysteresis, the
  /// progress watch, any escape, its learned cost and the visit memory. O(VisitSlots +
  /// LearnSlots) (the escape's node store is cleared when a search starts). On error the
  /// previous mission is left untouched.
  PlanError reset(const Vec3& start, const Vec3& goal, const CellSearchConfig& config = CellSearchConfig{}) {
    if (!all_finite(start) || !all_finite(goal)) return PlanError::NotFinite;
    if (!common_config_ok(config.vehicle_radius, config.avoidance_range, config.goal_tolerance, config.w1,
                          config.w2, config.visit_weight, config.visit_cap, VisitSlots > 0) ||
        !(config.grid > 0.0f) || !(config.big_step > 0.0f) || config.cell_size > MaxCellSize ||
        (config.cell_size != 0 && config.cell_size < 2) || !(config.escape_grid >= 0.0f) ||
        !(config.escape_path_weight >= 0.0f) || !(config.escape_heuristic_weight >= 1.0f) ||
        !(config.escape_heuristic_weight <= 100.0f) || !(config.known_radius >= 0.0f) ||
        config.escape_lookahead > MaxCellSize || config.known_radius > config.vehicle_radius ||
        kMaxNodesPerStep < 1 + (config.planar ? 8u : 26u)) {
      return PlanError::BadConfig;  // (the last: a StepNodeBudget too small for one fast layer)
    }
    cfg_ = config;
    known_radius_ = cfg_.known_radius > 0.0f ? cfg_.known_radius : cfg_.vehicle_radius;
    if (cfg_.cell_size == 0) cfg_.cell_size = static_cast<std::uint8_t>(MaxCellSize);
    if (cfg_.escape_grid == 0.0f) cfg_.escape_grid = cfg_.grid;
    start_ = start;
    goal_ = goal;
    if (cfg_.planar) goal_.z() = start.z();
    cost_.reset(start, goal_, cfg_.w1, cfg_.w2, cfg_.clear_steps_to_restore, cfg_.keep_side);
    this->target_ = goal_;
    best_h_ = (start - goal_).norm();
    stall_count_ = 0;
    route_left_ = -1.0f;
    best_route_ = 0.0f;
    route_id_ = 0;
    EscapeSettings e;
    e.grid = cfg_.escape_grid;
    e.z_levels = cfg_.escape_z_levels;
    e.planar = cfg_.planar;
    e.progress_min = cfg_.progress_min;
    e.path_weight = cfg_.escape_path_weight;
    e.through_unknown = cfg_.escape_through_unknown;
    e.heuristic_weight = cfg_.escape_heuristic_weight;
    e.search_nodes = cfg_.escape_search_nodes == 0 || cfg_.escape_search_nodes > EscapeNodes
                         ? EscapeNodes
                         : cfg_.escape_search_nodes;
    e.lookahead = cfg_.escape_lookahead > 0 ? cfg_.escape_lookahead : MaxCellSize;
    escape_.clear(e);
    visits_.clear();
    return PlanError::None;
  }

  /// Moves the goal (same mission, e.g. the navigator got a new goal): the start-goal line is
  /// re-anchored at `from`. Same checks and cost as reset(); keeps the config.
  PlanError retarget(const Vec3& from, const Vec3& goal) { return reset(from, goal, cfg_); }

  /// One planning step from the measured position `position`. Reads `map` only through the
  /// query concept (map_query.hpp). Never blocks, no heap. Cost: at most kMaxNodesPerStep
  /// node evaluations; map queries are made lazily in J order (one per tried node plus one
  /// for the way ahead), so a clear step makes two or three. The visit memory adds one O(1)
  /// table update per step and one O(1) look-up per candidate whose J is computed; the
  /// learned cost one O(1) look-up per escape node created, and, in the step an escape search
  /// ends, one O(1) table write per node it expanded (at most EscapeNodes).
  template <class Map>
  Plan step(const Map& map, const Vec3& position) {
    Plan plan;
    Vec3 p = position;
    if (cfg_.planar) p.z() = start_.z();
    float h = 0.0f;
    // NaN/Inf: NoPath (never plan from a broken estimate); Arrived; the recovery radius.
    if (!this->begin_step(map, all_finite(position), p, cfg_.grid, cfg_.vehicle_radius, cfg_.goal_tolerance,
                          plan, h))
      return plan;
    // Progress watch for dead ends.
    // Guided by a route (aim() with route_left >= 0), progress is along the route: its cost
    // left drops by progress_min; a new route restarts that watch from its own cost.
    const bool guided = route_left_ >= 0.0f;
    bool progressed = false;
    if (h < best_h_ - cfg_.progress_min) {
      best_h_ = h;
      progressed = !guided;
    }
    if (guided && route_left_ < best_route_ - cfg_.progress_min) {
      best_route_ = route_left_;
      progressed = true;
    }
    if (progressed) {
      stall_count_ = 0;
    } else if (stall_count_ < 0xFFFFu) {
      ++stall_count_;
    }
    // Guided, progress along the route ends an escape (the route leads on from here).
    if (escape_.active() && guided && progressed) escape_.stop();
    if (!escape_.active() && cfg_.escape_enabled && stall_count_ >= cfg_.stall_steps) escape_.begin(p, goal_);
    if (escape_.active() && run_escape(map, p, plan)) return plan;

    // Way ahead (toward the target), and the sign flip with hysteresis.
    const Vec3 aim = this->heading_point(p);
    const float ha = (aim - p).norm();
    const Vec3 to_goal = (aim - p) / ha;
    const float reach = cfg_.avoidance_range < ha ? cfg_.avoidance_range : ha;
    this->observe_way(query_along(map, p, p + to_goal * reach, plan) == Occupancy::Occupied, plan);

    if (cost_.sign() > 0) {
      plan_fast(map, p, plan);
      if (!plan.path.empty()) return plan;
    }
    plan_avoid(map, p, plan);
    return plan;
  }

  /// Plans toward `target` from now on (a route's sub-goal; on the plane when planar): H and the
  /// line L (from `from`) use it, arrival and the dead-end escape's search still use the goal.
  /// `route_left` (m, the route's cost from here to the goal; negative: no route) replaces the
  /// distance to the goal in the dead-end watch, so following a route that leads away from the
  /// goal is progress; `route_id` names the route (a new one restarts the watch from its cost).
  /// NaN/Inf: NotFinite, nothing changes. O(1).
  PlanError aim(const Vec3& from, const Vec3& target, float route_left = -1.0f, std::uint32_t route_id = 0) {
    if (!all_finite(from) || !all_finite(target) || std::isnan(route_left)) return PlanError::NotFinite;
    Vec3 t = target;
    if (cfg_.planar) t.z() = start_.z();
    this->aim_at(from, t);
    if (route_left >= 0.0f && (route_left_ < 0.0f || route_id != route_id_)) best_route_ = route_left;
    route_left_ = route_left;
    route_id_ = route_id;
    return PlanError::None;
  }

  // --- Introspection (O(1)) ---
  [[nodiscard]] const CellSearchConfig& config() const { return cfg_; }
  /// Start of the start-goal line (the mission start, or the last escape target).
  [[nodiscard]] const Vec3& line_start() const { return cost_.line_start(); }
  /// Unit vector from the line toward the side kept while s = -1; zero when none is chosen.
  [[nodiscard]] const Vec3& side() const { return cost_.side(); }
  [[nodiscard]] bool escaping() const { return escape_.active(); }
  /// Escapes started since reset() (one per detected dead end).
  [[nodiscard]] std::uint32_t escapes_started() const { return escape_.started(); }
  /// Escape searches run since reset(): an escape searches again from every frontier it
  /// reaches until a node that makes progress is reachable.
  [[nodiscard]] std::uint32_t escape_legs() const { return escape_.legs(); }
  /// J of `p` with the current sign and side (for tests and tools). O(1).
  [[nodiscard]] float cost(const Vec3& p) const { return cost_(p); }
  /// Entries the vehicle made into the lattice cell of `p` since reset() (0 without a visit
  /// memory). O(1).
  [[nodiscard]] std::uint8_t visits(const Vec3& p) const { return visits_.count(p, cfg_.grid); }

 private:
  using Escape = DeadEndEscape<EscapeNodes, EscapeStepExpansions, LearnSlots>;

  struct Candidate {
    float j;
    std::uint8_t dir;
  };

  static const LatticeOffset& direction(std::size_t i) { return lattice_direction(i); }
  [[nodiscard]] std::size_t direction_count() const {
    return cfg_.planar ? kPlanarDirections : kSpaceDirections;
  }

  static void count_query(Plan& plan) {
    if (plan.map_queries < 0xFFFFu) ++plan.map_queries;
  }
  // Whether n more node evaluations fit this step's budget (always, without a StepNodeBudget).
  static bool budget_allows(const Plan& plan, std::size_t n) {
    return static_cast<std::size_t>(plan.nodes_evaluated) + n <= kMaxNodesPerStep;
  }

  // The swept query of a segment under the unknown-space policy: Occupied when the inflated
  // capsule (vehicle_radius) touches an obstacle; else Free when the body's capsule
  // (known_radius) is known free, Unknown otherwise. A segment leaving the vehicle while it
  // recovers uses from_radius_ for both and needs its end node clear one level further out.
  template <class Map>
  Occupancy query_along(const Map& map, const Vec3& a, const Vec3& b, Plan& plan) const {
    count_query(plan);
    const bool recover = this->leaves_recovering(a, cfg_.vehicle_radius);
    const float r = recover ? from_radius_ : cfg_.vehicle_radius;
    Occupancy o = map.along(a, b, r);
    if (recover && o != Occupancy::Occupied) {
      count_query(plan);
      o = worst(o, map.around(b, recovery_exit_radius(from_radius_, cfg_.vehicle_radius)));
    }
    if (o != Occupancy::Unknown) return o;
    if (cfg_.commit_unknown) return Occupancy::Free;
    const float rk = known_radius_ < r ? known_radius_ : r;
    if (rk >= r) return o;
    count_query(plan);
    const Occupancy k = map.along(a, b, rk);
    return k == Occupancy::Occupied ? Occupancy::Unknown : k;
  }

  // Insertion sort by J (<= 26 items); stable, so equal J keeps direction order.
  static void sort_candidates(Candidate* c, std::size_t n) {
    for (std::size_t i = 1; i < n; ++i) {
      const Candidate key = c[i];
      std::size_t k = i;
      while (k > 0 && c[k - 1].j > key.j) {
        c[k] = c[k - 1];
        --k;
      }
      c[k] = key;
    }
  }

  // J of a candidate node: the paper's J, plus the visit term when the memory is on. O(1).
  [[nodiscard]] float candidate_cost(const Vec3& node) const {
    return cost_(node) + visits_.penalty(node, cfg_.grid, cfg_.visit_weight, cfg_.visit_cap);
  }

  template <class Map>
  void plan_fast(const Map& map, const Vec3& p, Plan& plan) {
    // Within one big step of the goal: go straight to it if the segment is free (the lattice
    // directions alone would circle it), else to the near side of its tolerance sphere.
    const std::size_t n = direction_count();
    if (!budget_allows(plan, 1 + n)) return;
    const float hg = (goal_ - p).norm();
    if (cfg_.approach_goal && hg <= cfg_.big_step) {
      bump(plan.nodes_evaluated, 1);
      if (query_along(map, p, goal_, plan) == Occupancy::Free) {
        (void)plan.path.push_back(goal_);
        plan.mode = PlanMode::Fast;
        return;
      }
      // The goal's own surroundings may be unseen (below a forward camera): then the near
      // side of the tolerance sphere, which arrives as well.
      const float near = 0.9f * cfg_.goal_tolerance;
      if (hg > near && budget_allows(plan, 2 + n)) {
        bump(plan.nodes_evaluated, 1);
        const Vec3 q = goal_ + (p - goal_) * (near / hg);
        if (query_along(map, p, q, plan) == Occupancy::Free) {
          (void)plan.path.push_back(q);
          plan.mode = PlanMode::Fast;
          return;
        }
      }
    }
    Candidate cand[26];
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 node = p + to_vec(direction(i)).normalized() * cfg_.big_step;
      cand[i] = Candidate{candidate_cost(node), static_cast<std::uint8_t>(i)};
    }
    bump(plan.nodes_evaluated, n);
    sort_candidates(cand, n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 node = p + to_vec(direction(cand[i].dir)).normalized() * cfg_.big_step;
      if (query_along(map, p, node, plan) == Occupancy::Free) {
        (void)plan.path.push_back(node);
        plan.mode = PlanMode::Fast;
        return;
      }
    }
  }

  template <class Map>
  void plan_avoid(const Map& map, const Vec3& p, Plan& plan) {
    plan.mode = PlanMode::NoPath;
    plan.path.clear();
    const std::size_t layers = cfg_.cell_size;
    const std::size_t n = direction_count();
    int cx = 0, cy = 0, cz = 0;  // previous pick, in lattice units around p
    Vec3 prev = p;
    Vec3 picks[MaxCellSize];
    bool pick_known[MaxCellSize] = {};
    for (Vec3& v : picks) v = p;
    std::size_t count = 0;
    for (std::size_t k = 1; k <= layers; ++k) {
      Candidate cand[26];
      std::size_t m = 0;
      const int layer = static_cast<int>(k);
      for (std::size_t i = 0; i < n; ++i) {
        const LatticeOffset& d = direction(i);
        const int x = cx + d.x, y = cy + d.y, z = cz + d.z;
        const int cheb = max3(abs_i(x), abs_i(y), abs_i(z));
        if (cheb != layer) continue;
        const Vec3 node =
            p + Vec3(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)) * cfg_.grid;
        cand[m++] = Candidate{candidate_cost(node), static_cast<std::uint8_t>(i)};
      }
      if (!budget_allows(plan, m)) break;  // the step's budget: the cell stops growing here
      bump(plan.nodes_evaluated, m);
      sort_candidates(cand, m);
      bool found = false;
      for (std::size_t i = 0; i < m && !found; ++i) {
        const LatticeOffset& d = direction(cand[i].dir);
        const int x = cx + d.x, y = cy + d.y, z = cz + d.z;
        const Vec3 node =
            p + Vec3(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)) * cfg_.grid;
        const Occupancy o = query_along(map, prev, node, plan);
        // Only the outermost (never committed) layer may look into Unknown.
        if (o == Occupancy::Free || (o == Occupancy::Unknown && k == layers)) {
          picks[count] = node;
          pick_known[count] = o == Occupancy::Free;
          ++count;
          cx = x;
          cy = y;
          cz = z;
          prev = node;
          found = true;
        }
      }
      if (!found) break;
    }
    // Commit the first cell_size - 1 picks (fewer if the cell stopped growing), never an
    // Unknown one.
    const std::size_t commit = count < layers ? count : layers - 1;
    for (std::size_t i = 0; i < commit && pick_known[i]; ++i) (void)plan.path.push_back(picks[i]);
    if (count > 0) cost_.choose_side(picks[count - 1]);
    if (!plan.path.empty()) plan.mode = PlanMode::Avoid;
  }

  static int abs_i(int v) { return v < 0 ? -v : v; }
  static int max3(int a, int b, int c) { return a > b ? (a > c ? a : c) : (b > c ? b : c); }

  // The dead-end escape's step (dead_end_escape.hpp), with this planner's segment query.
  // Returns true when the step ends with it (searching, or following its path).
  template <class Map>
  bool run_escape(const Map& map, const Vec3& p, Plan& plan) {
    using Outcome = typename Escape::Outcome;
    const auto along = [&](const Vec3& a, const Vec3& b) { return query_along(map, a, b, plan); };
    const Outcome o =
        escape_.step(map, along, p, goal_, best_h_, plan.nodes_evaluated, kMaxNodesPerStep, plan.path);
    if (o == Outcome::Hold || o == Outcome::Follow) {
      plan.mode = PlanMode::Escape;
      return true;
    }
    if (o == Outcome::Progress) {  // hand back to Cell A*, the line re-anchored at the target
      cost_.reanchor(escape_.target());
      best_h_ = (p - goal_).norm();
    }
    stall_count_ = 0;
    return false;  // the escape finished or was abandoned: plan normally this step
  }

  CellSearchConfig cfg_{};
  float known_radius_ = 0.0f;
  Vec3 start_ = Vec3::Zero();
  float best_h_ = 0.0f;
  std::uint16_t stall_count_ = 0;
  float route_left_ = -1.0f;  // the route's cost left (m) when guided, else negative
  float best_route_ = 0.0f;   // its least value since the route was published
  std::uint32_t route_id_ = 0;
  Escape escape_{};
};

}  // namespace cella
