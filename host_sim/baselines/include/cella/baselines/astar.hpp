// Grid A*: 8-connected in 2-D, 26-connected in 3-D, exact costs 1 / sqrt(2) / sqrt(3), the
// octile heuristic, the sub-move rule of grid.hpp, ties broken toward the larger g (fewer
// expansions in open space). With the full map it is the optimality oracle of the Moving AI
// check; on a KnownGrid's assumed map (unknown = free) it is the replanning baseline. Host only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cella/baselines/grid.hpp"
#include "cella/baselines/node_table.hpp"

namespace cella::baselines {

struct PathResult {
  bool found = false;
  double length = 0.0;       // sum of move costs (cells)
  std::vector<Cell> path;    // start..goal when requested
  std::size_t expanded = 0;  // nodes taken off the open list
  std::size_t bytes = 0;     // node table + open list capacity
};

class GridAStar {
 public:
  /// Plans on `grid` (kept by reference; it may change between calls). O(1).
  explicit GridAStar(const Grid& grid);

  /// Shortest path start -> goal. O(E log E) in the nodes it expands; never more than the grid.
  /// A blocked start or goal gives found == false.
  PathResult plan(const Cell& start, const Cell& goal, bool want_path);

 private:
  struct Node {
    double g = 0.0;
    std::int8_t parent = -1;  // index into moves() of the move that reached it
    bool closed = false;
  };
  struct Open {
    double f, g;
    CellIndex i;
    Cell c;
    bool operator<(const Open& o) const { return f > o.f || (f == o.f && g < o.g); }
  };
  const Grid& grid_;
  NodeTable<Node> nodes_;
  std::vector<Open> open_;
  std::vector<std::int64_t> deltas_;  // per move: target and sub-move index offsets
};

}  // namespace cella::baselines
