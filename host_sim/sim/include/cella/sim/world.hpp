// The simulated world: ground truth the sensors ray-cast against and the collision checker
// measures clearance to. Host only (heap, exceptions, double precision). A world combines any
// of: primitives (boxes, vertical cylinders for trees and poles, wires, walls, beams, door
// frames, a ground plane), a Moving AI 2-D `.map` grid extruded to a height, and an OctoMap
// `.bt` scan. Every query is exact against the geometry it holds (analytic for primitives,
// cell/voxel boxes for grids and scans). Sensors cast through World::caster(), a uniform grid
// over the primitives and a flat voxel grid of the scan walked cell by cell (a depth frame
// projects the primitives and the scan's voxels into its image instead), which gives the same
// hits as World::raycast (every primitive per ray) at a fraction of the cost.
#pragma once

#include <Eigen/Core>
#include <cstdint>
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

/// A wire or cable: the segment a-b thickened by `radius` (a capsule).
struct Wire {
  Vec3d a = Vec3d::Zero(), b = Vec3d::UnitX();
  double radius = 0.01;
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
  /// A voxel walk (3-D DDA) over a flat bit grid of the occupied leaves at the finest
  /// resolution, stored as 4^3 bricks: empty space is crossed by jumps (each brick knows how
  /// many bricks around it are empty), an occupied brick the ray's box in it misses is crossed
  /// in one step, then the exact entry point into the hit voxel's cube.
  /// O(jumps + bricks crossed near surfaces + voxels crossed in bricks the ray may touch).
  [[nodiscard]] std::optional<double> raycast(const Vec3d& o, const Vec3d& dir, double max_range) const;
  /// One frame of a level pinhole camera at o (world frame) turned by yaw, (c, s) = its cos and
  /// sin: ray i = v * cols + u has the world direction d[i], whose camera-frame tangents are
  /// col_tan[u] (falling) and row_tan[v] (falling); min_fwd is the least camera-frame forward
  /// component of the rays. Lowers t[i] to the ray's hit on the scan where that is nearer and
  /// within max_range: the same hits as raycast(), found by projecting the occupied voxels of
  /// the bricks within range and inside the frustum, nearest brick first (each brick's voxels
  /// from the camera's side), and taking each pixel's least entry into the voxel cubes its ray
  /// meets (the first voxel a ray enters is the one it enters first). False (t untouched) when
  /// the scan has no bit grid.
  /// Cost: O(bricks in the box within range + b log b for the b occupied ones in the frustum +
  /// pixels each of those covers + occupied voxels of those not yet hidden x pixels each covers).
  bool cast_frame(const Vec3d& o, double c, double s, const std::vector<Vec3d>& d,
                  const std::vector<double>& col_tan, const std::vector<double>& row_tan, double min_fwd,
                  double max_range, std::vector<double>& t) const;
  /// OctoMap's own castRay, then the entry point into the voxel it reports: the reference the
  /// voxel walk is checked against. O(voxels crossed, each an octree descent).
  [[nodiscard]] std::optional<double> raycast_octomap(const Vec3d& o, const Vec3d& dir,
                                                      double max_range) const;
  /// Whether the finest-resolution voxel holding world point p is occupied. O(1).
  [[nodiscard]] bool occupied_at(const Vec3d& p) const;
  /// Distance to the nearest occupied leaf cube within cap (cap when none), over the bit grid's
  /// bricks. O(bricks in the box + occupied voxels of those nearer than the best so far).
  [[nodiscard]] double clearance(const Vec3d& p, double cap) const;
  [[nodiscard]] double resolution() const;
  [[nodiscard]] Bounds occupied_bounds() const;
  /// Centres of occupied leaves (finest resolution) inside `box`, for plots. O(leaves in the box).
  [[nodiscard]] std::vector<Vec3d> occupied_centers(const Bounds& box) const;
  [[nodiscard]] const Vec3d& offset() const { return offset_; }
  /// The scan's tree (world = tree + offset()), for searches over its free and unknown space.
  [[nodiscard]] const octomap::OcTree& tree() const { return *tree_; }

 private:
  [[nodiscard]] bool occupied_cell(long x, long y, long z) const;
  /// The first occupied voxel of brick b the ray os + t*d meets in [t_in, t_out] (scan frame),
  /// as the entry parameter into it; nullopt when none. O(voxels crossed in the brick).
  [[nodiscard]] std::optional<double> brick_hit(const long b[3], const Vec3d& os, const Vec3d& d, double t_in,
                                                double t_out) const;
  void build_empty_reach();
  static constexpr long kBrick = 4;           ///< voxels per brick edge
  static constexpr unsigned kReachCap = 255;  ///< the most bricks an empty reach counts
  [[nodiscard]] std::size_t brick_index(long bx, long by, long bz) const {
    return static_cast<std::size_t>((bz * nby_ + by) * nbx_ + bx);
  }
  static unsigned bit_in_brick(long x, long y, long z) {
    return static_cast<unsigned>(((z & 3) << 4) | ((y & 3) << 2) | (x & 3));
  }
  std::unique_ptr<octomap::OcTree> tree_;
  Vec3d offset_;
  double res_ = 0.1;
  // The flat grid: cell (x, y, z) is the scan voxel whose lower corner is lo_ + (x, y, z) * res,
  // stored by 4 x 4 x 4 bricks, one 64-bit word each (a walk inside a brick reads one word).
  Vec3d lo_ = Vec3d::Zero();
  long nx_ = 0, ny_ = 0, nz_ = 0;
  long nbx_ = 0, nby_ = 0, nbz_ = 0;
  std::vector<std::uint64_t> bits_;
  /// Per brick, its empty reach: the Chebyshev distance (in bricks) to the nearest brick holding
  /// an occupied voxel, capped at kReachCap; 0 for such a brick. Every brick within reach - 1
  /// of it is empty, so a ray jumps to the far side of that cube.
  std::vector<std::uint8_t> reach_;
};

class World;

/// A world indexed for ray casting: the primitives binned into a uniform grid of cells (a ray
/// walks the cells it crosses and tests only the primitives binned there, stopping at the
/// first cell that ends beyond its nearest hit), the ground plane analytic, the grid and scan
/// layers by their own voxel walks. Hits are those of World::raycast, bit for bit for the
/// primitives. Holds a copy of the primitives: valid while it lives, whatever the world does.
class RayCaster {
 public:
  /// O(primitives x cells each covers).
  explicit RayCaster(const World& world);
  /// As World::raycast. O(cells crossed + primitives in them + grid/scan voxels crossed).
  [[nodiscard]] std::optional<double> raycast(const Vec3d& o, const Vec3d& dir, double max_range) const;
  /// One pinhole frame from o: ray i = v * cols + u has the camera-frame unit direction
  /// dirs[i] = normalize(1, col_tan[u], row_tan[v]) (x forward, y left, z up), turned by `yaw`
  /// about +z as a level camera's; writes its hit distance to t[i], or -1 when nothing is hit
  /// within max_range. The same hits as raycast() of each ray, found by projecting each
  /// primitive's bounds into the image and testing only the pixels it may cover, and the scan's
  /// voxels likewise (OctreeLayer::cast_frame) when col_tan and row_tan fall.
  /// Cost: O(primitives x (cols + rows) + pixels each covers + rays x grid voxels crossed) plus
  /// OctreeLayer::cast_frame's (or rays x scan voxels crossed).
  void cast_frame(const Vec3d& o, double yaw, const std::vector<Vec3d>& dirs,
                  const std::vector<double>& col_tan, const std::vector<double>& row_tan, double max_range,
                  std::vector<double>& t) const;

 private:
  struct Ref {
    std::uint32_t kind, index;  ///< kind 0 box, 1 cylinder, 2 wire
  };
  [[nodiscard]] std::optional<double> hit(const Ref& r, const Vec3d& o, const Vec3d& d) const;
  std::vector<Box> boxes_;
  std::vector<std::pair<double, double>> box_cs_;  ///< cos, sin of each box's yaw
  std::vector<Cylinder> cylinders_;
  std::vector<Wire> wires_;
  std::optional<double> ground_z_;
  std::shared_ptr<const GridLayer> grid_;
  std::shared_ptr<const OctreeLayer> octree_;
  Vec3d lo_ = Vec3d::Zero();
  double cell_ = 1.0;
  long nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<std::uint32_t> start_;  ///< per cell, its first entry in refs_ (CSR), one extra at the end
  std::vector<Ref> refs_;
  std::vector<std::pair<Bounds, Ref>> items_;  ///< every primitive with its bounds
};

class World {
 public:
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;
  std::vector<Wire> wires;
  std::optional<double> ground_z;  ///< a ground plane at this height, when set
  std::shared_ptr<const GridLayer> grid;
  std::shared_ptr<const OctreeLayer> octree;

  /// A wall from (x1, y1) to (x2, y2): a turned box of the given thickness, z_min..z_max.
  void add_wall(double x1, double y1, double x2, double y2, double thickness, double z_min, double z_max);

  /// A beam overhead: a box of cross-section width x depth (m) whose axis runs level from
  /// (x1, y1) to (x2, y2) at height z (the axis's height; the box spans z +- depth/2).
  void add_beam(double x1, double y1, double x2, double y2, double z, double width, double depth);

  /// A door frame: two posts and a lintel, all `thickness` square, around an opening `width`
  /// wide and `height` high (clear opening) centred at (x, y) on the floor z0, the opening
  /// facing along `yaw` (rad; the frame's plane is across it).
  void add_door_frame(double x, double y, double yaw, double width, double height, double thickness,
                      double z0);

  /// Distance along the unit vector `dir` from `o` to the first surface within max_range;
  /// nullopt when nothing is hit. A ray starting inside an obstacle hits at 0. Tests every
  /// primitive: the reference for RayCaster. O(primitives + cells/voxels crossed).
  [[nodiscard]] std::optional<double> raycast(const Vec3d& o, const Vec3d& dir, double max_range) const;

  /// The world indexed for ray casting, built on first use and again whenever the primitives,
  /// ground or layers differ from those it was built from. O(primitives) to check; a build is
  /// RayCaster's.
  [[nodiscard]] const RayCaster& caster() const;

  /// Distance from p to the nearest obstacle surface (0 inside one), capped at `cap`.
  /// `with_ground` false leaves the ground plane out (a car drives on it). O(primitives +
  /// (cap/cell)^2 grid cells + occupied scan leaves within cap).
  [[nodiscard]] double clearance(const Vec3d& p, double cap, bool with_ground = true) const;

  /// The same world with only the primitives that come within `range` of p (grid and scan are
  /// shared, not copied): a sensor frame casts its rays against this. O(primitives).
  [[nodiscard]] World near(const Vec3d& p, double range) const;

  /// Bounds of the obstacles (primitives, grid, scan), for plots.
  [[nodiscard]] Bounds obstacle_bounds() const;

 private:
  [[nodiscard]] std::uint64_t fingerprint() const;
  mutable std::shared_ptr<const RayCaster> caster_;
  mutable std::uint64_t caster_print_ = 0;
};

}  // namespace cella::sim
