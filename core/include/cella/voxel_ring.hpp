// A bounded 3-D occupancy window that moves with the vehicle (a voxel ring buffer).
//
// Keys: the global voxel key of a point is floor(p * (1 / resolution)) per axis (voxel_key()),
// correct for negative coordinates. The window covers keys [origin, origin + N) per axis and a
// key lives in storage slot key & (N - 1), so moving the window only resets the slabs that
// leave it. Storage is plain arrays inside the object: no heap, sizeof() is the whole cost.
//
// Cells hold quantised log-odds (int8, one unit = 1/32) with OctoMap's defaults (hit +0.85,
// miss -0.4, clamp [-2, +3.5], occupied above 0), or Unknown. A batch of points from one
// sensor origin is integrated as OctoMap's insertPointCloud does: every voxel on a ray from the
// origin up to (not including) its end voxel is free, the end voxel occupied, occupied wins
// over free, and each voxel gets at most one update per batch. Unlike OctoMap, only one ray
// is cast per distinct end voxel (the first point to reach it), which is what makes a depth
// frame cheap: a 320 x 240 frame has tens of thousands of points but a few thousand end voxels.
//
// A batch is integrated on per-brick bitmaps, so no voxel is updated twice and no set is
// kept. The points, in the order given (a depth image's rows), are reduced to rays: a point
// that repeats the end voxel of the one before it is only counted, and an end voxel that
// already cast its ray is found in a bitmap. Where the target has 128-bit vectors the points
// go four at a time through vector lanes, a block of 64 at a time in passes with no branch on
// the data (the square roots and divisions of many points overlap, and which points repeat
// is a lane mask), so only the points that do not repeat, about one in five of a depth frame,
// are looked at one by one. Each ray is walked as traverse_ray() walks it (the same float
// operations) with the window clipped once per ray, not tested per voxel, and, with vector
// lanes, four rays at a time, one per lane, so the unpredictable choice of axis is a mask
// and not a branch: every voxel a ray passes sets its bit in the batch's free bitmap, a voxel
// that several rays pass costs one bit-or per pass and nothing more. Finally the bricks of
// the key box within max_range of the origin are scanned once and each marked voxel is
// updated once, occupied before free.
//
// Every 4 x 4 x 4 brick of slots keeps two 64-bit masks, its occupied and its free voxels,
// updated with every cell write. The planner's around()/along() queries read only the masks
// of the bricks in reach: all-free bricks cost one word read, and inside the others only the
// occupied and unknown voxels of the queried part are looked at (bit scans), never the cells.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "cella/geometry.hpp"
#include "cella/map_query.hpp"
#include "cella/result.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__aarch64__)
#include <arm_neon.h>
#endif

namespace cella {

/// Whether a VoxelRing walks rays four at a time in vector lanes by default: where the target
/// has 128-bit vectors (SSE2, NEON); elsewhere one at a time. The map is the same either way.
#if defined(__SSE2__) || defined(__ARM_NEON)
inline constexpr bool kVoxelRingLanes = true;
#else
inline constexpr bool kVoxelRingLanes = false;
#endif

/// Global integer voxel coordinates.
struct VoxelKey {
  std::int32_t x = 0;
  std::int32_t y = 0;
  std::int32_t z = 0;
  friend constexpr bool operator==(const VoxelKey& a, const VoxelKey& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
  friend constexpr bool operator!=(const VoxelKey& a, const VoxelKey& b) { return !(a == b); }
};

/// Largest |p / resolution| a key may have; points beyond are treated as invalid input.
inline constexpr float kMaxKeyMagnitude = 1073741824.0f;  // 2^30

/// floor(x) as int32 for finite |x| < 2^30, without libm. O(1).
[[nodiscard]] inline std::int32_t floor_to_int(float x) {
  const auto i = static_cast<std::int32_t>(x);  // truncates toward zero
  return static_cast<float>(i) > x ? i - 1 : i;
}

/// The key of the voxel holding p, or false when p is not finite or too far out (|p/res| >=
/// 2^30). The key is floor(p_i * inv_resolution) with inv_resolution = 1 / resolution, in
/// float, exactly as every VoxelRing computes it. O(1).
[[nodiscard]] inline bool voxel_key(const Vec3& p, float inv_resolution, VoxelKey& key) {
  const float sx = p.x() * inv_resolution;
  const float sy = p.y() * inv_resolution;
  const float sz = p.z() * inv_resolution;
  // Written so that NaN fails every comparison and is rejected.
  if (!(std::fabs(sx) < kMaxKeyMagnitude && std::fabs(sy) < kMaxKeyMagnitude &&
        std::fabs(sz) < kMaxKeyMagnitude)) {
    return false;
  }
  key = VoxelKey{floor_to_int(sx), floor_to_int(sy), floor_to_int(sz)};
  return true;
}

/// Amanatides-Woo traversal of the segment a -> b through voxels of edge `resolution`: calls
/// visit(const VoxelKey&) for every voxel from key(a) up to but NOT including key(b), in
/// order, each face-adjacent to the previous one (OctoMap's computeRayKeys convention: nothing
/// when both ends share a voxel). Ties between axes step the higher axis first, as OctoMap.
/// The walk is forced to end exactly in key(b) after |dkx| + |dky| + |dkz| steps, so rounding
/// can never make it overshoot or loop. visit returns false to stop early. Returns the number
/// of voxels visited; 0 when a or b is invalid (see voxel_key). O(steps), no allocation.
template <class Visit>
std::uint32_t traverse_ray(const Vec3& a, const Vec3& b, float resolution, Visit&& visit) {
  const float inv = 1.0f / resolution;
  VoxelKey ka;
  VoxelKey kb;
  if (!voxel_key(a, inv, ka) || !voxel_key(b, inv, kb)) return 0;
  std::int32_t k[3] = {ka.x, ka.y, ka.z};
  const std::int32_t end[3] = {kb.x, kb.y, kb.z};
  std::int32_t step[3];
  std::uint32_t left[3];
  float t_max[3];
  float t_delta[3];
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::uint32_t total = 0;
  for (int i = 0; i < 3; ++i) {
    const float d = b(i) - a(i);
    if (end[i] == k[i]) {
      step[i] = 0;
      left[i] = 0;
      t_max[i] = kInf;
      t_delta[i] = kInf;
      continue;
    }
    // Different keys imply a(i) != b(i), so d != 0 and its sign matches the step.
    step[i] = end[i] > k[i] ? 1 : -1;
    left[i] = static_cast<std::uint32_t>(end[i] > k[i] ? end[i] - k[i] : k[i] - end[i]);
    const float border = static_cast<float>(step[i] > 0 ? k[i] + 1 : k[i]) * resolution;
    t_max[i] = (border - a(i)) / d;
    t_delta[i] = resolution / std::fabs(d);
    total += left[i];
  }
  if (total == 0) return 0;
  std::uint32_t visited = 1;
  VoxelKey cur{k[0], k[1], k[2]};
  if (!visit(cur)) return visited;
  // Registers only and selects instead of branches: the axis choice is unpredictable, and a
  // mispredicted branch per step would cost more than the rest of the step.
  float tx = t_max[0], ty = t_max[1], tz = t_max[2];
  std::uint32_t lx = left[0], ly = left[1], lz = left[2];
  for (std::uint32_t s = 1; s < total; ++s) {
    const bool x_first = tx < ty;  // tie x/y: y, tie with z: z (OctoMap's order)
    const bool bx = x_first && tx < tz;
    const bool by = !x_first && ty < tz;
    const bool bz = !bx && !by;
    cur.x += bx ? step[0] : 0;
    cur.y += by ? step[1] : 0;
    cur.z += bz ? step[2] : 0;
    lx -= bx ? 1u : 0u;
    ly -= by ? 1u : 0u;
    lz -= bz ? 1u : 0u;
    tx = bx ? (lx == 0 ? kInf : tx + t_delta[0]) : tx;
    ty = by ? (ly == 0 ? kInf : ty + t_delta[1]) : ty;
    tz = bz ? (lz == 0 ? kInf : tz + t_delta[2]) : tz;
    ++visited;
    if (!visit(cur)) return visited;
  }
  return visited;
}

/// Update model of a map. Log-odds are stored in units of kLogOddsQuantum (1/32), rounded to
/// nearest, so each value must lie within about +-3.96.
struct MapParams {
  float hit = 0.85f;            ///< log-odds added to an end voxel (OctoMap: prob 0.7)
  float miss = -0.4f;           ///< log-odds added to a voxel a ray passes (prob 0.4)
  float clamp_min = -2.0f;      ///< lower clamp (prob 0.1192)
  float clamp_max = 3.5f;       ///< upper clamp (prob 0.971)
  float occupied_above = 0.0f;  ///< a known voxel is Occupied when its log-odds exceed this
  float max_range = 4.5f;       ///< m; longer rays clear up to this range and mark nothing
};

inline constexpr float kLogOddsQuantum = 1.0f / 32.0f;
/// The stored value of an unknown voxel.
inline constexpr std::int8_t kUnknownLogOdds = -128;

/// round(x / kLogOddsQuantum), halves away from zero, for |x| < 4. O(1).
[[nodiscard]] inline std::int32_t quantise_log_odds(float x) {
  const float q = x * 32.0f;
  return q >= 0.0f ? floor_to_int(q + 0.5f) : -floor_to_int(-q + 0.5f);
}

enum class MapError : std::uint8_t {
  None = 0,
  BadResolution,        ///< resolution not finite or not in (0, 100] m
  BadParams,            ///< log-odds out of range / inconsistent, or max_range not in (0, 1e4] m
  NonFiniteInput,       ///< a NaN/Inf (or absurdly far) origin or recentre position
  OriginOutsideWindow,  ///< insert(): the sensor origin is not inside the window
  BadBatch,             ///< insert(): null points with count > 0, or more than 2^31 points
};

/// Work done by one insert() call.
struct InsertStats {
  std::uint32_t points = 0;            ///< points offered
  std::uint32_t rejected = 0;          ///< NaN/Inf/overflowing points: counted, never written
  std::uint32_t beyond_range = 0;      ///< points past max_range: cleared up to it, marked nothing
  std::uint32_t rays_cast = 0;         ///< rays actually traversed
  std::uint32_t duplicate_ends = 0;    ///< points whose end voxel already had a ray this batch
  std::uint32_t rays_clipped = 0;      ///< rays that left the window before their end voxel
  std::uint32_t voxels_traversed = 0;  ///< voxels visited by all rays, inside the window
  std::uint32_t occupied_updates = 0;  ///< voxels given a hit
  std::uint32_t free_updates = 0;      ///< voxels given a miss
};

/// The rolling window. NX, NY, NZ: voxels per axis, powers of two, at least 4; Lanes: walk
/// rays four at a time in vector lanes (same map, see kVoxelRingLanes). The resolution
/// is a run-time value (configure()). Construction leaves every voxel unknown, at resolution
/// 0.10 m, default MapParams, window centred on the world origin; it touches the whole storage
/// once (O(NX*NY*NZ)), so place large windows in static storage, not on the stack.
template <std::uint32_t NX, std::uint32_t NY, std::uint32_t NZ, bool Lanes = kVoxelRingLanes>
class VoxelRing {
  static constexpr bool is_pow2(std::uint32_t n) { return n >= 4 && (n & (n - 1)) == 0; }
  static_assert(is_pow2(NX) && is_pow2(NY) && is_pow2(NZ), "voxels per axis: powers of two, >= 4");
  static_assert(static_cast<std::uint64_t>(NX) * NY * NZ <= (1ull << 30), "window too large");

  static constexpr std::uint32_t log2(std::uint32_t n) { return n <= 1 ? 0 : 1 + log2(n >> 1); }
  // Bricks of 4 x 4 x 4 slots: one 64-bit word per brick for each batch bitmap.
  static constexpr std::uint32_t kBx = NX / 4;
  static constexpr std::uint32_t kBy = NY / 4;
  static constexpr std::uint32_t kBz = NZ / 4;
  static constexpr std::uint32_t kLogBy = log2(kBy);
  static constexpr std::uint32_t kLogBz = log2(kBz);
  static constexpr std::uint32_t kBricks = kBx * kBy * kBz;

 public:
  static constexpr std::uint32_t kVoxels = NX * NY * NZ;
  static constexpr std::uint32_t size_x() { return NX; }
  static constexpr std::uint32_t size_y() { return NY; }
  static constexpr std::uint32_t size_z() { return NZ; }

  VoxelRing() { (void)configure(0.1f, MapParams{}, Vec3::Zero()); }

  /// Sets resolution and update model, forgets every voxel (all unknown) and centres the
  /// window on `centre`. On error nothing changes. O(NX*NY*NZ) (clears the storage).
  MapError configure(float resolution, const MapParams& params, const Vec3& centre) {
    if (!(std::isfinite(resolution) && resolution > 0.0f && resolution <= 100.0f)) {
      return MapError::BadResolution;
    }
    const std::int32_t hit = quantise_log_odds_checked(params.hit);
    const std::int32_t miss = quantise_log_odds_checked(params.miss);
    const std::int32_t lo = quantise_log_odds_checked(params.clamp_min);
    const std::int32_t hi = quantise_log_odds_checked(params.clamp_max);
    const std::int32_t thr = quantise_log_odds_checked(params.occupied_above);
    if (hit < 1 || hit > 127 || miss > -1 || miss < -127 || lo < -127 || hi > 127 || lo > 0 || hi < 0 ||
        lo >= hi || thr < lo || thr >= hi ||
        !(std::isfinite(params.max_range) && params.max_range > 0.0f && params.max_range <= 1e4f)) {
      return MapError::BadParams;
    }
    VoxelKey c;
    if (!voxel_key(centre, 1.0f / resolution, c)) return MapError::NonFiniteInput;
    resolution_ = resolution;
    inv_resolution_ = 1.0f / resolution;
    params_ = params;
    hit_q_ = hit;
    miss_q_ = miss;
    clamp_lo_q_ = lo;
    clamp_hi_q_ = hi;
    threshold_q_ = thr;
    max_range2_ = params.max_range * params.max_range;
    origin_ = VoxelKey{c.x - static_cast<std::int32_t>(NX / 2), c.y - static_cast<std::int32_t>(NY / 2),
                       c.z - static_cast<std::int32_t>(NZ / 2)};
    clear_all();
    std::memset(occ_bits_, 0, sizeof(occ_bits_));
    std::memset(free_bits_, 0, sizeof(free_bits_));
    std::memset(ray_bits_, 0, sizeof(ray_bits_));
    return MapError::None;
  }

  // ---- the planner's queries (map_query.hpp) ----------------------------------------------

  /// Voxel edge in m. O(1).
  [[nodiscard]] float resolution() const { return resolution_; }

  /// True when p is finite and its voxel is inside the window. O(1).
  [[nodiscard]] bool in_window(const Vec3& p) const {
    VoxelKey k;
    return voxel_key(p, inv_resolution_, k) && key_in_window(k);
  }

  /// State of the voxel holding p; Unknown outside the window or for non-finite p. O(1).
  [[nodiscard]] Occupancy at(const Vec3& p) const {
    VoxelKey k;
    if (!voxel_key(p, inv_resolution_, k)) return Occupancy::Unknown;
    return at_key(k);
  }

  /// Worst state (Occupied > Unknown > Free) over every voxel whose cube comes within `radius`
  /// of p (closest point of the cube at distance <= radius; radius 0 is the voxel holding p).
  /// Voxels outside the window count as Unknown; non-finite input or negative radius answers
  /// Unknown. Cost: O(bricks of 4^3 voxels overlapping the ball's bounding box) with two mask
  /// reads each (bricks whose queried part is free, or cannot change the answer, need no
  /// geometry), plus one box-distance test per occupied or unknown voxel of the partly covered
  /// bricks; stops at the first occupied voxel. Never allocates, reads only.
  [[nodiscard]] Occupancy around(const Vec3& p, float radius) const {
    if (!(radius >= 0.0f) || !std::isfinite(radius) || !all_finite(p)) return Occupancy::Unknown;
    VoxelKey lo;
    VoxelKey hi;
    const Vec3 r = Vec3::Constant(radius);
    if (!voxel_key(p - r, inv_resolution_, lo) || !voxel_key(p + r, inv_resolution_, hi)) {
      return Occupancy::Unknown;
    }
    const float r2 = radius * radius;
    const float c[3] = {p.x(), p.y(), p.z()};
    return scan_region(lo, hi, [&](const float blo[3], const float bhi[3], Reach test) -> Cover {
      // Squared distance from p to the box [blo, bhi] (exact, so a voxel and a part agree);
      // for a part also to its farthest point.
      float d2 = 0.0f;
      float far2 = 0.0f;
      for (int i = 0; i < 3; ++i) {
        const float g = c[i] < blo[i] ? blo[i] - c[i] : (c[i] > bhi[i] ? c[i] - bhi[i] : 0.0f);
        d2 += g * g;
        const float g0 = c[i] - blo[i];
        const float g1 = bhi[i] - c[i];
        const float gf = g0 > g1 ? g0 : g1;
        far2 += gf * gf;
      }
      if (!(d2 <= r2)) return Cover::None;
      return test == Reach::Part && far2 <= r2 ? Cover::All : Cover::Some;
    });
  }

  /// Worst state over every voxel whose cube comes within `radius` of the segment ab (the
  /// swept volume of a sphere of that radius). along(a, a, r) == around(a, r), and so is a
  /// segment shorter than 1 um. Same answers for out-of-window / bad input as around().
  /// Cost: like around() over the segment's bounding box dilated by radius. A brick is passed
  /// over on its centre's distance to the segment; an occupied or unknown voxel is decided by
  /// its centre's squared distance (about 20 flops, no sqrt, no division) unless its centre
  /// lies in the thin shell where that is not enough (within radius + 0.5 res .. radius +
  /// 0.87 res), where two bounds (about 30 flops) and, failing them, an exact segment-to-cube
  /// distance (about 100 flops) decide. Never allocates, reads only.
  [[nodiscard]] Occupancy along(const Vec3& a, const Vec3& b, float radius) const {
    if (!(radius >= 0.0f) || !std::isfinite(radius) || !all_finite(a) || !all_finite(b)) {
      return Occupancy::Unknown;
    }
    const float pa[3] = {a.x(), a.y(), a.z()};
    const float d[3] = {b.x() - a.x(), b.y() - a.y(), b.z() - a.z()};
    const float dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (!(dd >= 1e-12f)) return around(a, radius);  // a point (also keeps 1 / dd finite)
    VoxelKey lo;
    VoxelKey hi;
    const Vec3 r = Vec3::Constant(radius);
    if (!voxel_key(a.cwiseMin(b) - r, inv_resolution_, lo) ||
        !voxel_key(a.cwiseMax(b) + r, inv_resolution_, hi)) {
      return Occupancy::Unknown;
    }
    const float inv_dd = 1.0f / dd;
    // A voxel whose centre is within radius + res / 2 (the inscribed ball) is reached; one
    // whose centre is beyond radius + res * sqrt(3) / 2 (the circumscribed ball) is not.
    const float res = resolution_;
    const float sure = radius + 0.5f * res;
    const float never = radius + 0.8660254f * res;
    const float sure2 = sure * sure;
    const float never2 = never * never;
    return scan_region(lo, hi, [&](const float blo[3], const float bhi[3], Reach test) -> Cover {
      float cen[3];
      float half2 = 0.0f;
      for (int i = 0; i < 3; ++i) {
        cen[i] = 0.5f * (blo[i] + bhi[i]);
        const float h = 0.5f * (bhi[i] - blo[i]);
        half2 += h * h;
      }
      const float dc2 = point_segment_distance2(cen, pa, d, inv_dd);
      if (test == Reach::Touches) {  // one voxel
        if (dc2 <= sure2) return Cover::Some;
        if (dc2 > never2) return Cover::None;
        return voxel_in_shell_reached(cen, blo, bhi, pa, d, inv_dd, radius) ? Cover::Some : Cover::None;
      }
      const float half = std::sqrt(half2);
      if (dc2 > (radius + half) * (radius + half)) return Cover::None;  // beyond the circumscribed ball
      return radius >= half && dc2 <= (radius - half) * (radius - half) ? Cover::All : Cover::Some;
    });
  }

  // ---- updates -----------------------------------------------------------------------------

  /// Integrates `count` points seen from sensor `origin` (see the file comment). NaN/Inf points
  /// are counted in `rejected` and never written; points farther than max_range clear free
  /// space up to max_range along their direction and mark nothing; rays stop where they leave
  /// the window; one ray per distinct in-window end voxel. The origin must be inside the
  /// window (error OriginOutsideWindow otherwise, and nothing changes).
  /// Cost: O(count) for the points (a floor per axis each, four points per vector operation
  /// where the target has 128-bit vectors; a few bit operations more for a point that does
  /// not repeat the end voxel of the one before it) + O(voxels traversed) for the rays (one
  /// bit-or each) + O(bricks of the window within max_range of the origin, three words each)
  /// to find the touched bricks + O(touched voxels) to apply (each updated once; with vector
  /// lanes a touched brick's 64 cells take four vector passes). Never allocates; with vector
  /// lanes it keeps a block of 64 points on the stack (about 2.3 KiB).
  Result<InsertStats, MapError> insert(const Vec3& origin, const Vec3* points, std::size_t count) {
    if (count > 0 && points == nullptr) return Result<InsertStats, MapError>::fail(MapError::BadBatch);
    if (count > (std::size_t{1} << 31)) return Result<InsertStats, MapError>::fail(MapError::BadBatch);
    VoxelKey ko;
    if (!voxel_key(origin, inv_resolution_, ko)) {
      return Result<InsertStats, MapError>::fail(MapError::NonFiniteInput);
    }
    if (!key_in_window(ko)) return Result<InsertStats, MapError>::fail(MapError::OriginOutsideWindow);

    InsertStats st;
    st.points = static_cast<std::uint32_t>(count);
    InsertStats walked;  // the walks' counts, apart so that st's stay in registers
    const float o[3] = {origin.x(), origin.y(), origin.z()};
    const std::uint32_t start = index_of(ko);
    // Neighbouring pixels mostly end in the same voxel: remember the last end voxel.
    LastEnd last;
    std::size_t i = 0;
    if constexpr (Lanes) {
      if (ends_fit(origin)) {
        i = take_lanes<false>(points, count, o, ko, start, last, st, walked);
      } else {
        i = take_lanes<true>(points, count, o, ko, start, last, st, walked);
      }
    }
    for (; i < count; ++i) {
      float e[3];
      float sk[3];
      bool finite = false;
      const bool hit = end_one(points[i], o, e, sk, finite);
      if (!finite) {  // a NaN/Inf coordinate
        ++st.rejected;
        continue;
      }
      if (!(std::fabs(sk[0]) < kMaxKeyMagnitude && std::fabs(sk[1]) < kMaxKeyMagnitude &&
            std::fabs(sk[2]) < kMaxKeyMagnitude)) {  // a far end at a tiny resolution overflows the key
        ++st.rejected;                               // (found by fuzz_voxel_ring)
        continue;
      }
      const VoxelKey ke{floor_to_int(sk[0]), floor_to_int(sk[1]), floor_to_int(sk[2])};
      if (last.valid && ke == last.key && (last.hit || !hit)) {  // a repeat: what note_end() would do
        st.beyond_range += hit ? 0u : 1u;
        ++st.duplicate_ends;
        continue;
      }
      if (note_end(hit, ke, last, st)) {
        cast_ray(o, e, ko, ke, start, walked);
        ++st.rays_cast;
      }
    }
    if constexpr (Lanes) walk_queued(walked);
    st.voxels_traversed = walked.voxels_traversed;
    st.rays_clipped = walked.rays_clipped;
    apply_batch(origin, st);
    return Result<InsertStats, MapError>::ok(st);
  }

  /// Moves the window so that `position` lies in its centre voxel (origin = key(position) -
  /// N/2 per axis), by whole voxels. Every slab of slots that leaves the window is reset to
  /// unknown; a shift of N or more on any axis resets everything. Returns the number of voxel
  /// slots cleared. Cost: O(slabs cleared x slab area), with all-unknown bricks skipped 16
  /// slots at a time; O(1) when the centre voxel is unchanged. Never allocates.
  Result<std::uint32_t, MapError> recentre(const Vec3& position) {
    VoxelKey c;
    if (!voxel_key(position, inv_resolution_, c)) {
      return Result<std::uint32_t, MapError>::fail(MapError::NonFiniteInput);
    }
    const VoxelKey next{c.x - static_cast<std::int32_t>(NX / 2), c.y - static_cast<std::int32_t>(NY / 2),
                        c.z - static_cast<std::int32_t>(NZ / 2)};
    const std::int64_t dx = static_cast<std::int64_t>(next.x) - origin_.x;
    const std::int64_t dy = static_cast<std::int64_t>(next.y) - origin_.y;
    const std::int64_t dz = static_cast<std::int64_t>(next.z) - origin_.z;
    std::uint32_t cleared = 0;
    if (abs64(dx) >= NX || abs64(dy) >= NY || abs64(dz) >= NZ) {
      clear_all();
      cleared = kVoxels;
    } else {
      cleared += clear_leaving(0, origin_.x, dx, NX);
      cleared += clear_leaving(1, origin_.y, dy, NY);
      cleared += clear_leaving(2, origin_.z, dz, NZ);
    }
    origin_ = next;
    return Result<std::uint32_t, MapError>::ok(cleared);
  }

  /// Marks free the *unknown* voxels whose centre lies within `radius` of `centre` (one miss,
  /// as if a ray had passed); known voxels, occupied ones above all, are left alone. For the
  /// space the vehicle itself fills, which no sensor sees. Returns the voxels changed; 0 for
  /// non-finite input or a negative radius. Cost: O((2 * radius / resolution + 1)^3), never
  /// allocates.
  std::uint32_t mark_free(const Vec3& centre, float radius) {
    if (!(radius >= 0.0f) || !std::isfinite(radius) || !all_finite(centre)) return 0;
    const float r2 = radius * radius;
    return mark_free_in(centre - Vec3::Constant(radius), centre + Vec3::Constant(radius),
                        [&](const Vec3& c) { return (c - centre).squaredNorm() <= r2; });
  }

  /// The same for a vertical cylinder: the unknown voxels whose centre lies within `radius` of
  /// the vertical through `centre` and from `below` under it to `above` over it. For a take-off
  /// spot, which is clear beside the vehicle but not necessarily above or below it. 0 for
  /// non-finite input or a negative extent. Cost: O((2 * radius / resolution + 1)^2 x
  /// ((below + above) / resolution + 1)), never allocates.
  std::uint32_t mark_free_column(const Vec3& centre, float radius, float below, float above) {
    if (!(radius >= 0.0f && below >= 0.0f && above >= 0.0f) || !std::isfinite(radius + below + above) ||
        !all_finite(centre)) {
      return 0;
    }
    const float r2 = radius * radius;
    return mark_free_in(centre - Vec3(radius, radius, below), centre + Vec3(radius, radius, above),
                        [&](const Vec3& c) {
                          const float dx = c.x() - centre.x(), dy = c.y() - centre.y();
                          return dx * dx + dy * dy <= r2;
                        });
  }

  // ---- inspection (tests, benchmarks, telemetry) -------------------------------------------

  /// Key of the window's minimum corner. O(1).
  [[nodiscard]] VoxelKey window_origin() const { return origin_; }
  [[nodiscard]] const MapParams& params() const { return params_; }
  [[nodiscard]] bool key_in_window(const VoxelKey& k) const {
    return static_cast<std::uint32_t>(k.x - origin_.x) < NX &&
           static_cast<std::uint32_t>(k.y - origin_.y) < NY &&
           static_cast<std::uint32_t>(k.z - origin_.z) < NZ;
  }
  /// State of one voxel by key; Unknown outside the window. O(1).
  [[nodiscard]] Occupancy at_key(const VoxelKey& k) const {
    if (!key_in_window(k)) return Occupancy::Unknown;
    return classify(cells_[index_of(k)]);
  }
  /// Stored log-odds of one voxel in units of kLogOddsQuantum; kUnknownLogOdds when unknown
  /// or outside the window. O(1).
  [[nodiscard]] std::int8_t log_odds_q(const VoxelKey& k) const {
    return key_in_window(k) ? cells_[index_of(k)] : kUnknownLogOdds;
  }
  /// The masks of the 4 x 4 x 4 brick of slots holding key k, as kept by every update: bit
  /// ((x & 3) << 4) | ((y & 3) << 2) | (z & 3) stands for key (x, y, z) of that brick; set in
  /// `occupied` / `free` when that voxel is; in neither: unknown. For keys in the window. O(1).
  struct BrickMasks {
    std::uint64_t occupied = 0;
    std::uint64_t free = 0;
  };
  [[nodiscard]] BrickMasks brick_masks(const VoxelKey& k) const {
    const std::uint32_t b = brick_of(k);
    return BrickMasks{occ_mask_[b], free_mask_[b]};
  }
  /// Voxels in the window in state s (kept up to date by every update). O(1).
  [[nodiscard]] std::uint32_t count(Occupancy s) const {
    if (s == Occupancy::Occupied) return total_occ_;
    if (s == Occupancy::Free) return total_free_;
    return kVoxels - total_occ_ - total_free_;
  }

 private:
  static std::int64_t abs64(std::int64_t v) { return v < 0 ? -v : v; }

  // Out-of-range input maps to a value configure() rejects.
  static std::int32_t quantise_log_odds_checked(float x) {
    if (!(std::fabs(x) <= 3.97f)) return 1000;
    return quantise_log_odds(x);
  }

  [[nodiscard]] Occupancy classify(std::int8_t v) const {
    if (v == kUnknownLogOdds) return Occupancy::Unknown;
    return v > threshold_q_ ? Occupancy::Occupied : Occupancy::Free;
  }

  static constexpr std::uint32_t brick_index(std::uint32_t sx, std::uint32_t sy, std::uint32_t sz) {
    return ((sx >> 2) << (kLogBy + kLogBz)) | ((sy >> 2) << kLogBz) | (sz >> 2);
  }
  static constexpr std::uint32_t local_index(std::uint32_t sx, std::uint32_t sy, std::uint32_t sz) {
    return ((sx & 3u) << 4) | ((sy & 3u) << 2) | (sz & 3u);
  }
  static std::uint32_t slot_x(std::int32_t k) { return static_cast<std::uint32_t>(k) & (NX - 1); }
  static std::uint32_t slot_y(std::int32_t k) { return static_cast<std::uint32_t>(k) & (NY - 1); }
  static std::uint32_t slot_z(std::int32_t k) { return static_cast<std::uint32_t>(k) & (NZ - 1); }
  static std::uint32_t brick_of(const VoxelKey& k) {
    return brick_index(slot_x(k.x), slot_y(k.y), slot_z(k.z));
  }
  static std::uint32_t local_of(const VoxelKey& k) {
    return local_index(slot_x(k.x), slot_y(k.y), slot_z(k.z));
  }
  static std::uint32_t index_of(const VoxelKey& k) { return (brick_of(k) << 6) | local_of(k); }

  // Sets one cell and keeps the brick masks and window counts in step. O(1).
  void set_cell(std::uint32_t brick, std::uint32_t idx, std::int8_t v) {
    const Occupancy before = classify(cells_[idx]);
    const Occupancy after = classify(v);
    cells_[idx] = v;
    if (before == after) return;
    const std::uint64_t bit = std::uint64_t{1} << (idx & 63u);
    if (before == Occupancy::Occupied) {
      occ_mask_[brick] &= ~bit;
      --total_occ_;
    } else if (before == Occupancy::Free) {
      free_mask_[brick] &= ~bit;
      --total_free_;
    }
    if (after == Occupancy::Occupied) {
      occ_mask_[brick] |= bit;
      ++total_occ_;
    } else if (after == Occupancy::Free) {
      free_mask_[brick] |= bit;
      ++total_free_;
    }
  }

  // A cell's value after adding delta (unknown counts as 0), clamped. O(1).
  [[nodiscard]] std::int8_t updated(std::int8_t v, std::int32_t delta) const {
    std::int32_t n = (v == kUnknownLogOdds ? 0 : v) + delta;
    n = n < clamp_lo_q_ ? clamp_lo_q_ : (n > clamp_hi_q_ ? clamp_hi_q_ : n);
    return static_cast<std::int8_t>(n);
  }

  void update_cell(std::uint32_t brick, std::uint32_t idx, std::int32_t delta) {
    set_cell(brick, idx, updated(cells_[idx], delta));
  }

  // Slot index of key k split by axis: idx = index_of(k) = x | y | z with the bits of each
  // axis in its own positions (kAxisMask), so one axis steps up with a carry through the
  // others' bits, ((v | ~M) + 1) & M, and the ring wraps by itself (step_bits()).
  static constexpr std::uint32_t kAxisMask[3] = {(3u << 4) | ((kBx - 1) << (6 + kLogBy + kLogBz)),
                                                 (3u << 2) | ((kBy - 1) << (6 + kLogBz)),
                                                 3u | ((kBz - 1) << 6)};

  // Walks the ray a -> b as traverse_ray() does (the same float operations, so the same
  // voxels) and marks in free_bits_ every voxel it visits inside the window; stops where the
  // ray leaves the window. Counts the voxels marked and the clipped ray in st; with Lanes the
  // walk waits in queue_ until kQueue rays are there or the batch ends (walk_queued()).
  // O(voxels visited).
  // ka, kb: the keys of a and b, start: index_of(ka).
  void cast_ray(const float a[3], const float b[3], const VoxelKey& ka, const VoxelKey& kb,
                std::uint32_t start, InsertStats& st) {
    const float res = resolution_;
    const std::int32_t k[3] = {ka.x, ka.y, ka.z};
    const std::int32_t end[3] = {kb.x, kb.y, kb.z};
    const std::int32_t lo[3] = {origin_.x, origin_.y, origin_.z};
    const std::int32_t n[3] = {static_cast<std::int32_t>(NX), static_cast<std::int32_t>(NY),
                               static_cast<std::int32_t>(NZ)};
    constexpr float kInf = std::numeric_limits<float>::infinity();
    Walk w{};
    const std::uint32_t end_index = index_of(kb);
    std::uint32_t total = 0;
    bool may_leave = false;
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t v = start & kAxisMask[i];
      w.u[i] = v;
      w.u_end[i] = v;
      if (end[i] == k[i]) {
        w.t[i] = kInf;
        w.dt[i] = kInf;
        continue;  // c = 0: the axis never steps
      }
      // Different keys imply a(i) != b(i), so d != 0 and its sign matches the step.
      const float d = b[i] - a[i];
      const bool up = end[i] > k[i];
      const auto left = static_cast<std::uint32_t>(up ? end[i] - k[i] : k[i] - end[i]);
      const auto room = static_cast<std::uint32_t>(up ? lo[i] + n[i] - 1 - k[i] : k[i] - lo[i]);
      // On an axis where the ray leaves the window, the counter runs down to kLeaves at the
      // step that leaves; elsewhere to 0 at the axis's last step.
      w.c[i] = left > room ? (room + 1) | kLeaves : left;
      may_leave = may_leave || left > room;
      const std::uint32_t v_end = end_index & kAxisMask[i];
      w.u_end[i] = v_end;
      if (!up) {  // walk down as up on the inverted bits
        w.u[i] = ~v & kAxisMask[i];
        w.u_end[i] = ~v_end & kAxisMask[i];
        w.flip |= kAxisMask[i];
      }
      const float border = static_cast<float>(up ? k[i] + 1 : k[i]) * res;
      w.t[i] = (border - a[i]) / d;
      w.dt[i] = res / std::fabs(d);
      total += left;
    }
    if (total == 0) return;
    w.total = total;
    w.may_leave = may_leave;
    mark_free(start);
    if constexpr (Lanes) {
      queue_[queued_] = w;
      if (++queued_ == kQueue) walk_queued(st);
      return;
    }
    const std::uint32_t marked = may_leave ? walk<true>(w) : walk<false>(w);
    st.voxels_traversed += marked;
    if (marked < total) ++st.rays_clipped;
  }

  // One ray's walk state after its first voxel (see cast_ray()). Per axis: the ray parameter
  // t of the next voxel border and its increment dt; a counter c of the steps left (0: t is
  // +inf from then on) or, on an axis where the ray leaves the window, of the steps until it
  // does, plus kLeaves; the axis's slot index bits u, inverted (flip) on an axis that walks
  // down, so that every step is an increment with a carry through the other axes' bits.
  static constexpr std::uint32_t kLeaves = 0x80000000u;
  struct Walk {
    float t[3];
    float dt[3];
    std::uint32_t c[3];
    std::uint32_t u[3];
    std::uint32_t u_end[3];  // u at the end voxel (an axis that does not leave the window)
    std::uint32_t flip;      // slot index = (u[0] | u[1] | u[2]) ^ flip
    std::uint32_t total;     // voxels to visit when nothing leaves the window
    bool may_leave;
  };

  // The next slot index bits of an axis (mask m) after one step. O(1).
  static std::uint32_t step_bits(std::uint32_t u, std::uint32_t m) { return ((u | ~m) + 1u) & m; }

  // Steps w until w.total voxels are marked or, with Clip, until it leaves the window.
  // Returns the voxels marked, the first one included.
  template <bool Clip>
  std::uint32_t walk(const Walk& w) {
    const std::uint32_t total = w.total;
    constexpr float kInf = std::numeric_limits<float>::infinity();
    float tx = w.t[0], ty = w.t[1], tz = w.t[2];
    std::uint32_t cx = w.c[0], cy = w.c[1], cz = w.c[2];
    std::uint32_t ux = w.u[0], uy = w.u[1], uz = w.u[2];
    std::uint32_t s = 1;
    for (; s < total; ++s) {
      const bool x_first = tx < ty;  // tie x/y: y, tie with z: z (OctoMap's order)
      if (x_first && tx < tz) {
        ux = step_bits(ux, kAxisMask[0]);
        tx = --cx == 0 ? kInf : tx + w.dt[0];
        if (Clip && cx == kLeaves) break;
      } else if (!x_first && ty < tz) {
        uy = step_bits(uy, kAxisMask[1]);
        ty = --cy == 0 ? kInf : ty + w.dt[1];
        if (Clip && cy == kLeaves) break;
      } else {
        uz = step_bits(uz, kAxisMask[2]);
        tz = --cz == 0 ? kInf : tz + w.dt[2];
        if (Clip && cz == kLeaves) break;
      }
      mark_free((ux | uy | uz) ^ w.flip);
    }
    return s;
  }

  // One miss into each unknown voxel of the box lo..hi (map frame) whose centre `inside`
  // accepts; the box's z bounds it exactly, `inside` shapes it across.
  template <class Inside>
  std::uint32_t mark_free_in(const Vec3& lo_m, const Vec3& hi_m, const Inside& inside) {
    VoxelKey lo;
    VoxelKey hi;
    if (!voxel_key(lo_m, inv_resolution_, lo) || !voxel_key(hi_m, inv_resolution_, hi)) return 0;
    std::uint32_t changed = 0;
    for (std::int32_t z = lo.z; z <= hi.z; ++z)
      for (std::int32_t y = lo.y; y <= hi.y; ++y)
        for (std::int32_t x = lo.x; x <= hi.x; ++x) {
          const VoxelKey k{x, y, z};
          if (!key_in_window(k)) continue;
          const std::uint32_t idx = index_of(k);
          if (cells_[idx] != kUnknownLogOdds) continue;
          const Vec3 c((static_cast<float>(x) + 0.5f) * resolution_,
                       (static_cast<float>(y) + 0.5f) * resolution_,
                       (static_cast<float>(z) + 0.5f) * resolution_);
          if (c.z() < lo_m.z() || c.z() > hi_m.z() || !inside(c)) continue;
          update_cell(brick_of(k), idx, miss_q_);
          ++changed;
        }
    return changed;
  }

  void mark_free(std::uint32_t idx) { free_bits_[idx >> 6] |= std::uint64_t{1} << (idx & 63u); }

  // Four rays at once, one per vector lane, each lane exactly the scalar walk() (the same
  // float operations, compared and selected per lane): the axis choice becomes masks instead
  // of mispredicted branches, and four walks overlap. A lane that is done or has left the
  // window stops moving and marks its last voxel again, which changes nothing. The lanes hold
  // the Walk fields, the slot index bits with the other axes' bits set so that a step is one
  // add.
  static constexpr int kLanes = 4;
  typedef float F4 __attribute__((vector_size(16)));
  typedef std::uint32_t U4 __attribute__((vector_size(16)));

  // Walks the queued rays, four at a time. The lanes of one walk take rays queue_[g],
  // queue_[g + groups], ...: rays found one after the other are neighbours that pass the same
  // free_bits_ words, and lanes that write one word in the same step wait on each other's
  // read-modify-write; rays a quarter of the queue apart part sooner.
  void walk_queued(InsertStats& st) {
    if constexpr (Lanes) {  // (without Lanes nothing is queued)
      const int groups = (queued_ + kLanes - 1) / kLanes;
      for (int g = 0; g < groups; ++g) {
        const Walk* lane[kLanes];
        int n = 0;
        bool clip = false;
        for (int j = 0; j < kLanes; ++j) {
          const int q = g + j * groups;
          if (q < queued_) {
            lane[n++] = &queue_[q];
            clip = clip || queue_[q].may_leave;
          }
        }
        if (clip) {
          walk_lanes<true>(lane, n, st);
        } else {
          walk_lanes<false>(lane, n, st);
        }
      }
      queued_ = 0;
    } else {
      (void)st;
    }
  }

  template <bool Clip>
  void walk_lanes(const Walk* const* lane, int queued, InsertStats& st) {
    // The lanes' fields, gathered as scalars first (then copied whole into the vectors).
    float tl[3][kLanes], dtl[3][kLanes];
    std::uint32_t cl[3][kLanes], wl[3][kLanes], wel[3][kLanes], flipl[kLanes];
    std::int32_t leftl[kLanes];  // steps per lane: the lane moves while it has steps left
    std::uint32_t longest = 0;
    for (int j = 0; j < kLanes; ++j) {
      const Walk& r = *lane[j < queued ? j : 0];
      for (int i = 0; i < 3; ++i) {
        tl[i][j] = r.t[i];
        dtl[i][j] = r.dt[i];
        cl[i][j] = r.c[i];
        wl[i][j] = r.u[i] | ~kAxisMask[i];
        wel[i][j] = r.u_end[i] | ~kAxisMask[i];
      }
      flipl[j] = r.flip | ~(kVoxels - 1);  // also clears the bits above the slot index
      // A clipped ray's length may pass 2^31; it leaves the window long before.
      const std::uint32_t steps = j < queued ? r.total - 1 : 0u;
      leftl[j] = static_cast<std::int32_t>(steps < 0x7FFFFFFFu ? steps : 0x7FFFFFFFu);
      longest =
          static_cast<std::uint32_t>(leftl[j]) > longest ? static_cast<std::uint32_t>(leftl[j]) : longest;
    }
    F4 t[3], dt[3];
    U4 c[3], w[3], w_end[3], flip;
    I4 left;
    std::memcpy(t, tl, sizeof(t));
    std::memcpy(dt, dtl, sizeof(dt));
    std::memcpy(c, cl, sizeof(c));
    std::memcpy(w, wl, sizeof(w));
    std::memcpy(w_end, wel, sizeof(w_end));
    std::memcpy(&flip, flipl, sizeof(flip));
    std::memcpy(&left, leftl, sizeof(left));
    const U4 leaves = {kLeaves, kLeaves, kLeaves, kLeaves};
    constexpr float kInf = std::numeric_limits<float>::infinity();
    const U4 inf = reinterpret_cast<U4>(F4{kInf, kInf, kInf, kInf});
    const U4 nm[3] = {U4{} + ~kAxisMask[0], U4{} + ~kAxisMask[1], U4{} + ~kAxisMask[2]};
    bool left_window[kLanes] = {false, false, false, false};
    for (std::uint32_t s = 0; s < longest; ++s) {
      const I4 moving = left > I4{};
      const I4 x_first = t[0] < t[1];  // tie x/y: y, tie with z: z
      U4 b[3];
      b[0] = reinterpret_cast<U4>(x_first & moving & (t[0] < t[2]));
      b[1] = reinterpret_cast<U4>(~x_first & moving & (t[1] < t[2]));
      b[2] = reinterpret_cast<U4>(moving) & ~(b[0] | b[1]);
      if (Clip) {
        for (int i = 0; i < 3; ++i) c[i] += b[i];  // a mask is all ones (-1) where the axis steps
        const U4 out =
            reinterpret_cast<U4>(moving) & ((c[0] == leaves) | (c[1] == leaves) | (c[2] == leaves));
        if (lane_bits(reinterpret_cast<I4>(out)) != 0) {
          for (int j = 0; j < queued; ++j) {
            if (out[j] == 0) continue;
            left_window[j] = true;
            st.voxels_traversed += s + 1;  // the lane's voxels so far
            ++st.rays_clipped;
          }
          left = reinterpret_cast<I4>(out) ? I4{} : left;
          for (int i = 0; i < 3; ++i) b[i] &= ~out;
        }
        // Every lane done or out of the window: the rest would only mark the last voxels again
        // (and `longest` counts a clipped ray's whole length, which may be billions of voxels).
        if (lane_bits(left > I4{}) == 0) break;
      }
      for (int i = 0; i < 3; ++i) {
        w[i] = (w[i] - b[i]) | nm[i];
        // Once an axis has made its last step its t is +inf: + inf keeps the others exact.
        const U4 done = Clip ? c[i] == 0 : w[i] == w_end[i];
        t[i] = (t[i] + reinterpret_cast<F4>(reinterpret_cast<U4>(dt[i]) & b[i])) +
               reinterpret_cast<F4>(inf & done);
      }
      left += moving;  // -1 where moving
      const U4 idx = (w[0] & w[1] & w[2]) ^ flip;
      for (int j = 0; j < kLanes; ++j) mark_free(idx[j]);
    }
    for (int j = 0; j < queued; ++j) {
      if (!left_window[j]) st.voxels_traversed += lane[j]->total;
    }
  }

  // The end of a point p seen from o, with the same float operations as take_lanes() has per
  // lane: finite: its squared distance len2 is finite; hit: it is within max_range, else its
  // end e is moved onto the ray at max_range; sk = e * (1 / resolution). O(1).
  bool end_one(const Vec3& p, const float o[3], float e[3], float sk[3], bool& finite) const {
    const float d[3] = {p.x() - o[0], p.y() - o[1], p.z() - o[2]};
    const float len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    finite = std::isfinite(len2);  // also catches any NaN/Inf coordinate
    const bool hit = len2 <= max_range2_;
    const float s = finite && !hit ? params_.max_range / std::sqrt(len2) : 0.0f;
    for (int i = 0; i < 3; ++i) {
      e[i] = hit ? p(i) : o[i] + d[i] * s;
      sk[i] = e[i] * inv_resolution_;
    }
    return hit;
  }

  typedef std::int32_t I4 __attribute__((vector_size(16)));
  // Bit j: lane j of m is set. O(1).
  static std::uint32_t lane_bits(I4 m) {
#if defined(__SSE2__)
    return static_cast<std::uint32_t>(_mm_movemask_ps(reinterpret_cast<__m128>(m)));
#else
    return static_cast<std::uint32_t>((m[0] & 1) | (m[1] & 2) | (m[2] & 4) | (m[3] & 8));
#endif
  }
  // Bits set in a 4-bit value. O(1).
  static std::uint32_t nibble_count(std::uint32_t m) {
    return static_cast<std::uint32_t>((0x4332322132212110ull >> (4u * (m & 0xFu))) & 0xFu);
  }
  // -(m[0] + m[1] + m[2] + m[3]) for lanes that count down from 0. O(1).
  static std::uint32_t lane_sum_negated(I4 m) {
    return 0u - static_cast<std::uint32_t>(m[0]) - static_cast<std::uint32_t>(m[1]) -
           static_cast<std::uint32_t>(m[2]) - static_cast<std::uint32_t>(m[3]);
  }
  // For each 4-bit lane mask, the lanes set in it in increasing order (then zeros).
  struct TakeLanes {
    std::uint8_t lane[16][kLanes];
  };
  static constexpr TakeLanes make_take_lanes() {
    TakeLanes t{};
    for (std::uint32_t m = 0; m < 16; ++m) {
      std::uint32_t n = 0;
      for (std::uint32_t j = 0; j < kLanes; ++j) {
        if ((m >> j) & 1u) t.lane[m][n++] = static_cast<std::uint8_t>(j);
      }
    }
    return t;
  }
  static constexpr TakeLanes kTakeLanes = make_take_lanes();
  // Each lane's predecessor: (a3, b0, b1, b2), in two shuffles of the kind SSE has. O(1).
  static I4 after(I4 a, I4 b) {
    return __builtin_shufflevector(__builtin_shufflevector(a, b, 3, 3, 4, 4), b, 0, 2, 5, 6);
  }
  // floor_to_int() per lane, for |x| < 2^30. O(1).
  static I4 floor_lanes(F4 x) {
    const I4 t = __builtin_convertvector(x, I4);
    return t + (__builtin_convertvector(t, F4) > x);  // -1 where truncation rounded up
  }
  static F4 sqrt_lanes(F4 x) {
#if defined(__SSE2__)
    return reinterpret_cast<F4>(_mm_sqrt_ps(reinterpret_cast<__m128>(x)));
#elif defined(__aarch64__)
    return reinterpret_cast<F4>(vsqrtq_f32(reinterpret_cast<float32x4_t>(x)));
#else
    for (int j = 0; j < kLanes; ++j) x[j] = std::sqrt(x[j]);
    return x;
#endif
  }

  // Four points, transposed, with what end_one() computes first: d = p - o, len2 = |d|^2
  // and the scale s = max_range / sqrt(len2) onto max_range. O(1).
  struct PointLanes {
    F4 p[3];
    F4 len2;
    F4 s;
  };
  static_assert(sizeof(Vec3) == 3 * sizeof(float), "points are packed float triples");
  PointLanes load_lanes(const Vec3* p, const float o[3]) const {
    F4 a, b, c;  // x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3: the four points' 48 bytes
    const auto* bytes = reinterpret_cast<const unsigned char*>(p);
    std::memcpy(&a, bytes, sizeof(a));
    std::memcpy(&b, bytes + sizeof(a), sizeof(b));
    std::memcpy(&c, bytes + 2 * sizeof(a), sizeof(c));
    // Each shuffle takes two lanes from its first operand, then two from its second (one
    // SSE shufps each).
    PointLanes r;
    r.p[0] = __builtin_shufflevector(a, __builtin_shufflevector(b, c, 2, 2, 5, 5), 0, 3, 4, 6);
    r.p[1] = __builtin_shufflevector(__builtin_shufflevector(a, b, 1, 1, 4, 4),
                                     __builtin_shufflevector(b, c, 3, 3, 6, 6), 0, 2, 4, 6);
    r.p[2] = __builtin_shufflevector(__builtin_shufflevector(a, b, 2, 2, 5, 5), c, 0, 2, 4, 7);
    F4 d[3];
    for (int i = 0; i < 3; ++i) d[i] = r.p[i] - o[i];
    r.len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    r.s = params_.max_range / sqrt_lanes(r.len2);
    return r;
  }

  // Whether the key of every finite end seen from o fits (|e / resolution| < 2^30): o's
  // scaled coordinates plus max_range in keys, with room for rounding, stay below. O(1).
  bool ends_fit(const Vec3& o) const {
    const float m = std::fabs(o.x() * inv_resolution_) + std::fabs(o.y() * inv_resolution_) +
                    std::fabs(o.z() * inv_resolution_) + params_.max_range * inv_resolution_;
    return m * 1.001f + 2.0f < 0.5f * kMaxKeyMagnitude;
  }

  // The end voxel of the last valid point of a batch, whether it is in the window and whether
  // a point ending there was a hit.
  struct LastEnd {
    VoxelKey key{};
    bool valid = false;
    bool hit = false;
  };

  // One point with a valid end of key ke, after the points that left `last`: marks the end
  // voxel occupied when a hit and counts the point; true when it is the first to reach its
  // end voxel (or that voxel is outside the window, where ends are not de-duplicated), so
  // that its ray is to be cast. Without branches but the caller's one on the answer: a point
  // repeating the last end voxel (same key, in the window, a hit or the point not) finds its
  // ray bit set and its occupied bit as it leaves it. O(1).
  bool note_end(bool hit, const VoxelKey& ke, LastEnd& last, InsertStats& st) {
    const bool valid = key_in_window(ke);
    const bool same = last.valid && ke == last.key;
    const std::uint32_t b = brick_of(ke);  // in range for any key; only written when valid
    const std::uint64_t bit = valid ? std::uint64_t{1} << local_of(ke) : 0;
    occ_bits_[b] |= hit ? bit : 0;
    const bool fresh = !valid || (ray_bits_[b] & bit) == 0;
    ray_bits_[b] |= bit;
    last.hit = (same && last.hit) || hit;
    last.key = ke;
    last.valid = valid;
    st.beyond_range += hit ? 0u : 1u;
    st.duplicate_ends += fresh ? 0u : 1u;
    return fresh;
  }

  // Points p[0 .. 4 m) for the largest such m <= count / 4, as insert()'s loop takes them
  // one at a time, with the same state `last` and counts. CheckFits: test that the keys fit
  // (ends_fit() says whether they surely do). Returns 4 m.
  // A block of groups of four at a time, in passes with no branch on the data, so that the
  // work of many points overlaps: their square roots and divisions; then their ends, keys and
  // which of them repeat the point before them (that point valid, in the window, with the
  // same key, and a hit or this point not), which are only counted; then note_end() on the
  // others, in order; then the rays of the points it marks as first.
  template <bool CheckFits>
  std::size_t take_lanes(const Vec3* points, std::size_t count, const float o[3], const VoxelKey& ko,
                         std::uint32_t start, LastEnd& last_end, InsertStats& counts, InsertStats& walked) {
    // Locals, so that nothing they might alias keeps them out of registers.
    LastEnd last = last_end;
    InsertStats st{};
    // The axes on which an end may lie outside the window: where the reach box does not fit.
    std::int64_t reach_lo[3];
    std::int64_t reach_hi[3];
    reach_box(Vec3(o[0], o[1], o[2]), reach_lo, reach_hi);
    const std::int64_t n[3] = {NX, NY, NZ};
    const std::int64_t win_lo[3] = {origin_.x, origin_.y, origin_.z};
    bool may_leave[3];
    for (int a = 0; a < 3; ++a) may_leave[a] = reach_lo[a] < win_lo[a] || reach_hi[a] > win_lo[a] + n[a] - 1;
    const I4 wlo[3] = {I4{} + origin_.x, I4{} + origin_.y, I4{} + origin_.z};
    const I4 wout[3] = {I4{} + static_cast<std::int32_t>(~(NX - 1)),
                        I4{} + static_cast<std::int32_t>(~(NY - 1)),
                        I4{} + static_cast<std::int32_t>(~(NZ - 1))};
    // Lane 3: the point before the group, from the state `last`.
    I4 prev_k[3] = {I4{} + last.key.x, I4{} + last.key.y, I4{} + last.key.z};
    I4 prev_ok = I4{} - static_cast<std::int32_t>(last.valid);
    I4 prev_hit = I4{} - static_cast<std::int32_t>(last.hit);
    constexpr std::size_t kBlock = 16;
    PointLanes pl[kBlock];
    I4 keys[kBlock][3];
    std::uint32_t hits[kBlock];
    // (group << 2) | lane of the points to note_end(), four bytes written at a time
    std::uint8_t todo[kBlock * kLanes + kLanes - 1];
    std::uint8_t fresh[kBlock * kLanes];  // of the points whose ray is cast
    // Per lane, minus the repeats, the repeats beyond max_range and the rejected points.
    I4 n_rep = {}, n_rep_far = {}, n_bad = {};
    std::size_t i = 0;
    while (i + kLanes <= count) {
      std::size_t groups = (count - i) / kLanes;
      groups = groups < kBlock ? groups : kBlock;
      for (std::size_t g = 0; g < groups; ++g) pl[g] = load_lanes(points + i + g * kLanes, o);
      std::uint32_t n_todo = 0;
      for (std::size_t g = 0; g < groups; ++g) {
        const PointLanes& q = pl[g];
        I4 ok = q.len2 < std::numeric_limits<float>::infinity();  // finite
        const I4 hit = q.len2 <= max_range2_;
        const std::uint32_t h = lane_bits(hit);
        F4 sk[3];
        // Depth frames come in runs of hits and of points beyond range: the lanes agree.
        if (h == 0xFu) {
          for (int a = 0; a < 3; ++a) sk[a] = q.p[a] * inv_resolution_;
        } else if (h == 0u) {
          for (int a = 0; a < 3; ++a) sk[a] = (o[a] + (q.p[a] - o[a]) * q.s) * inv_resolution_;
        } else {
          for (int a = 0; a < 3; ++a) sk[a] = (hit ? q.p[a] : o[a] + (q.p[a] - o[a]) * q.s) * inv_resolution_;
        }
        if (CheckFits) {
          for (int a = 0; a < 3; ++a)
            ok &= reinterpret_cast<F4>(reinterpret_cast<I4>(sk[a]) & 0x7FFFFFFF) < kMaxKeyMagnitude;
        }
        I4 same = ok & after(prev_ok, ok);
        for (int a = 0; a < 3; ++a) {
          const I4 k = floor_lanes(ok ? sk[a] : F4{});
          if (may_leave[a]) same &= ((k - wlo[a]) & wout[a]) == 0;  // in the window
          same &= k == after(prev_k[a], k);
          prev_k[a] = k;
          keys[g][a] = k;
        }
        same &= after(prev_hit, hit) | ~hit;
        prev_ok = ok;
        prev_hit = hit;
        hits[g] = h;
        n_rep += same;  // a mask is -1 where set
        n_rep_far += same & ~hit;
        n_bad += ~ok;
        const std::uint32_t take = lane_bits(ok & ~same);
        // The lanes in `take`, in order, plus the group, in four bytes (those past the count
        // are overwritten or never read). Adding to every byte at once carries into none.
        std::uint32_t lanes;
        std::memcpy(&lanes, kTakeLanes.lane[take], sizeof(lanes));
        lanes += static_cast<std::uint32_t>(g << 2) * 0x01010101u;
        std::memcpy(todo + n_todo, &lanes, sizeof(lanes));
        n_todo += nibble_count(take);
      }
      // A repeat leaves `last` as it is (its key is last's; a hit only after a hit).
      std::uint32_t n_fresh = 0;
      for (std::uint32_t t = 0; t < n_todo; ++t) {
        const std::uint32_t g = todo[t] >> 2;
        const std::uint32_t j = todo[t] & 3u;
        const bool hit = ((hits[g] >> j) & 1u) != 0;
        fresh[n_fresh] = todo[t];
        n_fresh += note_end(hit, VoxelKey{keys[g][0][j], keys[g][1][j], keys[g][2][j]}, last, st) ? 1u : 0u;
      }
      for (std::uint32_t t = 0; t < n_fresh; ++t) {
        const std::uint32_t g = fresh[t] >> 2;
        const std::uint32_t j = fresh[t] & 3u;
        const bool hit = ((hits[g] >> j) & 1u) != 0;
        float e[3];
        for (int a = 0; a < 3; ++a) e[a] = hit ? pl[g].p[a][j] : o[a] + (pl[g].p[a][j] - o[a]) * pl[g].s[j];
        cast_ray(o, e, ko, VoxelKey{keys[g][0][j], keys[g][1][j], keys[g][2][j]}, start, walked);
        ++st.rays_cast;
      }
      i += groups * kLanes;
    }
    last_end = last;
    st.duplicate_ends += lane_sum_negated(n_rep);
    st.beyond_range += lane_sum_negated(n_rep_far);
    st.rejected += lane_sum_negated(n_bad);
    counts.rejected += st.rejected;
    counts.beyond_range += st.beyond_range;
    counts.rays_cast += st.rays_cast;
    counts.duplicate_ends += st.duplicate_ends;
    return i;
  }

  // The keys [lo, hi] per axis that hold every point within max_range of o, key(o) -+ the
  // ball's radius in keys with room for the rounding of every product and sum (a relative
  // 2^-20 of the largest key magnitude, and two voxels); the whole int32 range on an axis
  // where that radius is not below the window's size. O(1).
  void reach_box(const Vec3& o, std::int64_t lo[3], std::int64_t hi[3]) const {
    const float inv = inv_resolution_;
    const float so[3] = {o.x() * inv, o.y() * inv, o.z() * inv};
    const float reach = params_.max_range * inv * 1.001f + 2.0f +
                        (std::fabs(so[0]) + std::fabs(so[1]) + std::fabs(so[2]) + params_.max_range * inv) *
                            (1.0f / 1048576.0f);
    const float n[3] = {static_cast<float>(NX), static_cast<float>(NY), static_cast<float>(NZ)};
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::numeric_limits<std::int32_t>::min();
      hi[i] = std::numeric_limits<std::int32_t>::max();
      if (reach < n[i]) {
        const std::int64_t c = floor_to_int(so[i]);
        const std::int64_t r = static_cast<std::int64_t>(reach) + 1;
        lo[i] = c - r;
        hi[i] = c + r;
      }
    }
  }

  // Applies the batch bitmaps (occupied wins over free) and clears them. Every voxel a batch
  // marks lies within max_range of the origin `o`, so only the bricks of that ball's key box
  // (clipped to the window) are read. O(bricks in the box, three words each) + O(touched
  // voxels).
  void apply_batch(const Vec3& o, InsertStats& st) {
    std::int64_t lo_k[3];
    std::int64_t hi_k[3];
    reach_box(o, lo_k, hi_k);
    const std::int32_t wlo[3] = {origin_.x, origin_.y, origin_.z};
    const std::int64_t n[3] = {NX, NY, NZ};
    std::int32_t blo[3];
    std::int32_t bhi[3];
    for (int i = 0; i < 3; ++i) {
      const std::int64_t lo = lo_k[i] > wlo[i] ? lo_k[i] : wlo[i];
      const std::int64_t hi = hi_k[i] < wlo[i] + n[i] - 1 ? hi_k[i] : wlo[i] + n[i] - 1;
      blo[i] = static_cast<std::int32_t>(lo >> 2);  // bricks are aligned in key space
      bhi[i] = static_cast<std::int32_t>(hi >> 2);
    }
    for (std::int32_t bx = blo[0]; bx <= bhi[0]; ++bx) {
      const std::uint32_t row_x = (static_cast<std::uint32_t>(bx) & (kBx - 1)) << (kLogBy + kLogBz);
      for (std::int32_t by = blo[1]; by <= bhi[1]; ++by) {
        const std::uint32_t row = row_x | (static_cast<std::uint32_t>(by) & (kBy - 1)) << kLogBz;
        for (std::int32_t bz = blo[2]; bz <= bhi[2]; ++bz) {
          const std::uint32_t b = row | (static_cast<std::uint32_t>(bz) & (kBz - 1));
          if ((occ_bits_[b] | free_bits_[b] | ray_bits_[b]) == 0) continue;
          const std::uint64_t occ = occ_bits_[b];
          const std::uint64_t fr = free_bits_[b] & ~occ;
          occ_bits_[b] = 0;
          free_bits_[b] = 0;
          ray_bits_[b] = 0;
          apply_brick(b, occ, fr, st);
        }
      }
    }
  }

  // Gives the voxels `occ` of brick b a hit and those in `fr` a miss, each once, and sets the
  // brick's masks and the window counts to match: every voxel updated is known afterwards.
  // O(voxels updated), no branch per voxel but the bit scan's.
  // With vector lanes the brick's 64 cells go 16 at a time, all of them: a touched brick of a
  // depth frame has about 40 voxels to update.
  void apply_brick(std::uint32_t b, std::uint64_t occ, std::uint64_t fr, InsertStats& st) {
    const std::uint64_t touched = occ | fr;
    std::uint64_t now_occ = 0;
    if constexpr (Lanes) {
      st.occupied_updates += bit_count(occ);
      st.free_updates += bit_count(fr);
      update_brick_lanes(b, occ, fr, now_occ);
    } else {
      st.occupied_updates += update_bits(b, occ, hit_q_, now_occ);
      st.free_updates += update_bits(b, fr, miss_q_, now_occ);
    }
    const std::uint64_t now_free = touched & ~now_occ;
    total_occ_ = total_occ_ + bit_count(now_occ) - bit_count(occ_mask_[b] & touched);
    total_free_ = total_free_ + bit_count(now_free) - bit_count(free_mask_[b] & touched);
    occ_mask_[b] = (occ_mask_[b] & ~touched) | now_occ;
    free_mask_[b] = (free_mask_[b] & ~touched) | now_free;
  }
  // Adds delta to the cells of brick b in `bits` (updated()) and sets in now_occ the bits of
  // those that end occupied. Returns the number of cells. O(cells).
  std::uint32_t update_bits(std::uint32_t b, std::uint64_t bits, std::int32_t delta, std::uint64_t& now_occ) {
    std::uint32_t n = 0;
    while (bits != 0) {
      const auto l = static_cast<std::uint32_t>(__builtin_ctzll(bits));
      bits &= bits - 1;
      std::int8_t& cell = cells_[(b << 6) | l];
      cell = updated(cell, delta);
      now_occ |= static_cast<std::uint64_t>(cell > threshold_q_) << l;
      ++n;
    }
    return n;
  }
  // update_bits() for the cells `occ` (+ hit) and `fr` (+ miss) of brick b at once, 16 cells
  // per vector: the same values, as the sum is saturated to int8 before the clamp, which
  // lies within [-127, 127]. O(64).
  void update_brick_lanes(std::uint32_t b, std::uint64_t occ, std::uint64_t fr, std::uint64_t& now_occ) {
    const I8 hit = I8{} + static_cast<std::int8_t>(hit_q_);
    const I8 miss = I8{} + static_cast<std::int8_t>(miss_q_);
    const I8 lo = I8{} + static_cast<std::int8_t>(clamp_lo_q_);
    const I8 hi = I8{} + static_cast<std::int8_t>(clamp_hi_q_);
    const I8 thr = I8{} + static_cast<std::int8_t>(threshold_q_);
    const I8 unknown = I8{} + kUnknownLogOdds;
    std::int8_t* cells = cells_ + (static_cast<std::size_t>(b) << 6);
    for (std::uint32_t k = 0; k < 4; ++k) {
      const auto occ16 = static_cast<std::uint32_t>(occ >> (16 * k)) & 0xFFFFu;
      const auto fr16 = static_cast<std::uint32_t>(fr >> (16 * k)) & 0xFFFFu;
      if ((occ16 | fr16) == 0) continue;
      const I8 is_occ = byte_masks(occ16);
      const I8 is_fr = byte_masks(fr16);
      I8 v;
      std::memcpy(&v, cells + std::size_t{16} * k, sizeof(v));
      const I8 known = v != unknown;
      I8 n = add_saturated(v & known, (hit & is_occ) | (miss & is_fr));
      n = n < lo ? lo : n;
      n = n > hi ? hi : n;
      const I8 touched = is_occ | is_fr;
      v = touched ? n : v;
      std::memcpy(cells + std::size_t{16} * k, &v, sizeof(v));
      now_occ |= static_cast<std::uint64_t>(byte_bits(touched & (v > thr))) << (16 * k);
    }
  }
  typedef std::int8_t I8 __attribute__((vector_size(16)));
  typedef std::uint8_t U8 __attribute__((vector_size(16)));
  // Byte j all ones where bit j of m (16 bits) is set. O(1).
  static I8 byte_masks(std::uint32_t m) {
    const U8 bit = {1, 2, 4, 8, 16, 32, 64, 128, 1, 2, 4, 8, 16, 32, 64, 128};
    const auto l = static_cast<std::uint8_t>(m & 0xFFu);
    const auto h = static_cast<std::uint8_t>(m >> 8);
    const U8 v = {l, l, l, l, l, l, l, l, h, h, h, h, h, h, h, h};
    return reinterpret_cast<I8>((v & bit) == bit);
  }
  // Bit j: byte j of m (all ones or zero) is set. O(1).
  static std::uint32_t byte_bits(I8 m) {
#if defined(__SSE2__)
    return static_cast<std::uint32_t>(_mm_movemask_epi8(reinterpret_cast<__m128i>(m)));
#elif defined(__aarch64__)
    const U8 bit = {1, 2, 4, 8, 16, 32, 64, 128, 1, 2, 4, 8, 16, 32, 64, 128};
    const uint8x16_t set = vandq_u8(reinterpret_cast<uint8x16_t>(m), reinterpret_cast<uint8x16_t>(bit));
    return static_cast<std::uint32_t>(vaddv_u8(vget_low_u8(set))) |
           static_cast<std::uint32_t>(vaddv_u8(vget_high_u8(set))) << 8;
#else
    std::uint32_t r = 0;
    for (int j = 0; j < 16; ++j) r |= static_cast<std::uint32_t>(m[j] != 0) << j;
    return r;
#endif
  }
  // a + b per byte, saturated to [-128, 127]. O(1).
  static I8 add_saturated(I8 a, I8 b) {
#if defined(__SSE2__)
    return reinterpret_cast<I8>(_mm_adds_epi8(reinterpret_cast<__m128i>(a), reinterpret_cast<__m128i>(b)));
#elif defined(__aarch64__)
    return reinterpret_cast<I8>(vqaddq_s8(reinterpret_cast<int8x16_t>(a), reinterpret_cast<int8x16_t>(b)));
#else
    for (int j = 0; j < 16; ++j) {
      const int v = a[j] + b[j];
      a[j] = static_cast<std::int8_t>(v < -128 ? -128 : (v > 127 ? 127 : v));
    }
    return a;
#endif
  }
  // Bits set in a 64-bit word, without a popcount instruction (not every target has one). O(1).
  static std::uint32_t bit_count(std::uint64_t x) {
    x = x - ((x >> 1) & 0x5555555555555555ull);
    x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
    x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0Full;
    return static_cast<std::uint32_t>((x * 0x0101010101010101ull) >> 56);
  }

  void clear_all() {
    std::memset(cells_, kUnknownLogOdds, sizeof(cells_));
    std::memset(occ_mask_, 0, sizeof(occ_mask_));
    std::memset(free_mask_, 0, sizeof(free_mask_));
    total_occ_ = 0;
    total_free_ = 0;
  }

  // Resets the slots whose keys leave the window when its origin on `axis` moves from `from`
  // by `delta` (|delta| < n). Returns slots cleared.
  std::uint32_t clear_leaving(int axis, std::int32_t from, std::int64_t delta, std::uint32_t n) {
    if (delta == 0) return 0;
    // Leaving keys: [from, from + delta) moving up, [from + n + delta, from + n) moving down.
    const std::int64_t first = delta > 0 ? from : static_cast<std::int64_t>(from) + n + delta;
    const std::int64_t last =
        delta > 0 ? static_cast<std::int64_t>(from) + delta : static_cast<std::int64_t>(from) + n;
    std::uint32_t cleared = 0;
    for (std::int64_t k = first; k < last; ++k) {
      cleared += clear_slab(axis, static_cast<std::uint32_t>(k) & (n - 1));
    }
    return cleared;
  }

  // Resets one slab of slots (slot `s` on `axis`) to unknown, skipping all-unknown bricks.
  std::uint32_t clear_slab(int axis, std::uint32_t s) {
    // The two other axes, as (count of bricks, brick stride) pairs, and the fixed brick part.
    std::uint32_t fixed_brick;
    std::uint32_t local_fixed;
    std::uint32_t na, nb, stride_a, stride_b, lshift_a, lshift_b;
    if (axis == 0) {
      fixed_brick = (s >> 2) << (kLogBy + kLogBz);
      local_fixed = (s & 3u) << 4;
      na = kBy, stride_a = 1u << kLogBz, lshift_a = 2;
      nb = kBz, stride_b = 1u, lshift_b = 0;
    } else if (axis == 1) {
      fixed_brick = (s >> 2) << kLogBz;
      local_fixed = (s & 3u) << 2;
      na = kBx, stride_a = 1u << (kLogBy + kLogBz), lshift_a = 4;
      nb = kBz, stride_b = 1u, lshift_b = 0;
    } else {
      fixed_brick = s >> 2;
      local_fixed = s & 3u;
      na = kBx, stride_a = 1u << (kLogBy + kLogBz), lshift_a = 4;
      nb = kBy, stride_b = 1u << kLogBz, lshift_b = 2;
    }
    for (std::uint32_t ia = 0; ia < na; ++ia) {
      for (std::uint32_t ib = 0; ib < nb; ++ib) {
        const std::uint32_t b = fixed_brick + ia * stride_a + ib * stride_b;
        if ((occ_mask_[b] | free_mask_[b]) == 0) continue;
        for (std::uint32_t u = 0; u < 4; ++u) {
          for (std::uint32_t v = 0; v < 4; ++v) {
            const std::uint32_t idx = (b << 6) | local_fixed | (u << lshift_a) | (v << lshift_b);
            if (cells_[idx] != kUnknownLogOdds) set_cell(b, idx, kUnknownLogOdds);
          }
        }
      }
    }
    return NX * NY * NZ / (axis == 0 ? NX : (axis == 1 ? NY : NZ));
  }

  // Whether the segment a + t d (t in [0, 1], inv_dd = 1 / |d|^2) comes within r of the cube
  // [lo, hi] with centre c, for a cube in the shell where its centre's distance alone cannot
  // tell. Two cheap bounds decide most: with q the segment's point closest to c and e = q - c,
  // the distance is at most |q - box| (a point of the segment), and at least |e| minus the
  // cube's extent along e / |e| (the plane through q normal to e has the whole segment on its
  // far side, as q is the closest point of a convex set). The exact distance decides the rest.
  __attribute__((noinline)) static bool voxel_in_shell_reached(const float c[3], const float lo[3],
                                                               const float hi[3], const float a[3],
                                                               const float d[3], float inv_dd, float r) {
    float t = ((c[0] - a[0]) * d[0] + (c[1] - a[1]) * d[1] + (c[2] - a[2]) * d[2]) * inv_dd;
    t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
    const float q[3] = {a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]};
    const float r2 = r * r;
    if (point_box_distance2(q, lo, hi) <= r2) return true;
    float e2 = 0.0f, l1 = 0.0f;
    for (int i = 0; i < 3; ++i) {
      const float e = q[i] - c[i];
      e2 += e * e;
      l1 += (e < 0.0f ? -e : e) * (0.5f * (hi[i] - lo[i]));
    }
    // |e| - l1 / |e| > r, i.e. e2 - l1 > r |e| (|e| > 0 in the shell), with a margin for rounding.
    if (e2 - l1 > r * std::sqrt(e2) + 1e-5f * (e2 + r2)) return false;
    return segment_box_distance2(a, d, lo, hi) <= r2;
  }

  // Squared distance from c to the segment a + t d, t in [0, 1]; inv_dd = 1 / |d|^2.
  static float point_segment_distance2(const float c[3], const float a[3], const float d[3], float inv_dd) {
    float t = ((c[0] - a[0]) * d[0] + (c[1] - a[1]) * d[1] + (c[2] - a[2]) * d[2]) * inv_dd;
    t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
    float s = 0.0f;
    for (int i = 0; i < 3; ++i) {
      const float e = a[i] + t * d[i] - c[i];
      s += e * e;
    }
    return s;
  }

  static float point_box_distance2(const float q[3], const float lo[3], const float hi[3]) {
    float s = 0.0f;
    for (int i = 0; i < 3; ++i) {
      const float g = q[i] < lo[i] ? lo[i] - q[i] : (q[i] > hi[i] ? q[i] - hi[i] : 0.0f);
      s += g * g;
    }
    return s;
  }

  // Exact (up to float rounding) squared distance between segment a + t d, t in [0, 1], and
  // the box [lo, hi]: the squared distance is a convex piecewise quadratic in t whose pieces
  // end where the segment crosses a box plane; minimise each piece in closed form.
  static float segment_box_distance2(const float a[3], const float d[3], const float lo[3],
                                     const float hi[3]) {
    float ts[8];
    int n = 0;
    ts[n++] = 0.0f;
    for (int i = 0; i < 3; ++i) {
      if (d[i] == 0.0f) continue;
      const float t0 = (lo[i] - a[i]) / d[i];
      const float t1 = (hi[i] - a[i]) / d[i];
      if (t0 > 0.0f && t0 < 1.0f) ts[n++] = t0;
      if (t1 > 0.0f && t1 < 1.0f) ts[n++] = t1;
    }
    ts[n++] = 1.0f;
    for (int i = 1; i < n; ++i) {  // insertion sort, at most 8 values
      const float v = ts[i];
      int j = i - 1;
      while (j >= 0 && ts[j] > v) {
        ts[j + 1] = ts[j];
        --j;
      }
      ts[j + 1] = v;
    }
    float best = std::numeric_limits<float>::infinity();
    for (int j = 0; j + 1 < n; ++j) {
      const float t0 = ts[j];
      const float t1 = ts[j + 1];
      const float tm = 0.5f * (t0 + t1);
      float qa = 0.0f;  // gap(t)^2 summed = qa t^2 + qb t + const on this piece
      float qb = 0.0f;
      for (int i = 0; i < 3; ++i) {
        const float s = a[i] + tm * d[i];
        if (s < lo[i]) {
          qa += d[i] * d[i];
          qb -= 2.0f * (lo[i] - a[i]) * d[i];
        } else if (s > hi[i]) {
          qa += d[i] * d[i];
          qb += 2.0f * (a[i] - hi[i]) * d[i];
        }
      }
      float t = t0;
      if (qa > 0.0f) {
        t = -qb / (2.0f * qa);
        t = t < t0 ? t0 : (t > t1 ? t1 : t);
      }
      const float q[3] = {a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]};
      const float v = point_box_distance2(q, lo, hi);
      if (v < best) best = v;
      const float qe[3] = {a[0] + t1 * d[0], a[1] + t1 * d[1], a[2] + t1 * d[2]};
      const float ve = point_box_distance2(qe, lo, hi);
      if (ve < best) best = ve;
    }
    const float q0 = point_box_distance2(a, lo, hi);
    return q0 < best ? q0 : best;
  }

  // The questions scan_region() asks of a query shape about a box [lo, hi], and the answers.
  enum class Reach : std::uint8_t {
    Touches,  // one voxel: does the shape come within reach of some point of it (exact)
    Part,     // a brick's part: None only when the shape surely misses it, All only when it
              // surely reaches every point of it, else Some (pruning tests, one evaluation)
  };
  enum class Cover : std::uint8_t { None, Some, All };

  // Bits of a brick's 64-bit mask (local index (x << 4) | (y << 2) | z) whose local x, y, z
  // lie in [lo, hi] per axis (0..3). O(1).
  // Tabulated (16 words per axis, indexed lo * 4 + hi): a 32-bit MCU has no 64-bit shifter.
  static std::uint64_t sub_box_mask(const std::uint32_t lo[3], const std::uint32_t hi[3]) {
    return kSpanMask[0][lo[0] * 4 + hi[0]] & kSpanMask[1][lo[1] * 4 + hi[1]] &
           kSpanMask[2][lo[2] * 4 + hi[2]];
  }
  // Bits [l * width, (h + 1) * width) of a 64-bit word.
  static constexpr std::uint64_t span_bits(std::uint32_t l, std::uint32_t h, std::uint32_t width) {
    const std::uint32_t top = (h + 1) * width;
    const std::uint64_t upto = top >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << top) - 1;
    return upto & ~((std::uint64_t{1} << (l * width)) - 1);
  }
  // The voxels of local x (axis 0), y (1) or z (2) in [l, h], at index l * 4 + h (l <= h).
  static constexpr std::uint64_t span_mask(int axis, std::uint32_t l, std::uint32_t h) {
    return axis == 0   ? span_bits(l, h, 16)
           : axis == 1 ? (span_bits(l, h, 4) & 0xFFFFu) * 0x0001000100010001ull
                       : (span_bits(l, h, 1) & 0xFu) * 0x1111111111111111ull;
  }
  struct SpanTable {
    std::uint64_t mask[3][16];
  };
  static constexpr SpanTable make_span_table() {
    SpanTable t{};
    for (int axis = 0; axis < 3; ++axis)
      for (std::uint32_t l = 0; l < 4; ++l)
        for (std::uint32_t h = l; h < 4; ++h) t.mask[axis][l * 4 + h] = span_mask(axis, l, h);
    return t;
  }
  static constexpr SpanTable kSpanTable = make_span_table();
  static constexpr const std::uint64_t (&kSpanMask)[3][16] = kSpanTable.mask;

  // Worst state over the voxels in key box [lo, hi] that the shape reaches, as decided by
  // covers(box_lo, box_hi, Reach::Touches) per voxel; covers() with Part on a brick's part in
  // the box only prunes or settles whole parts, so the answer is that of the
  // per-voxel test alone. Occupied voxels are tested before unknown ones, and no voxel is
  // tested that cannot change the answer.
  template <class Covers>
  Occupancy scan_region(VoxelKey lo, VoxelKey hi, Covers&& covers) const {
    Occupancy result = Occupancy::Free;
    const VoxelKey wlo = origin_;
    const VoxelKey whi{origin_.x + static_cast<std::int32_t>(NX) - 1,
                       origin_.y + static_cast<std::int32_t>(NY) - 1,
                       origin_.z + static_cast<std::int32_t>(NZ) - 1};
    // Any part outside the window is unknown. (The box is conservative: it holds every voxel
    // the shape can reach, so a shape that stays inside never gets Unknown from this.)
    if (lo.x < wlo.x || lo.y < wlo.y || lo.z < wlo.z || hi.x > whi.x || hi.y > whi.y || hi.z > whi.z) {
      result = Occupancy::Unknown;
    }
    lo = VoxelKey{lo.x > wlo.x ? lo.x : wlo.x, lo.y > wlo.y ? lo.y : wlo.y, lo.z > wlo.z ? lo.z : wlo.z};
    hi = VoxelKey{hi.x < whi.x ? hi.x : whi.x, hi.y < whi.y ? hi.y : whi.y, hi.z < whi.z ? hi.z : whi.z};
    if (lo.x > hi.x || lo.y > hi.y || lo.z > hi.z) return Occupancy::Unknown;
    const float res = resolution_;
    // Bricks are aligned in key space: keys 4m..4m+3 share one brick of slots. Clipping to
    // the window also keeps out the slots of a brick that hold keys from the far side.
    for (std::int32_t bx = lo.x >> 2; bx <= hi.x >> 2; ++bx) {
      for (std::int32_t by = lo.y >> 2; by <= hi.y >> 2; ++by) {
        for (std::int32_t bz = lo.z >> 2; bz <= hi.z >> 2; ++bz) {
          const VoxelKey k0{bx * 4, by * 4, bz * 4};
          const std::uint32_t b = brick_of(k0);
          const std::uint64_t free_bits = free_mask_[b];
          if (free_bits == ~std::uint64_t{0}) continue;                     // all free
          if (occ_mask_[b] == 0 && result == Occupancy::Unknown) continue;  // cannot get worse
          // The brick's keys clipped to the query box, as local coordinates 0..3.
          const std::int32_t a[3] = {k0.x > lo.x ? k0.x : lo.x, k0.y > lo.y ? k0.y : lo.y,
                                     k0.z > lo.z ? k0.z : lo.z};
          const std::int32_t z[3] = {k0.x + 3 < hi.x ? k0.x + 3 : hi.x, k0.y + 3 < hi.y ? k0.y + 3 : hi.y,
                                     k0.z + 3 < hi.z ? k0.z + 3 : hi.z};
          const std::uint32_t la[3] = {static_cast<std::uint32_t>(a[0] - k0.x),
                                       static_cast<std::uint32_t>(a[1] - k0.y),
                                       static_cast<std::uint32_t>(a[2] - k0.z)};
          const std::uint32_t lz[3] = {static_cast<std::uint32_t>(z[0] - k0.x),
                                       static_cast<std::uint32_t>(z[1] - k0.y),
                                       static_cast<std::uint32_t>(z[2] - k0.z)};
          const std::uint64_t part = sub_box_mask(la, lz);
          std::uint64_t occ = occ_mask_[b] & part;
          std::uint64_t unknown = result == Occupancy::Unknown ? 0 : ~(occ_mask_[b] | free_bits) & part;
          if ((occ | unknown) == 0) continue;  // the queried part is free (or only known-free now)
          const float blo[3] = {static_cast<float>(a[0]) * res, static_cast<float>(a[1]) * res,
                                static_cast<float>(a[2]) * res};
          const float bhi[3] = {static_cast<float>(z[0] + 1) * res, static_cast<float>(z[1] + 1) * res,
                                static_cast<float>(z[2] + 1) * res};
          const Cover part_cover = covers(blo, bhi, Reach::Part);
          if (part_cover == Cover::None) continue;
          if (part_cover == Cover::All) {
            if (occ != 0) return Occupancy::Occupied;
            result = Occupancy::Unknown;
            continue;
          }
          while (occ != 0) {
            if (voxel_reached(k0, occ, res, covers)) return Occupancy::Occupied;
          }
          while (unknown != 0) {
            if (voxel_reached(k0, unknown, res, covers)) {
              result = Occupancy::Unknown;
              break;
            }
          }
        }
      }
    }
    return result;
  }

  // Takes the lowest voxel out of `bits` (local indices of brick k0) and tests it. O(1).
  template <class Covers>
  static bool voxel_reached(const VoxelKey& k0, std::uint64_t& bits, float res, Covers& covers) {
    const auto l = static_cast<std::uint32_t>(__builtin_ctzll(bits));
    bits &= bits - 1;
    const std::int32_t x = k0.x + static_cast<std::int32_t>(l >> 4);
    const std::int32_t y = k0.y + static_cast<std::int32_t>((l >> 2) & 3u);
    const std::int32_t zz = k0.z + static_cast<std::int32_t>(l & 3u);
    const float vlo[3] = {static_cast<float>(x) * res, static_cast<float>(y) * res,
                          static_cast<float>(zz) * res};
    const float vhi[3] = {static_cast<float>(x + 1) * res, static_cast<float>(y + 1) * res,
                          static_cast<float>(zz + 1) * res};
    return covers(vlo, vhi, Reach::Touches) != Cover::None;
  }

  float resolution_ = 0.1f;
  float inv_resolution_ = 10.0f;
  MapParams params_{};
  std::int32_t hit_q_ = 27;
  std::int32_t miss_q_ = -13;
  std::int32_t clamp_lo_q_ = -64;
  std::int32_t clamp_hi_q_ = 112;
  std::int32_t threshold_q_ = 0;
  float max_range2_ = 20.25f;
  VoxelKey origin_{};
  std::uint32_t total_occ_ = 0;
  std::uint32_t total_free_ = 0;

  std::int8_t cells_[kVoxels];        // brick-major: (brick << 6) | local
  std::uint64_t occ_mask_[kBricks];   // occupied voxels per brick, bit = local index
  std::uint64_t free_mask_[kBricks];  // free voxels per brick (neither bit: unknown)
  // Per-batch bitmaps, one bit per voxel, one word per brick; all zero between batches.
  std::uint64_t occ_bits_[kBricks];   // end voxels of this batch (hits)
  std::uint64_t free_bits_[kBricks];  // voxels some ray of this batch passed
  std::uint64_t ray_bits_[kBricks];   // end voxels that already cast their ray
  static constexpr int kQueue = Lanes ? 32 : 1;
  Walk queue_[static_cast<std::size_t>(kQueue)]{};  // rays waiting for walk_queued() (Lanes)
  int queued_ = 0;
};

/// Microcontroller window: 64 x 64 x 8 voxels (6.4 x 6.4 x 0.8 m at 0.10 m, 12.8 x 12.8 x 1.6 m
/// at 0.20 m); the whole object, batch bitmaps included, fits in 64 KiB.
using McuVoxelRing = VoxelRing<64, 64, 8>;
static_assert(sizeof(McuVoxelRing) <= std::size_t{64} * 1024u, "the MCU map must fit in 64 KiB");

/// TX2 window: 256 x 256 x 64 voxels, 25.6 x 25.6 x 6.4 m at 0.10 m (about 6.5 MiB with the per-brick masks).
using Tx2VoxelRing = VoxelRing<256, 256, 64>;
static_assert(Tx2VoxelRing::size_x() * 0.1 >= 25.0 && Tx2VoxelRing::size_y() * 0.1 >= 25.0 &&
                  Tx2VoxelRing::size_z() * 0.1 >= 6.0,
              "the TX2 map must cover 25 x 25 x 6 m at 0.10 m");
static_assert(sizeof(Tx2VoxelRing) <= std::size_t{7} * 1024u * 1024u, "the TX2 map stays within 7 MiB");

}  // namespace cella
