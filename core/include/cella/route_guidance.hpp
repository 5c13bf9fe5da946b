// Route guidance above Cell A*: a coarse 2-D grid around the vehicle (2.5-D for a UAV), a
// budgeted wavefront (A* toward the vehicle) from the goal over it, and each period a sub-goal
// for Cell A* on the route's descending cost. Cell A* plans toward the sub-goal (H and the line L use it) and
// stays the one that keeps the body out of obstacles; the guidance only says which way round.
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
// two on each side). Unknown cells are
// traversable at a cost slightly above free (optimism, as D* Lite's free-space assumption); blocked cells are
// not. Diagonal moves need both side cells unblocked (no corner cutting).
//
// Route: a wavefront from the goal's cell (or, when the goal lies outside the window, from every
// border cell, each seeded with its octile distance to the goal), in A* order toward the
// vehicle's cell (cost + octile distance to it), expands at most
// Capacity::expansions_per_step cells per period, reading the classes as they are when it
// expands. It is published (used for sub-goals) once it has settled the vehicle's cell, and
// goes on expanding in place until it has covered the window. A new wavefront starts only when
// the published route may be wrong where the vehicle goes: the window recentred, a cell freed
// that shortens a route (a neighbour dearer than a way through it), or the sub-goal's descent
// finding the route cut ahead (a step dearer than its cells' costs say, or a local minimum
// that is no seed: a cell blocked since the route was built). A cell blocked off the route
// changes no cost on the way the vehicle goes and starts nothing; should the vehicle later
// come there, the descent finds the cut. A new wavefront runs in the second buffer while the
// published one stays in use, so the vehicle always follows the latest complete route and
// every wavefront runs to its publication.
//
// Sub-goal: from the vehicle's cell the route descends (least-cost unblocked neighbour, strictly
// lower) for at most `lookahead` cells; the sub-goal is the last of the leading cells whose
// straight line from the vehicle's cell crosses no blocked cell (supercover line), or the goal
// itself when the descent reaches its cell. The descent goes on to `lookahead` cells past the
// sight line to check the route ahead (above). Until a route is published the goal is the target.
// A vehicle's cell that the route's descent cannot leave (a local minimum that is no seed: its
// way on was blocked since the route was built) takes the cost of its cheapest way out, its
// least neighbour's plus the step (the LRTA* update), and starts a new wavefront: until that one
// publishes, the vehicle is led out by that neighbour instead of being sent at the goal, and a
// cell it has left this way is dearer, so it does not go back and forth.
//
// Memory: all in the object, 11 bytes per cell (class, two cost fields, the queued priority and
// its bucket list's two links) plus the bucket ring (2 bytes and a bit per bucket, a power of
// two above twice the window's octile diameter: 4,096 buckets for 128 x 128 cells). No heap,
// no exceptions, no libm transcendentals.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "cella/geometry.hpp"
#include "cella/map_query.hpp"

namespace cella {

/// The compile-time capacities of a RouteGuidance (a profile derives from this and overrides
/// what it changes).
struct RouteGuidanceCapacity {
  /// Cells per axis (powers of two; cells_x * cells_y <= 65,535).
  static constexpr std::size_t cells_x = 64;
  static constexpr std::size_t cells_y = 64;
  /// Wavefront expansions per period (each relaxes 8 neighbours): the bound of a period's search.
  static constexpr std::size_t expansions_per_step = 256;
  /// Expansions per period once the wavefront is published (covering the rest of the window,
  /// which the vehicle needs only when it leaves the route); expansions_per_step when larger.
  static constexpr std::size_t published_expansions_per_step = 256;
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
  bool guided = false;         ///< target is a sub-goal of a published route (else the goal)
  /// m, the published route's cost from the vehicle's cell to the goal; -1 without a route here
  float route_left = -1.0f;
  std::uint32_t route_id = 0;     ///< which published route (each wavefront's is new)
  std::uint16_t expansions = 0;   ///< wavefront expansions made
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
  static_assert(kCells <= 65535u, "cell indices are 16-bit");
  static_assert(Capacity::expansions_per_step >= 1 && Capacity::expansions_per_step <= 65535u,
                "expansions_per_step must be 1..65535");
  static_assert(Capacity::published_expansions_per_step >= 1, "published_expansions_per_step must be >= 1");
  // A published wavefront's budget (never above a building one's).
  static constexpr std::size_t kPublishedBudget =
      Capacity::published_expansions_per_step < Capacity::expansions_per_step
          ? Capacity::published_expansions_per_step
          : Capacity::expansions_per_step;
  static_assert(Capacity::refresh_per_step >= 1 && Capacity::refresh_per_step <= 65535u,
                "refresh_per_step must be 1..65535");
  static_assert(Capacity::max_levels >= 1 && Capacity::max_levels <= 3, "max_levels must be 1..3");
  static_assert(Capacity::max_lookahead >= 1 && Capacity::max_lookahead <= 255, "max_lookahead 1..255");

 public:
  static constexpr bool kEnabled = true;
  static constexpr std::size_t kCellsX = NX;
  static constexpr std::size_t kCellsY = NY;
  static constexpr std::size_t kExpansionsPerStep = Capacity::expansions_per_step;
  static constexpr std::size_t kRefreshPerStep = Capacity::refresh_per_step;
  /// The cost of a step to a free neighbour (straight, diagonal) and to an unknown one.
  static constexpr std::uint16_t kStraight = 10, kDiagonal = 14, kUnknownExtra = 1;
  static constexpr std::uint16_t kInfinite = 0xFFFFu;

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
    for (std::size_t i = 0; i < kCells; ++i) cls_[i] = kUnknownClass;
    drop_routes();
    return GuidanceError::None;
  }

  /// A new goal (ENU; its z is the flight band's reference altitude): the routes are dropped
  /// and a wavefront starts from it at the next step; the grid's classes stay. NaN/Inf: an
  /// error, nothing changes. Cost: O(cells) (the wavefront's buffers are cleared).
  GuidanceError set_goal(const Vec3& goal) {
    if (!all_finite(goal)) return GuidanceError::NotFinite;
    goal_ = goal;
    goal_kx_ = key(goal.x());
    goal_ky_ = key(goal.y());
    have_goal_ = true;
    drop_routes();
    return GuidanceError::None;
  }

  /// Forgets the goal (the target is then the position itself). O(1).
  void clear_goal() { have_goal_ = false; }

  /// One period from the vehicle at `position`, reading `map` only through the query concept
  /// (map_query.hpp). Cost: the window's recentring when the vehicle nears its edge (O(cells)
  /// at most, resetting the cells that enter), a new wavefront when the route may be wrong
  /// (O(cells) to clear its cost buffer, O(cells queued) the queue, O(cells_x + cells_y) to
  /// seed the border), at most refresh_per_step map.around queries (a freed cell's shortcut
  /// test: 8 neighbours and 4 diagonals), at most expansions_per_step wavefront expansions (8
  /// neighbours, O(1) queue work each and a scan of at most kBuckets / 64 words per pop), and
  /// the sub-goal: the vehicle's cell's repair (8 neighbours), at most lookahead descent steps
  /// of 8 neighbours, each with a coarse line check of O(lookahead) cells until one fails. No
  /// heap, never blocks. NaN/Inf position or no goal: an error value, nothing changes.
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
    follow(position);
    refresh(map, position, out);
    if (!building_ && stale_ && published_) start_wavefront(position);
    if (!building_ && !published_) start_wavefront(position);
    expand(position, out);
    if (published_) choose_target(position, out);
    return out;
  }

  // --- Introspection (O(1) unless stated) ---
  [[nodiscard]] const RouteGuidanceConfig& config() const { return cfg_; }
  /// A route is published: sub-goals come from it.
  [[nodiscard]] bool route_ready() const { return published_; }
  /// The published route has covered the whole window (its wavefront is empty).
  [[nodiscard]] bool route_complete() const { return published_ && front_complete_; }
  /// Wavefronts started since set_goal().
  [[nodiscard]] std::uint32_t wavefronts() const { return wavefronts_; }
  /// Whether the cell holding p is in the window.
  [[nodiscard]] bool in_grid(const Vec3& p) const {
    return have_window_ && all_finite(p) && inside(key(p.x()), key(p.y()));
  }
  /// The published route's cost from the cell holding p to the goal (in tenths of a cell;
  /// kInfinite when not reached, outside the window or no route).
  [[nodiscard]] std::uint16_t route_cost(const Vec3& p) const {
    if (!published_ || !in_grid(p)) return kInfinite;
    return dist_[front_][slot(key(p.x()), key(p.y()))];
  }
  /// The cell holding p is blocked (false outside the window).
  [[nodiscard]] bool blocked(const Vec3& p) const {
    return in_grid(p) && (cls_[slot(key(p.x()), key(p.y()))] & kClassMask) == kBlockedClass;
  }
  /// The centre of the cell holding p (z as given). O(1).
  [[nodiscard]] Vec3 cell_centre(const Vec3& p) const {
    return Vec3((static_cast<float>(key(p.x())) + 0.5f) * cfg_.cell,
                (static_cast<float>(key(p.y())) + 0.5f) * cfg_.cell, p.z());
  }

 private:
  static constexpr std::uint8_t kFreeClass = 0, kUnknownClass = 1, kBlockedClass = 2, kClassMask = 3;
  static constexpr std::size_t kSamples = 6;  // map queries per cell and level at most (level_class)
  static constexpr std::uint16_t kNone = 0xFFFFu;
  static constexpr std::uint16_t kNotQueued = 0xFFFFu;
  static constexpr std::uint16_t kMaxCost = 60000u;
  // The bucket ring's size: a power of two above twice the window's octile diameter plus the
  // largest step of priority (see the queue below).
  static constexpr std::size_t ring_size(std::size_t span) {
    return span <= 1 ? 1 : 2 * ring_size((span + 1) / 2);
  }
  static constexpr std::size_t kOctileDiameter =
      std::size_t{kStraight} * ((NX > NY ? NX : NY) - 1u) +
      std::size_t{kDiagonal - kStraight} * ((NX < NY ? NX : NY) - 1u);
  static constexpr std::size_t kBuckets = ring_size(std::size_t{2} * kOctileDiameter + 64u);
  static constexpr std::size_t kBucketWords = kBuckets / 64u;
  static_assert(kMaxCost + kBuckets / 2u < kNotQueued, "a priority must fit 16 bits below kNotQueued");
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
    return static_cast<std::uint8_t>(cls_[slot(kx, ky)] & kClassMask);
  }
  [[nodiscard]] bool open(std::int32_t kx, std::int32_t ky) const {
    return inside(kx, ky) && cls(kx, ky) != kBlockedClass;
  }

  void drop_routes() {
    published_ = false;
    building_ = false;
    stale_ = false;
    front_complete_ = false;
    wavefronts_ = 0;
    for (std::size_t i = 0; i < kCells; ++i) {
      dist_[0][i] = kInfinite;
      dist_[1][i] = kInfinite;
    }
    reset_queue();
  }

  // Keeps the vehicle away from the window's edges: recentres by whole cells, resetting the
  // cells that enter (unknown, unreached in both fields).
  void follow(const Vec3& p) {
    const std::int32_t kx = key(p.x()), ky = key(p.y());
    const auto qx = static_cast<std::int32_t>(NX / 4), qy = static_cast<std::int32_t>(NY / 4);
    if (have_window_ && kx >= ox_ + qx && kx < ox_ + static_cast<std::int32_t>(NX) - qx && ky >= oy_ + qy &&
        ky < oy_ + static_cast<std::int32_t>(NY) - qy)
      return;
    const std::int32_t nox = kx - static_cast<std::int32_t>(NX / 2),
                       noy = ky - static_cast<std::int32_t>(NY / 2);
    for (std::size_t s = 0; s < kCells; ++s) {
      const auto sx = static_cast<std::int32_t>(s % NX), sy = static_cast<std::int32_t>(s / NX);
      const std::int32_t nkx = nox + ((sx - nox) & kMaskX), nky = noy + ((sy - noy) & kMaskY);
      std::int32_t okx = 0, oky = 0;
      key_of(s, okx, oky);
      if (have_window_ && okx == nkx && oky == nky) continue;  // the same cell stays
      cls_[s] = kUnknownClass;
      dist_[0][s] = kInfinite;
      dist_[1][s] = kInfinite;
    }
    ox_ = nox;
    oy_ = noy;
    have_window_ = true;
    building_ = false;  // the wavefront's seeds changed: start again (the published field stays)
    clear_queue();
    stale_ = true;
  }

  // Refreshes up to refresh_per_step queries' worth of the cells near the vehicle, round robin.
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
      const std::uint8_t before = static_cast<std::uint8_t>(cls_[s] & kClassMask);
      cls_[s] = static_cast<std::uint8_t>(best | (best_level << 2));
      // A cell freed that shortens a route (shortcut()): a new wavefront. A cell blocked matters only
      // where it cuts the route ahead (choose_target()) or the wavefront still to come.
      if (before == kBlockedClass && best != kBlockedClass &&
          (shortcut(front_, kx, ky) || (building_ && shortcut(back_, kx, ky))))
        stale_ = true;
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

  // Whether the freed cell (kx, ky) shortens a route of field f: a neighbour dearer than a way
  // through the cell, or a diagonal the cell no longer blocks between two of its side
  // neighbours (free costs; the unknown extra is no reason for a new wavefront). Cost: O(1),
  // 8 neighbours and 4 diagonals.
  [[nodiscard]] bool shortcut(std::uint8_t f, std::int32_t kx, std::int32_t ky) const {
    const std::uint16_t* d = dist_[f];
    std::uint32_t via = kInfinite;  // the cheapest way into the cell
    std::uint32_t cost[3][3];
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const std::int32_t nx = kx + dx, ny = ky + dy;
        cost[dy + 1][dx + 1] = kInfinite;
        if ((dx == 0 && dy == 0) || !open(nx, ny)) continue;
        const bool diagonal = dx != 0 && dy != 0;
        if (diagonal && (!open(kx + dx, ky) || !open(kx, ky + dy))) continue;
        const std::uint32_t step_cost = diagonal ? kDiagonal : kStraight;
        cost[dy + 1][dx + 1] = step_cost;
        const std::uint16_t nd = d[slot(nx, ny)];
        if (nd != kInfinite && nd + step_cost < via) via = nd + step_cost;
      }
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (cost[dy + 1][dx + 1] == kInfinite || via == kInfinite) continue;
        if (d[slot(kx + dx, ky + dy)] > via + cost[dy + 1][dx + 1]) return true;
      }
    // The diagonals between the cell's side neighbours it stood beside.
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2) {
        const std::int32_t ax = kx + sx, ay = ky, bx = kx, by = ky + sy;
        if (!open(ax, ay) || !open(bx, by) || !open(kx + sx, ky + sy)) continue;
        const std::uint16_t da = d[slot(ax, ay)], db = d[slot(bx, by)];
        if (da != kInfinite && db > da + kDiagonal) return true;
        if (db != kInfinite && da > db + kDiagonal) return true;
      }
    return false;
  }

  // Octile cost between two keys, saturated at kMaxCost.
  static std::uint16_t octile(std::int32_t ax, std::int32_t ay, std::int32_t bx, std::int32_t by) {
    // Keys differ by at most 2e9 (key() clamps to +-1e9): 32 bits unsigned, the sum 64.
    const std::uint32_t dx = ax > bx ? static_cast<std::uint32_t>(ax) - static_cast<std::uint32_t>(bx)
                                     : static_cast<std::uint32_t>(bx) - static_cast<std::uint32_t>(ax);
    const std::uint32_t dy = ay > by ? static_cast<std::uint32_t>(ay) - static_cast<std::uint32_t>(by)
                                     : static_cast<std::uint32_t>(by) - static_cast<std::uint32_t>(ay);
    const std::uint64_t lo = dx < dy ? dx : dy, hi = dx < dy ? dy : dx;
    const std::uint64_t c = kStraight * hi + (kDiagonal - kStraight) * lo;
    return static_cast<std::uint16_t>(c > kMaxCost ? kMaxCost : c);
  }

  void start_wavefront(const Vec3& p) {
    aim_kx_ = key(p.x());
    aim_ky_ = key(p.y());
    back_ = published_ ? static_cast<std::uint8_t>(1u - front_) : front_;
    building_ = true;  // before seeding: the queue orders by the building field
    std::uint16_t* d = dist_[back_];
    for (std::size_t i = 0; i < kCells; ++i) d[i] = kInfinite;
    clear_queue();
    seeding_ = true;
    if (inside(goal_kx_, goal_ky_)) {
      const std::size_t s = slot(goal_kx_, goal_ky_);
      d[s] = 0;
      push(s);
    } else {  // every border cell, seeded with its octile distance to the goal's cell
      const auto last_x = static_cast<std::int32_t>(NX - 1), last_y = static_cast<std::int32_t>(NY - 1);
      for (std::int32_t i = 0; i < static_cast<std::int32_t>(NX); ++i) {
        seed(ox_ + i, oy_);
        seed(ox_ + i, oy_ + last_y);
      }
      for (std::int32_t j = 1; j < last_y; ++j) {
        seed(ox_, oy_ + j);
        seed(ox_ + last_x, oy_ + j);
      }
    }
    seeding_ = false;
    building_ = true;
    stale_ = false;
    ++wavefronts_;
  }

  void seed(std::int32_t kx, std::int32_t ky) {
    if (cls(kx, ky) == kBlockedClass) return;
    const std::size_t s = slot(kx, ky);
    dist_[back_][s] = octile(kx, ky, goal_kx_, goal_ky_);
    push(s);
  }

  // Up to expansions_per_step wavefront expansions into the building buffer, or, once that was
  // published, up to published_expansions_per_step on into the published one until the window
  // is covered.
  void expand(const Vec3& p, GuidanceStep& out) {
    const bool in_front = published_ && !building_;
    if (!building_ && (front_complete_ || !published_)) return;
    if (in_front && queued_ == 0) {
      front_complete_ = true;
      return;
    }
    std::uint16_t* d = dist_[building_ ? back_ : front_];
    const std::int32_t vx = key(p.x()), vy = key(p.y());
    std::size_t n = 0;
    const std::size_t budget = in_front ? kPublishedBudget : Capacity::expansions_per_step;
    while (n < budget && queued_ > 0) {
      const std::size_t s = pop();
      ++n;
      std::int32_t kx = 0, ky = 0;
      key_of(s, kx, ky);
      const std::uint16_t base = d[s];
      // The 3 x 3 block's classes once (blocked or outside: kBlockedClass).
      std::uint8_t c3[3][3];
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          c3[dy + 1][dx + 1] = inside(kx + dx, ky + dy) ? cls(kx + dx, ky + dy) : kBlockedClass;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const std::uint8_t k = c3[dy + 1][dx + 1];
          if ((dx == 0 && dy == 0) || k == kBlockedClass) continue;
          const bool diagonal = dx != 0 && dy != 0;
          if (diagonal && (c3[1][dx + 1] == kBlockedClass || c3[dy + 1][1] == kBlockedClass)) continue;
          const std::int32_t nx = kx + dx, ny = ky + dy;
          const std::size_t t = slot(nx, ny);
          const std::uint32_t step_cost =
              (diagonal ? kDiagonal : kStraight) + (k == kUnknownClass ? kUnknownExtra : 0u);
          const std::uint32_t c = base + step_cost;
          const auto nc = static_cast<std::uint16_t>(c > kMaxCost ? kMaxCost : c);
          if (nc < d[t]) {
            d[t] = nc;
            if (prio_[t] != kNotQueued) unlink(t);
            link(t, static_cast<std::uint32_t>(nc) + octile(nx, ny, aim_kx_, aim_ky_));
          }
        }
      }
      // Published once the vehicle's cell or a neighbour of it is settled.
      if (building_ && kx - vx <= 1 && vx - kx <= 1 && ky - vy <= 1 && vy - ky <= 1) publish();
    }
    if (building_ && queued_ == 0) publish();
    if (!building_ && published_ && queued_ == 0) front_complete_ = true;
    out.expansions = static_cast<std::uint16_t>(n);
  }

  void publish() {
    front_ = back_;
    published_ = true;
    published_id_ = wavefronts_;
    building_ = false;
    front_complete_ = queued_ == 0;
  }

  // The sub-goal on the published route (the goal while it is unusable here).
  void choose_target(const Vec3& p, GuidanceStep& out) {
    std::uint16_t* d = dist_[front_];
    const std::int32_t vx = key(p.x()), vy = key(p.y());
    if (!inside(vx, vy)) return;
    std::int32_t cx = vx, cy = vy;
    if (open(vx, vy)) repair(d, vx, vy);
    std::uint16_t cd = open(vx, vy) ? d[slot(vx, vy)] : kInfinite;
    if (cd == kInfinite) {  // the vehicle's own cell is blocked or unreached: its best neighbour
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::int32_t nx = vx + dx, ny = vy + dy;
          if ((dx == 0 && dy == 0) || !open(nx, ny)) continue;
          const std::uint16_t nd = d[slot(nx, ny)];
          if (nd < cd) cd = nd, cx = nx, cy = ny;
        }
      if (cd == kInfinite) return;
    }
    const float route_left = static_cast<float>(cd) * (cfg_.cell / static_cast<float>(kStraight));
    std::int32_t sx = cx, sy = cy;  // the sub-goal's cell
    bool have = cx != vx || cy != vy;
    bool in_sight = true;  // every cell so far is in straight sight of the vehicle's cell
    bool broken = false;   // a step of the descent is dearer than its cells' costs say
    for (std::size_t k = 0; k < cfg_.lookahead && cd > 0; ++k) {
      std::int32_t bx = cx, by = cy;
      std::uint16_t bd = cd;
      std::uint32_t bstep = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::int32_t nx = cx + dx, ny = cy + dy;
          if ((dx == 0 && dy == 0) || !open(nx, ny)) continue;
          const bool diagonal = dx != 0 && dy != 0;
          if (diagonal && (!open(cx + dx, cy) || !open(cx, cy + dy))) continue;
          const std::uint16_t nd = d[slot(nx, ny)];
          if (nd < bd) bd = nd, bx = nx, by = ny, bstep = diagonal ? kDiagonal : kStraight;
        }
      if (bd >= cd) {  // a local minimum: a seed, or the route through here was cut
        broken = !is_seed(cx, cy, cd);
        break;
      }
      // A cell's cost came from a neighbour at its cost less the step (free cost; a cell that
      // turned unknown since costs 1 more and is no reason for a new wavefront): a blocked cell
      // on the route leaves a dearer step only.
      if (static_cast<std::uint32_t>(bd) + bstep > cd) broken = true;
      cx = bx, cy = by, cd = bd;
      if (in_sight && !line_clear(vx, vy, cx, cy)) in_sight = false;
      if (in_sight) {
        sx = cx, sy = cy;
        have = true;
      }
    }
    // The published route is cut ahead of the vehicle by a cell blocked since it was built: a
    // new wavefront (a cell blocked off the route changes no cost on the way the vehicle goes).
    if (broken && !building_) stale_ = true;
    out.route_left = route_left;
    out.route_id = published_id_;
    if (sx == goal_kx_ && sy == goal_ky_) {
      out.target = goal_;
      out.guided = true;
      return;
    }
    if (!have) return;  // the vehicle's cell is the route's lowest here: the goal's way
    out.target = centre(sx, sy, (cls_[slot(sx, sy)] >> 2) & 3u);
    out.guided = true;
  }

  // The route cut at the vehicle's own cell (a local minimum that is no seed: a cell of the
  // way on was blocked since the route was built) until a new wavefront publishes: the cell
  // takes the cost of its way out, its least neighbour's cost plus the step (the LRTA* update),
  // so the descent leaves it toward that neighbour and the vehicle, back here, is led on
  // instead of to the same cell again (no flip-flop between the goal and the cut route).
  // Cost: O(1), 8 neighbours.
  void repair(std::uint16_t* d, std::int32_t vx, std::int32_t vy) {
    const std::size_t v = slot(vx, vy);
    if (d[v] == kInfinite || d[v] == 0 || is_seed(vx, vy, d[v])) return;
    std::uint32_t best = kInfinite;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const std::int32_t nx = vx + dx, ny = vy + dy;
        if ((dx == 0 && dy == 0) || !open(nx, ny)) continue;
        const bool diagonal = dx != 0 && dy != 0;
        if (diagonal && (!open(vx + dx, vy) || !open(vx, vy + dy))) continue;
        const std::uint16_t nd = d[slot(nx, ny)];
        if (nd == kInfinite) continue;
        const std::uint32_t c = static_cast<std::uint32_t>(nd) + (diagonal ? kDiagonal : kStraight) +
                                (cls(vx, vy) == kUnknownClass ? kUnknownExtra : 0u);
        if (c < best) best = c;
      }
    // No neighbour on the route: the vehicle's cell keeps its cost (the goal's way).
    if (best == kInfinite || best <= d[v]) return;
    d[v] = static_cast<std::uint16_t>(best > kMaxCost ? kMaxCost : best);
    if (!building_) stale_ = true;  // the route is cut here: a new wavefront
  }

  // The cell is one the wavefront started from at cost c: the goal's, or a border cell with
  // its octile distance to the goal when the goal lies outside the window.
  [[nodiscard]] bool is_seed(std::int32_t kx, std::int32_t ky, std::uint16_t c) const {
    if (inside(goal_kx_, goal_ky_)) return kx == goal_kx_ && ky == goal_ky_ && c == 0;
    const bool border = kx == ox_ || ky == oy_ || kx == ox_ + static_cast<std::int32_t>(NX) - 1 ||
                        ky == oy_ + static_cast<std::int32_t>(NY) - 1;
    return border && c == octile(kx, ky, goal_kx_, goal_ky_);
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

  // --- Bucket queue of slots, ordered by cost + octile distance to the vehicle's cell when
  // the wavefront started (A* toward it: the vehicle's cell is settled early; a fixed,
  // consistent heuristic, so every settled cell's cost is exact and the wavefront, run on,
  // settles the whole window). With a consistent heuristic the popped priorities never
  // decrease and a relaxed cell's priority is at most 29 above the popped one; the seeds span
  // at most twice the window's octile diameter. So every queued priority lies within
  // kBuckets of the least one, and a ring of kBuckets doubly linked lists (one per priority,
  // last in first out, which favours the deepest cell among equals) replaces a heap: push,
  // decrease and unlink are O(1), pop is O(kBuckets / 64) word tests at most (a bit per
  // non-empty bucket). Priorities are clamped into the ring's span, so a saturated cost can
  // only reorder, never index out of it.
  [[nodiscard]] const std::uint16_t* queue_field() const { return dist_[building_ ? back_ : front_]; }
  [[nodiscard]] std::uint32_t priority(std::size_t s, const std::uint16_t* d) const {
    std::int32_t kx = 0, ky = 0;
    key_of(s, kx, ky);
    return static_cast<std::uint32_t>(d[s]) + octile(kx, ky, aim_kx_, aim_ky_);
  }
  void link(std::size_t s, std::uint32_t f) {
    if (queued_ == 0) {
      queue_min_ = f;
    } else if (f < queue_min_) {
      if (seeding_) {
        queue_min_ = f;  // the seeds' span fits the ring (kBuckets)
      } else {
        f = queue_min_;  // only a saturated cost is below the popped priority
      }
    }
    if (f > queue_min_ + (kBuckets - 1u)) f = queue_min_ + (kBuckets - 1u);
    const auto b = static_cast<std::size_t>(f & (kBuckets - 1u));
    prio_[s] = static_cast<std::uint16_t>(f);
    const std::uint16_t head = bucket_[b];
    next_[s] = head;
    prev_[s] = kNone;
    if (head != kNone) prev_[head] = static_cast<std::uint16_t>(s);
    bucket_[b] = static_cast<std::uint16_t>(s);
    nonempty_[b >> 6] |= std::uint64_t{1} << (b & 63u);
    ++queued_;
  }
  void unlink(std::size_t s) {
    const auto b = static_cast<std::size_t>(prio_[s] & (kBuckets - 1u));
    const std::uint16_t p = prev_[s], n = next_[s];
    if (p == kNone) {
      bucket_[b] = n;
      if (n == kNone) nonempty_[b >> 6] &= ~(std::uint64_t{1} << (b & 63u));
    } else {
      next_[p] = n;
    }
    if (n != kNone) prev_[n] = p;
    prio_[s] = kNotQueued;
    --queued_;
  }
  void push(std::size_t s) { link(s, priority(s, queue_field())); }
  std::size_t pop() {
    const auto b0 = static_cast<std::size_t>(queue_min_ & (kBuckets - 1u));
    std::size_t w = b0 >> 6;
    std::uint64_t bits = nonempty_[w] & (~std::uint64_t{0} << (b0 & 63u));
    for (std::size_t i = 0; bits == 0 && i < kBucketWords; ++i) {
      w = (w + 1u) & (kBucketWords - 1u);
      bits = nonempty_[w];
    }
    const std::size_t b = (w << 6) | static_cast<std::size_t>(__builtin_ctzll(bits));
    queue_min_ += static_cast<std::uint32_t>((b - b0) & (kBuckets - 1u));
    const std::uint16_t top = bucket_[b];
    unlink(top);
    return top;
  }
  // Empties the queue: O(queued cells + kBuckets / 64), every queued cell found through its
  // bucket.
  void clear_queue() {
    for (std::size_t w = 0; w < kBucketWords; ++w) {
      std::uint64_t bits = nonempty_[w];
      while (bits != 0) {
        const std::size_t b = (w << 6) | static_cast<std::size_t>(__builtin_ctzll(bits));
        bits &= bits - 1u;
        for (std::uint16_t s = bucket_[b]; s != kNone; s = next_[s]) prio_[s] = kNotQueued;
        bucket_[b] = kNone;
      }
      nonempty_[w] = 0;
    }
    queued_ = 0;
    queue_min_ = 0;
  }
  // The queue as construction leaves it (every cell unqueued, every bucket empty). O(cells).
  void reset_queue() {
    for (std::size_t i = 0; i < kCells; ++i) prio_[i] = kNotQueued;
    for (std::size_t b = 0; b < kBuckets; ++b) bucket_[b] = kNone;
    for (std::size_t w = 0; w < kBucketWords; ++w) nonempty_[w] = 0;
    queued_ = 0;
    queue_min_ = 0;
  }

  RouteGuidanceConfig cfg_{};
  float inv_cell_ = 2.0f;
  Vec3 goal_ = Vec3::Zero();
  std::int32_t goal_kx_ = 0, goal_ky_ = 0;
  std::int32_t aim_kx_ = 0, aim_ky_ = 0;  // the vehicle's cell when the wavefront started
  std::int32_t ox_ = 0, oy_ = 0;          // key of the window's lowest cell
  std::int32_t cursor_ = 0;               // the refresh's round robin
  bool have_window_ = false;
  bool have_goal_ = false;
  bool published_ = false;       // dist_[front_] is a route in use
  bool building_ = false;        // a wavefront runs into dist_[back_]
  bool stale_ = false;           // a cell's blockedness changed since the building one started
  bool front_complete_ = false;  // the published wavefront covered the window
  std::uint8_t front_ = 0, back_ = 0;
  std::size_t queued_ = 0;       // cells in the queue
  std::uint32_t queue_min_ = 0;  // no queued priority is below this
  bool seeding_ = false;         // start_wavefront() is seeding the border
  std::uint32_t wavefronts_ = 0;
  std::uint32_t published_id_ = 0;
  std::uint8_t cls_[kCells] = {};  // class (bits 0-1) and the level it is passable at (bits 2-3)
  std::uint16_t dist_[2][kCells] = {};
  std::uint16_t prio_[kCells] = {};            // a queued cell's priority (cost + heuristic), kNotQueued
  std::uint16_t next_[kCells] = {};            // its bucket's list, toward the tail
  std::uint16_t prev_[kCells] = {};            // and toward the head (kNone at the head)
  std::uint16_t bucket_[kBuckets] = {};        // each priority's list head (kNone: empty)
  std::uint64_t nonempty_[kBucketWords] = {};  // a bit per non-empty bucket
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
