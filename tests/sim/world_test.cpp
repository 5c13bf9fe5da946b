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
  for (double x = 2.0; x < 2.6; x += 0.05)
    for (double y = -0.3; y < 0.3; y += 0.05)
      for (double z = 0.0; z < 3.0; z += 0.05) tree.updateNode(octomap::point3d(x, y, z), true);
  for (double x = -3.0; x < 3.0; x += 0.05)
    for (double y = -3.0; y < 3.0; y += 0.05) tree.updateNode(octomap::point3d(x, y, 3.5), true);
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
