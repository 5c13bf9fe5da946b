// The simulated world: ground truth the sensors ray-cast against and the collision checker
// measures clearance to. Host only (heap, exceptions, double precision). A world combines any
// of: primitives (boxes, vertical cylinders for trees, walls, a ground plane), a Moving AI 2-D
// `.map` grid extruded to a height, and an OctoMap `.bt` scan. Every query is exact against
// the geometry it holds (analytic for primitives, cell/voxel boxes for grids and scans).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace cella::sim {

using Vec3d = Eigen::Vector3d;

/// A box, optionally turned by `yaw` (rad, about +z) around its centre.
struct Box {
  Vec3d center = Vec3d::Zero();
  Vec3d half_size = Vec3d::Constant(0.5);
  double yaw = 0.0;
};

/// A vertical cylinder (a tree trunk, a post): axis through (x, y), from z_min to z_max.
struct Cylinder {
  double x = 0.0, y = 0.0, radius = 0.5, z_min = 0.0, z_max = 1.0;
};

/// Axis-aligned bounds.
struct Bounds {
  Vec3d min = Vec3d::Constant(1e300);
  Vec3d max = Vec3d::Constant(-1e300);
  void grow(const Vec3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  [[nodiscard]] bool empty() const { return min.x() > max.x(); }
};

/// A Moving AI 2-D grid (`.map`): cell (col, row) is the column of space
/// [x0 + col*cell, x0 + (col+1)*cell] x [y0 + row*cell, y0 + (row+1)*cell] x [0, height].
/// Blocked characters: `@`, `O`, `T`, `W`; everything else is passable.
class GridLayer {
 public:
  /// Reads `path`; throws std::runtime_error naming the file and line on a malformed file.
  GridLayer(const std::string& path, double cell, double height, double x0, double y0);
  [[nodiscard]] bool blocked(long col, long row) const;
  [[nodiscard]] long width() const { return width_; }
  [[nodiscard]] long height_cells() const { return height_cells_; }
  [[nodiscard]] double cell() const { return cell_; }
  [[nodiscard]] double height() const { return height_; }
  [[nodiscard]] double x0() const { return x0_; }
  [[nodiscard]] double y0() const { return y0_; }
  /// Exact ray cast (2-D DDA over the cells, then the z interval of each blocked column).
  /// O(cells crossed).
  [[nodiscard]] std::optional<double> raycast(const Vec3d& o, const Vec3d& dir, double max_range) const;
  /// Distance to the nearest blocked column, capped. O((cap/cell)^2).
  [[nodiscard]] double clearance(const Vec3d& p, double cap) const;

 private:
  long width_ = 0, height_cells_ = 0;
  double cell_, height_, x0_, y0_;
  std::vector<unsigned char> blocked_;
};

/// An OctoMap scan, translated by `offset` (world = scan + offset). Occupied leaves are
/// obstacles, unknown and free space are not.
class OctreeLayer {
 public:
  /// Reads a binary `.bt` file; throws std::runtime_error when it cannot.
  OctreeLayer(const std::string& path, const Vec3d& offset);
  ~OctreeLayer();
  OctreeLayer(const OctreeLayer&) = delete;
  OctreeLayer& operator=(const OctreeLayer&) = delete;
  /// OctoMap's castRay (voxel walk at the finest resolution), then the exact entry point into
  /// the hit voxel's cube. O(voxels crossed).
  [[nodiscard]] std::optional<double> raycast(const Vec3d& o, const Vec3d& dir, double max_range) const;
  /// Distance to the nearest occupied leaf cube within cap (cap when none). O(leaves in the box).
  [[nodiscard]] double clearance(const Vec3d& p, double cap) const;
  [[nodiscard]] double resolution() const;
  [[nodiscard]] Bounds occupied_bounds() const;
  /// Centres of occupied leaves (finest resolution) inside `box`, for plots. O(leaves in the box).
  [[nodiscard]] std::vector<Vec3d> occupied_centers(const Bounds& box) const;
  [[nodiscard]] const Vec3d& offset() const { return offset_; }

 private:
  std::unique_ptr<octomap::OcTree> tree_;
  Vec3d offset_;
};

class World {
 public:
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;
  std::optional<double> ground_z;  ///< a ground plane at this height, when set
  std::shared_ptr<const GridLayer> grid;
  std::shared_ptr<const OctreeLayer> octree;

  /// A wall from (x1, y1) to (x2, y2): a turned box of the given thickness, z_min..z_max.
  void add_wall(double x1, double y1, double x2, double y2, double thickness, double z_min, double z_max);

  /// Distance along the unit vector `dir` from `o` to the first surface within max_range;
  /// nullopt when nothing is hit. A ray starting inside an obstacle hits at 0. O(primitives +
  /// cells/voxels crossed).
  [[nodiscard]] std::optional<double> raycast(const Vec3d& o, const Vec3d& dir, double max_range) const;

  /// Distance from p to the nearest obstacle surface (0 inside one), capped at `cap`.
  /// `with_ground` false leaves the ground plane out (a car drives on it). O(primitives +
  /// (cap/cell)^2 grid cells + occupied scan leaves within cap).
  [[nodiscard]] double clearance(const Vec3d& p, double cap, bool with_ground = true) const;

  /// The same world with only the primitives that come within `range` of p (grid and scan are
  /// shared, not copied): a sensor frame casts its rays against this. O(primitives).
  [[nodiscard]] World near(const Vec3d& p, double range) const;

  /// Bounds of the obstacles (primitives, grid, scan), for plots.
  [[nodiscard]] Bounds obstacle_bounds() const;
};

}  // namespace cella::sim
