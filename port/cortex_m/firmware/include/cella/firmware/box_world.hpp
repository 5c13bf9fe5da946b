// A small compiled-in world of axis-aligned boxes, and a range sensor that casts a fixed fan of
// rays against it: the firmware's built-in scenario generates its sensor points on target from
// this instead of replaying a recording. Pure float arithmetic (slab intersection, divisions
// only; the fan's directions come from fmath::sin_cos), so every target computes the same bits.
// No heap: the capacities are template parameters.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "cella/float_math.hpp"
#include "cella/geometry.hpp"
#include "cella/static_vector.hpp"

namespace cella::firmware {

struct Box {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
};

/// Up to MaxBoxes solid boxes. Everything outside them is free space.
template <std::size_t MaxBoxes>
class BoxWorld {
 public:
  /// Adds the solid box [lo, hi]; false (nothing added) when full, or when lo > hi on an
  /// axis or a corner is not finite. O(1).
  bool add_box(const Vec3& lo, const Vec3& hi) {
    if (!all_finite(lo) || !all_finite(hi) || !(lo.array() <= hi.array()).all()) return false;
    return boxes_.push_back(Box{lo, hi});
  }
  void clear() { boxes_.clear(); }
  [[nodiscard]] std::size_t size() const { return boxes_.size(); }

  /// True when p lies inside (or on) a box. O(boxes).
  [[nodiscard]] bool occupied(const Vec3& p) const {
    for (const Box& b : boxes_)
      if ((p.array() >= b.lo.array()).all() && (p.array() <= b.hi.array()).all()) return true;
    return false;
  }

  /// Distance along the unit ray o + t d to the first box surface, t in [0, max_t]; max_t
  /// when nothing is hit (a ray starting inside a box hits at 0). O(boxes).
  [[nodiscard]] float cast(const Vec3& o, const Vec3& d, float max_t) const {
    float best = max_t;
    for (const Box& b : boxes_) {
      float t0 = 0.0f;
      float t1 = best;
      bool miss = false;
      for (int i = 0; i < 3 && !miss; ++i) {
        if (d(i) == 0.0f) {  // parallel to this slab: inside it or never
          miss = o(i) < b.lo(i) || o(i) > b.hi(i);
          continue;
        }
        float ta = (b.lo(i) - o(i)) / d(i);
        float tb = (b.hi(i) - o(i)) / d(i);
        if (ta > tb) {
          const float s = ta;
          ta = tb;
          tb = s;
        }
        if (ta > t0) t0 = ta;
        if (tb < t1) t1 = tb;
        miss = t0 > t1;
      }
      if (!miss && t0 < best) best = t0;
    }
    return best;
  }

  /// Distance from p to the nearest box (0 inside one), at most `limit`. O(boxes).
  [[nodiscard]] float clearance(const Vec3& p, float limit) const {
    float best2 = limit * limit;
    for (const Box& b : boxes_) {
      const Vec3 gap = (b.lo - p).cwiseMax(p - b.hi).cwiseMax(0.0f);
      const float d2 = gap.squaredNorm();
      if (d2 < best2) best2 = d2;
    }
    return best2 < limit * limit ? std::sqrt(best2) : limit;
  }

 private:
  StaticVector<Box, MaxBoxes> boxes_;
};

/// A fan of Azimuths x Elevations rays (a spinning multi-beam range finder): azimuths evenly
/// over the full circle, elevations evenly over [-max_elevation, +max_elevation].
template <std::size_t Azimuths, std::size_t Elevations>
class RangeFan {
  static_assert(Azimuths >= 1 && Elevations >= 1, "a fan needs rays");

 public:
  static constexpr std::size_t kRays = Azimuths * Elevations;

  /// Computes the ray directions (fmath::sin_cos: the same bits on every target). O(kRays).
  void configure(float max_range, float max_elevation) {
    max_range_ = max_range;
    for (std::size_t e = 0; e < Elevations; ++e) {
      const float el = Elevations == 1 ? 0.0f
                                       : -max_elevation + 2.0f * max_elevation * static_cast<float>(e) /
                                                              static_cast<float>(Elevations - 1);
      float se = 0.0f, ce = 1.0f;
      fmath::sin_cos(el, se, ce);
      for (std::size_t a = 0; a < Azimuths; ++a) {
        const float az = fmath::kTwoPi * static_cast<float>(a) / static_cast<float>(Azimuths);
        float sa = 0.0f, ca = 1.0f;
        fmath::sin_cos(az, sa, ca);
        dirs_[e * Azimuths + a] = Vec3(ce * ca, ce * sa, se);
      }
    }
  }

  /// One scan from `origin`: out[i] is where ray i hits the world, or (no hit) the point a
  /// metre past max_range, which a VoxelRing clears up to its own max_range and does not mark.
  /// Returns kRays. O(kRays * boxes).
  template <class World>
  std::size_t scan(const World& world, const Vec3& origin, Vec3 (&out)[kRays]) const {
    for (std::size_t i = 0; i < kRays; ++i) {
      const float t = world.cast(origin, dirs_[i], max_range_);
      out[i] = origin + dirs_[i] * (t < max_range_ ? t : max_range_ + 1.0f);
    }
    return kRays;
  }
  [[nodiscard]] float max_range() const { return max_range_; }

 private:
  Vec3 dirs_[kRays] = {};
  float max_range_ = 4.0f;
};

}  // namespace cella::firmware
