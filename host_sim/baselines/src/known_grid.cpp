#include "cella/baselines/known_grid.hpp"

#include <algorithm>
#include <cmath>

namespace cella::baselines {

namespace {

// Squared distance from p to the box [lo, hi] (per axis). O(1).
double box_distance2(const double p[3], const double lo[3], const double hi[3], int dims) {
  double d2 = 0.0;
  for (int k = 0; k < dims; ++k) {
    const double d = p[k] < lo[k] ? lo[k] - p[k] : p[k] > hi[k] ? p[k] - hi[k] : 0.0;
    d2 += d * d;
  }
  return d2;
}

}  // namespace

KnownGrid::KnownGrid(const Grid& truth, float resolution) : truth_(truth), res_(resolution) {
  assumed_.resize(truth.nx, truth.ny, truth.nz);
  reset();
}

void KnownGrid::reset() {
  known_.assign(truth_.cells(), static_cast<std::uint8_t>(Occupancy::Unknown));
  std::fill(assumed_.blocked.begin(), assumed_.blocked.end(), std::uint8_t{0});
}

std::size_t KnownGrid::reveal(const Cell& c, double radius, std::vector<Cell>* newly_blocked) {
  const int r = int(std::floor(radius));
  const int rz = truth_.three_d() ? r : 0;
  const double r2 = radius * radius;
  std::size_t revealed = 0;
  for (int dz = -rz; dz <= rz; ++dz) {
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        if (double(dx * dx + dy * dy + dz * dz) > r2) continue;
        const Cell v{c.x + dx, c.y + dy, c.z + dz};
        if (!truth_.inside(v)) continue;
        const CellIndex i = truth_.index(v);
        if (known_[i] != static_cast<std::uint8_t>(Occupancy::Unknown)) continue;
        ++revealed;
        const bool blocked = truth_.blocked[i] != 0;
        known_[i] = static_cast<std::uint8_t>(blocked ? Occupancy::Occupied : Occupancy::Free);
        if (blocked) {
          assumed_.blocked[i] = 1;
          if (newly_blocked) newly_blocked->push_back(v);
        }
      }
    }
  }
  return revealed;
}

Occupancy KnownGrid::state(const Cell& c) const {
  if (!truth_.inside(c)) return Occupancy::Occupied;
  return static_cast<Occupancy>(known_[truth_.index(c)]);
}

Cell KnownGrid::cell_of(const Vec3& p) const {
  Cell c;
  c.x = int(std::floor(p.x() / res_));
  c.y = int(std::floor(p.y() / res_));
  c.z = truth_.three_d() ? int(std::floor(p.z() / res_)) : 0;
  return c;
}

Vec3 KnownGrid::centre(const Cell& c) const {
  return Vec3((float(c.x) + 0.5f) * res_, (float(c.y) + 0.5f) * res_,
              truth_.three_d() ? (float(c.z) + 0.5f) * res_ : 0.0f);
}

Occupancy KnownGrid::at(const Vec3& p) const {
  if (!all_finite(p)) return Occupancy::Occupied;
  return state(cell_of(p));
}

Occupancy KnownGrid::around(const Vec3& p, float radius) const {
  if (!all_finite(p) || !(radius >= 0.0f)) return Occupancy::Occupied;
  const int dims = truth_.three_d() ? 3 : 2;
  const double res = double(res_);
  const double q[3] = {double(p.x()) / res, double(p.y()) / res, double(p.z()) / res};
  const double rc = double(radius) / res;
  const double r2 = rc * rc + 1e-9;
  Occupancy worst_seen = Occupancy::Free;
  const int z0 = dims == 3 ? int(std::floor(q[2] - rc)) : 0, z1 = dims == 3 ? int(std::floor(q[2] + rc)) : 0;
  for (int z = z0; z <= z1; ++z) {
    for (int y = int(std::floor(q[1] - rc)); y <= int(std::floor(q[1] + rc)); ++y) {
      for (int x = int(std::floor(q[0] - rc)); x <= int(std::floor(q[0] + rc)); ++x) {
        const double lo[3] = {double(x), double(y), double(z)}, hi[3] = {x + 1.0, y + 1.0, z + 1.0};
        if (box_distance2(q, lo, hi, dims) > r2) continue;
        worst_seen = worst(worst_seen, state(Cell{x, y, z}));
        if (worst_seen == Occupancy::Occupied) return worst_seen;
      }
    }
  }
  return worst_seen;
}

Occupancy KnownGrid::along(const Vec3& a, const Vec3& b, float r) const {
  if (!all_finite(a) || !all_finite(b) || !(r >= 0.0f)) return Occupancy::Occupied;
  const int dims = truth_.three_d() ? 3 : 2;
  const double res = double(res_);
  const double pa[3] = {double(a.x()) / res, double(a.y()) / res, double(a.z()) / res};
  const double pb[3] = {double(b.x()) / res, double(b.y()) / res, double(b.z()) / res};
  const double rc = double(r) / res;
  const double r2 = rc * rc + 1e-9;
  int lo_i[3], hi_i[3];
  for (int k = 0; k < 3; ++k) {
    lo_i[k] = int(std::floor(std::min(pa[k], pb[k]) - rc));
    hi_i[k] = int(std::floor(std::max(pa[k], pb[k]) + rc));
  }
  if (dims == 2) lo_i[2] = hi_i[2] = 0;
  Occupancy worst_seen = Occupancy::Free;
  for (int z = lo_i[2]; z <= hi_i[2]; ++z) {
    for (int y = lo_i[1]; y <= hi_i[1]; ++y) {
      for (int x = lo_i[0]; x <= hi_i[0]; ++x) {
        const Occupancy s = state(Cell{x, y, z});
        if (s == Occupancy::Free || static_cast<int>(s) <= static_cast<int>(worst_seen)) continue;
        // Distance from the segment to the box is convex in t: golden-section search.
        const double lo[3] = {double(x), double(y), double(z)}, hi[3] = {x + 1.0, y + 1.0, z + 1.0};
        auto f = [&](double t) {
          const double p[3] = {pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1]),
                               pa[2] + t * (pb[2] - pa[2])};
          return box_distance2(p, lo, hi, dims);
        };
        double t0 = 0.0, t1 = 1.0;
        const double phi = 0.6180339887498949;
        double m0 = t1 - phi * (t1 - t0), m1 = t0 + phi * (t1 - t0);
        double f0 = f(m0), f1 = f(m1);
        for (int it = 0; it < 40; ++it) {
          if (f0 < f1) {
            t1 = m1, m1 = m0, f1 = f0;
            m0 = t1 - phi * (t1 - t0);
            f0 = f(m0);
          } else {
            t0 = m0, m0 = m1, f0 = f1;
            m1 = t0 + phi * (t1 - t0);
            f1 = f(m1);
          }
        }
        const double best = std::min({f(0.0), f(1.0), f0, f1});
        if (best <= r2) {
          worst_seen = s;
          if (s == Occupancy::Occupied) return s;
        }
      }
    }
  }
  return worst_seen;
}

}  // namespace cella::baselines
