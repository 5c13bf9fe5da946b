#include "cella/baselines/astar.hpp"

#include <algorithm>

namespace cella::baselines {

GridAStar::GridAStar(const Grid& grid) : grid_(grid), nodes_(grid.cells()) {
  // Index offsets of each move's target and sub-move cells (7 slots per move).
  const std::int64_t sx = 1, sy = grid.nx, sz = std::int64_t(grid.nx) * grid.ny;
  for (const Move& m : moves(grid.three_d())) {
    std::int64_t d[7] = {m.dx * sx + m.dy * sy + m.dz * sz, 0, 0, 0, 0, 0, 0};
    for (int s = 0; s < m.n_sub; ++s) {
      const auto& o = m.sub[std::size_t(s)];
      d[1 + s] = o[0] * sx + o[1] * sy + o[2] * sz;
    }
    deltas_.insert(deltas_.end(), d, d + 7);
  }
}

PathResult GridAStar::plan(const Cell& start, const Cell& goal, bool want_path) {
  PathResult r;
  nodes_.clear();
  open_.clear();
  if (grid_.is_blocked(start) || grid_.is_blocked(goal)) return r;
  const auto& ms = moves(grid_.three_d());
  bool inserted;
  const CellIndex goal_i = grid_.index(goal);
  nodes_.get(grid_.index(start), inserted) = Node{0.0, -1, false};
  open_.push_back(Open{octile(start, goal), 0.0, grid_.index(start), start});
  while (!open_.empty()) {
    std::pop_heap(open_.begin(), open_.end());
    const Open top = open_.back();
    open_.pop_back();
    Node* n = nodes_.find(top.i);
    if (n->closed || top.g > n->g) continue;  // stale entry
    n->closed = true;
    ++r.expanded;
    if (top.i == goal_i) {
      r.found = true;
      r.length = n->g;
      break;
    }
    const Cell u = top.c;
    // Away from the border every cell a move touches is inside: test blocked[] by index offset.
    const bool interior = u.x > 0 && u.y > 0 && u.x + 1 < grid_.nx && u.y + 1 < grid_.ny &&
                          (!grid_.three_d() || (u.z > 0 && u.z + 1 < grid_.nz));
    for (std::size_t k = 0; k < ms.size(); ++k) {
      const Move& m = ms[k];
      if (interior) {
        const std::uint8_t* b = grid_.blocked.data() + top.i;
        const std::int64_t* d = deltas_.data() + 7 * k;
        bool ok = b[d[0]] == 0;
        for (int s = 0; ok && s < m.n_sub; ++s) ok = b[d[1 + s]] == 0;
        if (!ok) continue;
      } else if (!move_allowed(grid_, u, m)) {
        continue;
      }
      const Cell v{u.x + m.dx, u.y + m.dy, u.z + m.dz};
      const double g = top.g + m.cost;
      const CellIndex vi = grid_.index(v);
      Node& nv = nodes_.get(vi, inserted);
      if (!inserted && (nv.closed || nv.g <= g)) continue;
      nv.g = g;
      nv.parent = std::int8_t(k);
      open_.push_back(Open{g + octile(v, goal), g, vi, v});
      std::push_heap(open_.begin(), open_.end());
    }
  }
  r.bytes = nodes_.bytes() + open_.capacity() * sizeof(Open);
  if (r.found && want_path) {
    Cell c = goal;
    r.path.push_back(c);
    while (c != start) {
      const Move& m = ms[std::size_t(nodes_.find(grid_.index(c))->parent)];
      c = Cell{c.x - m.dx, c.y - m.dy, c.z - m.dz};
      r.path.push_back(c);
    }
    std::reverse(r.path.begin(), r.path.end());
  }
  return r;
}

}  // namespace cella::baselines
