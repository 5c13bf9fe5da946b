// The documented answer of VoxelRing::around()/along(), by brute force in double: the worst
// state of every voxel whose cube comes within r of the segment ab (outside the window counts
// as Unknown). Shared by the query tests of voxel_ring_test.cpp and the churn test of
// voxel_ring_property_test.cpp. Reads the map only through at_key(), i.e. the cells.
#pragma once

#include <algorithm>
#include <cmath>

#include "cella/voxel_ring.hpp"

namespace cella::test {

// Squared distance from point q to the voxel cube of key k, in double.
inline double point_voxel_d2(const double q[3], const VoxelKey& k, double res) {
  const int kk[3] = {k.x, k.y, k.z};
  double s = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double lo = kk[i] * res, hi = (kk[i] + 1) * res;
    const double g = q[i] < lo ? lo - q[i] : (q[i] > hi ? q[i] - hi : 0.0);
    s += g * g;
  }
  return s;
}

// Segment-to-cube distance in double by golden-section search (the function is convex in t).
inline double segment_voxel_distance(const Vec3& a, const Vec3& b, const VoxelKey& k, double res) {
  const Eigen::Vector3d ad = a.cast<double>(), bd = b.cast<double>();
  auto f = [&](double t) {
    const Eigen::Vector3d p = ad + t * (bd - ad);
    const double q[3] = {p.x(), p.y(), p.z()};
    return point_voxel_d2(q, k, res);
  };
  double lo = 0.0, hi = 1.0;
  const double g = 0.6180339887498949;
  for (int i = 0; i < 80; ++i) {
    const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    if (f(m1) <= f(m2))
      hi = m2;
    else
      lo = m1;
  }
  return std::sqrt(std::min({f(0.0), f(1.0), f(0.5 * (lo + hi))}));
}

/// static_cast<int>(Occupancy) of the documented answer over every voxel of the window, or -1
/// when some voxel (or the window's edge) is within 1e-5 m of the radius (too close to call in
/// float). around(p, r) is query_oracle(m, p, p, r).
template <class Ring>
int query_oracle(const Ring& m, const Vec3& a, const Vec3& b, float r) {
  const double res = static_cast<double>(m.resolution());
  const VoxelKey o = m.window_origin();
  const int wo[3] = {o.x, o.y, o.z};
  const int wn[3] = {static_cast<int>(Ring::size_x()), static_cast<int>(Ring::size_y()),
                     static_cast<int>(Ring::size_z())};
  Occupancy worst = Occupancy::Free;
  bool ambiguous = false;
  // Does the capsule leave the window? Compare against the window box in double.
  for (int i = 0; i < 3; ++i) {
    const double wlo = wo[i] * res, whi = (wo[i] + wn[i]) * res;
    const double mn = static_cast<double>(std::min(a(i), b(i))) - static_cast<double>(r);
    const double mx = static_cast<double>(std::max(a(i), b(i))) + static_cast<double>(r);
    if (mn < wlo || mx >= whi) worst = Occupancy::Unknown;
    if (std::fabs(mn - wlo) < 1e-5 || std::fabs(mx - whi) < 1e-5) ambiguous = true;
  }
  // Only voxels near the segment's bounding box can be within r; the rest are skipped.
  int lo[3], hi[3];
  for (int i = 0; i < 3; ++i) {
    const double mn = static_cast<double>(std::min(a(i), b(i))) - static_cast<double>(r);
    const double mx = static_cast<double>(std::max(a(i), b(i))) + static_cast<double>(r);
    lo[i] = std::max(wo[i], static_cast<int>(std::floor(mn / res)) - 1);
    hi[i] = std::min(wo[i] + wn[i] - 1, static_cast<int>(std::floor(mx / res)) + 1);
  }
  for (int x = lo[0]; x <= hi[0]; ++x)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int z = lo[2]; z <= hi[2]; ++z) {
        const VoxelKey k{x, y, z};
        const double d = segment_voxel_distance(a, b, k, res);
        if (d > 0.0 && std::fabs(d - static_cast<double>(r)) < 1e-5) ambiguous = true;
        if (d <= static_cast<double>(r)) worst = cella::worst(worst, m.at_key(k));
      }
  return ambiguous ? -1 : static_cast<int>(worst);
}

}  // namespace cella::test
