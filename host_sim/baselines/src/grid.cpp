#include "cella/baselines/grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace cella::baselines {

namespace {

std::vector<Move> make_moves(bool three_d) {
  std::vector<Move> out;
  const int zlo = three_d ? -1 : 0, zhi = three_d ? 1 : 0;
  for (int dz = zlo; dz <= zhi; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        Move m;
        m.dx = dx, m.dy = dy, m.dz = dz;
        m.axes = (dx != 0) + (dy != 0) + (dz != 0);
        m.cost = std::sqrt(double(m.axes));
        m.icost = m.axes == 1 ? 1000 : m.axes == 2 ? 1414 : 1732;
        // Proper non-zero sub-moves: every mask of the non-zero axes except the full one.
        for (int mask = 1; mask < 8; ++mask) {
          const int sx = (mask & 1) ? dx : 0, sy = (mask & 2) ? dy : 0, sz = (mask & 4) ? dz : 0;
          if ((mask & 1) && dx == 0) continue;
          if ((mask & 2) && dy == 0) continue;
          if ((mask & 4) && dz == 0) continue;
          if (sx == dx && sy == dy && sz == dz) continue;
          m.sub[std::size_t(m.n_sub++)] = {sx, sy, sz};
        }
        out.push_back(m);
      }
    }
  }
  return out;
}

void sorted_abs(const Cell& a, const Cell& b, int& hi, int& mid, int& lo) {
  int d[3] = {std::abs(a.x - b.x), std::abs(a.y - b.y), std::abs(a.z - b.z)};
  std::sort(d, d + 3);
  lo = d[0], mid = d[1], hi = d[2];
}

}  // namespace

const std::vector<Move>& moves(bool three_d) {
  static const std::vector<Move> m2 = make_moves(false);
  static const std::vector<Move> m3 = make_moves(true);
  return three_d ? m3 : m2;
}

double octile(const Cell& a, const Cell& b) {
  constexpr double kSqrt2 = 1.4142135623730951, kSqrt3 = 1.7320508075688772;
  if (a.z == b.z) {  // 2-D fast path (hot in the oracle)
    const int dx = std::abs(a.x - b.x), dy = std::abs(a.y - b.y);
    return dx > dy ? kSqrt2 * dy + (dx - dy) : kSqrt2 * dx + (dy - dx);
  }
  int hi, mid, lo;
  sorted_abs(a, b, hi, mid, lo);
  return kSqrt3 * lo + kSqrt2 * (mid - lo) + double(hi - mid);
}

std::int64_t octile_int(const Cell& a, const Cell& b) {
  int hi, mid, lo;
  sorted_abs(a, b, hi, mid, lo);
  return 1732 * std::int64_t(lo) + 1414 * std::int64_t(mid - lo) + 1000 * std::int64_t(hi - mid);
}

bool move_allowed(const Grid& g, const Cell& u, const Move& m) {
  const Cell v{u.x + m.dx, u.y + m.dy, u.z + m.dz};
  if (g.is_blocked(v)) return false;
  for (int i = 0; i < m.n_sub; ++i) {
    const auto& s = m.sub[std::size_t(i)];
    if (g.is_blocked(Cell{u.x + s[0], u.y + s[1], u.z + s[2]})) return false;
  }
  return true;
}

}  // namespace cella::baselines
