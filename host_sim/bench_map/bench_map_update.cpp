// bench_map_update --json OUT [--reps N]
// One synthetic 320 x 240 depth frame (tests/map/synthetic_depth_frame.hpp), 4.5 m range,
// 0.10 m voxels, integrated into a fresh cella::Tx2VoxelRing and into fresh OctoMap OcTrees
// (insertPointCloud with discretize on, OctoMap's own option for dense clouds, and plain)
// alternately in the same process; reports medians of thread CPU time (wall clock beside),
// the speed-ups against both, ns per traversed and per distinct voxel, the voxel counts, the
// one-voxel recentre of the TX2 window and the planner queries on the resulting map. Writes
// {"map_update": {...}} to OUT.
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "cella/voxel_ring.hpp"
#include "synthetic_depth_frame.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using cella::Occupancy;
using cella::Vec3;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU time of this thread: on a machine shared with other builds the wall clock also counts
// the time other processes held the core.
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

cella::Tx2VoxelRing g_map;

}  // namespace

int main(int argc, char** argv) {
  std::string json_path;
  int reps = 40;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--json") && i + 1 < argc)
      json_path = argv[++i];
    else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc)
      reps = std::max(3, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: %s --json OUT [--reps N]\n", argv[0]);
      return 2;
    }
  }
  const float res = 0.1f, max_range = 4.5f;
  const Vec3 origin(0.031f, 0.022f, 0.513f);
  const std::vector<Vec3> frame = cella::test::synthetic_depth_frame(origin);
  octomap::Pointcloud cloud;
  for (const Vec3& p : frame) cloud.push_back(p.x(), p.y(), p.z());
  const octomap::point3d o(origin.x(), origin.y(), origin.z());
  cella::MapParams params;
  params.max_range = max_range;

  std::vector<double> cella_ms, cella_wall_ms;
  // OctoMap twice: [0] insertPointCloud(..., discretize = true), [1] plain.
  std::vector<double> octo_ms[2], octo_wall_ms[2];
  cella::InsertStats st{};
  std::size_t octo_occ[2] = {0, 0}, octo_free[2] = {0, 0};
  for (int r = 0; r < reps; ++r) {
    // cella: a fresh map each time (the reset is not timed), several frames per OctoMap one.
    for (int k = 0; k < 5; ++k) {
      if (g_map.configure(res, params, origin) != cella::MapError::None) return 1;
      const auto t0 = Clock::now();
      const double c0 = thread_cpu_seconds();
      auto result = g_map.insert(origin, frame.data(), frame.size());
      cella_ms.push_back(1e3 * (thread_cpu_seconds() - c0));
      cella_wall_ms.push_back(1e3 * seconds_since(t0));
      if (!result.has_value()) return 1;
      st = result.value();
    }
    for (int v = 0; v < 2; ++v) {
      auto tree = std::make_unique<octomap::OcTree>(static_cast<double>(res));
      tree->setProbHit(0.7);
      tree->setProbMiss(0.4);
      tree->setClampingThresMin(0.1192);
      tree->setClampingThresMax(0.971);
      tree->setOccupancyThres(0.5);
      const auto t0 = Clock::now();
      const double c0 = thread_cpu_seconds();
      tree->insertPointCloud(cloud, o, static_cast<double>(max_range), false, /*discretize=*/v == 0);
      octo_ms[v].push_back(1e3 * (thread_cpu_seconds() - c0));
      octo_wall_ms[v].push_back(1e3 * seconds_since(t0));
      if (r == 0) {
        tree->expand();
        for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
          (tree->isNodeOccupied(*it) ? octo_occ[v] : octo_free[v])++;
        }
      }
    }
  }
  const std::uint32_t occ = g_map.count(Occupancy::Occupied), fr = g_map.count(Occupancy::Free);

  // Steady state: the same frame again into the populated map.
  std::vector<double> steady_ms;
  for (int k = 0; k < 5 * reps; ++k) {
    const double c0 = thread_cpu_seconds();
    (void)g_map.insert(origin, frame.data(), frame.size());
    steady_ms.push_back(1e3 * (thread_cpu_seconds() - c0));
  }

  // Planner queries on the map: random points / 0.5 m segments in the camera's view, r 0.3 m.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> ux(0.3f, 4.2f), uy(-2.0f, 2.0f), uz(-0.9f, 0.9f), ud(-0.3f, 0.3f);
  std::vector<double> around_ns, along_ns;
  int blocked = 0;
  for (int q = 0; q < 20000; ++q) {
    const Vec3 a = origin + Vec3(ux(rng), uy(rng), uz(rng));
    const Vec3 b = a + Vec3(ud(rng), ud(rng), ud(rng));
    auto t0 = Clock::now();
    const Occupancy s1 = g_map.around(a, 0.3f);
    around_ns.push_back(1e9 * seconds_since(t0));
    t0 = Clock::now();
    const Occupancy s2 = g_map.along(a, b, 0.3f);
    along_ns.push_back(1e9 * seconds_since(t0));
    blocked += (s1 == Occupancy::Occupied) + (s2 == Occupancy::Occupied);
  }

  // One-voxel shifts of the TX2 window, back and forth (each clears one 256 x 64 slab).
  std::vector<double> recentre_us;
  std::uint32_t cleared = 0;
  for (int k = 0; k < 400; ++k) {
    const Vec3 c = origin + Vec3(k % 2 ? 0.0f : res, 0.0f, 0.0f);
    const auto t0 = Clock::now();
    auto r = g_map.recentre(c);
    recentre_us.push_back(1e6 * seconds_since(t0));
    if (!r.has_value()) return 1;
    cleared = r.value();
  }

  // The same shifts through observed space: put the frame at the window's low-x edge (origin
  // 12.3 m ahead), then step +x one voxel at a time, so every cleared slab cuts the frustum.
  if (g_map.configure(res, params, origin) != cella::MapError::None) return 1;
  (void)g_map.insert(origin, frame.data(), frame.size());
  const std::uint32_t known_before = g_map.count(Occupancy::Occupied) + g_map.count(Occupancy::Free);
  std::vector<double> observed_us;
  for (int k = 0; k < 45; ++k) {
    const Vec3 c = origin + Vec3(12.8f - 0.5f + res * static_cast<float>(k), 0.0f, 0.0f);
    const auto t0 = Clock::now();
    auto r = g_map.recentre(c);
    const double us = 1e6 * seconds_since(t0);
    if (!r.has_value()) return 1;
    if (k > 0) observed_us.push_back(us);  // the first call moves 123 voxels: all slabs at once
  }
  const std::uint32_t known_after = g_map.count(Occupancy::Occupied) + g_map.count(Occupancy::Free);

  const double c50 = median(cella_ms), od50 = median(octo_ms[0]), op50 = median(octo_ms[1]);
  double load1 = -1.0;
  if (FILE* la = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(la, "%lf", &load1) != 1) load1 = -1.0;
    std::fclose(la);
  }
  // Distinct voxels: the ones the frame changes, each updated once.
  const std::uint32_t distinct = st.free_updates + st.occupied_updates;
  char buf[4096];
  std::snprintf(
      buf, sizeof buf,
      "{\"map_update\": {\"frame\": \"synthetic 320x240, 4.5 m range, 0.10 m voxels\", \"points\": %u, "
      "\"repetitions_cella\": %zu, \"repetitions_octomap\": %zu, "
      "\"cella_ms_p50\": %.4f, \"cella_ms_p90\": %.4f, \"cella_steady_ms_p50\": %.4f, "
      "\"octomap_discretize_ms_p50\": %.3f, \"octomap_plain_ms_p50\": %.3f, "
      "\"speedup_vs_octomap_discretize\": %.2f, \"speedup_vs_octomap_plain\": %.2f, "
      "\"octomap_plain_over_discretize\": %.2f, "
      "\"cella_wall_ms_p50\": %.4f, \"octomap_discretize_wall_ms_p50\": %.3f, "
      "\"octomap_plain_wall_ms_p50\": %.3f, \"timing\": \"thread CPU time, medians; wall-clock medians "
      "beside\", "
      "\"load_average_1min\": %.2f, \"ns_per_traversed_voxel\": %.3f, \"ns_per_distinct_voxel\": %.3f, "
      "\"rays_cast\": %u, \"voxels_traversed\": %u, \"distinct_voxels\": %u, "
      "\"occupied_voxels_cella\": %u, \"occupied_voxels_octomap_discretize\": %zu, "
      "\"occupied_voxels_octomap_plain\": %zu, "
      "\"free_voxels_cella\": %u, \"free_voxels_octomap_discretize\": %zu, \"free_voxels_octomap_plain\": "
      "%zu, "
      "\"recentre_us_p50\": %.3f, \"recentre_slots_cleared\": %u, "
      "\"recentre_observed_slab_us_p50\": %.3f, \"recentre_observed_slab_us_max\": %.3f, "
      "\"recentre_observed_known_voxels_cleared\": %u, "
      "\"around_ns_p50\": %.1f, \"around_ns_p99\": %.1f, \"along_ns_p50\": %.1f, \"along_ns_p99\": %.1f, "
      "\"storage_bytes_tx2\": %zu, \"storage_bytes_mcu\": %zu}}\n",
      st.points, cella_ms.size(), octo_ms[0].size(), c50, percentile(cella_ms, 0.9), median(steady_ms), od50,
      op50, od50 / c50, op50 / c50, op50 / od50, median(cella_wall_ms), median(octo_wall_ms[0]),
      median(octo_wall_ms[1]), load1, 1e6 * c50 / static_cast<double>(st.voxels_traversed),
      1e6 * c50 / static_cast<double>(distinct), st.rays_cast, st.voxels_traversed, distinct, occ,
      octo_occ[0], octo_occ[1], fr, octo_free[0], octo_free[1], median(recentre_us), cleared,
      median(observed_us), *std::max_element(observed_us.begin(), observed_us.end()),
      known_before - known_after, median(around_ns), percentile(around_ns, 0.99), median(along_ns),
      percentile(along_ns, 0.99), sizeof(cella::Tx2VoxelRing), sizeof(cella::McuVoxelRing));
  std::fputs(buf, stdout);
  std::fprintf(stdout,
               "cella %.3f ms per frame: %.2f ns per traversed voxel (%u), %.1f ns per distinct changed "
               "voxel (%u); OctoMap with discretize %.2f ms (%.1fx)\n",
               c50, 1e6 * c50 / static_cast<double>(st.voxels_traversed), st.voxels_traversed,
               1e6 * c50 / static_cast<double>(distinct), distinct, od50, od50 / c50);
  std::fprintf(stdout, "(queries answering Occupied: %d of 40000)\n", blocked);
  if (!json_path.empty()) {
    FILE* f = std::fopen(json_path.c_str(), "w");
    if (!f) return 1;
    std::fputs(buf, f);
    std::fclose(f);
  }
  return 0;
}
