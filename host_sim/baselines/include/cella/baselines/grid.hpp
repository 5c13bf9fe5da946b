// One grid type for the 2-D Moving AI maps (nz == 1, 8-connected) and the 3-D Warframe voxel
// maps (26-connected), and the move rule both benchmark families share: a move by offset d
// from u is legal only when u + d' is free for EVERY non-zero sub-move d' of d (each component
// 0 or d's). In 2-D that is "no corner cutting" (a diagonal needs both side cells free); in 3-D a
// 3-axis diagonal needs its 3 face and 3 edge neighbours free (shared/datasets/README.md).
// Host only (heap allowed).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace cella::baselines {

using CellIndex = std::uint64_t;
inline constexpr CellIndex kNoCell = ~CellIndex{0};

struct Cell {
  int x = 0, y = 0, z = 0;
  friend bool operator==(const Cell& a, const Cell& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
  friend bool operator!=(const Cell& a, const Cell& b) { return !(a == b); }
};

/// One neighbour offset with its sub-moves and costs (exact and integer, 1000 per cell).
struct Move {
  int dx = 0, dy = 0, dz = 0;
  int axes = 0;            // non-zero components: 1, 2 or 3
  double cost = 0.0;       // 1, sqrt(2), sqrt(3)
  std::int64_t icost = 0;  // 1000, 1414, 1732 (D* Lite: integer keys, no float ties)
  int n_sub = 0;           // proper sub-moves (excluding the move itself)
  std::array<std::array<int, 3>, 6> sub{};
};

/// The 8 (2-D) or 26 (3-D) moves. O(1) after the first call.
const std::vector<Move>& moves(bool three_d);

/// Octile distance in 2-D / 3-D: sqrt3*c + sqrt2*(b-c) + (a-b), a>=b>=c the sorted |d|.
/// It is the exact free-space shortest path under moves(), so it is a consistent heuristic. O(1).
double octile(const Cell& a, const Cell& b);
/// The same with the integer costs 1000 / 1414 / 1732. O(1).
std::int64_t octile_int(const Cell& a, const Cell& b);

/// Occupancy grid; cells outside the box count as blocked. x fastest, then y, then z.
struct Grid {
  int nx = 0, ny = 0, nz = 1;
  std::vector<std::uint8_t> blocked;  // 1 = blocked

  [[nodiscard]] bool three_d() const { return nz > 1; }
  [[nodiscard]] CellIndex cells() const { return CellIndex(nx) * CellIndex(ny) * CellIndex(nz); }
  [[nodiscard]] bool inside(const Cell& c) const {
    return c.x >= 0 && c.y >= 0 && c.z >= 0 && c.x < nx && c.y < ny && c.z < nz;
  }
  [[nodiscard]] CellIndex index(const Cell& c) const {
    return CellIndex(c.x) + CellIndex(nx) * (CellIndex(c.y) + CellIndex(ny) * CellIndex(c.z));
  }
  [[nodiscard]] Cell cell(CellIndex i) const {
    Cell c;
    c.x = int(i % CellIndex(nx));
    i /= CellIndex(nx);
    c.y = int(i % CellIndex(ny));
    c.z = int(i / CellIndex(ny));
    return c;
  }
  [[nodiscard]] bool is_blocked(const Cell& c) const { return !inside(c) || blocked[index(c)] != 0; }
  void resize(int x, int y, int z) {
    nx = x, ny = y, nz = z;
    blocked.assign(cells(), 0);
  }
};

/// True when the move m from u is legal on g (target and all sub-move cells free). O(sub-moves).
bool move_allowed(const Grid& g, const Cell& u, const Move& m);

}  // namespace cella::baselines
