// Worlds: exact ray casts against primitives, Moving AI grids and OctoMap scans. Independent
// oracles: closed-form distances, the world's own distance field (a ray and a distance query
// are separate code paths), and brute force over every occupied OctoMap leaf.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "cella/sim/sensors.hpp"
#include "cella/sim/world.hpp"

using cella::sim::Vec3d;
using cella::sim::World;

namespace {
std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("cella_sim_" + std::to_string(::getpid()) + "_" + name))
      .string();
}
}  // namespace

TEST(World, RayHitsBoxCylinderWallAndGroundAtClosedFormDistances) {
  World w;
  w.boxes.push_back({Vec3d(5, 0, 1), Vec3d(1, 1, 1), 0.0});  // x from 4 to 6
  EXPECT_NEAR(*w.raycast(Vec3d(0, 0, 1), Vec3d(1, 0, 0), 10), 4.0, 1e-12);
  EXPECT_FALSE(w.raycast(Vec3d(0, 0, 1), Vec3d(1, 0, 0), 3.9));             // beyond range
  EXPECT_FALSE(w.raycast(Vec3d(0, 0, 1), Vec3d(-1, 0, 0), 100));            // behind
  EXPECT_NEAR(*w.raycast(Vec3d(5, 0, 1), Vec3d(1, 0, 0), 10), 0.0, 1e-12);  // inside

  World c;
  c.cylinders.push_back({0.0, 5.0, 0.5, 0.0, 3.0});
  EXPECT_NEAR(*c.raycast(Vec3d(0, 0, 1), Vec3d(0, 1, 0), 10), 4.5, 1e-12);
  EXPECT_FALSE(c.raycast(Vec3d(0, 0, 3.5), Vec3d(0, 1, 0), 10));  // over the top
  // Down onto the top cap from above.
  EXPECT_NEAR(*c.raycast(Vec3d(0, 5, 10), Vec3d(0, 0, -1), 20), 7.0, 1e-12);

  World wall;
  wall.add_wall(3, -3, 3, 3, 0.2, 0, 4);  // a wall along y at x = 3, 0.2 thick
  EXPECT_NEAR(*wall.raycast(Vec3d(0, 1, 2), Vec3d(1, 0, 0), 10), 2.9, 1e-12);
  World diag;  // the same wall turned 45 degrees: from (0,2) to (2,0); ray along x=y
  diag.add_wall(0, 2, 2, 0, 0.2, 0, 4);
  EXPECT_NEAR(*diag.raycast(Vec3d(0, 0, 1), Vec3d(1, 1, 0).normalized(), 10), std::sqrt(2.0) - 0.1, 1e-12);

  World g;
  g.ground_z = 0.0;
  EXPECT_NEAR(*g.raycast(Vec3d(0, 0, 2), Vec3d(1, 0, -1).normalized(), 10), 2.0 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(g.clearance(Vec3d(0, 0, 2), 10), 2.0, 1e-12);
  EXPECT_NEAR(g.clearance(Vec3d(0, 0, 2), 10, /*with_ground=*/false), 10.0, 1e-12);
}

TEST(World, RayAndDistanceFieldAgreeOnRandomPrimitiveWorlds) {
  cella::sim::Rng rng(7);
  World w;
  w.ground_z = 0.0;
  for (int i = 0; i < 12; ++i) {
    w.boxes.push_back({Vec3d(rng.uniform() * 20 - 10, rng.uniform() * 20 - 10, 1.5),
                       Vec3d(0.2 + rng.uniform(), 0.2 + rng.uniform(), 1.5), rng.uniform() * 3});
    w.cylinders.push_back({rng.uniform() * 20 - 10, rng.uniform() * 20 - 10, 0.1 + rng.uniform(), 0, 4});
  }
  int hits = 0;
  for (int k = 0; k < 400; ++k) {
    const Vec3d o(rng.uniform() * 24 - 12, rng.uniform() * 24 - 12, 0.5 + rng.uniform() * 4);
    if (w.clearance(o, 1) < 1e-6) continue;
    const Vec3d d = Vec3d(rng.normal(), rng.normal(), rng.normal()).normalized();
    const auto t = w.raycast(o, d, 15);
    const double end = t ? *t : 15.0;
    if (t) {
      ++hits;
      EXPECT_LT(w.clearance(o + *t * d, 1), 1e-9) << "hit point must lie on a surface";
    }
    for (double s = 0; s < end - 1e-6; s += 0.05) {
      ASSERT_GT(w.clearance(o + s * d, 1), 0.0) << "free before the first hit, ray " << k << " s=" << s;
    }
  }
  EXPECT_GT(hits, 100);
}

namespace {
// Boxes, cylinders, poles, wires, beams and door frames scattered over 20 x 20 m, a ground.
World thin_and_thick_world(cella::sim::Rng& rng) {
  World w;
  w.ground_z = 0.0;
  auto u = [&](double a, double b) { return a + (b - a) * rng.uniform(); };
  for (int i = 0; i < 10; ++i) {
    w.boxes.push_back({Vec3d(u(-10, 10), u(-10, 10), 1.5), Vec3d(u(0.2, 1.2), u(0.2, 1.2), 1.5), u(0, 3)});
    w.cylinders.push_back({u(-10, 10), u(-10, 10), u(0.1, 1.0), 0, 4});
    w.cylinders.push_back({u(-10, 10), u(-10, 10), 0.01, 0, 3});  // a pole 2 cm across
    const Vec3d a(u(-10, 10), u(-10, 10), u(0.5, 4)), b(u(-10, 10), u(-10, 10), u(0.5, 4));
    w.wires.push_back({a, b, u(0.005, 0.05)});
    w.add_beam(u(-10, 10), u(-10, 10), u(-10, 10), u(-10, 10), u(2, 4), 0.08, 0.12);
    w.add_door_frame(u(-10, 10), u(-10, 10), u(0, 3), 0.9, 2.0, 0.08, 0.0);
  }
  return w;
}
}  // namespace

TEST(World, WireAndPoleAreHitAtClosedFormDistances) {
  World w;
  w.wires.push_back({Vec3d(3, -5, 2), Vec3d(3, 5, 2), 0.01});  // a wire across the way, 2 cm thick
  EXPECT_NEAR(*w.raycast(Vec3d(0, 0, 2), Vec3d(1, 0, 0), 10), 2.99, 1e-12);
  EXPECT_FALSE(w.raycast(Vec3d(0, 0, 2.02), Vec3d(1, 0, 0), 10));             // 1 cm over it
  EXPECT_NEAR(*w.raycast(Vec3d(3, 7, 2), Vec3d(0, -1, 0), 10), 1.99, 1e-12);  // onto its end cap
  EXPECT_NEAR(w.clearance(Vec3d(3, 0, 3), 5), 0.99, 1e-12);
  World b;
  b.add_beam(-5, 1, 5, 1, 3.0, 0.1, 0.2);  // along x at y = 1, z from 2.9 to 3.1
  EXPECT_NEAR(*b.raycast(Vec3d(0, 1, 1), Vec3d(0, 0, 1), 10), 1.9, 1e-12);
  EXPECT_NEAR(*b.raycast(Vec3d(0, 0, 3), Vec3d(0, 1, 0), 10), 0.95, 1e-12);
  World d;
  d.add_door_frame(5, 0, 0.0, 1.0, 2.0, 0.1, 0.0);  // opening facing +x, y in [-0.5, 0.5], z in [0, 2]
  EXPECT_FALSE(d.raycast(Vec3d(0, 0, 1), Vec3d(1, 0, 0), 10));                  // through the opening
  EXPECT_NEAR(*d.raycast(Vec3d(0, 0, 2.05), Vec3d(1, 0, 0), 10), 4.95, 1e-12);  // the lintel
  EXPECT_NEAR(*d.raycast(Vec3d(0, 0.55, 1), Vec3d(1, 0, 0), 10), 4.95, 1e-12);  // a post
  EXPECT_FALSE(d.raycast(Vec3d(0, 0.61, 1), Vec3d(1, 0, 0), 10));               // beside it
}

TEST(RayCaster, GivesTheHitsOfEveryPrimitiveTestedOverRandomRays) {
  cella::sim::Rng rng(21);
  const World w = thin_and_thick_world(rng);
  const cella::sim::RayCaster& caster = w.caster();
  int hits = 0, thin_hits = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3d o(rng.uniform() * 24 - 12, rng.uniform() * 24 - 12, 0.2 + rng.uniform() * 4.5);
    const Vec3d d = Vec3d(rng.normal(), rng.normal(), rng.normal()).normalized();
    const auto want = w.raycast(o, d, 8.0);
    const auto got = caster.raycast(o, d, 8.0);
    ASSERT_EQ(got.has_value(), want.has_value()) << "ray " << k;
    if (!want) continue;
    ++hits;
    ASSERT_NEAR(*got, *want, 1e-9) << "ray " << k;
    World only_thin;
    only_thin.wires = w.wires;
    const auto tw = only_thin.raycast(o, d, 8.0);
    thin_hits += tw && std::abs(*tw - *want) < 1e-12;
  }
  EXPECT_GT(hits, 8000);
  EXPECT_GT(thin_hits, 20) << "the wires are among the first hits";
}

namespace {
// A synthetic scan's pillar (x 2.0-2.6, y -0.3-0.3, z 0-3 m) and the slab over it (z 3.5 m).
void add_pillar_and_slab(octomap::OcTree& tree) {
  for (double x = 2.0; x < 2.6; x += 0.05)
    for (double y = -0.3; y < 0.3; y += 0.05)
      for (double z = 0.0; z < 3.0; z += 0.05) tree.updateNode(octomap::point3d(x, y, z), true);
  for (double x = -3.0; x < 3.0; x += 0.05)
    for (double y = -3.0; y < 3.0; y += 0.05) tree.updateNode(octomap::point3d(x, y, 3.5), true);
}

// The dense default camera's pixel rays (sensor frame, row by row) and the tangents of its
// columns and rows, as cast_frame takes them.
void dense_camera_rays(std::vector<Vec3d>& dirs, std::vector<double>& col_tan, std::vector<double>& row_tan) {
  const cella::sim::DepthCameraConfig cfg;
  const double tx = std::tan(0.5 * cfg.fov_h_deg * M_PI / 180),
               ty = std::tan(0.5 * cfg.fov_v_deg * M_PI / 180);
  for (int v = 0; v < cfg.height; ++v) {
    row_tan.push_back(-(2.0 * (v + 0.5) / cfg.height - 1.0) * ty);
    for (int u = 0; u < cfg.width; ++u) {
      const double px = (2.0 * (u + 0.5) / cfg.width - 1.0) * tx;
      if (v == 0) col_tan.push_back(-px);
      dirs.push_back(Vec3d(1.0, -px, row_tan.back()).normalized());
    }
  }
}
}  // namespace

TEST(RayCaster, DepthFramesGiveTheHitsOfEveryPrimitiveTestedPerRay) {
  cella::sim::Rng rng(22);
  const World w = thin_and_thick_world(rng);
  std::vector<Vec3d> dirs;
  std::vector<double> col_tan, row_tan;
  dense_camera_rays(dirs, col_tan, row_tan);
  std::vector<double> t;
  long differ = 0, hits = 0;
  for (int k = 0; k < 12; ++k) {
    Vec3d o(rng.uniform() * 20 - 10, rng.uniform() * 20 - 10, 0.3 + rng.uniform() * 3.5);
    if (k == 0) o = w.boxes[0].center;  // from inside a box: every pixel at 0
    const double yaw = rng.uniform() * 2 * M_PI;
    w.caster().cast_frame(o, yaw, dirs, col_tan, row_tan, 6.0, t);
    ASSERT_EQ(t.size(), dirs.size());
    const double c = std::cos(yaw), s = std::sin(yaw);
    for (std::size_t i = 0; i < dirs.size(); i += 7) {
      const Vec3d& r = dirs[i];
      const auto want = w.raycast(o, Vec3d(c * r.x() - s * r.y(), s * r.x() + c * r.y(), r.z()), 6.0);
      hits += want.has_value();
      differ += want.has_value() != (t[i] >= 0) || (want && std::abs(*want - t[i]) > 1e-9);
      if (k == 0) ASSERT_EQ(t[i], 0.0);
    }
  }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(hits, 20000);
}

TEST(RayCaster, DepthFramesOverAScanGiveTheVoxelWalksHitsBitForBit) {
  // A synthetic scan: a pillar, a slab overhead, a pruned 0.8 m cube and scattered voxels, with a
  // ground plane and a box beside them; frames from random poses (some beside a voxel, one inside
  // one) against the ray-by-ray caster, whose scan walk is checked against OctoMap's castRay.
  octomap::OcTree tree(0.1);
  add_pillar_and_slab(tree);
  for (double x = -2.4; x < -1.6; x += 0.05)
    for (double y = 0.8; y < 1.6; y += 0.05)
      for (double z = 0.8; z < 1.6; z += 0.05) tree.updateNode(octomap::point3d(x, y, z), true);
  cella::sim::Rng rng(31);
  std::vector<Vec3d> lone;
  for (int k = 0; k < 400; ++k) {
    lone.emplace_back(rng.uniform() * 8 - 4, rng.uniform() * 8 - 4, rng.uniform() * 3.4);
    tree.updateNode(octomap::point3d(static_cast<float>(lone.back().x()), static_cast<float>(lone.back().y()),
                                     static_cast<float>(lone.back().z())),
                    true);
  }
  tree.updateInnerOccupancy();
  tree.prune();
  const auto path = temp_path("frame_scan.bt");
  ASSERT_TRUE(tree.writeBinary(path));
  const Vec3d offset(1, -2, 0.3);
  World w;
  w.octree = std::make_shared<cella::sim::OctreeLayer>(path, offset);
  w.ground_z = 0.2;
  w.boxes.push_back({Vec3d(-1, -4, 1), Vec3d(0.3, 0.3, 1), 0.4});
  std::vector<Vec3d> dirs;
  std::vector<double> col_tan, row_tan;
  dense_camera_rays(dirs, col_tan, row_tan);
  std::vector<double> t;
  long differ = 0, hits = 0, scan_hits = 0, far_from_castray = 0, rays = 0;
  for (int k = 0; k < 16; ++k) {
    Vec3d o(rng.uniform() * 8 - 4, rng.uniform() * 8 - 4, 0.4 + rng.uniform() * 3);
    if (k % 4 == 1)
      o = lone[static_cast<std::size_t>(k)] + offset + Vec3d(0.12, -0.07, 0.03);  // beside a voxel
    if (k == 2) o = Vec3d(-2.0, 1.2, 1.2) + offset;  // inside the cube: every pixel at 0
    if (k == 3) o = Vec3d(0.0, 0.5, 1.0) + offset;   // on voxel faces along every axis
    if (k == 5) o = Vec3d(2.3, 0.0, 3.8) + offset;   // over the pillar, on a face of its voxels
    const double yaw = rng.uniform() * 2 * M_PI;
    w.caster().cast_frame(o, yaw, dirs, col_tan, row_tan, 5.0, t);
    ASSERT_EQ(t.size(), dirs.size());
    const double c = std::cos(yaw), s = std::sin(yaw);
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const Vec3d& r = dirs[i];
      const Vec3d d(c * r.x() - s * r.y(), s * r.x() + c * r.y(), r.z());
      const auto want = w.caster().raycast(o, d, 5.0);
      ++rays;
      hits += want.has_value();
      differ += (want ? *want : -1.0) != t[i];
      const auto on_scan = w.octree->raycast(o, d, 5.0);
      scan_hits += on_scan && *on_scan == t[i];  // the scan is what this ray sees
      if (k == 2) ASSERT_EQ(t[i], 0.0);
      if (i % 11 == 0) {  // the scan walk itself against OctoMap's castRay (no ground, no box)
        const auto a = w.octree->raycast(o, d, 5.0), b = w.octree->raycast_octomap(o, d, 5.0);
        far_from_castray += a.has_value() != b.has_value() || (a && std::abs(*a - *b) > 1e-3);
      }
    }
  }
  EXPECT_EQ(differ, 0);
  EXPECT_GT(hits, rays / 3);
  EXPECT_GT(scan_hits, rays / 10) << scan_hits;
  EXPECT_LE(far_from_castray, 2) << "at most a grazing ray or two may differ";
  std::filesystem::remove(path);
}

TEST(RayCaster, FollowsTheWorldItIndexes) {
  World w;
  w.boxes.push_back({Vec3d(5, 0, 1), Vec3d(1, 1, 1), 0.0});
  EXPECT_NEAR(*w.caster().raycast(Vec3d(0, 0, 1), Vec3d(1, 0, 0), 10), 4.0, 1e-12);
  w.boxes[0].center.x() = 7;  // moved in place: the index is rebuilt
  EXPECT_NEAR(*w.caster().raycast(Vec3d(0, 0, 1), Vec3d(1, 0, 0), 10), 6.0, 1e-12);
  w.wires.push_back({Vec3d(2, -1, 1), Vec3d(2, 1, 1), 0.02});
  EXPECT_NEAR(*w.caster().raycast(Vec3d(0, 0, 1), Vec3d(1, 0, 0), 10), 1.98, 1e-12);
}

TEST(World, MovingAiGridColumnsAreHitExactly) {
  const auto path = temp_path("grid.map");
  {
    std::ofstream f(path);
    f << "type octile\nheight 3\nwidth 4\nmap\n....\n..@.\n....\n";
  }
  cella::sim::GridLayer g(path, 1.0, 2.0, 0.0, 0.0);  // blocked cell (2, 1): x 2..3, y 1..2, z 0..2
  EXPECT_TRUE(g.blocked(2, 1));
  EXPECT_FALSE(g.blocked(1, 1));
  EXPECT_NEAR(*g.raycast(Vec3d(0.5, 1.5, 1), Vec3d(1, 0, 0), 10), 1.5, 1e-12);
  EXPECT_FALSE(g.raycast(Vec3d(0.5, 1.5, 2.5), Vec3d(1, 0, 0), 10));             // above the column
  EXPECT_NEAR(*g.raycast(Vec3d(2.5, 1.5, 5), Vec3d(0, 0, -1), 10), 3.0, 1e-12);  // onto its top
  // From outside the grid, diagonally: enters the block through its corner region.
  const Vec3d d = Vec3d(1, 1, 0).normalized();
  EXPECT_NEAR(*g.raycast(Vec3d(0.5, -0.5, 1), d, 10), std::sqrt(2.0) * 1.5, 1e-9);
  EXPECT_NEAR(g.clearance(Vec3d(0.5, 1.5, 1), 5), 1.5, 1e-12);
  EXPECT_NEAR(g.clearance(Vec3d(2.5, 1.5, 3), 5), 1.0, 1e-12);

  {
    std::ofstream f(path);
    f << "type octile\nheight 3\nwidth 4\nmap\n....\n..@\n....\n";
  }
  try {
    cella::sim::GridLayer bad(path, 1.0, 2.0, 0.0, 0.0);
    FAIL() << "a short row must be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":6:"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(World, ShippedMovingAiMapLoads) {
  cella::sim::GridLayer g(std::string(CELLA_SHARED_DIR) + "/datasets/movingai-2d/grid/arena.map", 0.5, 3, 0,
                          0);
  EXPECT_EQ(g.width(), 49);
  EXPECT_EQ(g.height_cells(), 49);
  EXPECT_TRUE(g.blocked(0, 0));   // 'T'
  EXPECT_FALSE(g.blocked(3, 1));  // '.'
}

// Brute force: the nearest entry into any occupied leaf cube of the tree.
static std::optional<double> brute_force(const octomap::OcTree& tree, const Vec3d& o, const Vec3d& d,
                                         double range) {
  std::optional<double> best;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double h = 0.5 * it.getSize();
    const Vec3d c(it.getX(), it.getY(), it.getZ());
    double t0 = 0, t1 = 1e300;
    bool miss = false;
    for (int i = 0; i < 3 && !miss; ++i) {
      const double lo = c[i] - h, hi = c[i] + h;
      if (d[i] == 0) {
        miss = o[i] < lo || o[i] > hi;
        continue;
      }
      double a = (lo - o[i]) / d[i], b = (hi - o[i]) / d[i];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
      miss = t0 > t1;
    }
    if (!miss && t0 <= range && (!best || t0 < *best)) best = t0;
  }
  return best;
}

TEST(World, OctomapRaysMatchBruteForceOverEveryLeaf) {
  // A synthetic scan: a pillar and a slab, written to .bt and read back through the layer.
  octomap::OcTree tree(0.1);
  add_pillar_and_slab(tree);
  tree.updateInnerOccupancy();
  const auto path = temp_path("scan.bt");
  ASSERT_TRUE(tree.writeBinary(path));
  const Vec3d offset(10, 0, 0);
  cella::sim::OctreeLayer layer(path, offset);
  octomap::OcTree back(path);
  cella::sim::Rng rng(3);
  int hits = 0, agree = 0, n = 300;
  for (int k = 0; k < n; ++k) {
    const Vec3d o(rng.uniform() * 2 - 1, rng.uniform() * 2 - 1, 0.5 + rng.uniform() * 2);
    const Vec3d d = Vec3d(rng.normal(), rng.normal(), rng.normal()).normalized();
    const auto got = layer.raycast(o + offset, d, 6.0);
    const auto want = brute_force(back, o, d, 6.0);
    if (want) ++hits;
    // castRay walks voxels in float: allow a hair of a voxel.
    if (got.has_value() == want.has_value() && (!got || std::abs(*got - *want) < 1e-3)) ++agree;
  }
  EXPECT_GT(hits, 60);
  EXPECT_GE(agree, n - 2) << "at most a grazing ray or two may differ";
  // The voxel walk against OctoMap's own castRay.
  int same = 0;
  for (int k = 0; k < n; ++k) {
    const Vec3d o(rng.uniform() * 2 - 1, rng.uniform() * 2 - 1, 0.5 + rng.uniform() * 2);
    const Vec3d d = Vec3d(rng.normal(), rng.normal(), rng.normal()).normalized();
    const auto a = layer.raycast(o + offset, d, 6.0), b = layer.raycast_octomap(o + offset, d, 6.0);
    same += a.has_value() == b.has_value() && (!a || std::abs(*a - *b) < 1e-3);
  }
  EXPECT_GE(same, n - 2);
  EXPECT_TRUE(layer.occupied_at(Vec3d(12.25, 0.05, 1.0)));
  EXPECT_FALSE(layer.occupied_at(Vec3d(11.5, 0.05, 1.0)));
  // Clearance against the nearest occupied leaf cube, by brute force.
  for (int k = 0; k < 20; ++k) {
    const Vec3d p(rng.uniform() * 4, rng.uniform() * 4 - 2, rng.uniform() * 4);
    double want = 1.5;
    for (auto it = back.begin_leafs(), end = back.end_leafs(); it != end; ++it) {
      if (!back.isNodeOccupied(*it)) continue;
      const Vec3d c(it.getX(), it.getY(), it.getZ());
      const Vec3d q = ((c - p).cwiseAbs() - Vec3d::Constant(0.5 * it.getSize())).cwiseMax(Vec3d::Zero());
      want = std::min(want, q.norm());
    }
    EXPECT_NEAR(layer.clearance(p + offset, 1.5), want, 1e-6);
  }
  std::filesystem::remove(path);
}

TEST(World, RealScanLoadsAndRaysStopAtItsWalls) {
  World w;
  w.octree = std::make_shared<cella::sim::OctreeLayer>(
      std::string(CELLA_SHARED_DIR) + "/datasets/octomap/geb079.bt", Vec3d::Zero());
  EXPECT_NEAR(w.octree->resolution(), 0.08, 1e-9);
  octomap::OcTree tree(std::string(CELLA_SHARED_DIR) + "/datasets/octomap/geb079.bt");
  cella::sim::Rng rng(11);
  int agree = 0, hits = 0;
  for (int k = 0; k < 20; ++k) {
    const Vec3d o(rng.uniform() * 20, rng.uniform() * 4 - 2, 1.2);
    const Vec3d d = Vec3d(rng.normal(), rng.normal(), 0.2 * rng.normal()).normalized();
    const auto got = w.raycast(o, d, 5.0);
    const auto want = brute_force(tree, o, d, 5.0);
    hits += want.has_value();
    agree += got.has_value() == want.has_value() && (!got || std::abs(*got - *want) < 1e-3);
  }
  EXPECT_GT(hits, 5);
  EXPECT_GE(agree, 19);
}
