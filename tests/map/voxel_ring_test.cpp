// Unit tests of cella::VoxelRing: keys, traversal, insertion rules, log-odds, recentre, and
// the planner's queries against a brute-force evaluation of their documented definition.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "alloc_guard.hpp"
#include "cella/voxel_ring.hpp"
#include "query_oracle.hpp"

namespace {

using cella::MapError;
using cella::MapParams;
using cella::Occupancy;
using cella::Vec3;
using cella::VoxelKey;
using cella::test::AllocationGuard;

using SmallRing = cella::VoxelRing<16, 16, 8>;

VoxelKey key(const Vec3& p, float res) {
  VoxelKey k;
  EXPECT_TRUE(cella::voxel_key(p, 1.0f / res, k));
  return k;
}

TEST(VoxelKey, FloorsNegativeCoordinates) {
  EXPECT_EQ(key(Vec3(0.0f, 0.05f, 0.25f), 0.1f), (VoxelKey{0, 0, 2}));
  EXPECT_EQ(key(Vec3(-0.05f, -0.1f, -0.25f), 0.1f), (VoxelKey{-1, -1, -3}));
  EXPECT_EQ(key(Vec3(-1e-6f, -3.0f, 7.0f), 0.5f), (VoxelKey{-1, -6, 14}));
  VoxelKey k;
  EXPECT_FALSE(cella::voxel_key(Vec3(NAN, 0.0f, 0.0f), 10.0f, k));
  EXPECT_FALSE(cella::voxel_key(Vec3(0.0f, INFINITY, 0.0f), 10.0f, k));
  EXPECT_FALSE(cella::voxel_key(Vec3(0.0f, 0.0f, 2e9f), 10.0f, k));
}

// Slab test in double: does the segment pass through (or touch) the voxel, within eps?
bool segment_touches_voxel(const Vec3& a, const Vec3& b, const VoxelKey& k, double res, double eps) {
  double t0 = 0.0, t1 = 1.0;
  const int kk[3] = {k.x, k.y, k.z};
  for (int i = 0; i < 3; ++i) {
    const double lo = kk[i] * res - eps, hi = (kk[i] + 1) * res + eps;
    const double o = static_cast<double>(a(i)), d = static_cast<double>(b(i)) - o;
    if (d == 0.0) {
      if (o < lo || o > hi) return false;
      continue;
    }
    double ta = (lo - o) / d, tb = (hi - o) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

TEST(TraverseRay, StraightRayExcludesTheEndVoxel) {
  std::vector<VoxelKey> seen;
  const auto n =
      cella::traverse_ray(Vec3(0.05f, 0.05f, 0.05f), Vec3(0.55f, 0.05f, 0.05f), 0.1f, [&](const VoxelKey& k) {
        seen.push_back(k);
        return true;
      });
  ASSERT_EQ(n, 5u);
  ASSERT_EQ(seen.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(seen[static_cast<std::size_t>(i)], (VoxelKey{i, 0, 0}));
  EXPECT_EQ(cella::traverse_ray(Vec3(0.01f, 0.01f, 0.01f), Vec3(0.09f, 0.02f, 0.03f), 0.1f,
                                [](const VoxelKey&) { return true; }),
            0u);
}

TEST(TraverseRay, RandomRaysAreConnectedExactAndComplete) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  const float res = 0.1f;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    const VoxelKey ka = key(a, res), kb = key(b, res);
    std::vector<VoxelKey> seen;
    cella::traverse_ray(a, b, res, [&](const VoxelKey& k) {
      seen.push_back(k);
      return true;
    });
    const auto manhattan =
        static_cast<std::size_t>(std::abs(kb.x - ka.x) + std::abs(kb.y - ka.y) + std::abs(kb.z - ka.z));
    ASSERT_EQ(seen.size(), manhattan) << trial;
    if (seen.empty()) continue;
    EXPECT_EQ(seen.front(), ka);
    seen.push_back(kb);  // the walk must end face-adjacent to the end voxel
    for (std::size_t i = 0; i < seen.size(); ++i) {
      EXPECT_TRUE(segment_touches_voxel(a, b, seen[i], res, 1e-4)) << trial << " step " << i;
      if (i > 0) {
        const VoxelKey& p = seen[i - 1];
        EXPECT_EQ(std::abs(p.x - seen[i].x) + std::abs(p.y - seen[i].y) + std::abs(p.z - seen[i].z), 1);
      }
    }
  }
}

SmallRing make_small(float res = 0.1f, const Vec3& centre = Vec3::Zero(), MapParams params = MapParams{}) {
  SmallRing m;
  EXPECT_EQ(m.configure(res, params, centre), MapError::None);
  return m;
}

TEST(VoxelRing, OneRayMarksFreeThenOccupied) {
  SmallRing m = make_small(0.1f, Vec3(0.5f, 0.0f, 0.0f));
  const Vec3 o(0.05f, 0.05f, 0.05f);
  const Vec3 p(1.05f, 0.05f, 0.05f);
  cella::InsertStats st;
  {
    AllocationGuard g("insert");
    auto r = m.insert(o, &p, 1);
    ASSERT_TRUE(r.has_value());
    st = r.value();
  }
  EXPECT_EQ(st.rays_cast, 1u);
  EXPECT_EQ(st.voxels_traversed, 10u);
  EXPECT_EQ(st.occupied_updates, 1u);
  EXPECT_EQ(st.free_updates, 10u);
  EXPECT_EQ(m.count(Occupancy::Occupied), 1u);
  EXPECT_EQ(m.count(Occupancy::Free), 10u);
  AllocationGuard g("queries");
  for (int x = 0; x < 10; ++x) EXPECT_EQ(m.at_key(VoxelKey{x, 0, 0}), Occupancy::Free) << x;
  EXPECT_EQ(m.at(p), Occupancy::Occupied);
  EXPECT_EQ(m.log_odds_q(VoxelKey{10, 0, 0}), 27);  // +0.85 in 1/32 units
  EXPECT_EQ(m.log_odds_q(VoxelKey{3, 0, 0}), -13);  // -0.4
  EXPECT_EQ(m.at(Vec3(0.05f, 0.15f, 0.05f)), Occupancy::Unknown);
  EXPECT_EQ(m.at(Vec3(50.0f, 0.0f, 0.0f)), Occupancy::Unknown);
}

TEST(VoxelRing, RejectsNonFinitePointsAndCountsThem) {
  SmallRing m = make_small();
  const Vec3 pts[4] = {Vec3(NAN, 0.0f, 0.0f), Vec3(0.3f, INFINITY, 0.0f), Vec3(0.0f, 0.0f, -INFINITY),
                       Vec3(3e38f, 3e38f, 0.0f)};
  AllocationGuard g("insert");
  auto r = m.insert(Vec3(0.05f, 0.05f, 0.05f), pts, 4);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r.value().rejected, 4u);
  EXPECT_EQ(r.value().rays_cast, 0u);
  EXPECT_EQ(m.count(Occupancy::Unknown), SmallRing::kVoxels);
}

TEST(VoxelRing, BadInputIsAnErrorAndChangesNothing) {
  SmallRing m = make_small();
  const Vec3 p(0.3f, 0.0f, 0.0f);
  ASSERT_TRUE(m.insert(Vec3(0.05f, 0.05f, 0.05f), &p, 1).has_value());
  const auto occ = m.count(Occupancy::Occupied), fr = m.count(Occupancy::Free);
  AllocationGuard g("errors");
  EXPECT_EQ(m.insert(Vec3(5.0f, 0.0f, 0.0f), &p, 1).error(), MapError::OriginOutsideWindow);
  EXPECT_EQ(m.insert(Vec3(NAN, 0.0f, 0.0f), &p, 1).error(), MapError::NonFiniteInput);
  EXPECT_EQ(m.insert(Vec3::Zero(), nullptr, 3).error(), MapError::BadBatch);
  EXPECT_EQ(m.recentre(Vec3(0.0f, NAN, 0.0f)).error(), MapError::NonFiniteInput);
  EXPECT_EQ(m.configure(0.0f, MapParams{}, Vec3::Zero()), MapError::BadResolution);
  MapParams bad;
  bad.clamp_max = 5.0f;  // beyond the int8 range
  EXPECT_EQ(m.configure(0.1f, bad, Vec3::Zero()), MapError::BadParams);
  bad = MapParams{};
  bad.max_range = -1.0f;
  EXPECT_EQ(m.configure(0.1f, bad, Vec3::Zero()), MapError::BadParams);
  EXPECT_EQ(m.count(Occupancy::Occupied), occ);
  EXPECT_EQ(m.count(Occupancy::Free), fr);
  EXPECT_FLOAT_EQ(m.resolution(), 0.1f);
}

TEST(VoxelRing, BeyondRangeClearsUpToRangeAndMarksNothing) {
  MapParams params;
  params.max_range = 0.45f;
  SmallRing m = make_small(0.1f, Vec3::Zero(), params);
  const Vec3 o(0.05f, 0.05f, 0.05f);
  const Vec3 p(0.75f, 0.05f, 0.05f);  // 0.7 m away: clears up to x = 0.5 (key 5), marks nothing
  AllocationGuard g("insert");
  auto r = m.insert(o, &p, 1);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r.value().beyond_range, 1u);
  EXPECT_EQ(m.count(Occupancy::Occupied), 0u);
  EXPECT_EQ(m.count(Occupancy::Free), 5u);  // keys 0..4; the end voxel (key 5) is excluded
  EXPECT_EQ(m.at_key(VoxelKey{4, 0, 0}), Occupancy::Free);
  EXPECT_EQ(m.at_key(VoxelKey{5, 0, 0}), Occupancy::Unknown);
}

TEST(VoxelRing, OneRayPerEndVoxelAndOccupiedWins) {
  SmallRing m = make_small();
  const Vec3 o(0.05f, 0.05f, 0.05f);
  Vec3 pts[102];
  for (int i = 0; i < 100; ++i) pts[i] = Vec3(0.31f + 0.0005f * static_cast<float>(i), 0.02f, 0.07f);
  pts[100] = Vec3(0.65f, 0.05f, 0.05f);  // its ray passes through the voxel the others end in
  pts[101] = Vec3(0.35f, 0.05f, 0.05f);  // same end voxel again
  AllocationGuard g("insert");
  auto r = m.insert(o, pts, 102);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r.value().rays_cast, 2u);
  EXPECT_EQ(r.value().duplicate_ends, 100u);
  EXPECT_EQ(m.at_key(VoxelKey{3, 0, 0}), Occupancy::Occupied);
  EXPECT_EQ(m.log_odds_q(VoxelKey{3, 0, 0}), 27);  // one update per batch, not one per point
  EXPECT_EQ(m.at_key(VoxelKey{4, 0, 0}), Occupancy::Free);
  EXPECT_EQ(m.at_key(VoxelKey{6, 0, 0}), Occupancy::Occupied);
}

// A miss, then hits and misses, ending in one voxel: the voxel gets its one hit, whatever the
// points' place among the batch's groups of four (k points before them).
template <class AnyRing>
void miss_then_hit_in_one_end_voxel(int k) {
  AnyRing m;
  MapParams params;
  params.max_range = 0.5f;
  ASSERT_EQ(m.configure(0.1f, params, Vec3::Zero()), MapError::None);
  const Vec3 o(0.05f, 0.05f, 0.05f);
  std::vector<Vec3> pts;
  for (int i = 0; i < k; ++i) {  // hits in distinct voxels, x <= -1
    pts.emplace_back(0.05f - 0.1f * static_cast<float>(1 + i % 4), 0.05f - 0.1f * static_cast<float>(i / 4),
                     0.05f);
  }
  pts.emplace_back(0.95f, 0.05f, 0.05f);   // beyond range: clears up to x = 0.55, voxel 5
  pts.emplace_back(0.54f, 0.05f, 0.05f);   // a hit in voxel 5
  pts.emplace_back(0.97f, 0.05f, 0.05f);   // beyond range again
  pts.emplace_back(0.545f, 0.05f, 0.05f);  // and a hit again
  cella::Result<cella::InsertStats, MapError> r =
      cella::Result<cella::InsertStats, MapError>::fail(MapError::None);
  {
    AllocationGuard g("insert");
    r = m.insert(o, pts.data(), pts.size());
  }
  ASSERT_TRUE(r.has_value());
  const auto k_u = static_cast<std::uint32_t>(k);
  EXPECT_EQ(r.value().rays_cast, k_u + 1) << "k " << k;
  EXPECT_EQ(r.value().duplicate_ends, 3u) << "k " << k;
  EXPECT_EQ(r.value().beyond_range, 2u) << "k " << k;
  EXPECT_EQ(r.value().occupied_updates, k_u + 1) << "k " << k;
  EXPECT_EQ(m.log_odds_q(VoxelKey{5, 0, 0}), 27) << "k " << k;  // one hit, no miss
  for (int x = 1; x < 5; ++x) EXPECT_EQ(m.log_odds_q(VoxelKey{x, 0, 0}), -13) << "k " << k << " x " << x;
}

TEST(VoxelRing, MissThenHitInOneEndVoxelEndsOccupiedAtEveryLane) {
  for (int k = 0; k < 8; ++k) {
    miss_then_hit_in_one_end_voxel<SmallRing>(k);
    miss_then_hit_in_one_end_voxel<cella::VoxelRing<16, 16, 8, false>>(k);
  }
}

// At a (legal) denormal resolution every end's key overflows: a batch long enough to go
// through the vector lanes rejects each point once, as one point at a time does.
template <class AnyRing>
void tiny_resolution_rejects_every_point() {
  static AnyRing m;
  const float res = 5.62951e-39f;
  ASSERT_EQ(m.configure(res, MapParams{}, Vec3::Zero()), MapError::None);
  const Vec3 origin(res, 0.0f, 0.0f);
  std::vector<Vec3> pts;
  for (int i = 0; i < 11; ++i)
    pts.emplace_back(100.0f - static_cast<float>(i), 0.5f * static_cast<float>(i), 1.0f);
  pts[5] = Vec3(NAN, 0.0f, 0.0f);
  cella::Result<cella::InsertStats, MapError> r =
      cella::Result<cella::InsertStats, MapError>::fail(MapError::None);
  {
    AllocationGuard g("insert");
    r = m.insert(origin, pts.data(), pts.size());
  }
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r.value().points, 11u);
  EXPECT_EQ(r.value().rejected, 11u);
  EXPECT_EQ(r.value().beyond_range, 0u);
  EXPECT_EQ(r.value().rays_cast, 0u);
  EXPECT_EQ(m.count(Occupancy::Unknown), AnyRing::kVoxels);
}

TEST(VoxelRing, TinyResolutionRejectsEveryPointFourAtATimeToo) {
  tiny_resolution_rejects_every_point<SmallRing>();
  tiny_resolution_rejects_every_point<cella::VoxelRing<16, 16, 8, false>>();
}

TEST(VoxelRing, LogOddsClampAndFlip) {
  SmallRing m = make_small();
  const Vec3 o(0.05f, 0.05f, 0.05f);
  const Vec3 wall(0.35f, 0.05f, 0.05f);
  const Vec3 far(0.75f, 0.05f, 0.05f);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(m.insert(o, &wall, 1).has_value());
  EXPECT_EQ(m.log_odds_q(VoxelKey{3, 0, 0}), 112);  // clamp +3.5
  EXPECT_EQ(m.log_odds_q(VoxelKey{1, 0, 0}), -64);  // clamp -2
  // The wall is gone: misses bring it down by 13 each, it turns free after 9.
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(m.insert(o, &far, 1).has_value());
  EXPECT_EQ(m.log_odds_q(VoxelKey{3, 0, 0}), 112 - 8 * 13);
  EXPECT_EQ(m.at_key(VoxelKey{3, 0, 0}), Occupancy::Occupied);
  ASSERT_TRUE(m.insert(o, &far, 1).has_value());
  EXPECT_EQ(m.at_key(VoxelKey{3, 0, 0}), Occupancy::Free);
  EXPECT_EQ(m.count(Occupancy::Occupied), 1u);  // only the far end voxel
}

TEST(VoxelRing, RecentreClearsOnlyLeavingSlabs) {
  SmallRing m = make_small(0.1f, Vec3::Zero());
  EXPECT_EQ(m.window_origin(), (VoxelKey{-8, -8, -4}));
  const Vec3 o(-0.55f, 0.05f, 0.05f);
  const Vec3 p(-0.75f, 0.05f, 0.05f);  // key -8: the lowest x slab
  ASSERT_TRUE(m.insert(o, &p, 1).has_value());
  ASSERT_EQ(m.at_key(VoxelKey{-8, 0, 0}), Occupancy::Occupied);
  ASSERT_EQ(m.at_key(VoxelKey{-6, 0, 0}), Occupancy::Free);
  {
    AllocationGuard g("recentre");
    auto r = m.recentre(Vec3(0.15f, 0.0f, 0.0f));  // +1 voxel in x
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r.value(), 16u * 8u);  // one x slab
    EXPECT_EQ(m.window_origin(), (VoxelKey{-7, -8, -4}));
    EXPECT_EQ(m.at_key(VoxelKey{-8, 0, 0}), Occupancy::Unknown);  // left the window
    EXPECT_EQ(m.at_key(VoxelKey{-6, 0, 0}), Occupancy::Free);     // kept
    EXPECT_EQ(m.at_key(VoxelKey{8, 0, 0}), Occupancy::Unknown);   // entered, same slot as -8
    EXPECT_EQ(m.count(Occupancy::Occupied), 0u);
    EXPECT_EQ(m.recentre(Vec3(0.15f, 0.0f, 0.0f)).value(), 0u);                  // same centre voxel: no work
    EXPECT_EQ(m.recentre(Vec3(0.15f, 0.0f, -0.25f)).value(), 16u * 16u * 3u);    // 3 z slabs
    EXPECT_EQ(m.recentre(Vec3(40.0f, 0.0f, 0.0f)).value(), SmallRing::kVoxels);  // beyond: all
  }
  EXPECT_EQ(m.count(Occupancy::Unknown), SmallRing::kVoxels);
}

// ---- queries against brute force ---------------------------------------------------------

TEST(VoxelRing, QueriesMatchBruteForceOnRandomMaps) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-0.8f, 0.8f);
  std::uniform_real_distribution<float> uz(-0.4f, 0.4f);
  std::uniform_real_distribution<float> ur(0.0f, 0.35f);
  int compared = 0, occupied = 0, unknown = 0, free_answers = 0;
  for (int map_i = 0; map_i < 12; ++map_i) {
    SmallRing m = make_small(0.1f, Vec3(0.0f, 0.0f, 0.0f));
    ASSERT_TRUE(m.recentre(Vec3(0.4f * u(rng), 0.4f * u(rng), 0.3f * uz(rng))).has_value());  // unaligned
    const Vec3 o(0.01f, 0.02f, 0.03f);
    // A shell of points 0.45-0.75 m out (rays clear a free core) plus scattered points.
    std::vector<Vec3> pts;
    const int n = 40 + map_i * 30;
    for (int i = 0; i < n; ++i) {
      Vec3 d(u(rng), u(rng), uz(rng));
      if (d.norm() < 1e-3f) continue;
      pts.push_back(o + d.normalized() * (0.45f + 0.3f * std::fabs(u(rng)) / 0.8f));
      if (i % 4 == 0) pts.emplace_back(u(rng), u(rng), uz(rng));
    }
    ASSERT_TRUE(m.insert(o, pts.data(), pts.size()).has_value());
    for (int q = 0; q < 150; ++q) {
      const float spread = (q % 2 == 0) ? 0.5f : 1.0f;  // half the queries in the free core
      const Vec3 a = Vec3(u(rng), u(rng), uz(rng)) * spread;
      const Vec3 b = (q % 3 == 0) ? a : Vec3(Vec3(u(rng), u(rng), uz(rng)) * spread);
      const float r = (q % 7 == 0) ? 0.0f : ur(rng);
      const int expected = cella::test::query_oracle(m, a, b, r);
      if (expected < 0) continue;
      Occupancy got;
      {
        AllocationGuard g("query");
        got = (q % 3 == 0) ? m.around(a, r) : m.along(a, b, r);
      }
      ASSERT_EQ(static_cast<int>(got), expected) << "map " << map_i << " query " << q;
      ++compared;
      occupied += got == Occupancy::Occupied;
      unknown += got == Occupancy::Unknown;
      free_answers += got == Occupancy::Free;
    }
  }
  EXPECT_GT(compared, 1500);
  // The random maps must exercise every answer, or the comparison proves little.
  EXPECT_GT(occupied, 50);
  EXPECT_GT(unknown, 50);
  EXPECT_GT(free_answers, 50);
}

TEST(VoxelRing, QueriesOnBadInputAnswerUnknown) {
  SmallRing m = make_small();
  const Vec3 p(0.35f, 0.05f, 0.05f);
  ASSERT_TRUE(m.insert(Vec3(0.05f, 0.05f, 0.05f), &p, 1).has_value());
  AllocationGuard g("queries");
  EXPECT_EQ(m.around(Vec3(0.15f, 0.05f, 0.05f), -1.0f), Occupancy::Unknown);
  EXPECT_EQ(m.around(Vec3(0.15f, 0.05f, 0.05f), NAN), Occupancy::Unknown);
  EXPECT_EQ(m.along(Vec3(NAN, 0.0f, 0.0f), Vec3::Zero(), 0.1f), Occupancy::Unknown);
  EXPECT_FALSE(m.in_window(Vec3(NAN, 0.0f, 0.0f)));
  EXPECT_TRUE(m.in_window(Vec3(0.7f, -0.8f, 0.3f)));
  EXPECT_FALSE(m.in_window(Vec3(0.8f, 0.0f, 0.0f)));
  EXPECT_EQ(m.around(Vec3(0.15f, 0.05f, 0.05f), 0.0f), Occupancy::Free);
  EXPECT_EQ(m.around(Vec3(0.15f, 0.05f, 0.05f), 0.16f), Occupancy::Occupied);
  EXPECT_EQ(m.along(Vec3(0.05f, 0.05f, 0.05f), Vec3(0.25f, 0.05f, 0.05f), 0.0f), Occupancy::Free);
  EXPECT_EQ(m.along(Vec3(0.05f, 0.05f, 0.05f), Vec3(0.35f, 0.05f, 0.05f), 0.0f), Occupancy::Occupied);
  // r = 0.04 stays 0.01 short of the neighbours (y, z unknown; x = 3 occupied), 0.06 reaches them.
  EXPECT_EQ(m.along(Vec3(0.05f, 0.05f, 0.05f), Vec3(0.25f, 0.05f, 0.05f), 0.04f), Occupancy::Free);
  EXPECT_EQ(m.along(Vec3(0.05f, 0.05f, 0.05f), Vec3(0.25f, 0.05f, 0.05f), 0.06f), Occupancy::Occupied);
  EXPECT_EQ(m.along(Vec3(0.15f, 0.05f, 0.05f), Vec3(0.15f, 0.25f, 0.05f), 0.0f), Occupancy::Unknown);
}

// The TX2 window is 5.6 MiB: keep it in static storage.
cella::Tx2VoxelRing g_tx2;

TEST(VoxelRing, Tx2WindowShiftCostsOneSlab) {
  ASSERT_EQ(g_tx2.configure(0.1f, MapParams{}, Vec3(-3.0f, -4.0f, 1.0f)), MapError::None);
  const Vec3 o(-3.0f, -4.0f, 1.0f);
  const Vec3 p(-1.0f, -4.0f, 1.0f);
  ASSERT_TRUE(g_tx2.insert(o, &p, 1).has_value());
  AllocationGuard g("recentre");
  auto r = g_tx2.recentre(Vec3(-2.9f, -4.0f, 1.0f));
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r.value(), 256u * 64u);
  EXPECT_EQ(g_tx2.count(Occupancy::Occupied), 1u);
  EXPECT_EQ(g_tx2.at(p), Occupancy::Occupied);
}

}  // namespace
