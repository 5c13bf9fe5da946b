// A small dense voxel grid implementing the map query concept (core/include/cella/map_query.hpp),
// for planner tests on every target (no heap: the voxels are a member array). Conservative like
// a real map must be: around/along cover every voxel whose cube can touch the query sphere /
// capsule (centre within r + half the voxel diagonal).
//
// Two layers: `truth` (what the world is) and the answered state. reveal(p, R) copies the truth
// inside a sphere into the answered state (a simple sensor without occlusion); fill_known()
// answers the truth everywhere.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "cella/geometry.hpp"
#include "cella/map_query.hpp"

namespace cella::test {

template <int NX, int NY, int NZ>
class GridMap {
 public:
  GridMap(const Vec3& origin, float resolution) : origin_(origin), res_(resolution) { clear(); }

  /// Everything free in the truth, Unknown in the answers.
  void clear() {
    for (std::size_t i = 0; i < kCount; ++i) {
      truth_[i] = Occupancy::Free;
      known_[i] = Occupancy::Unknown;
    }
  }
  /// Marks the axis-aligned box [lo, hi] (every voxel whose centre is inside) in the truth.
  void add_box(const Vec3& lo, const Vec3& hi, Occupancy o = Occupancy::Occupied) {
    for (int z = 0; z < NZ; ++z)
      for (int y = 0; y < NY; ++y)
        for (int x = 0; x < NX; ++x) {
          const Vec3 c = centre(x, y, z);
          if ((c.array() >= lo.array()).all() && (c.array() <= hi.array()).all()) truth_[index(x, y, z)] = o;
        }
  }
  /// Answers the truth everywhere.
  void fill_known() {
    for (std::size_t i = 0; i < kCount; ++i) known_[i] = truth_[i];
  }
  /// Forgets the box [lo, hi] (every voxel whose centre is inside): Unknown again.
  void forget_box(const Vec3& lo, const Vec3& hi) {
    for (int z = 0; z < NZ; ++z)
      for (int y = 0; y < NY; ++y)
        for (int x = 0; x < NX; ++x) {
          const Vec3 c = centre(x, y, z);
          if ((c.array() >= lo.array()).all() && (c.array() <= hi.array()).all())
            known_[index(x, y, z)] = Occupancy::Unknown;
        }
  }
  /// Answers the truth within `radius` of `p`; returns the voxels newly known.
  int reveal(const Vec3& p, float radius) {
    int lo[3], hi[3];
    box_of(p, p, radius, lo, hi);
    int n = 0;
    const float r2 = radius * radius;
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          if ((centre(x, y, z) - p).squaredNorm() > r2) continue;
          const std::size_t i = index(x, y, z);
          if (known_[i] != truth_[i]) ++n;
          known_[i] = truth_[i];
        }
    return n;
  }

  // --- the query concept ---
  [[nodiscard]] Occupancy at(const Vec3& p) const {
    int v[3];
    if (!voxel_of(p, v)) return Occupancy::Unknown;
    return known_[index(v[0], v[1], v[2])];
  }
  [[nodiscard]] Occupancy around(const Vec3& p, float radius) const { return along(p, p, radius); }
  [[nodiscard]] Occupancy along(const Vec3& a, const Vec3& b, float r) const {
    if (!all_finite(a) || !all_finite(b) || !std::isfinite(r)) return Occupancy::Occupied;
    const float reach = r + res_ * 0.8660254f;
    int lo[3], hi[3];
    const bool inside = box_of(a, b, reach, lo, hi);
    Occupancy worst_seen = inside ? Occupancy::Free : Occupancy::Unknown;
    const Vec3 ab = b - a;
    const float len2 = ab.squaredNorm();
    const float reach2 = reach * reach;
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          const Vec3 c = centre(x, y, z);
          const Vec3 ac = c - a;
          float t = len2 > 0.0f ? ac.dot(ab) / len2 : 0.0f;
          t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
          if ((ac - t * ab).squaredNorm() > reach2) continue;
          const Occupancy o = known_[index(x, y, z)];
          if (o == Occupancy::Occupied) return o;
          worst_seen = worst(worst_seen, o);
        }
    return worst_seen;
  }
  [[nodiscard]] float resolution() const { return res_; }
  [[nodiscard]] bool in_window(const Vec3& p) const {
    int v[3];
    return voxel_of(p, v);
  }

  /// The truth at p (tests use it as the collision oracle).
  [[nodiscard]] Occupancy truth_at(const Vec3& p) const {
    int v[3];
    if (!voxel_of(p, v)) return Occupancy::Unknown;
    return truth_[index(v[0], v[1], v[2])];
  }
  /// Distance from p to the nearest occupied voxel cube of the truth within `limit` (else limit).
  [[nodiscard]] float clearance(const Vec3& p, float limit) const {
    int lo[3], hi[3];
    box_of(p, p, limit, lo, hi);
    float best = limit;
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          if (truth_[index(x, y, z)] != Occupancy::Occupied) continue;
          const Vec3 c = centre(x, y, z);
          const Vec3 d = ((p - c).cwiseAbs().array() - 0.5f * res_).cwiseMax(0.0f).matrix();
          const float dist = d.norm();
          if (dist < best) best = dist;
        }
    return best;
  }
  [[nodiscard]] Vec3 centre(int x, int y, int z) const {
    return origin_ + Vec3((static_cast<float>(x) + 0.5f) * res_, (static_cast<float>(y) + 0.5f) * res_,
                          (static_cast<float>(z) + 0.5f) * res_);
  }

 private:
  static constexpr std::size_t kCount = static_cast<std::size_t>(NX) * NY * NZ;
  static std::size_t index(int x, int y, int z) {
    return (static_cast<std::size_t>(z) * NY + static_cast<std::size_t>(y)) * NX +
           static_cast<std::size_t>(x);
  }
  bool voxel_of(const Vec3& p, int v[3]) const {
    const int n[3] = {NX, NY, NZ};
    for (int i = 0; i < 3; ++i) {
      const float f = std::floor((p(i) - origin_(i)) / res_);
      if (!(f >= 0.0f) || !(f < static_cast<float>(n[i]))) return false;
      v[i] = static_cast<int>(f);
    }
    return true;
  }
  // Voxel index box covering [min(a,b) - r, max(a,b) + r], clipped; false if it was clipped.
  bool box_of(const Vec3& a, const Vec3& b, float r, int lo[3], int hi[3]) const {
    const int n[3] = {NX, NY, NZ};
    bool inside = true;
    for (int i = 0; i < 3; ++i) {
      const float mn = (a(i) < b(i) ? a(i) : b(i)) - r, mx = (a(i) > b(i) ? a(i) : b(i)) + r;
      float l = std::floor((mn - origin_(i)) / res_), h = std::floor((mx - origin_(i)) / res_);
      if (l < 0.0f) {
        l = 0.0f;
        inside = false;
      }
      if (h > static_cast<float>(n[i] - 1)) {
        h = static_cast<float>(n[i] - 1);
        inside = false;
      }
      lo[i] = static_cast<int>(l);
      hi[i] = static_cast<int>(h);
    }
    return inside;
  }

  Vec3 origin_;
  float res_;
  Occupancy truth_[kCount];
  Occupancy known_[kCount];
};

}  // namespace cella::test
