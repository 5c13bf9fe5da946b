#include "cella/sim/world.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace cella::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Entry parameter of the ray o + t*d (t >= 0) into the axis-aligned box [lo, hi]; nullopt on a
// miss. A ray starting inside enters at 0.
std::optional<double> ray_aabb(const Vec3d& o, const Vec3d& d, const Vec3d& lo, const Vec3d& hi) {
  double t0 = 0.0, t1 = kInf;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (o[i] < lo[i] || o[i] > hi[i]) return std::nullopt;
      continue;
    }
    double a = (lo[i] - o[i]) / d[i], b = (hi[i] - o[i]) / d[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return std::nullopt;
  }
  return t0;
}

double aabb_distance(const Vec3d& p, const Vec3d& lo, const Vec3d& hi) {
  const Vec3d q = (lo - p).cwiseMax(p - hi).cwiseMax(Vec3d::Zero());
  return q.norm();
}

Vec3d rotate_z(const Vec3d& v, double c, double s) {
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

std::optional<double> ray_box(const Box& b, const Vec3d& o, const Vec3d& d) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const Vec3d lo = rotate_z(o - b.center, c, -s), ld = rotate_z(d, c, -s);
  return ray_aabb(lo, ld, -b.half_size, b.half_size);
}

double box_distance(const Box& b, const Vec3d& p) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  return aabb_distance(rotate_z(p - b.center, c, -s), -b.half_size, b.half_size);
}

std::optional<double> ray_cylinder(const Cylinder& cy, const Vec3d& o, const Vec3d& d) {
  // t interval inside the infinite vertical cylinder ...
  double lo = -kInf, hi = kInf;
  const double ox = o.x() - cy.x, oy = o.y() - cy.y;
  const double a = d.x() * d.x() + d.y() * d.y();
  const double cc = ox * ox + oy * oy - cy.radius * cy.radius;
  if (a < 1e-18) {
    if (cc > 0.0) return std::nullopt;
  } else {
    const double b = ox * d.x() + oy * d.y();
    const double disc = b * b - a * cc;
    if (disc < 0.0) return std::nullopt;
    const double r = std::sqrt(disc);
    lo = (-b - r) / a;
    hi = (-b + r) / a;
  }
  // ... and inside its z slab.
  if (d.z() == 0.0) {
    if (o.z() < cy.z_min || o.z() > cy.z_max) return std::nullopt;
  } else {
    double za = (cy.z_min - o.z()) / d.z(), zb = (cy.z_max - o.z()) / d.z();
    if (za > zb) std::swap(za, zb);
    lo = std::max(lo, za);
    hi = std::min(hi, zb);
  }
  lo = std::max(lo, 0.0);
  if (lo > hi) return std::nullopt;
  return lo;
}

double cylinder_distance(const Cylinder& cy, const Vec3d& p) {
  const double radial = std::max(std::hypot(p.x() - cy.x, p.y() - cy.y) - cy.radius, 0.0);
  const double vertical = std::max({cy.z_min - p.z(), p.z() - cy.z_max, 0.0});
  return std::hypot(radial, vertical);
}

void keep_nearest(std::optional<double>& best, std::optional<double> t) {
  if (t && (!best || *t < *best)) best = t;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// GridLayer

GridLayer::GridLayer(const std::string& path, double cell, double height, double x0, double y0)
    : cell_(cell), height_(height), x0_(x0), y0_(y0) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the grid map");
  std::string line;
  long lineno = 0;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(path + ":" + std::to_string(lineno) + ": " + what);
  };
  bool saw_map = false;
  while (!saw_map && std::getline(in, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "type") continue;
    if (key == "height") {
      if (!(ls >> height_cells_) || height_cells_ <= 0) fail("bad 'height'");
    } else if (key == "width") {
      if (!(ls >> width_) || width_ <= 0) fail("bad 'width'");
    } else if (key == "map") {
      saw_map = true;
    } else {
      fail("unexpected header line '" + line + "' (want type/height/width/map)");
    }
  }
  if (!saw_map || width_ <= 0 || height_cells_ <= 0) fail("missing 'height', 'width' or 'map' header");
  blocked_.assign(static_cast<std::size_t>(width_ * height_cells_), 0);
  for (long row = 0; row < height_cells_; ++row) {
    if (!std::getline(in, line)) fail("the map has fewer rows than 'height'");
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (static_cast<long>(line.size()) != width_)
      fail("row length " + std::to_string(line.size()) + " != width");
    for (long col = 0; col < width_; ++col) {
      const char c = line[static_cast<std::size_t>(col)];
      blocked_[static_cast<std::size_t>(row * width_ + col)] = (c == '@' || c == 'O' || c == 'T' || c == 'W');
    }
  }
}

bool GridLayer::blocked(long col, long row) const {
  if (col < 0 || row < 0 || col >= width_ || row >= height_cells_) return false;
  return blocked_[static_cast<std::size_t>(row * width_ + col)] != 0;
}

std::optional<double> GridLayer::raycast(const Vec3d& o, const Vec3d& d, double max_range) const {
  const Vec3d lo(x0_, y0_, 0.0);
  const Vec3d hi(x0_ + static_cast<double>(width_) * cell_, y0_ + static_cast<double>(height_cells_) * cell_,
                 height_);
  const auto enter = ray_aabb(o, d, lo, hi);
  if (!enter || *enter > max_range) return std::nullopt;
  // z slab of the ray: the t interval where 0 <= z <= height.
  double tz0 = -kInf, tz1 = kInf;
  if (d.z() != 0.0) {
    tz0 = (0.0 - o.z()) / d.z();
    tz1 = (height_ - o.z()) / d.z();
    if (tz0 > tz1) std::swap(tz0, tz1);
  }
  double t = *enter;
  const Vec3d p = o + t * d;
  long col = std::clamp(static_cast<long>(std::floor((p.x() - x0_) / cell_)), 0L, width_ - 1);
  long row = std::clamp(static_cast<long>(std::floor((p.y() - y0_) / cell_)), 0L, height_cells_ - 1);
  const long step_c = d.x() > 0 ? 1 : -1, step_r = d.y() > 0 ? 1 : -1;
  auto next_boundary = [&](double origin, double dir, long idx, long step, double base) {
    if (dir == 0.0) return kInf;
    const double edge = base + static_cast<double>(idx + (step > 0 ? 1 : 0)) * cell_;
    return (edge - origin) / dir;
  };
  double t_next_c = next_boundary(o.x(), d.x(), col, step_c, x0_);
  double t_next_r = next_boundary(o.y(), d.y(), row, step_r, y0_);
  const double dt_c = d.x() == 0.0 ? kInf : cell_ / std::abs(d.x());
  const double dt_r = d.y() == 0.0 ? kInf : cell_ / std::abs(d.y());
  while (t <= max_range && col >= 0 && row >= 0 && col < width_ && row < height_cells_) {
    const double t_exit = std::min(t_next_c, t_next_r);
    if (blocked(col, row)) {
      const double a = std::max(t, tz0), b = std::min(t_exit, tz1);
      if (a <= b) {
        if (a > max_range) return std::nullopt;
        return a;
      }
    }
    if (t_exit == kInf) break;
    t = t_exit;
    if (t_next_c < t_next_r) {
      col += step_c;
      t_next_c += dt_c;
    } else {
      row += step_r;
      t_next_r += dt_r;
    }
  }
  return std::nullopt;
}

double GridLayer::clearance(const Vec3d& p, double cap) const {
  double best = cap;
  const long c0 = static_cast<long>(std::floor((p.x() - cap - x0_) / cell_));
  const long c1 = static_cast<long>(std::floor((p.x() + cap - x0_) / cell_));
  const long r0 = static_cast<long>(std::floor((p.y() - cap - y0_) / cell_));
  const long r1 = static_cast<long>(std::floor((p.y() + cap - y0_) / cell_));
  for (long r = std::max(r0, 0L); r <= std::min(r1, height_cells_ - 1); ++r) {
    for (long c = std::max(c0, 0L); c <= std::min(c1, width_ - 1); ++c) {
      if (!blocked(c, r)) continue;
      const Vec3d lo(x0_ + static_cast<double>(c) * cell_, y0_ + static_cast<double>(r) * cell_, 0.0);
      best = std::min(best, aabb_distance(p, lo, lo + Vec3d(cell_, cell_, height_)));
    }
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// OctreeLayer

OctreeLayer::OctreeLayer(const std::string& path, const Vec3d& offset) : offset_(offset) {
  std::ifstream probe(path, std::ios::binary);
  if (!probe) throw std::runtime_error(path + ": cannot open the OctoMap file");
  tree_ = std::make_unique<octomap::OcTree>(0.1);
  if (!tree_->readBinary(path) || tree_->size() == 0) {
    throw std::runtime_error(path + ": not a readable OctoMap binary (.bt) tree");
  }
}

OctreeLayer::~OctreeLayer() = default;

double OctreeLayer::resolution() const {
  return tree_->getResolution();
}

std::optional<double> OctreeLayer::raycast(const Vec3d& o, const Vec3d& d, double max_range) const {
  const Vec3d os = o - offset_;
  octomap::point3d end;
  const octomap::point3d origin(static_cast<float>(os.x()), static_cast<float>(os.y()),
                                static_cast<float>(os.z()));
  const octomap::point3d dir(static_cast<float>(d.x()), static_cast<float>(d.y()), static_cast<float>(d.z()));
  if (!tree_->castRay(origin, dir, end, /*ignoreUnknownCells=*/true, max_range + tree_->getResolution())) {
    return std::nullopt;
  }
  const double h = 0.5 * tree_->getResolution();
  const Vec3d c(end.x(), end.y(), end.z());
  auto t = ray_aabb(os, d, c - Vec3d::Constant(h), c + Vec3d::Constant(h));
  // castRay walks keys in float; when the exact line grazes past the voxel it reported, take
  // the distance to the voxel as the hit (off by at most a voxel diagonal's rounding).
  const double tt = t ? *t : std::max(0.0, (c - os).dot(d) - h);
  if (tt > max_range) return std::nullopt;
  return tt;
}

double OctreeLayer::clearance(const Vec3d& p, double cap) const {
  const Vec3d ps = p - offset_;
  const octomap::point3d lo(static_cast<float>(ps.x() - cap), static_cast<float>(ps.y() - cap),
                            static_cast<float>(ps.z() - cap));
  const octomap::point3d hi(static_cast<float>(ps.x() + cap), static_cast<float>(ps.y() + cap),
                            static_cast<float>(ps.z() + cap));
  double best = cap;
  for (auto it = tree_->begin_leafs_bbx(lo, hi), end = tree_->end_leafs_bbx(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const double h = 0.5 * it.getSize();
    const Vec3d c(it.getX(), it.getY(), it.getZ());
    best = std::min(best, aabb_distance(ps, c - Vec3d::Constant(h), c + Vec3d::Constant(h)));
  }
  return best;
}

Bounds OctreeLayer::occupied_bounds() const {
  double x0, y0, z0, x1, y1, z1;
  tree_->getMetricMin(x0, y0, z0);
  tree_->getMetricMax(x1, y1, z1);
  Bounds b;
  b.grow(Vec3d(x0, y0, z0) + offset_);
  b.grow(Vec3d(x1, y1, z1) + offset_);
  return b;
}

std::vector<Vec3d> OctreeLayer::occupied_centers(const Bounds& box) const {
  std::vector<Vec3d> out;
  const Vec3d lo = box.min - offset_, hi = box.max - offset_;
  const octomap::point3d a(static_cast<float>(lo.x()), static_cast<float>(lo.y()),
                           static_cast<float>(lo.z()));
  const octomap::point3d b(static_cast<float>(hi.x()), static_cast<float>(hi.y()),
                           static_cast<float>(hi.z()));
  for (auto it = tree_->begin_leafs_bbx(a, b), end = tree_->end_leafs_bbx(); it != end; ++it) {
    if (tree_->isNodeOccupied(*it)) out.emplace_back(Vec3d(it.getX(), it.getY(), it.getZ()) + offset_);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// World

void World::add_wall(double x1, double y1, double x2, double y2, double thickness, double z_min,
                     double z_max) {
  Box b;
  const double len = std::hypot(x2 - x1, y2 - y1);
  b.center = Vec3d(0.5 * (x1 + x2), 0.5 * (y1 + y2), 0.5 * (z_min + z_max));
  b.half_size = Vec3d(0.5 * len + 0.5 * thickness, 0.5 * thickness, 0.5 * (z_max - z_min));
  b.yaw = std::atan2(y2 - y1, x2 - x1);
  boxes.push_back(b);
}

std::optional<double> World::raycast(const Vec3d& o, const Vec3d& d, double max_range) const {
  std::optional<double> best;
  for (const auto& b : boxes) keep_nearest(best, ray_box(b, o, d));
  for (const auto& c : cylinders) keep_nearest(best, ray_cylinder(c, o, d));
  if (ground_z) {
    if (o.z() <= *ground_z) {
      keep_nearest(best, 0.0);
    } else if (d.z() < 0.0) {
      keep_nearest(best, (*ground_z - o.z()) / d.z());
    }
  }
  const double reach = best ? std::min(*best, max_range) : max_range;
  if (grid) keep_nearest(best, grid->raycast(o, d, reach));
  if (octree) keep_nearest(best, octree->raycast(o, d, best ? std::min(*best, max_range) : max_range));
  if (best && *best > max_range) return std::nullopt;
  return best;
}

double World::clearance(const Vec3d& p, double cap, bool with_ground) const {
  double best = cap;
  for (const auto& b : boxes) best = std::min(best, box_distance(b, p));
  for (const auto& c : cylinders) best = std::min(best, cylinder_distance(c, p));
  if (with_ground && ground_z) best = std::min(best, std::max(p.z() - *ground_z, 0.0));
  if (grid && best > 0.0) best = std::min(best, grid->clearance(p, best));
  if (octree && best > 0.0) best = std::min(best, octree->clearance(p, best));
  return best;
}

World World::near(const Vec3d& p, double range) const {
  World w;
  w.ground_z = ground_z;
  w.grid = grid;
  w.octree = octree;
  for (const auto& b : boxes) {
    if (box_distance(b, p) <= range) w.boxes.push_back(b);
  }
  for (const auto& c : cylinders) {
    if (cylinder_distance(c, p) <= range) w.cylinders.push_back(c);
  }
  return w;
}

Bounds World::obstacle_bounds() const {
  Bounds b;
  for (const auto& x : boxes) {
    const double r = x.half_size.head<2>().norm();
    b.grow(x.center - Vec3d(r, r, x.half_size.z()));
    b.grow(x.center + Vec3d(r, r, x.half_size.z()));
  }
  for (const auto& c : cylinders) {
    b.grow(Vec3d(c.x - c.radius, c.y - c.radius, c.z_min));
    b.grow(Vec3d(c.x + c.radius, c.y + c.radius, c.z_max));
  }
  if (grid) {
    b.grow(Vec3d(grid->x0(), grid->y0(), 0.0));
    b.grow(Vec3d(grid->x0() + static_cast<double>(grid->width()) * grid->cell(),
                 grid->y0() + static_cast<double>(grid->height_cells()) * grid->cell(), grid->height()));
  }
  if (octree) {
    const Bounds o = octree->occupied_bounds();
    b.grow(o.min);
    b.grow(o.max);
  }
  return b;
}

}  // namespace cella::sim
