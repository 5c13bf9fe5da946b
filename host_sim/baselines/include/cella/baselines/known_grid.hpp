// What a vehicle knows of a Moving AI grid: the cells its sensor has revealed so far. The sensor
// sees every cell whose centre lies within `radius` cells (Euclidean, centre to centre) of the
// vehicle's cell, through walls (no occlusion: the same optimistic sensor for every planner).
//
// KnownGrid answers the planner's map query concept (core/include/cella/map_query.hpp), so Cell
// A* reads exactly what D* Lite and replanning A* read: cell (x, y, z) is the box
// [x, x+1) * res by [y, y+1) * res by [z, z+1) * res in world metres (2-D grids ignore z).
// Unrevealed cells are Unknown; outside the grid is Occupied (the map's border is a wall, known
// to everyone) and not in_window. The grid planners plan on assumed(): revealed blocked cells
// blocked, unknown cells free (the freespace assumption of D* Lite). Host only.
#pragma once

#include <cstdint>
#include <vector>

#include "cella/baselines/grid.hpp"
#include "cella/geometry.hpp"
#include "cella/map_query.hpp"

namespace cella::baselines {

class KnownGrid {
 public:
  /// `truth` is kept by reference. O(cells) (allocates the known and assumed layers).
  explicit KnownGrid(const Grid& truth, float resolution = 1.0f);

  /// Forget everything. O(cells).
  void reset();

  /// Reveal the cells within `radius` cells of c; appends the newly revealed blocked ones to
  /// `newly_blocked` (if set). Returns how many cells were newly revealed. O(radius^dims).
  std::size_t reveal(const Cell& c, double radius, std::vector<Cell>* newly_blocked);

  [[nodiscard]] const Grid& truth() const { return truth_; }
  [[nodiscard]] const Grid& assumed() const { return assumed_; }
  [[nodiscard]] Occupancy state(const Cell& c) const;
  [[nodiscard]] Cell cell_of(const Vec3& p) const;
  [[nodiscard]] Vec3 centre(const Cell& c) const;

  // The map query concept (map_query.hpp).
  /// The cell holding p. O(1).
  [[nodiscard]] Occupancy at(const Vec3& p) const;
  /// Worst cell whose box is within `radius` of p. O((radius/res)^dims).
  [[nodiscard]] Occupancy around(const Vec3& p, float radius) const;
  /// Worst cell whose box is within `r` of segment ab (a box the segment only touches at a
  /// corner counts: that is the no-corner-cutting rule). O(cells in the swept box * 40).
  [[nodiscard]] Occupancy along(const Vec3& a, const Vec3& b, float r) const;
  [[nodiscard]] float resolution() const { return res_; }
  [[nodiscard]] bool in_window(const Vec3& p) const { return truth_.inside(cell_of(p)); }

  /// Bytes held by the known and assumed layers.
  [[nodiscard]] std::size_t bytes() const { return known_.capacity() + assumed_.blocked.capacity(); }

 private:
  const Grid& truth_;
  float res_;
  std::vector<std::uint8_t> known_;  // Occupancy per cell, Unknown until revealed
  Grid assumed_;
};

}  // namespace cella::baselines
