// D* Lite (Koenig & Likhachev 2002, the basic version with km) on the grid of grid.hpp:
// 8-connected in 2-D, 26-connected in 3-D, the sub-move rule, INTEGER edge costs 1000 / 1414 /
// 1732 and the integer octile heuristic, so keys compare exactly (floating ties make D* Lite walk
// back and forth; shared/docs/field-notes.md). It searches from the goal on a KnownGrid's
// assumed() map (unknown = free) and repairs when cells turn out blocked. Host only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cella/baselines/grid.hpp"
#include "cella/baselines/node_table.hpp"

namespace cella::baselines {

class DStarLite {
 public:
  static constexpr std::int64_t kInf = std::int64_t{1} << 60;

  /// Plans on `map` (kept by reference; its blocked cells may only be added between calls,
  /// each reported through cells_changed()). O(1) + node table.
  explicit DStarLite(const Grid& map);

  /// New problem. O(1).
  void reset(const Cell& start, const Cell& goal);
  /// ComputeShortestPath from the current start. Returns false when no path exists.
  /// O(expanded * neighbours * log open). expanded() tells the work done.
  bool compute();
  /// The vehicle moved to `start` and `changed` cells became blocked: km update and repair of
  /// every vertex whose edges changed (each changed cell and its neighbours). O(changed * 27).
  void cells_changed(const Cell& start, const std::vector<Cell>& changed);
  /// The best successor of the current start (argmin cost + g, ties to the one nearer the goal),
  /// or false when none has a finite cost. O(neighbours).
  bool next(Cell& out) const;

  [[nodiscard]] std::int64_t g_start() const;
  [[nodiscard]] std::size_t expanded() const { return expanded_; }
  /// Bytes held: node table and open list capacity.
  [[nodiscard]] std::size_t bytes() const { return nodes_.bytes() + heap_.capacity() * sizeof(HeapEntry); }

 private:
  struct Node {
    std::int64_t g = kInf, rhs = kInf;
    std::int32_t heap = -1;  // position in heap_, -1 when not queued
  };
  struct Key {
    std::int64_t k1, k2;
    bool operator<(const Key& o) const { return k1 < o.k1 || (k1 == o.k1 && k2 < o.k2); }
  };
  struct HeapEntry {
    Key key;
    CellIndex i;
  };

  Key key_of(const Cell& c, const Node& n) const;
  std::int64_t g_of(CellIndex i) const;
  void update_vertex(const Cell& u);
  void heap_set(CellIndex i, Node& n, const Key& k);
  void heap_remove(Node& n);
  void sift_up(std::size_t pos);
  void sift_down(std::size_t pos);
  void place(std::size_t pos, const HeapEntry& e);

  const Grid& map_;
  mutable NodeTable<Node> nodes_;
  std::vector<HeapEntry> heap_;
  Cell start_, goal_, last_;
  std::int64_t km_ = 0;
  std::size_t expanded_ = 0;
};

}  // namespace cella::baselines
