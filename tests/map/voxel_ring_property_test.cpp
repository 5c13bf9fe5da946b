// Property test: VoxelRing against a naive reference written here, an unbounded std::map keyed
// by voxel that forgets whatever is outside the current window. Thousands of random batches
// and moves (negative coordinates, wrap-around, jumps beyond the window, NaN points, points
// beyond range, duplicate end voxels, origins outside the window); after every step every
// voxel of the window must hold the same quantised log-odds in both.
//
// Dense depth frames (the benchmark's 320 x 240 frame from several poses, clipped by the
// window) are compared the same way, voxel by voxel after every insert, in a 128 x 128 x 32
// window and in the MCU's 64 x 64 x 8 one.
//
// The reference shares only cella::traverse_ray (the Amanatides-Woo walk, tested on its own
// in voxel_ring_test.cpp); keys, windowing, clipping, de-duplication, "occupied wins", the
// log-odds arithmetic and the recentre bookkeeping are re-implemented from the documentation.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "alloc_guard.hpp"
#include "cella/voxel_ring.hpp"
#include "query_oracle.hpp"
#include "synthetic_depth_frame.hpp"

namespace {

using cella::Vec3;
using cella::VoxelKey;
using Key = std::tuple<int, int, int>;

constexpr int kNx = 16, kNy = 16, kNz = 8;
int g_queries[3] = {};  // answers of compare_queries() so far: free, unknown, occupied
using Ring = cella::VoxelRing<kNx, kNy, kNz>;

struct Reference {
  int nx = kNx, ny = kNy, nz = kNz;  // window size in voxels
  float res = 0.25f;
  float inv = 1.0f / 0.25f;
  float max_range = 2.5f;
  // OctoMap's defaults in 1/32 log-odds units: +0.85, -0.4, [-2, 3.5], occupied above 0.
  int hit = 27, miss = -13, lo = -64, hi = 112;
  Key origin{};
  std::map<Key, int> cells;  // absent: unknown

  static int fl(float v) { return static_cast<int>(std::floor(v)); }
  Key key(const Vec3& p) const { return Key{fl(p.x() * inv), fl(p.y() * inv), fl(p.z() * inv)}; }
  bool in_window(const Key& k) const {
    return std::get<0>(k) >= std::get<0>(origin) && std::get<0>(k) < std::get<0>(origin) + nx &&
           std::get<1>(k) >= std::get<1>(origin) && std::get<1>(k) < std::get<1>(origin) + ny &&
           std::get<2>(k) >= std::get<2>(origin) && std::get<2>(k) < std::get<2>(origin) + nz;
  }
  void recentre(const Vec3& p) {
    const Key c = key(p);
    origin = Key{std::get<0>(c) - nx / 2, std::get<1>(c) - ny / 2, std::get<2>(c) - nz / 2};
    for (auto it = cells.begin(); it != cells.end();)
      it = in_window(it->first) ? std::next(it) : cells.erase(it);
  }
  void update(const Key& k, int delta) {
    auto it = cells.find(k);
    const int v = (it == cells.end() ? 0 : it->second) + delta;
    cells[k] = std::min(hi, std::max(lo, v));
  }
  // Returns false (and changes nothing) when the origin is outside the window.
  bool insert(const Vec3& o, const std::vector<Vec3>& pts, unsigned& rays, unsigned& rejected) {
    if (!in_window(key(o))) return false;
    std::set<Key> occ, fr, cast;
    rays = rejected = 0;
    for (const Vec3& p : pts) {
      const float dx = p.x() - o.x(), dy = p.y() - o.y(), dz = p.z() - o.z();
      const float len2 = dx * dx + dy * dy + dz * dz;
      if (!std::isfinite(len2)) {
        ++rejected;
        continue;
      }
      const bool is_hit = len2 <= max_range * max_range;
      Vec3 e = p;
      if (!is_hit) {
        const float s = max_range / std::sqrt(len2);
        e = Vec3(o.x() + dx * s, o.y() + dy * s, o.z() + dz * s);
      }
      const Key ke = key(e);
      if (in_window(ke)) {
        if (is_hit) occ.insert(ke);
        if (!cast.insert(ke).second) continue;  // one ray per end voxel
      }
      ++rays;
      cella::traverse_ray(o, e, res, [&](const VoxelKey& k) {
        const Key kk{k.x, k.y, k.z};
        if (in_window(kk)) fr.insert(kk);  // clipping: nothing outside the window is kept
        return true;
      });
    }
    for (const Key& k : occ) update(k, hit);
    for (const Key& k : fr) {
      if (!occ.count(k)) update(k, miss);
    }
    return true;
  }
};

// Compares every voxel of the window, its log-odds and its bits in the brick masks the queries
// read; returns the number of mismatches (reports the first few).
template <class AnyRing>
int compare(const AnyRing& m, const Reference& ref, int step) {
  int bad = 0;
  const VoxelKey o = m.window_origin();
  EXPECT_EQ((Key{o.x, o.y, o.z}), ref.origin) << "step " << step;
  unsigned occ = 0, fr = 0;
  for (int x = 0; x < ref.nx; ++x)
    for (int y = 0; y < ref.ny; ++y)
      for (int z = 0; z < ref.nz; ++z) {
        const Key k{o.x + x, o.y + y, o.z + z};
        auto it = ref.cells.find(k);
        const int expect = it == ref.cells.end() ? cella::kUnknownLogOdds : it->second;
        const int got = m.log_odds_q(VoxelKey{o.x + x, o.y + y, o.z + z});
        if (expect != cella::kUnknownLogOdds) (expect > 0 ? occ : fr)++;
        if (got != expect && ++bad <= 5) {
          ADD_FAILURE() << "step " << step << " voxel (" << o.x + x << "," << o.y + y << "," << o.z + z
                        << "): cella " << got << " reference " << expect;
        }
        const VoxelKey vk{o.x + x, o.y + y, o.z + z};
        const auto masks = m.brick_masks(vk);
        const unsigned bit = static_cast<unsigned>(((vk.x & 3) << 4) | ((vk.y & 3) << 2) | (vk.z & 3));
        const bool mask_occ = ((masks.occupied >> bit) & 1u) != 0;
        const bool mask_free = ((masks.free >> bit) & 1u) != 0;
        const bool ref_occ = expect != cella::kUnknownLogOdds && expect > 0;
        const bool ref_free = expect != cella::kUnknownLogOdds && expect <= 0;
        if ((mask_occ != ref_occ || mask_free != ref_free) && ++bad <= 5) {
          ADD_FAILURE() << "step " << step << " voxel (" << vk.x << "," << vk.y << "," << vk.z
                        << "): masks occupied " << mask_occ << " free " << mask_free << ", reference "
                        << expect;
        }
      }
  EXPECT_EQ(m.count(cella::Occupancy::Occupied), occ) << "step " << step;
  EXPECT_EQ(m.count(cella::Occupancy::Free), fr) << "step " << step;
  return bad;
}

// Random around()/along() queries near `pos` against the brute-force oracle (which reads the
// cells, not the masks): after inserts, evictions and window shifts the masks must still give
// the documented answers, also where a query's box is clipped by the window edge.
template <class AnyRing>
int compare_queries(const AnyRing& m, const Vec3& pos, std::mt19937& rng, int step) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_real_distribution<float> ur(0.0f, 3.0f);
  const float res = m.resolution();
  int bad = 0;
  for (int q = 0; q < 6; ++q) {
    const Vec3 a = pos + Vec3(u(rng), u(rng), 0.5f * u(rng)) * (7.0f * res);
    const Vec3 b = q % 3 == 0 ? a : Vec3(a + Vec3(u(rng), u(rng), u(rng)) * (5.0f * res));
    const float r = q % 5 == 0 ? 0.0f : ur(rng) * res;
    const int expected = cella::test::query_oracle(m, a, b, r);
    if (expected < 0) continue;
    cella::Occupancy got;
    {
      cella::test::AllocationGuard g("query");
      got = q % 3 == 0 ? m.around(a, r) : m.along(a, b, r);
    }
    if (static_cast<int>(got) != expected && ++bad <= 3) {
      ADD_FAILURE() << "step " << step << " query " << q << ": got " << static_cast<int>(got) << " expected "
                    << expected;
    }
    ++g_queries[static_cast<int>(got)];
  }
  return bad;
}

Ring g_ring;
cella::VoxelRing<kNx, kNy, kNz, false> g_ring_one_lane;  // rays walked one at a time

template <class AnyRing>
void run(AnyRing& g_ring, unsigned seed, int steps, float res) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_int_distribution<int> pick(0, 99);
  Reference ref;
  ref.res = res;
  ref.inv = 1.0f / res;
  ref.max_range = 10.0f * res;
  cella::MapParams params;
  params.max_range = ref.max_range;
  Vec3 pos(-3.1f, -5.7f, -2.2f);  // start in negative coordinates
  ASSERT_EQ(g_ring.configure(res, params, pos), cella::MapError::None);
  ref.recentre(pos);
  ref.cells.clear();
  int mismatches = 0, rejected_batches = 0, jumps = 0;
  for (int& n : g_queries) n = 0;
  for (int step = 0; step < steps && mismatches == 0; ++step) {
    const int kind = pick(rng);
    if (kind < 30) {
      // Move: mostly small steps, some multi-slab shifts (wrap-around), some jumps.
      const float scale = kind < 20 ? 1.5f * res : (kind < 27 ? 6.0f * res : 60.0f * res);
      jumps += kind >= 27;
      pos += Vec3(u(rng), u(rng), 0.5f * u(rng)) * scale;
      {
        cella::test::AllocationGuard g("recentre");
        ASSERT_TRUE(g_ring.recentre(pos).has_value());
      }
      ref.recentre(pos);
    } else {
      // A batch from an origin near the centre (sometimes outside the window).
      const float spread = pick(rng) < 5 ? 12.0f * res : 3.0f * res;
      const Vec3 o = pos + Vec3(u(rng), u(rng), 0.5f * u(rng)) * spread;
      std::vector<Vec3> pts;
      const int n = pick(rng) % 40;
      for (int i = 0; i < n; ++i) {
        const int c = pick(rng);
        if (c < 5) {
          pts.emplace_back(NAN, u(rng), u(rng));
        } else if (c < 8) {
          pts.emplace_back(u(rng), -INFINITY, u(rng));
        } else if (c < 25 && !pts.empty()) {
          pts.push_back(pts.back() + Vec3(u(rng), u(rng), u(rng)) * (0.2f * res));  // same voxel, mostly
        } else if (c < 30) {
          pts.push_back(o + Vec3(u(rng), u(rng), u(rng)) * (0.3f * res));  // end in the origin's voxel
        } else {
          const Vec3 d(u(rng), u(rng), 0.6f * u(rng));
          pts.push_back(o + d * (16.0f * res));  // some beyond max range, some leave the window
        }
      }
      unsigned ref_rays = 0, ref_rejected = 0;
      const bool ref_ok = ref.insert(o, pts, ref_rays, ref_rejected);
      cella::InsertStats st;
      {
        cella::test::AllocationGuard g("insert");
        auto r = g_ring.insert(o, pts.data(), pts.size());
        ASSERT_EQ(r.has_value(), ref_ok) << "step " << step;
        if (!ref_ok) {
          ASSERT_EQ(r.error(), cella::MapError::OriginOutsideWindow);
          ++rejected_batches;
        }
        st = r.value();
      }
      if (ref_ok) {
        ASSERT_EQ(st.rays_cast, ref_rays) << "step " << step;
        ASSERT_EQ(st.rejected, ref_rejected) << "step " << step;
      }
    }
    mismatches += compare(g_ring, ref, step);
    if (step % 8 == 0) mismatches += compare_queries(g_ring, pos, rng, step);
  }
  EXPECT_EQ(mismatches, 0);
  // The queries must have met every answer, or they prove little.
  EXPECT_GT(g_queries[0], 20);
  EXPECT_GT(g_queries[1], 20);
  EXPECT_GT(g_queries[2], 20);
  EXPECT_GT(rejected_batches, 0);
  EXPECT_GT(jumps, 0);
}

TEST(VoxelRingProperty, MatchesNaiveReferenceAtQuarterMetre) {
  run(g_ring, 1, 4000, 0.25f);
}
TEST(VoxelRingProperty, MatchesNaiveReferenceAtTenCentimetres) {
  run(g_ring, 2, 4000, 0.1f);
}
TEST(VoxelRingProperty, MatchesNaiveReferenceAtOddResolution) {
  run(g_ring, 3, 2000, 0.137f);
}
TEST(VoxelRingProperty, MatchesNaiveReferenceWalkingOneRayAtATime) {
  run(g_ring_one_lane, 7, 3000, 0.1f);
}

// Long batches of runs of points ending in one voxel (hits and points beyond range mixed, NaN
// among them, ends outside the window), with moves between them, into a ring that takes the
// points four at a time and one that takes them one at a time: every count of every batch and
// every voxel must agree, and the rays and rejections must be the reference's.
TEST(VoxelRingProperty, FourAtATimeCountsAsOneAtATime) {
  Ring& four = g_ring;
  cella::VoxelRing<kNx, kNy, kNz, false>& one = g_ring_one_lane;
  static_assert(cella::kVoxelRingLanes, "the host walks four rays at a time");
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_int_distribution<int> pick(0, 99);
  const float res = 0.25f;
  Reference ref;
  ref.res = res;
  ref.inv = 1.0f / res;
  ref.max_range = 10.0f * res;
  cella::MapParams params;
  params.max_range = ref.max_range;
  Vec3 pos(-2.3f, 1.7f, -0.6f);
  ASSERT_EQ(four.configure(res, params, pos), cella::MapError::None);
  ASSERT_EQ(one.configure(res, params, pos), cella::MapError::None);
  ref.recentre(pos);
  ref.cells.clear();
  int mismatches = 0;
  unsigned clipped = 0, outside_repeats = 0, miss_then_hit = 0;
  for (int step = 0; step < 300 && mismatches == 0; ++step) {
    pos += Vec3(u(rng), u(rng), 0.5f * u(rng)) * (2.0f * res);
    ASSERT_TRUE(four.recentre(pos).has_value());
    ASSERT_TRUE(one.recentre(pos).has_value());
    ref.recentre(pos);
    const Vec3 o = pos + Vec3(u(rng), u(rng), 0.5f * u(rng)) * (2.0f * res);
    std::vector<Vec3> pts;
    const int n = pick(rng) * 3 + pick(rng) % 4;  // up to 300, any remainder of 4
    while (static_cast<int>(pts.size()) < n) {
      // A run: points around one end, within range (hits) or beyond it along the same ray.
      const Vec3 d = Vec3(u(rng), u(rng), 0.7f * u(rng)).normalized();
      const float dist = (0.3f + 0.7f * std::fabs(u(rng))) * ref.max_range;
      const int len = 1 + pick(rng) % 9;
      bool missed = false;
      for (int i = 0; i < len; ++i) {
        const int c = pick(rng);
        if (c < 4) {
          pts.emplace_back(NAN, u(rng), u(rng));
        } else if (c < 40) {
          pts.push_back(o + d * (2.0f * ref.max_range));  // beyond range: ends at max_range
          missed = true;
        } else {
          const float at = c < 70 ? 0.999f * ref.max_range : dist;  // the first: the same end voxel
          pts.push_back(o + d * at + Vec3(u(rng), u(rng), u(rng)) * (0.01f * res));
          miss_then_hit += missed && c < 70;
        }
      }
      const Vec3 e = o + d * ref.max_range;
      if (!ref.in_window(ref.key(e)) && len > 1) ++outside_repeats;
    }
    pts.resize(static_cast<std::size_t>(n));
    unsigned ref_rays = 0, ref_rejected = 0;
    const bool ref_ok = ref.insert(o, pts, ref_rays, ref_rejected);
    auto a = four.insert(o, pts.data(), pts.size());
    auto b = one.insert(o, pts.data(), pts.size());
    ASSERT_EQ(a.has_value(), ref_ok) << "step " << step;
    ASSERT_EQ(b.has_value(), ref_ok) << "step " << step;
    if (ref_ok) {
      const cella::InsertStats& x = a.value();
      const cella::InsertStats& y = b.value();
      EXPECT_EQ(x.points, y.points) << "step " << step;
      EXPECT_EQ(x.rejected, y.rejected) << "step " << step;
      EXPECT_EQ(x.beyond_range, y.beyond_range) << "step " << step;
      EXPECT_EQ(x.rays_cast, y.rays_cast) << "step " << step;
      EXPECT_EQ(x.duplicate_ends, y.duplicate_ends) << "step " << step;
      EXPECT_EQ(x.rays_clipped, y.rays_clipped) << "step " << step;
      EXPECT_EQ(x.voxels_traversed, y.voxels_traversed) << "step " << step;
      EXPECT_EQ(x.occupied_updates, y.occupied_updates) << "step " << step;
      EXPECT_EQ(x.free_updates, y.free_updates) << "step " << step;
      EXPECT_EQ(x.rays_cast, ref_rays) << "step " << step;
      EXPECT_EQ(x.rejected, ref_rejected) << "step " << step;
      EXPECT_EQ(x.points, x.rejected + x.rays_cast + x.duplicate_ends) << "step " << step;
      clipped += x.rays_clipped;
      if (::testing::Test::HasFailure()) ++mismatches;
    }
    mismatches += compare(four, ref, step) + compare(one, ref, step);
  }
  EXPECT_EQ(mismatches, 0);
  // The batches must have met what the lanes treat apart, or they prove little.
  EXPECT_GT(clipped, 50u);
  EXPECT_GT(outside_repeats, 50u);
  EXPECT_GT(miss_then_hit, 200u);
}

// The benchmark's depth frame seen from `o`, turned by `yaw` about the vertical through o,
// each point moved by up to `jitter` m per axis.
std::vector<Vec3> posed_frame(const Vec3& o, float yaw, float jitter, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Vec3> pts = cella::test::synthetic_depth_frame(o);
  const float c = std::cos(yaw), s = std::sin(yaw);
  for (Vec3& p : pts) {
    const Vec3 d = p - o;
    p = o + Vec3(c * d.x() - s * d.y(), s * d.x() + c * d.y(), d.z()) + Vec3(u(rng), u(rng), u(rng)) * jitter;
  }
  return pts;
}

template <class AnyRing>
void run_dense(AnyRing& ring, float res, unsigned seed, int frames) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Reference ref;
  ref.nx = static_cast<int>(AnyRing::size_x());
  ref.ny = static_cast<int>(AnyRing::size_y());
  ref.nz = static_cast<int>(AnyRing::size_z());
  ref.res = res;
  ref.inv = 1.0f / res;
  ref.max_range = 4.5f;
  cella::MapParams params;
  params.max_range = ref.max_range;
  Vec3 pos(-1.3f, 2.9f, -0.4f);
  ASSERT_EQ(ring.configure(res, params, pos), cella::MapError::None);
  ref.recentre(pos);
  int mismatches = 0;
  unsigned clipped = 0, cast = 0;
  for (int f = 0; f < frames && mismatches == 0; ++f) {
    // Drift with some turns; the camera sits near the window's vertical centre.
    pos += Vec3(u(rng), u(rng), 0.2f * u(rng)) * (4.0f * res);
    ASSERT_TRUE(ring.recentre(pos).has_value());
    ref.recentre(pos);
    const Vec3 o = pos + Vec3(u(rng), u(rng), u(rng)) * (0.5f * res);
    const float jitter = f % 3 == 0 ? 0.0f : 0.02f;
    const std::vector<Vec3> pts = posed_frame(o, 0.7f * static_cast<float>(f), jitter, rng);
    unsigned ref_rays = 0, ref_rejected = 0;
    ASSERT_TRUE(ref.insert(o, pts, ref_rays, ref_rejected));
    auto r = ring.insert(o, pts.data(), pts.size());
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r.value().rays_cast, ref_rays) << "frame " << f;
    clipped += r.value().rays_clipped;
    cast += r.value().rays_cast;
    mismatches += compare(ring, ref, f);
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(clipped, cast / 20);  // the window cuts many rays, or the clipping goes untested
}

cella::VoxelRing<128, 128, 32> g_wide_ring;
cella::VoxelRing<64, 64, 8, true> g_mcu_ring;       // the MCU window, four rays at a time
cella::VoxelRing<64, 64, 8, false> g_mcu_ring_one;  // and one at a time, as on the MCU

TEST(VoxelRingProperty, DenseFramesMatchPerRayReference) {
  run_dense(g_wide_ring, 0.1f, 4, 8);
}
TEST(VoxelRingProperty, DenseFramesMatchPerRayReferenceOddResolution) {
  run_dense(g_wide_ring, 0.073f, 5, 6);
}
TEST(VoxelRingProperty, DenseFramesMatchPerRayReferenceInMcuWindow) {
  run_dense(g_mcu_ring, 0.1f, 6, 8);
}
TEST(VoxelRingProperty, DenseFramesMatchPerRayReferenceInMcuWindowOneRayAtATime) {
  run_dense(g_mcu_ring_one, 0.1f, 6, 8);
}

}  // namespace
