// Route guidance above Cell A*: a coarse 2-D grid around the vehicle (2.5-D for a UAV), an
// incremental search over it (D* Lite, from the goal toward the vehicle, resumed across periods
// under a budget), and each period a sub-goal for Cell A* on the route's descending cost. Cell
// A* plans toward the sub-goal (H and the line L use it) and stays the one that keeps the body
// out of obstacles; the guidance only says which way round.
//
// Grid: Capacity::cells_x x cells_y cells of edge `cell` metres (run time), ring-buffered like
// VoxelRing: a cell's key is floor(p / cell), its slot key & (cells - 1); the window recentres
// on the vehicle when it comes within a quarter of the window of an edge, and only the cells
// that enter are reset. The grid may reach beyond the map's window: cells outside the refresh
// square keep their last class (blocked / unknown / free), a bounded summary of what left the
// map.
//
// Classes: each period up to Capacity::refresh_per_step map queries refresh the cells within
// refresh_radius of the vehicle, round robin. A cell is blocked when the inflated body
// (vehicle_radius) can stand neither at its centre nor at one of its quadrants' centres at any
// of the `levels` altitudes of the flight band (ref_z + (i - (levels - 1) / 2) * level_step,
// ref_z the goal's altitude; a car and a planar UAV use one level), i.e. map.around(point,
// vehicle_radius) is Occupied at all of them; it is free when one is known free, else unknown.
// The quadrants (config `quadrants`, a UAV's) let a gap 2 * vehicle_radius + cell / 2 wide
// through wherever it lies on the grid (a depth camera's noise narrows a doorway by a voxel or
// two on each side). Unknown cells cost as free ones (D* Lite's free-space assumption), so only
// a cell's blocking or unblocking changes the search; blocked cells are not crossed. Diagonal
// moves need both side cells unblocked (no corner cutting).
//
// Route: D* Lite (Koenig and Likhachev 2002, the optimized version) with the goal's cell as its
// root, or, when the goal lies outside the window, every border cell seeded with its octile
// distance to the goal (the way beyond the window assumed straight). Each cell keeps its cost
// to the goal (g) and its one-step lookahead (rhs); a cell blocked or unblocked, a cell that
// enters the window and the border when the window moves update only their own lookahead, and
// the search re-expands what that changes on the way to the vehicle's cell, in key order
// (cost + octile distance to the vehicle + the key modifier of its moves). It expands at most
// Capacity::expansions_per_step cells per period and resumes where it stopped, so a route cut
// ahead is repaired in the periods that follow while the vehicle keeps the route as it is.
//
// Sub-goal: from the vehicle's cell the route descends (the move of least cost plus the
// neighbour's cost) for at most `lookahead` cells; the sub-goal is the last of the leading cells
// whose straight line from the vehicle's cell crosses no blocked cell (supercover line), or the
// goal itself when the descent reaches its cell. Until the vehicle's cell has a route the goal
// is the target. GuidanceStep::route_id changes when a search round that raised costs (the map
// cut a route) settles, so the planner's progress watch restarts from the new cost; the vehicle
// moving back along its route changes nothing, so a vehicle that makes no progress still
// stalls and the planner's dead-end escape takes over.
//
// Memory: all in the object: per cell its state (the two costs, its heap position, its class:
// 12 bytes with 16-bit slot indices, up to 65,534 cells, 16 above) and a heap entry (its key
// and slot: 10 or 12 bytes). No heap allocation, no exceptions, no libm transcendentals.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "cella/geometry.hpp"
#include "cella/map_query.hpp"

namespace cella {

/// The compile-time capacities of a RouteGuidance (a profile derives from this and overrides
/// what it changes).
struct RouteGuidanceCapacity {
  /// Cells per axis (powers of two; at most 2^28 cells, 16-bit slot indices below 65,535).
  static constexpr std::size_t cells_x = 64;
  static constexpr std::size_t cells_y = 64;
  /// Search expansions per period (each updates up to 9 cells): the bound of a period's search.
  static constexpr std::size_t expansions_per_step = 256;
  /// Map queries (map.around) per period to refresh the cells near the vehicle.
  static constexpr std::size_t refresh_per_step = 128;
  /// Altitude levels of the flight band at most (2.5-D for a UAV; 1 for a car). 1..3.
  static constexpr std::size_t max_levels = 1;
  /// Cells the sub-goal may lie ahead along the route at most.
  static constexpr std::size_t max_lookahead = 16;
};

/// Tuning of a RouteGuidance. Lengths in metres.
struct RouteGuidanceConfig {
  bool enabled = true;           ///< false: the target is always the goal (nothing runs)
  float cell = 0.5f;             ///< coarse cell edge
  float vehicle_radius = 0.35f;  ///< the inflated body (the planner's vehicle_radius)
  float refresh_radius = 6.0f;   ///< cells whose centre lies within this of the vehicle are refreshed
  std::uint8_t lookahead = 0;    ///< cells along the route to the sub-goal at most; 0: max_lookahead
  std::uint8_t levels = 1;       ///< altitude levels of the flight band (odd; <= max_levels)
  float level_step = 0.5f;       ///< m between levels
  /// A cell whose centre the body does not fit is tried at its quadrants' centres too (a UAV's
  /// doorway narrowed by depth noise). Off for a car: a gap only a quadrant fits is one its
  /// turning circle rarely takes.
  bool quadrants = true;
};

/// Why RouteGuidance refused a call; the state is left as it was.
enum class GuidanceError : std::uint8_t {
  None = 0,
  NotFinite = 1,  ///< goal or position has NaN/Inf
  BadConfig = 2,  ///< a config value out of range
  NoGoal = 3,     ///< step() before set_goal()
};

/// What one RouteGuidance::step() did.
struct GuidanceStep {
  Vec3 target = Vec3::Zero();  ///< where Cell A* should head this period
  bool guided = false;         ///< target is a sub-goal of the route (else the goal)
  /// m, the route's cost from the vehicle's cell to the goal; -1 without a route here
  float route_left = -1.0f;
  std::uint32_t route_id = 0;     ///< which route (new each time the map cuts it and it is repaired)
  std::uint16_t expansions = 0;   ///< search expansions made
  std::uint16_t map_queries = 0;  ///< map.around queries made refreshing cells
  GuidanceError error = GuidanceError::None;
};

template <class Capacity = RouteGuidanceCapacity>
class RouteGuidance {
  static constexpr std::size_t NX = Capacity::cells_x;
  static constexpr std::size_t NY = Capacity::cells_y;
  static constexpr std::size_t kCells = NX * NY;
  static_assert(NX >= 4 && NY >= 4 && (NX & (NX - 1)) == 0 && (NY & (NY - 1)) == 0,
                "cells_x and cells_y must be powers of two >= 4");
  static_assert(kCells <= (std::size_t{1} << 28), "at most 2^28 cells");
  static_assert(Capacity::expansions_per_step >= 1 && Capacity::expansions_per_step <= 65535u,
                "expansions_per_step must be 1..65535");
  static_assert(Capacity::refresh_per_step >= 1 && Capacity::refresh_per_step <= 65535u,
                "refresh_per_step must be 1..65535");
  static_assert(Capacity::max_levels >= 1 && Capacity::max_levels <= 3, "max_levels must be 1..3");
  static_assert(Capacity::max_lookahead >= 1 && Capacity::max_lookahead <= 255, "max_lookahead 1..255");
  // A slot index: 16 bits while every slot and the "none" mark fit, else 32.
  using Index = std::conditional_t<(kCells < 0xFFFFu), std::uint16_t, std::uint32_t>;

 public:
  static constexpr bool kEnabled = true;
  static constexpr std::size_t kCellsX = NX;
  static constexpr std::size_t kCellsY = NY;
  static constexpr std::size_t kExpansionsPerStep = Capacity::expansions_per_step;
  static constexpr std::size_t kRefreshPerStep = Capacity::refresh_per_step;
  /// The cost of a step to a neighbour (straight, diagonal), known free or unknown alike.
  static constexpr std::uint32_t kStraight = 10, kDiagonal = 14;
  /// No route (a cost field's "unreached").
  static constexpr std::uint32_t kInfinite = 0xFFFFFFFFu;

  /// Whether configure() would take `c`. O(1).
  [[nodiscard]] static bool valid(const RouteGuidanceConfig& c) {
    return c.cell > 0.0f && c.cell < 1.0e3f && c.vehicle_radius >= 0.0f && c.vehicle_radius < 1.0e3f &&
           c.refresh_radius >= 0.0f && c.refresh_radius < 1.0e4f && c.lookahead <= Capacity::max_lookahead &&
           c.levels >= 1 && c.levels <= Capacity::max_levels && (c.levels % 2u) == 1u &&
           c.level_step >= 0.0f && c.level_step < 1.0e3f;
  }

  /// Takes the tuning and forgets the grid and the goal (every cell unknown). On error nothing
  /// changes. Cost: O(cells).
  GuidanceError configure(const RouteGuidanceConfig& config) {
    if (!valid(config)) return GuidanceError::BadConfig;
    cfg_ = config;
    if (cfg_.lookahead == 0) cfg_.lookahead = static_cast<std::uint8_t>(Capacity::max_lookahead);
    inv_cell_ = 1.0f / cfg_.cell;
    have_window_ = false;
    have_goal_ = false;
    cursor_ = 0;  // the refresh starts where a new object's does: the same inputs, the same periods
    for (std::size_t i = 0; i < kCells; ++i) {
      cells_[i].cls = kUnknownClass;
      heap_slot_[i] = 0;  // touches the queue's pages here, not in a period
      heap_key_[i] = 0;
    }
    forget_route();
    return GuidanceError::None;
  }

  /// A new goal (ENU; its z is the flight band's reference altitude): the route is forgotten
  /// and the search starts from the goal at the next step; the grid's classes stay. NaN/Inf: an
  /// error, nothing changes. Cost: O(cells) (the cost fields and the queue are cleared).
  GuidanceError set_goal(const Vec3& goal) {
    if (!all_finite(goal)) return GuidanceError::NotFinite;
    goal_ = goal;
    goal_kx_ = key(goal.x());
    goal_ky_ = key(goal.y());
    have_goal_ = true;
    forget_route();
    return GuidanceError::None;
  }

  /// Forgets the goal (the target is then the position itself). O(1).
  void clear_goal() { have_goal_ = false; }

  /// One period from the vehicle at `position`, reading `map` only through the query concept
  /// (map_query.hpp). Cost: the window's recentring when the vehicle nears its edge (a reset of
  /// each cell that enters, about a quarter of the window's cells per axis it moves on, all of
  /// them after a jump; O(cells_x + cells_y) cell updates at its edges), the goal's
  /// seeding after set_goal() (O(cells_x + cells_y) cell updates), at most refresh_per_step
  /// map.around queries (a cell blocked or unblocked: 9 cell updates), at most
  /// expansions_per_step search expansions (each up to 9 cell updates), and the sub-goal (at
  /// most lookahead descent steps of 8 neighbours, each with a coarse line check of
  /// O(lookahead) cells until one fails). A cell update reads 8 neighbours and moves one queue
  /// entry (O(log cells)). No heap, never blocks. NaN/Inf position or no goal: an error value,
  /// nothing changes.
  template <class Map>
  GuidanceStep step(const Map& map, const Vec3& position) {
    GuidanceStep out;
    if (!all_finite(position)) {
      out.error = GuidanceError::NotFinite;
      out.target = have_goal_ ? goal_ : Vec3::Zero();
      return out;
    }
    if (!have_goal_) {
      out.error = GuidanceError::NoGoal;
      out.target = position;
      return out;
    }
    out.target = goal_;
    if (!cfg_.enabled) return out;
    note_move(position);  // first: every key computed this period measures from this cell
    follow(position);
    if (!seeded_) seed_goal();
    refresh(map, position, out);
    pick_start(position);
    search(out);
    choose_target(position, out);
    return out;
  }

  // --- Introspection (O(1) unless stated) ---
  [[nodiscard]] const RouteGuidanceConfig& config() const { return cfg_; }
  /// The vehicle's cell has a route to the goal: sub-goals come from it.
  [[nodiscard]] bool route_ready() const { return have_start_ && cells_[start_].g != kInfinite; }
  /// The search has settled the vehicle's cell: its cost is exact on the map as last refreshed
  /// (nothing queued could lower or raise it). O(1).
  [[nodiscard]] bool settled() const { return have_start_ && !start_unsettled(); }
  /// Rounds of the search since set_goal(): the first, and one each time a map change or a move
  /// leaves the vehicle's cell unsettled and the search resumes.
  [[nodiscard]] std::uint32_t searches() const { return searches_; }
  /// Whether the cell holding p is in the window.
  [[nodiscard]] bool in_grid(const Vec3& p) const {
    return have_window_ && all_finite(p) && inside(key(p.x()), key(p.y()));
  }
  /// The route's cost from the cell holding p to the goal, in tenths of a cell: exact where the
  /// search settled it (kInfinite when not reached, outside the window or no goal).
  [[nodiscard]] std::uint32_t route_cost(const Vec3& p) const {
    if (!have_goal_ || !in_grid(p)) return kInfinite;
    return cells_[slot(key(p.x()), key(p.y()))].g;
  }
  /// The cell holding p is blocked (false outside the window).
  [[nodiscard]] bool blocked(const Vec3& p) const {
    return in_grid(p) && (cells_[slot(key(p.x()), key(p.y()))].cls & kClassMask) == kBlockedClass;
  }
  /// The centre of the cell holding p (z as given). O(1).
  [[nodiscard]] Vec3 cell_centre(const Vec3& p) const {
    return Vec3((static_cast<float>(key(p.x())) + 0.5f) * cfg_.cell,
                (static_cast<float>(key(p.y())) + 0.5f) * cfg_.cell, p.z());
  }

 private:
  static constexpr std::uint8_t kFreeClass = 0, kUnknownClass = 1, kBlockedClass = 2, kClassMask = 3;
  static constexpr std::size_t kSamples = 6;  // map queries per cell and level at most (level_class)
  static constexpr Index kNone = static_cast<Index>(~Index{0});
  // Costs saturate here (a goal 10^8 cells away still orders correctly beside the window).
  static constexpr std::uint32_t kMaxCost = 1u << 30;
  static constexpr std::uint64_t kNoKey = ~std::uint64_t{0};
  static constexpr std::int32_t kMaskX = static_cast<std::int32_t>(NX - 1);
  static constexpr std::int32_t kMaskY = static_cast<std::int32_t>(NY - 1);

  [[nodiscard]] std::int32_t key(float v) const {
    const float k = std::floor(v * inv_cell_);
    if (!(k > -1.0e9f)) return -1000000000;
    if (!(k < 1.0e9f)) return 1000000000;
    return static_cast<std::int32_t>(k);
  }
  [[nodiscard]] bool inside(std::int32_t kx, std::int32_t ky) const {
    return kx >= ox_ && kx < ox_ + static_cast<std::int32_t>(NX) && ky >= oy_ &&
           ky < oy_ + static_cast<std::int32_t>(NY);
  }
  [[nodiscard]] bool on_border(std::int32_t kx, std::int32_t ky) const {
    return kx == ox_ || ky == oy_ || kx == ox_ + static_cast<std::int32_t>(NX) - 1 ||
           ky == oy_ + static_cast<std::int32_t>(NY) - 1;
  }
  [[nodiscard]] static std::size_t slot(std::int32_t kx, std::int32_t ky) {
    return static_cast<std::size_t>(kx & kMaskX) + NX * static_cast<std::size_t>(ky & kMaskY);
  }
  // The key of a slot in the current window.
  void key_of(std::size_t s, std::int32_t& kx, std::int32_t& ky) const {
    const auto sx = static_cast<std::int32_t>(s % NX), sy = static_cast<std::int32_t>(s / NX);
    kx = ox_ + ((sx - ox_) & kMaskX);
    ky = oy_ + ((sy - oy_) & kMaskY);
  }
  [[nodiscard]] float level_z(std::size_t level) const {
    const float half = static_cast<float>(cfg_.levels - 1u) * 0.5f;
    return goal_.z() + (static_cast<float>(level) - half) * cfg_.level_step;
  }
  [[nodiscard]] Vec3 centre(std::int32_t kx, std::int32_t ky, std::size_t level) const {
    return Vec3((static_cast<float>(kx) + 0.5f) * cfg_.cell, (static_cast<float>(ky) + 0.5f) * cfg_.cell,
                level_z(level));
  }
  [[nodiscard]] std::uint8_t cls(std::int32_t kx, std::int32_t ky) const {
    return static_cast<std::uint8_t>(cells_[slot(kx, ky)].cls & kClassMask);
  }
  [[nodiscard]] bool is_goal(std::int32_t kx, std::int32_t ky) const {
    return kx == goal_kx_ && ky == goal_ky_;
  }
  // A cell the route may hold: in the window and not blocked (the goal's cell always: the
  // planner decides whether the body reaches it).
  [[nodiscard]] bool open(std::int32_t kx, std::int32_t ky) const {
    return inside(kx, ky) && (cls(kx, ky) != kBlockedClass || is_goal(kx, ky));
  }
  static std::uint32_t add(std::uint32_t a, std::uint32_t b) {
    if (a == kInfinite || b == kInfinite) return kInfinite;
    const std::uint32_t c = a + b;
    return c > kMaxCost ? kMaxCost : c;
  }
  // The cost of the move from the open cell (kx, ky) to its neighbour (kx + dx, ky + dy):
  // 10 straight, 14 diagonal; kInfinite into a closed cell or across a closed corner (no corner
  // cutting). O(1).
  [[nodiscard]] std::uint32_t move_cost(std::int32_t kx, std::int32_t ky, int dx, int dy) const {
    const std::int32_t nx = kx + dx, ny = ky + dy;
    if (!open(nx, ny)) return kInfinite;
    const bool diagonal = dx != 0 && dy != 0;
    if (diagonal && (!open(kx + dx, ky) || !open(kx, ky + dy))) return kInfinite;
    return diagonal ? kDiagonal : kStraight;
  }

  // Octile cost between two keys, saturated at kMaxCost.
  static std::uint32_t octile(std::int32_t ax, std::int32_t ay, std::int32_t bx, std::int32_t by) {
    // Keys differ by at most 2e9 (key() clamps to +-1e9): 32 bits unsigned, the sum 64.
    const std::uint32_t dx = ax > bx ? static_cast<std::uint32_t>(ax) - static_cast<std::uint32_t>(bx)
                                     : static_cast<std::uint32_t>(bx) - static_cast<std::uint32_t>(ax);
    const std::uint32_t dy = ay > by ? static_cast<std::uint32_t>(ay) - static_cast<std::uint32_t>(by)
                                     : static_cast<std::uint32_t>(by) - static_cast<std::uint32_t>(ay);
    const std::uint64_t lo = dx < dy ? dx : dy, hi = dx < dy ? dy : dx;
    const std::uint64_t c = kStraight * hi + (kDiagonal - kStraight) * lo;
    return static_cast<std::uint32_t>(c > kMaxCost ? kMaxCost : c);
  }

  // The cost of ending the route at the open cell (kx, ky): 0 at the goal's cell; with the goal
  // outside the window, a border cell's octile distance to it (the route beyond the window is
  // assumed straight); else none.
  [[nodiscard]] std::uint32_t seed_cost(std::int32_t kx, std::int32_t ky) const {
    if (inside(goal_kx_, goal_ky_)) return is_goal(kx, ky) ? 0u : kInfinite;
    return on_border(kx, ky) ? octile(kx, ky, goal_kx_, goal_ky_) : kInfinite;
  }

  // The open cell's best move: the least move cost plus the neighbour's cost (kInfinite when
  // no move leads to a reached cell), its neighbour in (bx, by). O(1), 8 neighbours.
  [[nodiscard]] std::uint32_t best_move(std::int32_t kx, std::int32_t ky, std::int32_t& bx,
                                        std::int32_t& by) const {
    std::uint32_t best = kInfinite;
    bx = kx, by = ky;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const std::uint32_t c = move_cost(kx, ky, dx, dy);
        if (c == kInfinite) continue;
        const std::uint32_t via = add(c, cells_[slot(kx + dx, ky + dy)].g);
        if (via < best) best = via, bx = kx + dx, by = ky + dy;
      }
    return best;
  }

  // The one-step lookahead of the cell (D* Lite's rhs): its seed or its best move. O(1).
  [[nodiscard]] std::uint32_t lookahead_cost(std::int32_t kx, std::int32_t ky) const {
    if (!open(kx, ky)) return kInfinite;
    std::int32_t bx = 0, by = 0;
    const std::uint32_t seed = seed_cost(kx, ky), move = best_move(kx, ky, bx, by);
    return seed < move ? seed : move;
  }

  void forget_route() {
    for (std::size_t i = 0; i < kCells; ++i) {
      cells_[i].g = kInfinite;
      cells_[i].rhs = kInfinite;
      cells_[i].pos = kNone;
    }
    queued_ = 0;
    km_ = 0;
    have_last_ = false;
    have_start_ = false;
    seeded_ = false;
    searching_ = false;
    searches_ = 0;
    route_id_ = 0;
    raised_ = false;
  }

  // --- The search: D* Lite (Koenig and Likhachev, the optimized version) from the goal toward
  // the vehicle's cell, over the cells' move costs. g_ is a cell's cost to the goal as last
  // settled, rhs_ its one-step lookahead; a cell whose two differ is queued by the key
  // [min(g, rhs) + octile(cell, last) + km, min(g, rhs)] (last: the vehicle's cell when km was
  // last raised, by the octile distance of each move, so queued keys stay lower bounds).

  [[nodiscard]] std::uint64_t key_of_cell(std::size_t s, std::int32_t kx, std::int32_t ky) const {
    const std::uint32_t m = cells_[s].g < cells_[s].rhs ? cells_[s].g : cells_[s].rhs;
    if (m == kInfinite) return kNoKey;
    std::uint64_t k1 = std::uint64_t{m} + octile(kx, ky, last_kx_, last_ky_) + km_;
    if (k1 > 0xFFFFFFFEu) k1 = 0xFFFFFFFEu;
    return (k1 << 32) | m;
  }

  // Brings the cell's rhs up to date and queues it when inconsistent. O(1) + O(log cells).
  void update_cell(std::int32_t kx, std::int32_t ky) {
    if (!inside(kx, ky)) return;
    const std::size_t s = slot(kx, ky);
    cells_[s].rhs = lookahead_cost(kx, ky);
    requeue(s, kx, ky);
  }
  void requeue(std::size_t s, std::int32_t kx, std::int32_t ky) {
    if (cells_[s].g != cells_[s].rhs) {
      heap_set(s, key_of_cell(s, kx, ky));
    } else if (cells_[s].pos != kNone) {
      heap_remove(s);
    }
  }
  // The cell and its 8 neighbours (a change of its class changes the moves into it, and the
  // diagonals past it).
  void update_around(std::int32_t kx, std::int32_t ky) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) update_cell(kx + dx, ky + dy);
  }

  // The vehicle's cell is not settled: something queued keys below it, or it is inconsistent.
  [[nodiscard]] bool start_unsettled() const {
    if (cells_[start_].g != cells_[start_].rhs) return true;
    if (queued_ == 0) return false;
    std::int32_t kx = 0, ky = 0;
    key_of(start_, kx, ky);
    return heap_key_[0] < key_of_cell(start_, kx, ky);
  }

  // Up to expansions_per_step expansions, until the vehicle's cell is settled.
  void search(GuidanceStep& out) {
    if (!have_start_) return;
    std::size_t n = 0;
    bool was_settled = !searching_;
    while (n < Capacity::expansions_per_step && queued_ > 0 && start_unsettled()) {
      if (was_settled) {
        ++searches_;
        was_settled = false;
      }
      searching_ = true;
      ++n;
      const std::size_t u = heap_slot_[0];
      const std::uint64_t old_key = heap_key_[0];
      std::int32_t kx = 0, ky = 0;
      key_of(u, kx, ky);
      const std::uint64_t new_key = key_of_cell(u, kx, ky);
      if (old_key < new_key) {
        heap_set(u, new_key);
      } else if (cells_[u].g > cells_[u].rhs) {  // overconsistent: settle it and offer it to its neighbours
        cells_[u].g = cells_[u].rhs;
        heap_remove(u);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const std::int32_t px = kx + dx, py = ky + dy;
            if ((dx == 0 && dy == 0) || !open(px, py)) continue;
            const std::size_t p = slot(px, py);
            const std::uint32_t via = add(move_cost(px, py, -dx, -dy), cells_[u].g);
            if (via < cells_[p].rhs) {
              cells_[p].rhs = via;
              requeue(p, px, py);
            }
          }
      } else {  // underconsistent: raise it, and every neighbour that went through it looks again
        raised_ = true;
        const std::uint32_t old_g = cells_[u].g;
        cells_[u].g = kInfinite;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const std::int32_t px = kx + dx, py = ky + dy;
            if (!inside(px, py)) continue;
            const std::size_t p = slot(px, py);
            if ((dx == 0 && dy == 0) ||
                (open(px, py) && cells_[p].rhs == add(move_cost(px, py, -dx, -dy), old_g)))
              cells_[p].rhs = lookahead_cost(px, py);
            requeue(p, px, py);
          }
      }
    }
    if (!start_unsettled()) {
      searching_ = false;
      // A round that raised costs settled: the map cut a route near the vehicle's, so the
      // route is a new one (the planner's progress watch restarts from its cost).
      if (raised_) ++route_id_;
      raised_ = false;
    }
    out.expansions = static_cast<std::uint16_t>(n);
  }

  // The goal's cell, or with the goal outside the window every border cell, takes its seed.
  // O(cells_x + cells_y) cell updates.
  void seed_goal() {
    seeded_ = true;
    if (inside(goal_kx_, goal_ky_)) {
      update_cell(goal_kx_, goal_ky_);
      return;
    }
    update_border(ox_, oy_);
  }
  // Every cell of the window's border ring with origin (bx, by) that lies in the current window.
  void update_border(std::int32_t bx, std::int32_t by) {
    const auto w = static_cast<std::int32_t>(NX), h = static_cast<std::int32_t>(NY);
    for (std::int32_t i = 0; i < w; ++i) {
      update_cell(bx + i, by);
      update_cell(bx + i, by + h - 1);
    }
    for (std::int32_t j = 1; j < h - 1; ++j) {
      update_cell(bx, by + j);
      update_cell(bx + w - 1, by + j);
    }
  }

  // The vehicle's move: km grows by its octile distance, so the queued keys stay lower bounds
  // of their keys from the new cell. O(1).
  void note_move(const Vec3& p) {
    const std::int32_t vx = key(p.x()), vy = key(p.y());
    if (!have_last_) {
      last_kx_ = vx, last_ky_ = vy;
      have_last_ = true;
    } else if (vx != last_kx_ || vy != last_ky_) {
      km_ += octile(last_kx_, last_ky_, vx, vy);
      last_kx_ = vx, last_ky_ = vy;
    }
  }
  // The cell the search settles: the vehicle's, or when that is closed the neighbour it can
  // move to (no diagonal past a closed side, as every route move) of least move plus cost.
  // O(1).
  void pick_start(const Vec3& p) {
    const std::int32_t vx = key(p.x()), vy = key(p.y());
    have_start_ = false;
    if (!inside(vx, vy)) return;
    if (open(vx, vy)) {
      start_ = slot(vx, vy);
      have_start_ = true;
      return;
    }
    std::uint32_t best = kInfinite;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const std::uint32_t c = (dx == 0 && dy == 0) ? kInfinite : move_cost(vx, vy, dx, dy);
        if (c == kInfinite) continue;
        const std::size_t s = slot(vx + dx, vy + dy);
        const std::uint32_t via = add(c, cells_[s].g);
        if (!have_start_ || via < best) {
          best = via;
          start_ = s;
          have_start_ = true;
        }
      }
  }

  // Keeps the vehicle away from the window's edges: recentres by whole cells, resetting the
  // cells that enter (unknown, no cost), and updates the cells whose lookahead the move
  // changes: the entering cells beside the kept ones, the new border (its seeds, and the kept
  // cells that lost neighbours) and the old border's kept cells (their seeds are gone).
  void follow(const Vec3& p) {
    const std::int32_t kx = key(p.x()), ky = key(p.y());
    const auto w = static_cast<std::int32_t>(NX), h = static_cast<std::int32_t>(NY);
    const std::int32_t qx = w / 4, qy = h / 4;
    if (have_window_ && kx >= ox_ + qx && kx < ox_ + w - qx && ky >= oy_ + qy && ky < oy_ + h - qy) return;
    const std::int32_t nox = kx - w / 2, noy = ky - h / 2;
    const std::int32_t old_ox = ox_, old_oy = oy_;
    const bool had_window = have_window_;
    auto reset = [this](std::size_t s) {
      if (cells_[s].pos != kNone) heap_remove(s);
      cells_[s].cls = kUnknownClass;
      cells_[s].g = kInfinite;
      cells_[s].rhs = kInfinite;
    };
    const std::int64_t sx = std::int64_t{nox} - old_ox, sy = std::int64_t{noy} - old_oy;
    if (!had_window) {
      // configure() left every cell unknown and unreached (the only way to lose the window).
    } else if (sx >= w || -sx >= w || sy >= h || -sy >= h) {
      for (std::size_t s = 0; s < kCells; ++s) reset(s);
    } else {  // only the cells that enter: the new columns, then the new rows of the kept columns
      const std::int32_t cx0 = sx > 0 ? old_ox + w : nox, cx1 = sx > 0 ? nox + w : old_ox;
      for (std::int32_t y = noy; y < noy + h; ++y)
        for (std::int32_t x = cx0; x < cx1; ++x) reset(slot(x, y));
      const std::int32_t kx0 = sx > 0 ? nox : old_ox, kx1 = sx > 0 ? old_ox + w : nox + w;
      const std::int32_t ry0 = sy > 0 ? old_oy + h : noy, ry1 = sy > 0 ? noy + h : old_oy;
      for (std::int32_t y = ry0; y < ry1; ++y)
        for (std::int32_t x = kx0; x < kx1; ++x) reset(slot(x, y));
    }
    ox_ = nox;
    oy_ = noy;
    have_window_ = true;
    if (!had_window || !seeded_) return;  // seed_goal() seeds the new window
    // The kept rectangle [x0, x1) x [y0, y1), and the ring of cells just outside it.
    const std::int32_t x0 = old_ox > nox ? old_ox : nox, y0 = old_oy > noy ? old_oy : noy;
    const std::int32_t x1 = (old_ox < nox ? old_ox : nox) + w, y1 = (old_oy < noy ? old_oy : noy) + h;
    if (x0 < x1 && y0 < y1) {
      for (std::int32_t x = x0 - 1; x <= x1; ++x) {
        update_cell(x, y0 - 1);
        update_cell(x, y1);
      }
      for (std::int32_t y = y0; y < y1; ++y) {
        update_cell(x0 - 1, y);
        update_cell(x1, y);
      }
      update_border(old_ox, old_oy);
    }
    update_border(ox_, oy_);
    if (inside(goal_kx_, goal_ky_)) update_cell(goal_kx_, goal_ky_);
  }

  // Refreshes up to refresh_per_step queries' worth of the cells near the vehicle, round robin;
  // a cell blocked or unblocked updates the search around it.
  template <class Map>
  void refresh(const Map& map, const Vec3& p, GuidanceStep& out) {
    const auto r = static_cast<std::int32_t>(std::ceil(cfg_.refresh_radius * inv_cell_));
    const std::int32_t side = 2 * r + 1;
    const std::int32_t count = side * side;
    const std::int32_t kx0 = key(p.x()) - r, ky0 = key(p.y()) - r;
    const float r2 = (cfg_.refresh_radius + cfg_.cell) * (cfg_.refresh_radius + cfg_.cell);
    const std::size_t levels = cfg_.levels;
    std::size_t queries = 0;
    for (std::int32_t visited = 0;
         visited < count && queries + kSamples * levels <= Capacity::refresh_per_step; ++visited) {
      if (cursor_ >= count) cursor_ = 0;
      const std::int32_t kx = kx0 + cursor_ % side, ky = ky0 + cursor_ / side;
      ++cursor_;
      if (!inside(kx, ky)) continue;
      const Vec3 c = centre(kx, ky, (levels - 1u) / 2u);
      const float dx = c.x() - p.x(), dy = c.y() - p.y();
      if (dx * dx + dy * dy > r2) continue;
      std::uint8_t best = kBlockedClass;
      std::uint8_t best_level = 0;
      // Levels from the band's middle outwards: the first known-free one wins.
      for (std::size_t i = 0; i < levels && best != kFreeClass; ++i) {
        const std::size_t mid = (levels - 1u) / 2u;
        const std::size_t level = i == 0 ? mid : (i % 2u == 1u ? mid - (i + 1u) / 2u : mid + i / 2u);
        const std::uint8_t k = level_class(map, centre(kx, ky, level), queries);
        if (k < best) {
          best = k;
          best_level = static_cast<std::uint8_t>(level);
        }
      }
      const std::size_t s = slot(kx, ky);
      const auto before = static_cast<std::uint8_t>(cells_[s].cls & kClassMask);
      cells_[s].cls = static_cast<std::uint8_t>(best | (best_level << 2));
      // Only blocking or unblocking changes a move's cost (unknown costs as free).
      if (seeded_ && (before == kBlockedClass) != (best == kBlockedClass)) update_around(kx, ky);
    }
    out.map_queries = static_cast<std::uint16_t>(queries);
  }

  // The class of a cell at one level: free when the inflated body fits at its centre or, failing
  // that, at one of its four quadrants' centres (a gap the body fits through need not hold a
  // cell centre: the centre alone needs it 2 * vehicle_radius + cell wide); unknown when none is
  // free but one is unknown; blocked when the body fits at none. An obstacle within
  // vehicle_radius - cell * 0.354 of the centre is within vehicle_radius of every quadrant's
  // centre: such a cell is blocked after two queries. 1, 2 or kSamples map queries, counted in
  // `queries`.
  template <class Map>
  std::uint8_t level_class(const Map& map, const Vec3& c, std::size_t& queries) const {
    ++queries;
    const Occupancy o = map.around(c, cfg_.vehicle_radius);
    if (o != Occupancy::Occupied) return o == Occupancy::Free ? kFreeClass : kUnknownClass;
    const float q = 0.25f * cfg_.cell;
    const float inner = cfg_.vehicle_radius - 1.4143f * q;
    if (!cfg_.quadrants) return kBlockedClass;
    ++queries;
    if (map.around(c, inner > 0.0f ? inner : 0.0f) == Occupancy::Occupied) return kBlockedClass;
    std::uint8_t best = kBlockedClass;
    const Vec3 quadrant[4] = {c + Vec3(q, q, 0.0f), c + Vec3(-q, q, 0.0f), c + Vec3(-q, -q, 0.0f),
                              c + Vec3(q, -q, 0.0f)};
    for (std::size_t i = 0; i < 4 && best != kFreeClass; ++i) {
      ++queries;
      const Occupancy k = map.around(quadrant[i], cfg_.vehicle_radius);
      if (k == Occupancy::Free) best = kFreeClass;
      if (k == Occupancy::Unknown) best = kUnknownClass;
    }
    return best;
  }

  // The sub-goal: from the vehicle's settled cell the route descends (the move of least cost
  // plus the neighbour's cost, D* Lite's path) for at most `lookahead` cells; the sub-goal is
  // the last of the leading cells whose straight line from the vehicle's cell crosses no
  // blocked cell, or the goal when the descent reaches its cell. The target stays the goal
  // while the vehicle's cell has no route.
  void choose_target(const Vec3& p, GuidanceStep& out) {
    if (!have_start_) return;
    std::int32_t cx = 0, cy = 0;
    key_of(start_, cx, cy);
    const std::uint32_t here = cells_[start_].rhs < cells_[start_].g ? cells_[start_].rhs : cells_[start_].g;
    if (here == kInfinite) return;
    if (route_id_ == 0) route_id_ = 1;  // the first route
    out.route_left = static_cast<float>(here) * (cfg_.cell / static_cast<float>(kStraight));
    out.route_id = route_id_;
    const std::int32_t vx = key(p.x()), vy = key(p.y());
    std::int32_t sx = cx, sy = cy;  // the sub-goal's cell
    bool have = cx != vx || cy != vy;
    bool in_sight = true;  // every cell so far is in straight sight of the vehicle's cell
    std::uint32_t cd = here;
    for (std::size_t k = 0; k < cfg_.lookahead && !is_goal(cx, cy); ++k) {
      if (seed_cost(cx, cy) <= cd) break;  // the route ends here (a border cell's seed)
      std::int32_t bx = cx, by = cy;
      const std::uint32_t bd = best_move(cx, cy, bx, by);
      const std::uint32_t next = cells_[slot(bx, by)].g;
      if (bd == kInfinite || next >= cd) break;  // no way on, or a loop while the search settles
      cx = bx, cy = by, cd = next;
      if (in_sight && !line_clear(vx, vy, cx, cy)) in_sight = false;
      if (in_sight) {
        sx = cx, sy = cy;
        have = true;
      }
    }
    if (is_goal(sx, sy)) {
      out.target = goal_;
      out.guided = true;
      return;
    }
    if (!have) return;  // the vehicle's cell is the route's end here: the goal's way
    out.target = centre(sx, sy, (cells_[slot(sx, sy)].cls >> 2) & 3u);
    out.guided = true;
  }

  // No blocked cell on the supercover line from cell a to cell b (a's own cell not checked).
  [[nodiscard]] bool line_clear(std::int32_t ax, std::int32_t ay, std::int32_t bx, std::int32_t by) const {
    const std::int32_t dx = bx - ax, dy = by - ay;
    const std::int32_t nx = dx < 0 ? -dx : dx, ny = dy < 0 ? -dy : dy;
    const std::int32_t sx = dx < 0 ? -1 : 1, sy = dy < 0 ? -1 : 1;
    std::int32_t x = ax, y = ay;
    for (std::int32_t ix = 0, iy = 0; ix < nx || iy < ny;) {
      const std::int64_t decision =
          static_cast<std::int64_t>(1 + 2 * ix) * ny - static_cast<std::int64_t>(1 + 2 * iy) * nx;
      if (decision == 0) {  // through a corner: both side cells must be open
        if (!open(x + sx, y) || !open(x, y + sy)) return false;
        x += sx, y += sy, ++ix, ++iy;
      } else if (decision < 0) {
        x += sx, ++ix;
      } else {
        y += sy, ++iy;
      }
      if (!open(x, y)) return false;
    }
    return true;
  }

  // --- The queue: a binary min-heap of slots by key, with each slot's heap position (kNone:
  // not queued). Set, remove and pop are O(log cells).
  void heap_set(std::size_t s, std::uint64_t k) {
    std::size_t i = cells_[s].pos;
    if (cells_[s].pos == kNone) {
      i = queued_++;
      heap_slot_[i] = static_cast<Index>(s);
      heap_key_[i] = k;
      cells_[s].pos = static_cast<Index>(i);
      sift_up(i);
      return;
    }
    const std::uint64_t old = heap_key_[i];
    heap_key_[i] = k;
    if (k < old) {
      sift_up(i);
    } else {
      sift_down(i);
    }
  }
  void heap_remove(std::size_t s) {
    const std::size_t i = cells_[s].pos;
    cells_[s].pos = kNone;
    const std::size_t last = --queued_;
    if (i == last) return;
    heap_slot_[i] = heap_slot_[last];
    heap_key_[i] = heap_key_[last];
    cells_[heap_slot_[i]].pos = static_cast<Index>(i);
    if (i > 0 && heap_key_[i] < heap_key_[(i - 1) / 2]) {
      sift_up(i);
    } else {
      sift_down(i);
    }
  }
  void place(std::size_t i, Index s, std::uint64_t k) {
    heap_slot_[i] = s;
    heap_key_[i] = k;
    cells_[s].pos = static_cast<Index>(i);
  }
  void sift_up(std::size_t i) {
    const Index s = heap_slot_[i];
    const std::uint64_t k = heap_key_[i];
    while (i > 0) {
      const std::size_t parent = (i - 1) / 2;
      if (heap_key_[parent] <= k) break;
      place(i, heap_slot_[parent], heap_key_[parent]);
      i = parent;
    }
    place(i, s, k);
  }
  void sift_down(std::size_t i) {
    const Index s = heap_slot_[i];
    const std::uint64_t k = heap_key_[i];
    for (;;) {
      std::size_t child = 2 * i + 1;
      if (child >= queued_) break;
      if (child + 1 < queued_ && heap_key_[child + 1] < heap_key_[child]) ++child;
      if (heap_key_[child] >= k) break;
      place(i, heap_slot_[child], heap_key_[child]);
      i = child;
    }
    place(i, s, k);
  }

  RouteGuidanceConfig cfg_{};
  float inv_cell_ = 2.0f;
  Vec3 goal_ = Vec3::Zero();
  std::int32_t goal_kx_ = 0, goal_ky_ = 0;
  std::int32_t last_kx_ = 0, last_ky_ = 0;  // the vehicle's cell when km_ was last raised
  std::int32_t ox_ = 0, oy_ = 0;            // key of the window's lowest cell
  std::int32_t cursor_ = 0;                 // the refresh's round robin
  std::uint64_t km_ = 0;                    // D* Lite's key modifier
  std::size_t start_ = 0;                   // the slot the search settles (the vehicle's)
  std::size_t queued_ = 0;                  // cells in the queue
  std::uint32_t searches_ = 0;
  std::uint32_t route_id_ = 0;
  bool have_window_ = false;
  bool have_goal_ = false;
  bool have_last_ = false;
  bool have_start_ = false;
  bool seeded_ = false;     // the goal's seed is in the search
  bool searching_ = false;  // a round of the search is under way
  bool raised_ = false;     // the round under way raised a cell's cost
  // A cell's state, together so that a neighbour's is one cache line away.
  struct CellState {
    std::uint32_t g;    // cost to the goal as last settled (kInfinite: none)
    std::uint32_t rhs;  // the one-step lookahead
    Index pos;          // place in the heap (kNone: not queued)
    std::uint8_t cls;   // class (bits 0-1) and the level it is passable at (bits 2-3)
  };
  CellState cells_[kCells] = {};
  Index heap_slot_[kCells] = {};         // the heap: slots
  std::uint64_t heap_key_[kCells] = {};  // and their keys
};

/// The profile policy "no route guidance": the planner always heads for the goal. Empty.
struct NoRouteGuidance {
  static constexpr bool kEnabled = false;
};

/// One guidance period, then Cell A* aimed at its target (H and the line L use it; the
/// planner's own goal still decides arrival). Cost: RouteGuidance::step plus Search::aim (O(1)).
template <class Guidance, class Search, class Map>
GuidanceStep guide(Guidance& guidance, Search& search, const Map& map, const Vec3& position) {
  GuidanceStep g = guidance.step(map, position);
  if (g.error == GuidanceError::None) {
    (void)search.aim(position, g.target, g.route_left, g.route_id);
  }
  return g;
}

}  // namespace cella
