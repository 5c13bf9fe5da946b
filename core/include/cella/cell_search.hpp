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
// Dead ends (beyond the paper): when the best distance to the goal has not dropped by
// `progress_min` for `stall_steps` steps, an escape search starts: best-first (priority
// g + escape_heuristic_weight * h) over the lattice around the vehicle (spacing escape_grid,
// escape_z_levels layers up and down, at most EscapeNodes nodes, EscapeStepExpansions
// expansions per step so a step stays bounded; the vehicle holds while it runs). Its target is
// the first expanded node that makes real progress (H < best H - progress_min).
//  - With `escape_through_unknown` (the default) the search crosses Unknown space as if it were
//    free (D* Lite's free-space assumption), so its path heads round the obstacle toward the
//    goal, not to the nearest frontier. When its node budget (escape_search_nodes) is spent
//    first, the target is its most promising open node, and every node it expanded learns
//    h >= (f* - g) / weight (RTAA*; kept in a bounded LearnedCost table of LearnSlots cells,
//    visit_memory.hpp, h = H + learned), so the next search from there does not lead back into
//    the same pocket and a big dead end is escaped by a chain of searches instead of a cycle.
//    Only the prefix of the path whose segments are known free is ever committed; when the next
//    segment is not free (newly seen obstacle, still unknown) it searches again from there.
//  - Without it, the search stays on the known-free lattice; failing a progress node (search
//    space exhausted), the target is the frontier node (next to Unknown or the window's edge)
//    of least H + escape_path_weight * g, skipping the last 16 frontier targets already reached.
// The vehicle follows the path; at a target that is not real progress it searches again from
// there (the navigator turns to look while a search runs, so the unknown there becomes known),
// keeping the best H of the dead end. At real progress Cell A* takes over again with the
// start-goal line re-anchored at that node (so L no longer pulls back into the trap).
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

#include <cstddef>
#include <cstdint>

#include "cella/cell_cost.hpp"
#include "cella/geometry.hpp"
#include "cella/map_query.hpp"
#include "cella/static_vector.hpp"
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
  std::uint8_t clear_steps_to_restore = 5;  ///< hysteresis of the sign flip, in steps
  bool planar = false;                      ///< 2-D: 8 neighbours, z stays at the start's z
  bool commit_unknown = false;              ///< treat Unknown as Free (only for fully known maps)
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
struct CellPlan {
  PlanMode mode = PlanMode::NoPath;
  bool way_blocked = false;           ///< the way-ahead query hit an obstacle this step
  std::int8_t sign = 1;               ///< s used in J this step (+1 or -1)
  std::uint16_t nodes_evaluated = 0;  ///< lattice nodes whose J or validity was computed
  std::uint16_t map_queries = 0;      ///< swept queries into the map (along)
  /// The vehicle was inside the inflated obstacles (overshoot, estimate drift): the segments
  /// leaving it were checked with a shrunken radius, their end nodes with the full one.
  bool recovering = false;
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
class CellSearch {
  static constexpr std::size_t MaxCellSize = Capacity::max_cell_size;
  static constexpr std::size_t EscapeNodes = Capacity::escape_nodes;
  static constexpr std::size_t EscapeStepExpansions = Capacity::escape_step_expansions;
  static constexpr std::size_t VisitSlots = Capacity::visit_slots;
  static constexpr std::size_t LearnSlots = Capacity::learn_slots;
  static constexpr std::size_t StepNodeBudget = Capacity::step_node_budget;
  static_assert(MaxCellSize >= 2 && MaxCellSize <= 32, "max_cell_size must be 2..32");
  static_assert(EscapeNodes >= 8 && EscapeNodes < 32768, "escape_nodes must be 8..32767");
  static_assert(EscapeStepExpansions >= 1, "escape_step_expansions must be positive");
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
  /// progress watch, any escape and the visit memory. O(VisitSlots) (the escape hash table is
  /// cleared lazily). On error the previous mission is left untouched.
  PlanError reset(const Vec3& start, const Vec3& goal, const CellSearchConfig& config = CellSearchConfig{}) {
    if (!all_finite(start) || !all_finite(goal)) return PlanError::NotFinite;
    if (!(config.grid > 0.0f) || !(config.big_step > 0.0f) || !(config.vehicle_radius >= 0.0f) ||
        !(config.avoidance_range >= 0.0f) || !(config.goal_tolerance > 0.0f) ||
        config.cell_size > MaxCellSize || (config.cell_size != 0 && config.cell_size < 2) ||
        !(config.escape_grid >= 0.0f) || !(config.w1 >= 0.0f) || !(config.w2 >= 0.0f) ||
        !(config.escape_path_weight >= 0.0f) || !(config.escape_heuristic_weight >= 1.0f) ||
        !(config.escape_heuristic_weight <= 100.0f) || !(config.known_radius >= 0.0f) ||
        config.escape_lookahead > MaxCellSize || config.known_radius > config.vehicle_radius ||
        !(config.visit_weight >= 0.0f) || !(config.visit_weight <= 1.0e6f) ||
        (VisitSlots == 0 && config.visit_weight > 0.0f) || config.visit_cap == 0 ||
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
    cost_.reset(start, goal_, cfg_.w1, cfg_.w2, cfg_.clear_steps_to_restore);
    best_h_ = (start - goal_).norm();
    stall_count_ = 0;
    escape_ = EscapeState::Off;
    escapes_started_ = 0;
    escape_legs_ = 0;
    visited_count_ = 0;
    visits_.clear();
    learned_.clear();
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
    plan.sign = cost_.sign();
    if (!all_finite(position)) return plan;  // NoPath: never plan from a broken estimate
    Vec3 p = position;
    if (cfg_.planar) p.z() = start_.z();
    visits_.visit(p, cfg_.grid);
    const float h = (p - goal_).norm();
    if (h <= cfg_.goal_tolerance) {
      plan.mode = PlanMode::Arrived;
      return plan;
    }
    // Inside the inflated obstacles already (tracking overshoot, a jump of the estimate)? Then
    // segments leaving the vehicle are checked with the largest radius the vehicle's own spot
    // still clears, and their end nodes with the full radius, so it can back out.
    from_ = p;
    from_radius_ = recovery_radius(map, p, cfg_.vehicle_radius, plan.map_queries);
    plan.recovering = from_radius_ < cfg_.vehicle_radius;
    // Progress watch for dead ends.
    if (h < best_h_ - cfg_.progress_min) {
      best_h_ = h;
      stall_count_ = 0;
    } else if (stall_count_ < 0xFFFFu) {
      ++stall_count_;
    }
    if (escape_ == EscapeState::Off && cfg_.escape_enabled && stall_count_ >= cfg_.stall_steps) {
      begin_escape(p);
    }
    if (escape_ != EscapeState::Off) {
      escape_step(map, p, plan);
      if (plan.mode == PlanMode::Escape) return plan;
      // The escape finished or was abandoned: plan normally this step.
    }

    // Way ahead, and the sign flip with hysteresis.
    const Vec3 to_goal = (goal_ - p) / h;
    const float reach = cfg_.avoidance_range < h ? cfg_.avoidance_range : h;
    plan.way_blocked = query_along(map, p, p + to_goal * reach, plan) == Occupancy::Occupied;
    cost_.observe(plan.way_blocked);
    plan.sign = cost_.sign();

    if (cost_.sign() > 0) {
      plan_fast(map, p, plan);
      if (!plan.path.empty()) return plan;
    }
    plan_avoid(map, p, plan);
    return plan;
  }

  // --- Introspection (O(1)) ---
  [[nodiscard]] const CellSearchConfig& config() const { return cfg_; }
  [[nodiscard]] const Vec3& goal() const { return goal_; }
  /// Start of the start-goal line (the mission start, or the last escape target).
  [[nodiscard]] const Vec3& line_start() const { return cost_.line_start(); }
  [[nodiscard]] std::int8_t sign() const { return cost_.sign(); }
  /// Unit vector from the line toward the side kept while s = -1; zero when none is chosen.
  [[nodiscard]] const Vec3& side() const { return cost_.side(); }
  [[nodiscard]] bool escaping() const { return escape_ != EscapeState::Off; }
  /// Escapes started since reset() (one per detected dead end).
  [[nodiscard]] std::uint32_t escapes_started() const { return escapes_started_; }
  /// Escape searches run since reset(): an escape searches again from every frontier it
  /// reaches until a node that makes progress is reachable.
  [[nodiscard]] std::uint32_t escape_legs() const { return escape_legs_; }
  /// J of `p` with the current sign and side (for tests and tools). O(1).
  [[nodiscard]] float cost(const Vec3& p) const { return cost_(p); }
  /// Entries the vehicle made into the lattice cell of `p` since reset() (0 without a visit
  /// memory). O(1).
  [[nodiscard]] std::uint8_t visits(const Vec3& p) const { return visits_.count(p, cfg_.grid); }

 private:
  enum class EscapeState : std::uint8_t { Off, Searching, Following };

  struct Offset {
    std::int8_t x, y, z;
  };
  struct Candidate {
    float j;
    std::uint8_t dir;
  };
  struct EscapeNode {
    std::int16_t x, y, z;
    std::uint16_t parent;  // index into escape_nodes_; the root is its own parent
    float g;               // path length from the root, m
    float f;               // priority: g + H
  };

  static constexpr std::size_t kHashSize = [] {
    std::size_t n = 1;
    while (n < 2 * EscapeNodes) n <<= 1;
    return n;
  }();

  // The 26 lattice directions (the first 8 are the planar ones), in a fixed order, so ties
  // in J are broken the same way on every target.
  static const Offset& direction(std::size_t i) {
    static constexpr Offset kDirs[26] = {
        {1, 0, 0},   {-1, 0, 0}, {0, 1, 0},   {0, -1, 0},  {1, 1, 0},   {1, -1, 0},  {-1, 1, 0},
        {-1, -1, 0}, {0, 0, 1},  {0, 0, -1},  {1, 0, 1},   {-1, 0, 1},  {0, 1, 1},   {0, -1, 1},
        {1, 1, 1},   {1, -1, 1}, {-1, 1, 1},  {-1, -1, 1}, {1, 0, -1},  {-1, 0, -1}, {0, 1, -1},
        {0, -1, -1}, {1, 1, -1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, -1}};
    return kDirs[i];
  }
  [[nodiscard]] std::size_t direction_count() const { return cfg_.planar ? 8u : 26u; }
  static Vec3 to_vec(const Offset& o) {
    return Vec3(static_cast<float>(o.x), static_cast<float>(o.y), static_cast<float>(o.z));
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
    const bool recover = from_radius_ < cfg_.vehicle_radius && a == from_;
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

  static void bump(std::uint16_t& counter, std::size_t n) {
    const std::size_t v = counter + n;
    counter = static_cast<std::uint16_t>(v > 0xFFFFu ? 0xFFFFu : v);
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
    if (hg <= cfg_.big_step) {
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
        const Offset& d = direction(i);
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
        const Offset& d = direction(cand[i].dir);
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

  // --- Dead-end escape ---

  void begin_escape(const Vec3& p) {
    if (escape_ == EscapeState::Off) {
      ++escapes_started_;
      visited_count_ = 0;
      visited_next_ = 0;
    }
    escape_ = EscapeState::Searching;
    ++escape_legs_;
    escape_origin_ = p;
    for (std::size_t i = 0; i < kHashSize; ++i) hash_[i] = 0;
    escape_nodes_[0] = EscapeNode{0, 0, 0, 0, 0.0f, (p - goal_).norm()};
    for (std::uint8_t& b : closed_) b = 0;
    (void)hash_insert(0, 0, 0, 0);
    escape_count_ = 1;
    heap_size_ = 0;
    heap_push(0);
    escape_best_ = -1;
    escape_best_score_ = 0.0f;
    escape_progress_ = false;
    path_len_ = 0;
    path_cursor_ = 0;
  }

  static std::uint32_t hash_of(int x, int y, int z) {
    std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093u;
    h ^= static_cast<std::uint32_t>(y) * 19349663u;
    h ^= static_cast<std::uint32_t>(z) * 83492791u;
    return h;
  }
  // Returns the node index or -1. Bounded probe: the table is at most half full.
  [[nodiscard]] int hash_find(int x, int y, int z) const {
    std::size_t slot = hash_of(x, y, z) & (kHashSize - 1);
    for (std::size_t probe = 0; probe < kHashSize; ++probe) {
      const std::uint16_t v = hash_[slot];
      if (v == 0) return -1;
      const EscapeNode& e = escape_nodes_[v - 1u];
      if (e.x == x && e.y == y && e.z == z) return static_cast<int>(v - 1u);
      slot = (slot + 1) & (kHashSize - 1);
    }
    return -1;
  }
  bool hash_insert(int x, int y, int z, std::size_t index) {
    std::size_t slot = hash_of(x, y, z) & (kHashSize - 1);
    for (std::size_t probe = 0; probe < kHashSize; ++probe) {
      if (hash_[slot] == 0) {
        hash_[slot] = static_cast<std::uint16_t>(index + 1);
        return true;
      }
      slot = (slot + 1) & (kHashSize - 1);
    }
    return false;
  }
  // Escape heuristic: distance to the goal plus what earlier searches learned about the cell.
  [[nodiscard]] std::size_t escape_budget() const {
    const std::size_t n = cfg_.escape_search_nodes;
    return n == 0 || n > EscapeNodes ? EscapeNodes : n;
  }
  [[nodiscard]] float learn_unit() const { return cfg_.escape_grid * 0.125f; }
  [[nodiscard]] float escape_h(const Vec3& pos) const {
    return (pos - goal_).norm() + learned_.cost(pos, cfg_.escape_grid, learn_unit());
  }
  // RTAA* update after a search through Unknown: every expanded node s learns
  // h(s) >= (f* - g(s)) / weight, f* the priority of the node the search settled on. One O(1)
  // table write per escape node (at most EscapeNodes), in the step the search ends.
  void learn(float f_star) {
    if (LearnSlots == 0) return;
    for (std::size_t i = 0; i < escape_count_; ++i) {
      if ((closed_[i / 8] & (1u << (i % 8))) == 0) continue;
      const Vec3 pos = escape_pos(escape_nodes_[i]);
      const float h = (f_star - escape_nodes_[i].g) / cfg_.escape_heuristic_weight;
      learned_.raise(pos, cfg_.escape_grid, learn_unit(), h - (pos - goal_).norm());
    }
  }
  [[nodiscard]] Vec3 escape_pos(const EscapeNode& e) const {
    return escape_origin_ +
           Vec3(static_cast<float>(e.x), static_cast<float>(e.y), static_cast<float>(e.z)) * cfg_.escape_grid;
  }

  // Frontier targets already reached in this escape (bounded: the oldest is overwritten), so
  // a frontier that stays a frontier after the vehicle looked from it is not chosen again.
  void remember_frontier(const Vec3& target) {
    visited_[visited_next_] = target;
    visited_next_ = (visited_next_ + 1) % kVisitedFrontiers;
    if (visited_count_ < kVisitedFrontiers) ++visited_count_;
  }
  [[nodiscard]] bool near_visited(const Vec3& pos) const {
    const float r = 2.0f * cfg_.escape_grid;
    for (std::size_t i = 0; i < visited_count_; ++i) {
      if ((visited_[i] - pos).squaredNorm() < r * r) return true;
    }
    return false;
  }

  void consider_target(std::size_t index, bool frontier) {
    const Vec3 pos = escape_pos(escape_nodes_[index]);
    const float h = (pos - goal_).norm();
    if (!frontier && !(h < best_h_ - cfg_.progress_min)) return;
    if (frontier && near_visited(pos)) return;
    const float score = h + cfg_.escape_path_weight * escape_nodes_[index].g;
    if (escape_best_ < 0 || score < escape_best_score_) {
      escape_best_ = static_cast<int>(index);
      escape_best_score_ = score;
    }
  }

  // Binary min-heap of node indices by f (open list of the escape search). O(log n).
  void heap_push(std::size_t index) {
    std::size_t i = heap_size_++;
    heap_[i] = static_cast<std::uint16_t>(index);
    while (i > 0) {
      const std::size_t up = (i - 1) / 2;
      if (!(escape_nodes_[heap_[i]].f < escape_nodes_[heap_[up]].f)) break;
      const std::uint16_t t = heap_[i];
      heap_[i] = heap_[up];
      heap_[up] = t;
      i = up;
    }
  }
  std::size_t heap_pop() {
    const std::size_t top = heap_[0];
    heap_[0] = heap_[--heap_size_];
    std::size_t i = 0;
    for (;;) {
      const std::size_t l = 2 * i + 1, r = l + 1;
      std::size_t m = i;
      if (l < heap_size_ && escape_nodes_[heap_[l]].f < escape_nodes_[heap_[m]].f) m = l;
      if (r < heap_size_ && escape_nodes_[heap_[r]].f < escape_nodes_[heap_[m]].f) m = r;
      if (m == i) break;
      const std::uint16_t t = heap_[i];
      heap_[i] = heap_[m];
      heap_[m] = t;
      i = m;
    }
    return top;
  }

  template <class Map>
  void escape_step(const Map& map, const Vec3& p, Plan& plan) {
    if (escape_ == EscapeState::Searching) {
      plan.mode = PlanMode::Escape;
      const std::size_t n = direction_count();
      const int zl = static_cast<int>(cfg_.escape_z_levels);
      const bool optimistic = cfg_.escape_through_unknown;
      bool done = false;
      for (std::size_t e = 0; e < EscapeStepExpansions && heap_size_ > 0 && !done && budget_allows(plan, n);
           ++e) {
        if (optimistic && escape_count_ >= escape_budget()) {
          // Budget spent: head for the most promising open node (least g + weight * h), and
          // learn (RTAA*) so the next search from there does not lead back here.
          escape_best_ = static_cast<int>(heap_[0]);
          escape_progress_ =
              (escape_pos(escape_nodes_[heap_[0]]) - goal_).norm() < best_h_ - cfg_.progress_min;
          learn(escape_nodes_[heap_[0]].f);
          done = true;
          break;
        }
        const std::size_t u = heap_pop();
        closed_[u / 8] = static_cast<std::uint8_t>(closed_[u / 8] | (1u << (u % 8)));
        const EscapeNode cur = escape_nodes_[u];
        const Vec3 upos = escape_pos(cur);
        if (u != 0 && (upos - goal_).norm() < best_h_ - cfg_.progress_min) {
          escape_best_ = static_cast<int>(u);  // real progress: go there
          escape_progress_ = true;
          if (optimistic) learn(cur.f);
          done = true;
          break;
        }
        bool frontier = false;
        for (std::size_t i = 0; i < n; ++i) {
          const Offset& d = direction(i);
          const int x = cur.x + d.x, y = cur.y + d.y, z = cur.z + d.z;
          if (z > zl || z < -zl) continue;
          if (x > 30000 || x < -30000 || y > 30000 || y < -30000) continue;
          if (hash_find(x, y, z) >= 0) continue;
          bump(plan.nodes_evaluated, 1);
          const float g = cur.g + to_vec(d).norm() * cfg_.escape_grid;
          EscapeNode next{static_cast<std::int16_t>(x),
                          static_cast<std::int16_t>(y),
                          static_cast<std::int16_t>(z),
                          static_cast<std::uint16_t>(u),
                          g,
                          0.0f};
          const Vec3 vpos = escape_pos(next);
          if (!map.in_window(vpos)) {
            frontier = true;
            continue;
          }
          const Occupancy o = query_along(map, upos, vpos, plan);
          if (o == Occupancy::Unknown) frontier = true;
          const bool passable =
              o == Occupancy::Free || (o == Occupancy::Unknown && cfg_.escape_through_unknown);
          if (!passable || escape_count_ >= EscapeNodes) continue;
          next.f = g + cfg_.escape_heuristic_weight * escape_h(vpos);
          escape_nodes_[escape_count_] = next;
          (void)hash_insert(x, y, z, escape_count_);
          heap_push(escape_count_);
          ++escape_count_;
        }
        if (frontier && !optimistic && u != 0) consider_target(u, true);
      }
      if (!done && heap_size_ > 0) return;  // keep searching next step
      if (escape_best_ <= 0) {              // nothing better reachable
        escape_ = EscapeState::Off;
        stall_count_ = 0;
        plan.mode = PlanMode::NoPath;
        return;
      }
      // Extract the path root -> target (stored reversed, followed from the back).
      path_len_ = 0;
      for (int v = escape_best_; v != 0 && path_len_ < EscapeNodes; v = escape_nodes_[v].parent) {
        path_[path_len_++] = static_cast<std::uint16_t>(v);
      }
      path_cursor_ = path_len_;  // next waypoint is path_[path_cursor_ - 1]
      escape_ = EscapeState::Following;
      return;
    }
    // Following: advance past reached waypoints, pull the string as far as the map allows.
    const float reach = cfg_.escape_grid * 0.6f;
    while (path_cursor_ > 0 && (escape_pos(escape_nodes_[path_[path_cursor_ - 1]]) - p).norm() < reach)
      --path_cursor_;
    if (path_cursor_ == 0) {
      const Vec3 target = escape_pos(escape_nodes_[static_cast<std::size_t>(escape_best_)]);
      if (!escape_progress_) {  // a frontier reached: look again from here, same best H
        remember_frontier(target);
        begin_escape(p);
        plan.mode = PlanMode::Escape;
        return;
      }
      escape_ = EscapeState::Off;  // real progress: hand back to Cell A*
      cost_.reanchor(target);
      best_h_ = (p - goal_).norm();
      stall_count_ = 0;
      visited_count_ = 0;
      return;
    }
    std::size_t first = path_cursor_;  // 1-based position of the first waypoint to commit
    const std::size_t look = cfg_.escape_lookahead > 0 ? cfg_.escape_lookahead : MaxCellSize;
    std::size_t checks = 0;  // at most look + 1 <= MaxCellSize + 1 per step (kMaxNodesPerStep)
    for (std::size_t j = (path_cursor_ > look ? path_cursor_ - look : 1); j < path_cursor_; ++j) {
      ++checks;
      if (query_along(map, p, escape_pos(escape_nodes_[path_[j - 1]]), plan) == Occupancy::Free) {
        first = j;
        break;
      }
    }
    if (first == path_cursor_) {
      ++checks;
      if (query_along(map, p, escape_pos(escape_nodes_[path_[first - 1]]), plan) != Occupancy::Free) {
        bump(plan.nodes_evaluated, checks);
        begin_escape(p);  // the path got blocked (newly seen obstacle): search again from here
        plan.mode = PlanMode::Escape;
        return;
      }
    }
    path_cursor_ = first;
    plan.mode = PlanMode::Escape;
    (void)plan.path.push_back(escape_pos(escape_nodes_[path_[first - 1]]));
    // The rest of the path may run through Unknown (escape_through_unknown): commit further
    // waypoints only while their segments are known free, within the same check budget.
    for (std::size_t j = first - 1; j > 0 && !plan.path.full() && checks < look + 1; --j) {
      ++checks;
      if (query_along(map, escape_pos(escape_nodes_[path_[j]]), escape_pos(escape_nodes_[path_[j - 1]]),
                      plan) != Occupancy::Free)
        break;
      (void)plan.path.push_back(escape_pos(escape_nodes_[path_[j - 1]]));
    }
    bump(plan.nodes_evaluated, checks);
  }

  CellSearchConfig cfg_{};
  Vec3 from_ = Vec3::Zero();  // this step's position and the radius its segments are checked with
  float from_radius_ = 0.0f;
  float known_radius_ = 0.0f;
  Vec3 start_ = Vec3::Zero();
  Vec3 goal_ = Vec3::Zero();
  CellCost cost_{};
  float best_h_ = 0.0f;
  std::uint16_t stall_count_ = 0;
  std::uint32_t escapes_started_ = 0;

  EscapeState escape_ = EscapeState::Off;
  VisitMemory<VisitSlots> visits_{};   // empty (fits in padding) when VisitSlots is 0
  LearnedCost<LearnSlots> learned_{};  // the escape's learned cost-to-go; empty when LearnSlots is 0
  std::uint8_t closed_[(EscapeNodes + 7) / 8]{};  // escape nodes expanded in this search (bitset)
  Vec3 escape_origin_ = Vec3::Zero();
  EscapeNode escape_nodes_[EscapeNodes]{};
  std::uint16_t hash_[kHashSize]{};
  std::uint16_t path_[EscapeNodes]{};
  std::uint16_t heap_[EscapeNodes]{};
  std::size_t heap_size_ = 0;
  std::size_t escape_count_ = 0;
  int escape_best_ = -1;
  float escape_best_score_ = 0.0f;
  bool escape_progress_ = false;  // the target makes real progress (else it is a frontier)
  std::uint32_t escape_legs_ = 0;
  static constexpr std::size_t kVisitedFrontiers = 16;
  Vec3 visited_[kVisitedFrontiers]{};
  std::size_t visited_count_ = 0;
  std::size_t visited_next_ = 0;
  std::size_t path_len_ = 0;
  std::size_t path_cursor_ = 0;
};

}  // namespace cella
