// OctoMap (Debian liboctomap-dev) as an independent oracle: the same synthetic depth frame,
// resolution, sensor origin, max range and log-odds model go into cella's VoxelRing and into
// OctoMap's insertPointCloud; the occupied and free voxel sets must agree.
//
// Tolerance, and why: OctoMap casts one ray per point (76800 here), cella one ray per distinct
// end voxel (the first point reaching it). A voxel grazed only by a later ray into an already
// served end voxel is free in OctoMap and unknown in cella; and the two compute keys in float
// (cella) and double (OctoMap), which can put a point lying within ~1e-7 m of a voxel face on
// different sides. So: occupied sets agree to within 0.5 % of OctoMap's count; cella's free
// set lies inside OctoMap's (up to 0.1 %) and misses at most 6 % of it (measured: 2.5 % at
// 0.10 m, 5.3 % at 0.15 m, two thirds of it on the max-range shell); no voxel is occupied in
// one and free in the other beyond 0.5 %; the log-odds of the common voxels agree to within
// the 1/64 quantisation step.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <tuple>

#include "alloc_guard.hpp"
#include "cella/voxel_ring.hpp"
#include "synthetic_depth_frame.hpp"

namespace {

using cella::Occupancy;
using cella::Vec3;
using Key = std::tuple<int, int, int>;

cella::Tx2VoxelRing g_map;  // 5.6 MiB: static storage

struct Case {
  const char* name;
  Vec3 origin;
  float resolution;
};

struct Comparison {
  std::size_t both = 0, only_cella = 0, only_octomap = 0;
};

Comparison compare(const std::set<Key>& cella_set, const std::set<Key>& octo_set) {
  Comparison c;
  for (const Key& k : cella_set) (octo_set.count(k) ? c.both : c.only_cella)++;
  for (const Key& k : octo_set) c.only_octomap += cella_set.count(k) == 0 ? 1u : 0u;
  return c;
}

void run_case(const Case& tc) {
  SCOPED_TRACE(tc.name);
  const float max_range = 4.5f;
  const std::vector<Vec3> points = cella::test::synthetic_depth_frame(tc.origin);
  ASSERT_EQ(points.size(), 320u * 240u);

  cella::MapParams params;  // OctoMap's defaults in log-odds
  params.max_range = max_range;
  ASSERT_EQ(g_map.configure(tc.resolution, params, tc.origin), cella::MapError::None);
  cella::InsertStats st;
  {
    cella::test::AllocationGuard guard("insert");
    auto r = g_map.insert(tc.origin, points.data(), points.size());
    ASSERT_TRUE(r.has_value());
    st = r.value();
  }
  EXPECT_EQ(st.rays_clipped, 0u);  // the window holds the whole frame
  EXPECT_GT(st.beyond_range, 1000u);
  EXPECT_GT(st.duplicate_ends, 10000u);

  octomap::OcTree tree(static_cast<double>(tc.resolution));
  tree.setProbHit(0.7);
  tree.setProbMiss(0.4);
  tree.setClampingThresMin(0.1192);
  tree.setClampingThresMax(0.971);
  tree.setOccupancyThres(0.5);
  octomap::Pointcloud cloud;
  for (const Vec3& p : points) cloud.push_back(p.x(), p.y(), p.z());
  const octomap::point3d o(tc.origin.x(), tc.origin.y(), tc.origin.z());
  tree.insertPointCloud(cloud, o, static_cast<double>(max_range));
  tree.expand();  // every leaf at the finest depth, one per voxel

  std::set<Key> octo_occ, octo_free, cella_occ, cella_free;
  double worst_log_odds_diff = 0.0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    ASSERT_EQ(it.getDepth(), tree.getTreeDepth());
    const octomap::OcTreeKey k = it.getKey();
    const Key key{static_cast<int>(k[0]) - 32768, static_cast<int>(k[1]) - 32768,
                  static_cast<int>(k[2]) - 32768};
    (tree.isNodeOccupied(*it) ? octo_occ : octo_free).insert(key);
    const cella::VoxelKey ck{std::get<0>(key), std::get<1>(key), std::get<2>(key)};
    const std::int8_t q = g_map.log_odds_q(ck);
    if (q != cella::kUnknownLogOdds) {
      const double diff = std::fabs(static_cast<double>(q) / 32.0 - static_cast<double>(it->getLogOdds()));
      worst_log_odds_diff = std::max(worst_log_odds_diff, diff);
    }
  }
  // cella's known voxels: every ray stays within max_range of the origin.
  const cella::VoxelKey c0 = g_map.window_origin();
  for (std::uint32_t x = 0; x < cella::Tx2VoxelRing::size_x(); ++x)
    for (std::uint32_t y = 0; y < cella::Tx2VoxelRing::size_y(); ++y)
      for (std::uint32_t z = 0; z < cella::Tx2VoxelRing::size_z(); ++z) {
        const cella::VoxelKey k{c0.x + static_cast<int>(x), c0.y + static_cast<int>(y),
                                c0.z + static_cast<int>(z)};
        const Occupancy s = g_map.at_key(k);
        if (s == Occupancy::Occupied) cella_occ.insert(Key{k.x, k.y, k.z});
        if (s == Occupancy::Free) cella_free.insert(Key{k.x, k.y, k.z});
      }
  EXPECT_EQ(cella_occ.size(), g_map.count(Occupancy::Occupied));
  EXPECT_EQ(cella_free.size(), g_map.count(Occupancy::Free));

  const Comparison occ = compare(cella_occ, octo_occ);
  const Comparison fr = compare(cella_free, octo_free);
  const Comparison cross1 = compare(cella_free, octo_occ);
  const Comparison cross2 = compare(cella_occ, octo_free);
  std::printf("[%s] occupied: cella %zu octomap %zu (both %zu, only cella %zu, only octomap %zu)\n", tc.name,
              cella_occ.size(), octo_occ.size(), occ.both, occ.only_cella, occ.only_octomap);
  std::printf("[%s] free:     cella %zu octomap %zu (both %zu, only cella %zu, only octomap %zu)\n", tc.name,
              cella_free.size(), octo_free.size(), fr.both, fr.only_cella, fr.only_octomap);
  std::printf(
      "[%s] cella free & octomap occupied %zu, cella occupied & octomap free %zu; rays %u of %u points; "
      "max |log-odds diff| %.4f\n",
      tc.name, cross1.both, cross2.both, st.rays_cast, st.points, worst_log_odds_diff);
  // Where the free voxels only OctoMap has lie: mostly on the max-range shell, where the
  // 4.5 m rays of neighbouring pixels graze voxels that cella's one ray per end voxel misses.
  std::size_t shell = 0;
  for (const Key& k : octo_free) {
    if (cella_free.count(k)) continue;
    const double r = static_cast<double>(tc.resolution);
    const double dx = (std::get<0>(k) + 0.5) * r - static_cast<double>(tc.origin.x());
    const double dy = (std::get<1>(k) + 0.5) * r - static_cast<double>(tc.origin.y());
    const double dz = (std::get<2>(k) + 0.5) * r - static_cast<double>(tc.origin.z());
    shell += std::sqrt(dx * dx + dy * dy + dz * dz) >= static_cast<double>(max_range) - 0.5 ? 1u : 0u;
  }
  std::printf("[%s] free only in octomap: %zu within 0.5 m of max range, %zu elsewhere\n", tc.name, shell,
              fr.only_octomap - shell);
  ASSERT_GT(octo_occ.size(), 500u);
  ASSERT_GT(octo_free.size(), 5000u);
  EXPECT_LE(static_cast<double>(occ.only_cella + occ.only_octomap),
            0.005 * static_cast<double>(octo_occ.size()));
  EXPECT_LE(static_cast<double>(fr.only_cella), 0.001 * static_cast<double>(octo_free.size()));
  EXPECT_LE(static_cast<double>(fr.only_octomap), 0.06 * static_cast<double>(octo_free.size()));
  EXPECT_LE(static_cast<double>(cross1.both + cross2.both), 0.005 * static_cast<double>(octo_occ.size()));
  EXPECT_LE(worst_log_odds_diff, 1.0 / 64.0 + 1e-6);
}

TEST(VoxelRingVsOctomap, DepthFrameAt10cm) {
  run_case({"0.10 m", Vec3(0.031f, 0.022f, 0.513f), 0.1f});
}

TEST(VoxelRingVsOctomap, DepthFrameAt15cmNegativeCoordinates) {
  run_case({"0.15 m, negative", Vec3(-7.31f, -12.64f, -1.23f), 0.15f});
}

}  // namespace
