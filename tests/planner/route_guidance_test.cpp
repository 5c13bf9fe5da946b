// RouteGuidance (route_guidance.hpp) against an independent reference: the route costs are
// compared with a Bellman-Ford relaxation of the same 8-connected grid (no heap, no early
// stop), and sub-goals are followed cell line by cell line on hand-drawn grids.
#include "cella/route_guidance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "grid_map.hpp"

namespace {

using cella::GuidanceError;
using cella::Occupancy;
using cella::RouteGuidance;
using cella::RouteGuidanceCapacity;
using cella::RouteGuidanceConfig;
using cella::Vec3;

// A hand-drawn 2-D grid of 1 m cells: '#' occupied, '.' free, '?' unknown; outside the drawing
// is occupied (a known border). around(p, r) answers the cell holding p (r is 0 here).
struct HandGrid {
  std::vector<std::string> rows;  // rows[y][x]
  [[nodiscard]] int width() const { return static_cast<int>(rows[0].size()); }
  [[nodiscard]] int height() const { return static_cast<int>(rows.size()); }
  [[nodiscard]] char cell(int x, int y) const {
    if (x < 0 || y < 0 || x >= width() || y >= height()) return '#';
    return rows[static_cast<std::size_t>(y)][static_cast<std::size_t>(x)];
  }
  void set(int x, int y, char c) { rows[static_cast<std::size_t>(y)][static_cast<std::size_t>(x)] = c; }
  [[nodiscard]] Occupancy at(const Vec3& p) const {
    const char c = cell(static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y())));
    return c == '#' ? Occupancy::Occupied : (c == '?' ? Occupancy::Unknown : Occupancy::Free);
  }
  [[nodiscard]] Occupancy around(const Vec3& p, float) const { return at(p); }
  [[nodiscard]] Occupancy along(const Vec3& a, const Vec3&, float) const { return at(a); }
  [[nodiscard]] float resolution() const { return 1.0f; }
  [[nodiscard]] bool in_window(const Vec3& p) const {
    return p.x() >= 0.0f && p.y() >= 0.0f && p.x() < static_cast<float>(width()) &&
           p.y() < static_cast<float>(height());
  }
};

// A map whose outside is occupied (a known border), so a route cannot leave the drawing.
template <class Map>
struct Bordered {
  const Map& map;
  [[nodiscard]] Occupancy around(const Vec3& p, float r) const {
    return map.in_window(p) ? map.around(p, r) : Occupancy::Occupied;
  }
  [[nodiscard]] Occupancy at(const Vec3& p) const {
    return map.in_window(p) ? map.at(p) : Occupancy::Occupied;
  }
  [[nodiscard]] Occupancy along(const Vec3& a, const Vec3& b, float r) const { return map.along(a, b, r); }
  [[nodiscard]] float resolution() const { return map.resolution(); }
  [[nodiscard]] bool in_window(const Vec3& p) const { return map.in_window(p); }
};

HandGrid blank(int w, int h) {
  HandGrid g;
  g.rows.assign(static_cast<std::size_t>(h), std::string(static_cast<std::size_t>(w), '.'));
  return g;
}

Vec3 at_cell(int x, int y) {
  return Vec3(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f, 0.0f);
}

constexpr int kInf = 1 << 30;

// Bellman-Ford over the window [x0, x0 + w) x [y0, y0 + h): 10 straight, 14 diagonal (an unknown
// cell as a free one), no blocked cell, no corner cutting. Seeds: the goal's cell when it is inside,
// else every unblocked border cell with its octile distance (10/14) to the goal's cell.
std::vector<int> reference(const HandGrid& g, int x0, int y0, int w, int h, int gx, int gy) {
  std::vector<int> d(static_cast<std::size_t>(w * h), kInf);
  auto idx = [&](int x, int y) { return static_cast<std::size_t>((y - y0) * w + (x - x0)); };
  auto in = [&](int x, int y) { return x >= x0 && y >= y0 && x < x0 + w && y < y0 + h; };
  auto open = [&](int x, int y) { return in(x, y) && g.cell(x, y) != '#'; };
  if (in(gx, gy)) {
    d[idx(gx, gy)] = 0;
  } else {
    for (int y = y0; y < y0 + h; ++y)
      for (int x = x0; x < x0 + w; ++x) {
        const bool border = x == x0 || y == y0 || x == x0 + w - 1 || y == y0 + h - 1;
        if (!border || !open(x, y)) continue;
        const int dx = std::abs(x - gx), dy = std::abs(y - gy);
        d[idx(x, y)] = 10 * std::max(dx, dy) + 4 * std::min(dx, dy);
      }
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (int y = y0; y < y0 + h; ++y)
      for (int x = x0; x < x0 + w; ++x) {
        if (d[idx(x, y)] == kInf) continue;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            if ((dx == 0 && dy == 0) || !open(x + dx, y + dy)) continue;
            const bool diag = dx != 0 && dy != 0;
            if (diag && (!open(x + dx, y) || !open(x, y + dy))) continue;
            const int c = d[idx(x, y)] + (diag ? 14 : 10);
            if (c < d[idx(x + dx, y + dy)]) {
              d[idx(x + dx, y + dy)] = c;
              changed = true;
            }
          }
      }
  }
  return d;
}

struct Small : RouteGuidanceCapacity {
  static constexpr std::size_t cells_x = 64, cells_y = 64;
  static constexpr std::size_t expansions_per_step = 65535;
  static constexpr std::size_t refresh_per_step = 8192;
};
struct SmallBudget : Small {
  static constexpr std::size_t expansions_per_step = 7;
};
struct Tiny : Small {
  static constexpr std::size_t cells_x = 16, cells_y = 16;
};
struct TinySlow : Tiny {  // a repair takes several periods
  static constexpr std::size_t expansions_per_step = 3;
};
struct FewQueries : Small {  // the refresh takes several periods round the vehicle
  static constexpr std::size_t refresh_per_step = 16;
};

RouteGuidanceConfig unit_config() {
  RouteGuidanceConfig c;
  c.cell = 1.0f;
  c.vehicle_radius = 0.0f;
  c.refresh_radius = 200.0f;
  c.lookahead = 8;
  return c;
}

// Steps until the vehicle's cell is settled (at most `limit` steps); returns the steps taken.
template <class G, class Map>
int run_to_completion(G& g, const Map& map, const Vec3& p, int limit = 100000) {
  for (int i = 1; i <= limit; ++i) {
    (void)g.step(map, p);
    if (g.settled()) return i;
  }
  return -1;
}

// g configured with unit_config() and its route from `start` to `goal` over `map` complete.
template <class G, class Map>
void route_over(G& g, const Map& map, const Vec3& start, const Vec3& goal) {
  ASSERT_EQ(g.configure(unit_config()), GuidanceError::None);
  ASSERT_EQ(g.set_goal(goal), GuidanceError::None);
  ASSERT_GT(run_to_completion(g, map, start), 0);
}

// The window's extent, found through in_grid().
template <class G>
void window_of(const G& g, int& x0, int& y0, int& w, int& h) {
  x0 = 1 << 20, y0 = 1 << 20;
  int x1 = -(1 << 20), y1 = -(1 << 20);
  for (int y = -200; y < 200; ++y)
    for (int x = -200; x < 200; ++x)
      if (g.in_grid(at_cell(x, y))) {
        x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y);
      }
  w = x1 - x0 + 1, h = y1 - y0 + 1;
}

// The route from `start` (the search's own descent: the move of least cost plus the
// neighbour's cost) has the reference's cost at every cell, down to the goal's cell or a seeded
// border cell: the vehicle's cell's cost is exact and its route is a shortest one. D* Lite
// settles only what that needs, so cells off the route may still be unreached or stale.
template <class G>
void expect_matches_reference(const G& g, const HandGrid& map, const Vec3& start, int gx, int gy) {
  int x0, y0, w, h;
  window_of(g, x0, y0, w, h);
  ASSERT_EQ(w, static_cast<int>(G::kCellsX));
  const std::vector<int> ref = reference(map, x0, y0, w, h, gx, gy);
  auto ref_at = [&](int x, int y) { return ref[static_cast<std::size_t>((y - y0) * w + (x - x0))]; };
  auto in = [&](int x, int y) { return x >= x0 && y >= y0 && x < x0 + w && y < y0 + h; };
  auto open = [&](int x, int y) { return in(x, y) && (map.cell(x, y) != '#' || (x == gx && y == gy)); };
  int x = static_cast<int>(std::floor(start.x())), y = static_cast<int>(std::floor(start.y()));
  for (int k = 0; k < w * h; ++k) {
    const std::uint32_t c = g.route_cost(at_cell(x, y));
    ASSERT_NE(c, G::kInfinite) << x << "," << y;
    ASSERT_EQ(static_cast<int>(c), ref_at(x, y)) << x << "," << y << " after " << k << " cells";
    if (x == gx && y == gy) return;
    const bool border = x == x0 || y == y0 || x == x0 + w - 1 || y == y0 + h - 1;
    const int ox = std::abs(x - gx), oy = std::abs(y - gy);
    if (!in(gx, gy) && border && ref_at(x, y) == 10 * std::max(ox, oy) + 4 * std::min(ox, oy)) return;
    int best = kInf, bx = x, by = y;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !open(x + dx, y + dy)) continue;
        const bool diag = dx != 0 && dy != 0;
        if (diag && (!open(x + dx, y) || !open(x, y + dy))) continue;
        const std::uint32_t n = g.route_cost(at_cell(x + dx, y + dy));
        if (n == G::kInfinite) continue;
        const int v = static_cast<int>(n) + (diag ? 14 : 10);
        if (v < best) best = v, bx = x + dx, by = y + dy;
      }
    ASSERT_EQ(best, static_cast<int>(c)) << "the route's step from " << x << "," << y;
    x = bx, y = by;
  }
  FAIL() << "the route does not end";
}

// Follows the sub-goals (the vehicle jumps to each target) until it is within one cell of the
// goal; returns the length walked (-1 if it never gets there or crosses a blocked cell).
template <class G>
float follow(G& g, const HandGrid& map, Vec3 p, const Vec3& goal, int max_steps = 200) {
  float walked = 0.0f;
  for (int i = 0; i < max_steps; ++i) {
    if ((p - goal).norm() < 1.0f) return walked;
    const cella::GuidanceStep s = g.step(map, p);
    if (!s.guided) continue;
    // Every cell on the way (sampled finely) is open.
    for (int k = 1; k <= 50; ++k) {
      const Vec3 q = p + (s.target - p) * (static_cast<float>(k) / 50.0f);
      if (map.at(q) == Occupancy::Occupied) return -1.0f;
    }
    walked += (s.target - p).norm();
    p = s.target;
  }
  return -1.0f;
}

// A wall from y = 0 to 23 at x = 16: the route goes over its top end.
HandGrid wall_map() {
  HandGrid g = blank(32, 32);
  for (int y = 0; y < 24; ++y) g.set(16, y, '#');
  return g;
}

TEST(RouteGuidance, RouteAroundAWallMatchesReference) {
  static RouteGuidance<Small> g;
  ASSERT_EQ(g.configure(unit_config()), GuidanceError::None);
  const HandGrid map = wall_map();
  const Vec3 start = at_cell(4, 12), goal = at_cell(28, 12);
  ASSERT_EQ(g.set_goal(goal), GuidanceError::None);
  ASSERT_GT(run_to_completion(g, map, start), 0);
  expect_matches_reference(g, map, start, 28, 12);
  // The first sub-goal leads toward the wall's open end (above y = 23), not into the wall.
  const cella::GuidanceStep s = g.step(map, start);
  EXPECT_TRUE(s.guided);
  EXPECT_GT(s.target.y(), start.y());
  // Following sub-goals arrives, never through the wall, no longer than the route itself
  // (straight lines between the route's cells are no longer than the route).
  const float walked = follow(g, map, start, goal);
  ASSERT_GT(walked, 0.0f);
  const std::vector<int> ref = reference(map, -28, -20, 64, 64, 28, 12);
  const float route = static_cast<float>(ref[static_cast<std::size_t>((12 + 20) * 64 + (4 + 28))]) / 10.0f;
  EXPECT_LE(walked, route + 1.0f);
  EXPECT_GT(walked, 33.0f);  // over y = 24 and back down: two legs of about 17 cells
}

using GapGrid = cella::test::GridMap<64, 64, 8>;

// Over `grid` (0.1 m voxels, 6.4 m square, a wall at x = 2.95..3.25 m with a gap between y_lo
// and y_hi), guidance of 0.3 m cells for an inflated radius of 0.3 m routes from (1, 0.8) to
// (5.5, 0.8): the wall below the gap is blocked, the cell at (3.1, y_open) open, and following
// the sub-goals crosses x = 3.1 m inside the gap, every point on the way at least
// `min_clearance` from the wall, and arrives.
void route_through_gap(const GapGrid& grid, float y_lo, float y_hi, float y_open, float min_clearance) {
  const Bordered<GapGrid> map{grid};
  auto g = std::make_unique<RouteGuidance<Small>>();
  RouteGuidanceConfig c = unit_config();
  c.cell = 0.3f;
  c.vehicle_radius = 0.3f;
  ASSERT_EQ(g->configure(c), GuidanceError::None);
  const Vec3 start(1.0f, 0.8f, 0.0f), goal(5.5f, 0.8f, 0.0f);
  ASSERT_EQ(g->set_goal(goal), GuidanceError::None);
  ASSERT_GT(run_to_completion(*g, map, start), 0);
  EXPECT_TRUE(g->blocked(Vec3(3.1f, 1.0f, 0.0f)));
  EXPECT_FALSE(g->blocked(Vec3(3.1f, y_open, 0.0f)));
  ASSERT_NE(g->route_cost(start), (RouteGuidance<Small>::kInfinite));
  Vec3 p = start;
  bool crossed = false;
  for (int i = 0; i < 100 && (p - goal).norm() > 0.5f; ++i) {
    const cella::GuidanceStep s = g->step(map, p);
    ASSERT_TRUE(s.guided);
    for (int k = 1; k <= 40; ++k) {
      const Vec3 q = p + (s.target - p) * (static_cast<float>(k) / 40.0f);
      EXPECT_GE(grid.clearance(q, 1.0f), min_clearance) << q.transpose();
      if (!crossed && q.x() >= 3.1f) {
        crossed = true;
        EXPECT_GT(q.y(), y_lo);
        EXPECT_LT(q.y(), y_hi);
      }
    }
    p = s.target;
  }
  EXPECT_TRUE(crossed);
  EXPECT_LT((p - goal).norm(), 0.5f);
}

TEST(RouteGuidance, TakesAGapTwiceTheInflatedBodyWide) {
  // A gap of 4 * 0.3 m between y = 2.4 and 3.6; its middle cell is open.
  static GapGrid grid(Vec3(0.0f, 0.0f, -0.4f), 0.1f);
  grid.add_box(Vec3(2.95f, 0.0f, -1.0f), Vec3(3.25f, 2.4f, 1.0f));
  grid.add_box(Vec3(2.95f, 3.6f, -1.0f), Vec3(3.25f, 6.4f, 1.0f));
  grid.fill_known();
  route_through_gap(grid, 2.4f, 3.6f, 3.0f, 0.1f);
}

TEST(RouteGuidance, TakesAGapTheBodyFitsThroughBetweenCellCentres) {
  // A gap of 9 voxels (voxel centres y 2.18 and 3.08 are the last occupied ones): the body fits
  // (no voxel centre within 0.3 m plus half a voxel diagonal) with its centre in y (2.567,
  // 2.693), which holds no cell centre (2.55, 2.85) but a quadrant's (2.625).
  static GapGrid grid(Vec3(0.0f, 0.03f, -0.4f), 0.1f);
  grid.add_box(Vec3(2.95f, 0.0f, -1.0f), Vec3(3.25f, 2.2f, 1.0f));
  grid.add_box(Vec3(2.95f, 3.05f, -1.0f), Vec3(3.25f, 6.4f, 1.0f));
  grid.fill_known();
  const Bordered<GapGrid> map{grid};
  ASSERT_EQ(map.around(Vec3(3.15f, 2.55f, 0.0f), 0.3f), Occupancy::Occupied);  // no centre fits
  ASSERT_EQ(map.around(Vec3(3.15f, 2.85f, 0.0f), 0.3f), Occupancy::Occupied);
  ASSERT_EQ(map.around(Vec3(3.15f, 2.625f, 0.0f), 0.3f), Occupancy::Free);
  route_through_gap(grid, 2.2f, 3.05f, 2.5f, 0.05f);
}

TEST(RouteGuidance, GoalOutsideTheWindowAimsAtItsBorder) {
  // A 16-cell window over a 64 x 16 map; a wall at x = 10 leaves a gap at its top (y 13..15,
  // inside the window); the goal lies 50 cells east, far outside the window.
  HandGrid map = blank(64, 16);
  for (int y = 0; y < 13; ++y) map.set(10, y, '#');
  static RouteGuidance<Tiny> g;
  const Vec3 start = at_cell(5, 8), goal = at_cell(60, 4);
  ASSERT_NO_FATAL_FAILURE(route_over(g, map, start, goal));
  EXPECT_FALSE(g.in_grid(goal));
  expect_matches_reference(g, map, start, 60, 4);
  const cella::GuidanceStep s = g.step(map, start);
  ASSERT_TRUE(s.guided);
  EXPECT_GT(s.target.y(), 13.0f);  // to the wall's end first
  EXPECT_LT(s.target.x(), 11.0f);
  // Followed on (the window recentres as the vehicle moves), the sub-goals pass the wall's end
  // and head east, never through a blocked cell.
  Vec3 p = start;
  for (int i = 0; i < 40; ++i) {
    const cella::GuidanceStep t = g.step(map, p);
    ASSERT_TRUE(t.guided);
    for (int k = 1; k <= 50; ++k) {
      const Vec3 q = p + (t.target - p) * (static_cast<float>(k) / 50.0f);
      ASSERT_NE(map.at(q), Occupancy::Occupied) << q.transpose();
    }
    p = t.target;
  }
  EXPECT_GT(p.x(), 30.0f);
}

TEST(RouteGuidance, BudgetedExpansionsResumeToTheUnboundedRoute) {
  const HandGrid map = wall_map();
  static RouteGuidance<Small> full;
  static RouteGuidance<SmallBudget> budgeted;
  ASSERT_EQ(full.configure(unit_config()), GuidanceError::None);
  ASSERT_EQ(budgeted.configure(unit_config()), GuidanceError::None);
  const Vec3 start = at_cell(4, 12), goal = at_cell(28, 12);
  ASSERT_EQ(full.set_goal(goal), GuidanceError::None);
  ASSERT_EQ(budgeted.set_goal(goal), GuidanceError::None);
  EXPECT_EQ(run_to_completion(full, map, start), 1);
  const int steps = run_to_completion(budgeted, map, start);
  // The route round the wall's end takes many expansions, 7 per step.
  EXPECT_GE(steps, 10);
  const cella::GuidanceStep a = full.step(map, start);
  const cella::GuidanceStep b = budgeted.step(map, start);
  EXPECT_LE(b.expansions, 7);
  EXPECT_EQ(a.target, b.target);
  for (int y = -28; y < 60; ++y)
    for (int x = -28; x < 60; ++x)
      ASSERT_EQ(full.route_cost(at_cell(x, y)), budgeted.route_cost(at_cell(x, y)));
  expect_matches_reference(budgeted, map, start, 28, 12);
}

TEST(RouteGuidance, MapChangeRepairsTheRoute) {
  HandGrid map = wall_map();
  static RouteGuidance<SmallBudget> g;
  const Vec3 start = at_cell(4, 12), goal = at_cell(28, 12);
  ASSERT_NO_FATAL_FAILURE(route_over(g, map, start, goal));
  const std::uint32_t before = g.searches();
  const std::uint32_t old_cost = g.route_cost(start);
  // The top end closes; a door opens low in the wall.
  for (int y = 24; y < 32; ++y) map.set(16, y, '#');
  map.set(16, 2, '.');
  map.set(16, 3, '.');
  const int steps = run_to_completion(g, map, start);
  ASSERT_GT(steps, 0);
  // run_to_completion may stop at the old route's completion: step on until the repair lands.
  for (int i = 0; i < 5000 && g.route_cost(start) == old_cost; ++i) (void)g.step(map, start);
  // Exact at the vehicle's cell.
  {
    const std::vector<int> ref = reference(map, -28, -20, 64, 64, 28, 12);
    EXPECT_EQ(static_cast<int>(g.route_cost(start)),
              ref[static_cast<std::size_t>((12 + 20) * 64 + (4 + 28))]);
  }
  (void)run_to_completion(g, map, start);
  EXPECT_GT(g.searches(), before);
  EXPECT_NE(g.route_cost(start), old_cost);
  expect_matches_reference(g, map, start, 28, 12);
  const cella::GuidanceStep s = g.step(map, start);
  ASSERT_TRUE(s.guided);
  EXPECT_LT(s.target.y(), start.y());  // down toward the new door
  EXPECT_GT(follow(g, map, start, goal), 0.0f);
}

// The vehicle's own cell closed (it is inside the inflation), and so are the cells north, west
// and south of it: the route starts from the east neighbour, the one cell it can move to. The
// north-west one is nearer the goal, but reaching it cuts between two closed cells.
TEST(RouteGuidance, FromAClosedCellTheRouteStartsWhereTheVehicleCanMove) {
  HandGrid map = blank(32, 32);
  const int closed[][2] = {{10, 10}, {10, 11}, {9, 10}, {10, 9}};
  for (const auto& c : closed) map.set(c[0], c[1], '#');
  static RouteGuidance<Small> g;
  const Vec3 p = at_cell(10, 10);
  ASSERT_NO_FATAL_FAILURE(route_over(g, map, p, at_cell(4, 28)));
  const cella::GuidanceStep s = g.step(map, p);
  ASSERT_TRUE(s.guided);
  int x0, y0, w, h;
  window_of(g, x0, y0, w, h);
  const std::vector<int> ref = reference(map, x0, y0, w, h, 4, 28);
  auto ref_at = [&](int x, int y) { return ref[static_cast<std::size_t>((y - y0) * w + (x - x0))]; };
  ASSERT_LT(ref_at(9, 11), ref_at(11, 10));
  EXPECT_FLOAT_EQ(s.route_left, static_cast<float>(ref_at(11, 10)) / 10.0f);
  EXPECT_GT(s.target.x(), 10.0f);  // east first, round the closed cells
}

TEST(RouteGuidance, CellBlockedOffTheRouteStartsNoSearch) {
  HandGrid map = wall_map();
  static RouteGuidance<Small> g;
  const Vec3 start = at_cell(4, 12), goal = at_cell(28, 12);
  ASSERT_NO_FATAL_FAILURE(route_over(g, map, start, goal));
  const std::uint32_t before = g.searches();
  const std::uint32_t cost = g.route_cost(start);
  const Vec3 target = g.step(map, start).target;
  map.set(4, 2, '#');  // below the vehicle; its route climbs to the wall's top end
  for (int i = 0; i < 20; ++i) (void)g.step(map, start);
  EXPECT_TRUE(g.blocked(at_cell(4, 2)));
  EXPECT_EQ(g.searches(), before);
  EXPECT_EQ(g.route_cost(start), cost);
  EXPECT_EQ(g.step(map, start).target, target);
}

TEST(RouteGuidance, CellBlockedOnTheRouteStartsARepair) {
  HandGrid map = wall_map();
  static RouteGuidance<Small> g;
  const Vec3 start = at_cell(4, 12), goal = at_cell(28, 12);
  ASSERT_NO_FATAL_FAILURE(route_over(g, map, start, goal));
  const std::uint32_t before = g.searches();
  // A bar across the climb from (4, 12) to the wall's top end: the way round is to its west.
  for (int x = 6; x < 16; ++x) map.set(x, 17, '#');
  int i = 0;
  while (i < 20 && g.searches() == before) (void)g.step(map, start), ++i;
  EXPECT_GT(g.searches(), before);
  ASSERT_GT(run_to_completion(g, map, start), 0);
  expect_matches_reference(g, map, start, 28, 12);
  const float walked = follow(g, map, start, goal);
  EXPECT_GT(walked, 0.0f);
}

// A wall three cells thick, x = 15..17, from y = 0 to 23.
HandGrid thick_wall_map() {
  HandGrid g = blank(32, 32);
  for (int y = 0; y < 24; ++y)
    for (int x = 15; x < 18; ++x) g.set(x, y, '#');
  return g;
}

TEST(RouteGuidance, CellFreedStartsARepairOnlyWhereItShortensARoute) {
  HandGrid map = thick_wall_map();
  static RouteGuidance<Small> g;
  const Vec3 start = at_cell(4, 12), goal = at_cell(28, 12);
  ASSERT_NO_FATAL_FAILURE(route_over(g, map, start, goal));
  const std::uint32_t before = g.searches();
  // Inside the wall: a free cell with no open neighbour shortens nothing.
  map.set(16, 5, '.');
  for (int i = 0; i < 20; ++i) (void)g.step(map, start);
  EXPECT_FALSE(g.blocked(at_cell(16, 5)));
  EXPECT_EQ(g.searches(), before);
  expect_matches_reference(g, map, start, 28, 12);
  // A door through the wall's middle shortens the vehicle's route.
  for (int x = 15; x < 18; ++x) map.set(x, 12, '.');
  int i = 0;
  while (i < 20 && g.searches() == before) (void)g.step(map, start), ++i;
  EXPECT_GT(g.searches(), before);
  ASSERT_GT(run_to_completion(g, map, start), 0);
  expect_matches_reference(g, map, start, 28, 12);
  EXPECT_EQ(g.route_cost(start), 24 * 10);  // straight east through the door
}

// The vehicle's cell becomes a dead end of its route (every cell of its way on is blocked at
// once) and the search repairs it at 3 expansions a period: until the vehicle's cell has a
// route again the target is the goal and the vehicle waits (here); then it is led out of the
// cup by its one free neighbour, never back and forth between two cells, and arrives along the
// sub-goals.
TEST(RouteGuidance, ADeadEndAtTheVehicleLeadsOutOnceTheSearchRepairsIt) {
  HandGrid map = wall_map();
  static RouteGuidance<TinySlow> g;
  Vec3 p = at_cell(8, 16);
  const Vec3 goal = at_cell(12, 10);
  ASSERT_NO_FATAL_FAILURE(route_over(g, map, p, goal));
  const cella::GuidanceStep before = g.step(map, p);
  ASSERT_TRUE(before.guided);
  // A cup round (8, 16), open to the west only: the route led south-east.
  for (int x = 7; x <= 9; ++x) map.set(x, 15, '#');
  for (int y = 15; y <= 17; ++y) map.set(9, y, '#');
  map.set(8, 17, '#');
  int waited = 0, guided = 0, flips = 0;
  int previous_x = -1, previous_y = -1;
  int steps = 0;
  for (; steps < 200 && (p - goal).norm() >= 1.0f; ++steps) {
    const cella::GuidanceStep s = g.step(map, p);
    if (!s.guided) {
      EXPECT_EQ(guided, 0) << "the route is lost again at step " << steps;
      ++waited;
      continue;
    }
    if (guided++ == 0) {
      EXPECT_LT(s.target.x(), 8.0f);  // west, out by the cup's one opening
      EXPECT_NEAR(s.target.y(), 16.5f, 1.0f);
      EXPECT_NE(s.route_id, before.route_id);  // the cost left rose: a new route
    }
    ASSERT_NE(map.at(s.target), Occupancy::Occupied);
    const int x = static_cast<int>(std::floor(s.target.x())), y = static_cast<int>(std::floor(s.target.y()));
    if (x == previous_x && y == previous_y) ++flips;  // back to the cell it just left
    previous_x = static_cast<int>(std::floor(p.x()));
    previous_y = static_cast<int>(std::floor(p.y()));
    p = s.target;
  }
  EXPECT_LT(waited, 40);  // the repair's periods at 3 expansions each
  EXPECT_LT((p - goal).norm(), 1.0f) << "after " << steps << " steps";
  EXPECT_EQ(flips, 0);
}

// configure() forgets everything a run leaves: the same mission again gives the same periods
// (a benchmark runs its problems one after another on one object).
TEST(RouteGuidance, AReconfiguredObjectRepeatsTheSameMission) {
  const HandGrid map = wall_map();
  static RouteGuidance<FewQueries> g;
  RouteGuidanceConfig c = unit_config();
  c.refresh_radius = 6.0f;
  const Vec3 start = at_cell(13, 12), goal = at_cell(28, 12);  // the wall is seen over periods
  std::vector<Vec3> first;
  for (int run = 0; run < 2; ++run) {
    ASSERT_EQ(g.configure(c), GuidanceError::None);
    ASSERT_EQ(g.set_goal(goal), GuidanceError::None);
    Vec3 p = start;
    for (int i = 0; i < 13; ++i) {  // the refresh stops part way round the vehicle
      const cella::GuidanceStep s = g.step(map, p);
      if (run == 0) {
        first.push_back(s.target);
      } else {
        ASSERT_EQ(s.target, first[static_cast<std::size_t>(i)]) << "period " << i;
      }
      if (s.guided) p = s.target;
    }
  }
}

// D* Lite's free-space assumption: an unknown band costs as free space, and its cells becoming
// known free start no search.
TEST(RouteGuidance, UnknownCellsCostAsFreeOnes) {
  HandGrid map = blank(32, 32);
  for (int x = 6; x < 26; ++x) map.set(x, 12, '?');  // an unknown band
  static RouteGuidance<Small> g;
  ASSERT_NO_FATAL_FAILURE(route_over(g, map, at_cell(16, 4), at_cell(16, 20)));
  expect_matches_reference(g, map, at_cell(16, 4), 16, 20);
  EXPECT_EQ(g.route_cost(at_cell(16, 4)), 16u * 10u);  // straight through the band
  const std::uint32_t rounds = g.searches();
  for (int x = 6; x < 26; ++x) map.set(x, 12, '.');
  for (int i = 0; i < 5; ++i) EXPECT_EQ(g.step(map, at_cell(16, 4)).expansions, 0);
  EXPECT_EQ(g.searches(), rounds);
  EXPECT_EQ(g.route_cost(at_cell(16, 4)), 16u * 10u);
}

TEST(RouteGuidance, BadInputIsAnErrorAndLeavesStateIntact) {
  const HandGrid map = wall_map();
  static RouteGuidance<Small> g;
  RouteGuidanceConfig bad = unit_config();
  bad.cell = std::nanf("");
  EXPECT_EQ(g.configure(bad), GuidanceError::BadConfig);
  bad = unit_config();
  bad.levels = 2;
  EXPECT_EQ(g.configure(bad), GuidanceError::BadConfig);
  ASSERT_EQ(g.configure(unit_config()), GuidanceError::None);
  const Vec3 start = at_cell(4, 12), goal = at_cell(28, 12);
  EXPECT_EQ(g.step(map, start).error, GuidanceError::NoGoal);
  ASSERT_EQ(g.set_goal(goal), GuidanceError::None);
  ASSERT_GT(run_to_completion(g, map, start), 0);
  const cella::GuidanceStep before = g.step(map, start);
  const std::uint32_t cost = g.route_cost(start);
  const float nan = std::nanf("");
  EXPECT_EQ(g.set_goal(Vec3(nan, 1.0f, 0.0f)), GuidanceError::NotFinite);
  EXPECT_EQ(g.set_goal(Vec3(1.0f, INFINITY, 0.0f)), GuidanceError::NotFinite);
  EXPECT_EQ(g.configure(bad), GuidanceError::BadConfig);
  const cella::GuidanceStep nan_step = g.step(map, Vec3(nan, 0.0f, 0.0f));
  EXPECT_EQ(nan_step.error, GuidanceError::NotFinite);
  EXPECT_TRUE(g.route_ready());
  EXPECT_EQ(g.route_cost(start), cost);
  const cella::GuidanceStep after = g.step(map, start);
  EXPECT_EQ(after.target, before.target);
  EXPECT_EQ(after.error, GuidanceError::None);
}

}  // namespace
