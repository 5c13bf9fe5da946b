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

std::optional<double> ray_box(const Box& b, double c, double s, const Vec3d& o, const Vec3d& d) {
  const Vec3d lo = rotate_z(o - b.center, c, -s), ld = rotate_z(d, c, -s);
  return ray_aabb(lo, ld, -b.half_size, b.half_size);
}

std::optional<double> ray_box(const Box& b, const Vec3d& o, const Vec3d& d) {
  return ray_box(b, std::cos(b.yaw), std::sin(b.yaw), o, d);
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

// First sphere entry at t >= 0 of a ray starting outside it; nullopt on a miss.
std::optional<double> ray_sphere(const Vec3d& c, double r, const Vec3d& o, const Vec3d& d) {
  const Vec3d oc = o - c;
  const double b = d.dot(oc), cc = oc.squaredNorm() - r * r;
  const double h = b * b - cc;
  if (h < 0.0) return std::nullopt;
  const double t = -b - std::sqrt(h);
  if (t < 0.0) return std::nullopt;
  return t;
}

double segment_distance(const Vec3d& a, const Vec3d& b, const Vec3d& p) {
  const Vec3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double u = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + u * ab)).norm();
}

double wire_distance(const Wire& w, const Vec3d& p) {
  return std::max(segment_distance(w.a, w.b, p) - w.radius, 0.0);
}

// A capsule is the union of a finite cylinder and two end spheres; from outside, the entry
// into the union is the earliest entry into any of them.
std::optional<double> ray_wire(const Wire& w, const Vec3d& o, const Vec3d& d) {
  if (segment_distance(w.a, w.b, o) <= w.radius) return 0.0;
  std::optional<double> best;
  const Vec3d ab = w.b - w.a;
  const double len = ab.norm();
  if (len > 0.0) {
    const Vec3d axis = ab / len, oa = o - w.a;
    const Vec3d dp = d - d.dot(axis) * axis, op = oa - oa.dot(axis) * axis;
    const double a = dp.squaredNorm();
    if (a > 1e-18) {
      const double b = dp.dot(op), c = op.squaredNorm() - w.radius * w.radius;
      const double h = b * b - a * c;
      if (h >= 0.0) {
        const double t = (-b - std::sqrt(h)) / a;
        const double y = (oa + t * d).dot(axis);
        if (t >= 0.0 && y >= 0.0 && y <= len) best = t;
      }
    }
  }
  keep_nearest(best, ray_sphere(w.a, w.radius, o, d));
  keep_nearest(best, ray_sphere(w.b, w.radius, o, d));
  return best;
}

Bounds box_bounds(const Box& b) {
  const double c = std::abs(std::cos(b.yaw)), s = std::abs(std::sin(b.yaw));
  const Vec3d e(c * b.half_size.x() + s * b.half_size.y(), s * b.half_size.x() + c * b.half_size.y(),
                b.half_size.z());
  Bounds r;
  r.grow(b.center - e);
  r.grow(b.center + e);
  return r;
}

Bounds cylinder_bounds(const Cylinder& c) {
  Bounds r;
  r.grow(Vec3d(c.x - c.radius, c.y - c.radius, c.z_min));
  r.grow(Vec3d(c.x + c.radius, c.y + c.radius, c.z_max));
  return r;
}

Bounds wire_bounds(const Wire& w) {
  Bounds r;
  r.grow(w.a.cwiseMin(w.b) - Vec3d::Constant(w.radius));
  r.grow(w.a.cwiseMax(w.b) + Vec3d::Constant(w.radius));
  return r;
}

// floor() as an integer without a library call (the hot loops' voxel index).
inline long floor_long(double x) {
  const auto i = static_cast<long>(x);
  return i - (x < static_cast<double>(i) ? 1 : 0);
}

// Amanatides-Woo walk over the cells of a uniform grid (lower corner lo, edge h, n cells per
// axis) along o + t*d from t0 (inside the grid box) to t1: calls visit(x, y, z, t_in, t_out)
// per cell in order until it returns true. Returns whether it did.
template <class Visit>
bool walk_cells(const Vec3d& o, const Vec3d& d, double t0, double t1, const Vec3d& lo, double h,
                const long n[3], Visit&& visit) {
  long c[3], step[3];
  double t_next[3], dt[3];
  const Vec3d p = o + t0 * d;
  for (int i = 0; i < 3; ++i) {
    c[i] = std::clamp(floor_long((p[i] - lo[i]) / h), 0L, n[i] - 1);
    if (d[i] > 0.0) {
      step[i] = 1;
      t_next[i] = (lo[i] + static_cast<double>(c[i] + 1) * h - o[i]) / d[i];
      dt[i] = h / d[i];
    } else if (d[i] < 0.0) {
      step[i] = -1;
      t_next[i] = (lo[i] + static_cast<double>(c[i]) * h - o[i]) / d[i];
      dt[i] = -h / d[i];
    } else {
      step[i] = 0;
      t_next[i] = kInf;
      dt[i] = kInf;
    }
  }
  double t = t0;
  for (;;) {
    const int axis =
        t_next[0] < t_next[1] ? (t_next[0] < t_next[2] ? 0 : 2) : (t_next[1] < t_next[2] ? 1 : 2);
    const double t_out = std::min(t_next[axis], t1);
    if (visit(c[0], c[1], c[2], t, t_out)) return true;
    if (t_next[axis] >= t1) return false;
    t = t_next[axis];
    c[axis] += step[axis];
    if (c[axis] < 0 || c[axis] >= n[axis]) return false;
    t_next[axis] += dt[axis];
  }
}

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001B3ull;
  return h;
}

// The tangents a body inside the bounds [lo, hi] may cover in a level camera at o turned by
// (c, s) = (cos, sin) of its yaw: u = y / x (left), v = z / x (up) in the camera frame. dist is
// the distance from o to the bounds and min_fwd the least forward component of the camera's
// unit rays. A convex body ahead of the camera projects inside its corners' hull; a ray's hit
// lies at t >= dist, so at camera-frame x >= dist * min_fwd: the part of the bounds nearer the
// camera plane is cut off (corners and edge crossings of the cut), which keeps beside-the-camera
// bodies from spanning the whole image. whole: the camera is inside the bounds (every pixel may
// see it). False when the body covers no ray.
struct TanSpan {
  double u_lo = kInf, u_hi = -kInf, v_lo = kInf, v_hi = -kInf;
  bool whole = false;
};
bool project_bounds(const Vec3d& lo, const Vec3d& hi, const Vec3d& o, double c, double s, double dist,
                    double min_fwd, TanSpan& r) {
  r = TanSpan{};
  Vec3d q[8];
  for (int k = 0; k < 8; ++k) {
    const Vec3d w = Vec3d((k & 1 ? hi : lo).x(), (k & 2 ? hi : lo).y(), (k & 4 ? hi : lo).z()) - o;
    q[k] = Vec3d(c * w.x() + s * w.y(), -s * w.x() + c * w.y(), w.z());
  }
  const double cut = dist * min_fwd * (1.0 - 1e-9);
  auto take = [&](const Vec3d& p) {
    r.u_lo = std::min(r.u_lo, p.y() / p.x());
    r.u_hi = std::max(r.u_hi, p.y() / p.x());
    r.v_lo = std::min(r.v_lo, p.z() / p.x());
    r.v_hi = std::max(r.v_hi, p.z() / p.x());
  };
  bool any = false;
  for (int k = 0; k < 8; ++k) {
    if (q[k].x() >= cut && q[k].x() > 0.0) {
      take(q[k]);
      any = true;
    }
    for (int bit = 1; bit < 8; bit <<= 1) {  // the edges from corner k to a corner with that bit set
      if (k & bit) continue;
      const Vec3d& a = q[k];
      const Vec3d& e = q[k | bit];
      if ((a.x() < cut) == (e.x() < cut)) continue;
      const double f = (cut - a.x()) / (e.x() - a.x());
      Vec3d p = a + f * (e - a);
      p.x() = cut;
      if (cut > 0.0) {
        take(p);
        any = true;
      }
    }
  }
  r.whole = dist <= 0.0;
  return any || r.whole;
}

// Whether a pixel's tangent lies in [lo, hi], a hair wider than rounding.
bool tan_in(double tan, double lo, double hi) {
  const double pad = 1e-9;
  return tan >= lo - pad - pad * std::abs(lo) && tan <= hi + pad + pad * std::abs(hi);
}

// The pixels [first, last) of a falling tangent table (a camera's columns or rows) whose tangent
// tan_in [lo, hi] accepts: a guess from the table's mean spacing, then stepped to the exact
// ends. O(1) for an evenly spaced table, O(n) at worst.
void falling_span(const std::vector<double>& tan, double lo, double hi, std::size_t& first,
                  std::size_t& last) {
  const auto n = static_cast<long>(tan.size());
  const double spacing = n > 1 ? (tan.front() - tan.back()) / static_cast<double>(n - 1) : 1.0;
  auto guess = [&](double x) {
    const double k = (tan.front() - x) / spacing;
    return k <= 0.0 ? 0L : (k >= static_cast<double>(n) ? n : static_cast<long>(k));
  };
  // The first index at which `in` holds, `in` false then true along the table.
  auto edge = [&](long k, auto&& in) {
    while (k > 0 && in(tan[static_cast<std::size_t>(k - 1)])) --k;
    while (k < n && !in(tan[static_cast<std::size_t>(k)])) ++k;
    return k;
  };
  const long a = edge(guess(hi), [&](double x) { return tan_in(x, -kInf, hi); });
  const long b = std::max(a, edge(guess(lo), [&](double x) { return !tan_in(x, lo, kInf); }));
  first = static_cast<std::size_t>(a);
  last = static_cast<std::size_t>(b);
}

// A brick's word with each axis whose flip is 3 mirrored (coordinate k becomes 3 - k = k ^ 3).
std::uint64_t mirror_brick(std::uint64_t w, const unsigned flip[3]) {
  if (flip[0] != 0u) {  // x: the 2-bit position inside each group of 4 bits
    w = ((w & 0x5555555555555555ull) << 1) | ((w >> 1) & 0x5555555555555555ull);
    w = ((w & 0x3333333333333333ull) << 2) | ((w >> 2) & 0x3333333333333333ull);
  }
  if (flip[1] != 0u) {  // y: the 4-bit group inside each group of 16 bits
    w = ((w & 0x0F0F0F0F0F0F0F0Full) << 4) | ((w >> 4) & 0x0F0F0F0F0F0F0F0Full);
    w = ((w & 0x00FF00FF00FF00FFull) << 8) | ((w >> 8) & 0x00FF00FF00FF00FFull);
  }
  if (flip[2] != 0u) {  // z: the 16-bit group
    w = ((w & 0x0000FFFF0000FFFFull) << 16) | ((w >> 16) & 0x0000FFFF0000FFFFull);
    w = (w << 32) | (w >> 32);
  }
  return w;
}

bool falling(const std::vector<double>& tan) {
  for (std::size_t i = 1; i < tan.size(); ++i)
    if (!(tan[i] < tan[i - 1])) return false;
  return true;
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
  // The flat grid of occupied leaves at the finest resolution (a pruned leaf fills its cube).
  const double res = tree_->getResolution();
  res_ = res;
  Bounds occ;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const double h = 0.5 * it.getSize();
    const Vec3d c(it.getX(), it.getY(), it.getZ());
    occ.grow(c - Vec3d::Constant(h));
    occ.grow(c + Vec3d::Constant(h));
  }
  if (occ.empty()) return;
  lo_ = occ.min;
  nx_ = std::max(1L, std::lround((occ.max.x() - occ.min.x()) / res));
  ny_ = std::max(1L, std::lround((occ.max.y() - occ.min.y()) / res));
  nz_ = std::max(1L, std::lround((occ.max.z() - occ.min.z()) / res));
  const double cells = static_cast<double>(nx_) * static_cast<double>(ny_) * static_cast<double>(nz_);
  if (cells > 8e9) {  // over 1 GiB of bits: walk the octree instead
    nx_ = ny_ = nz_ = 0;
    return;
  }
  nbx_ = (nx_ + kBrick - 1) / kBrick;
  nby_ = (ny_ + kBrick - 1) / kBrick;
  nbz_ = (nz_ + kBrick - 1) / kBrick;
  bits_.assign(static_cast<std::size_t>(nbx_ * nby_ * nbz_), 0);
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const double h = 0.5 * it.getSize();
    const long n = std::max(1L, std::lround(it.getSize() / res));
    const long x0 = std::lround((it.getX() - h - lo_.x()) / res);
    const long y0 = std::lround((it.getY() - h - lo_.y()) / res);
    const long z0 = std::lround((it.getZ() - h - lo_.z()) / res);
    for (long z = z0; z < z0 + n; ++z)
      for (long y = y0; y < y0 + n; ++y)
        for (long x = x0; x < x0 + n; ++x) {
          bits_[brick_index(x >> 2, y >> 2, z >> 2)] |= std::uint64_t{1} << bit_in_brick(x, y, z);
        }
  }
  build_empty_reach();
}

namespace {

// One axis of a Chebyshev distance transform: g[i] = min_j max(|i - j|, f[j]) over a line
// (f[j] a distance already found along the other axes). Forward and backward, each with a
// deque of candidates j of rising f: a candidate with f no less than a later one's never wins
// again, and the front gives way once the next one's f is reached. O(n).
void chebyshev_line(std::vector<std::uint8_t>& f, std::vector<long>& q) {
  const long n = static_cast<long>(f.size());
  q.resize(static_cast<std::size_t>(n));
  std::vector<std::uint8_t> g(f);
  for (int dir = 0; dir < 2; ++dir) {
    long head = 0, tail = 0;
    for (long s = 0; s < n; ++s) {
      const long i = dir == 0 ? s : n - 1 - s;
      while (tail > head && f[static_cast<std::size_t>(q[tail - 1])] >= f[static_cast<std::size_t>(i)])
        --tail;
      q[tail++] = i;
      auto far = [&](long j) { return dir == 0 ? i - j : j - i; };
      while (tail - head >= 2 && far(q[head]) >= f[static_cast<std::size_t>(q[head + 1])]) ++head;
      const long j = q[head];
      const long v = std::max(far(j), static_cast<long>(f[static_cast<std::size_t>(j)]));
      auto& out = g[static_cast<std::size_t>(i)];
      out = static_cast<std::uint8_t>(std::min<long>(out, v));
    }
  }
  f.swap(g);
}

}  // namespace

void OctreeLayer::build_empty_reach() {
  reach_.assign(bits_.size(), static_cast<std::uint8_t>(kReachCap));
  for (std::size_t i = 0; i < bits_.size(); ++i)
    if (bits_[i] != 0) reach_[i] = 0;
  // Separable: min over bricks of max of the axis distances is three passes of one axis each.
  const long n[3] = {nbx_, nby_, nbz_};
  const long stride[3] = {1, nbx_, nbx_ * nby_};
  std::vector<std::uint8_t> line;
  std::vector<long> q;
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    line.resize(static_cast<std::size_t>(n[a]));
    for (long u = 0; u < n[b]; ++u)
      for (long v = 0; v < n[c]; ++v) {
        const long base = u * stride[b] + v * stride[c];
        for (long i = 0; i < n[a]; ++i)
          line[static_cast<std::size_t>(i)] = reach_[static_cast<std::size_t>(base + i * stride[a])];
        chebyshev_line(line, q);
        for (long i = 0; i < n[a]; ++i)
          reach_[static_cast<std::size_t>(base + i * stride[a])] = line[static_cast<std::size_t>(i)];
      }
  }
}

bool OctreeLayer::occupied_cell(long x, long y, long z) const {
  if (x < 0 || y < 0 || z < 0 || x >= nx_ || y >= ny_ || z >= nz_) return false;
  return (bits_[brick_index(x >> 2, y >> 2, z >> 2)] >> bit_in_brick(x, y, z)) & 1u;
}

bool OctreeLayer::occupied_at(const Vec3d& p) const {
  const double res = tree_->getResolution();
  const Vec3d q = (p - offset_ - lo_) / res;
  return occupied_cell(static_cast<long>(std::floor(q.x())), static_cast<long>(std::floor(q.y())),
                       static_cast<long>(std::floor(q.z())));
}

OctreeLayer::~OctreeLayer() = default;

double OctreeLayer::resolution() const {
  return tree_->getResolution();
}

std::optional<double> OctreeLayer::raycast(const Vec3d& o, const Vec3d& d, double max_range) const {
  if (nx_ == 0) return raycast_octomap(o, d, max_range);
  const Vec3d os = o - offset_;
  const double brick = res_ * kBrick, inv_brick = 1.0 / brick;
  const long nb[3] = {nbx_, nby_, nbz_};
  const long stride[3] = {1, nbx_, nbx_ * nby_};
  const long nv[3] = {nx_, ny_, nz_};
  // Entry into and exit from the grid box (slabs; a ray parallel to a slab outside it misses).
  double inv[3], t0 = 0.0, t1 = max_range;
  for (int i = 0; i < 3; ++i) {
    const double hi = lo_[i] + res_ * static_cast<double>(nv[i]);
    if (d[i] == 0.0) {
      if (os[i] < lo_[i] || os[i] > hi) return std::nullopt;
      inv[i] = kInf;
      continue;
    }
    inv[i] = 1.0 / d[i];
    double a = (lo_[i] - os[i]) * inv[i], b = (hi - os[i]) * inv[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (t0 > t1) return std::nullopt;
  // Brick by brick (Amanatides-Woo), jumping across empty cubes; g is the ray's origin in the
  // grid's brick coordinates and `index` the brick's flat index.
  double g[3], t_next[3], dt[3];
  long c[3], step[3];
  for (int i = 0; i < 3; ++i) {
    g[i] = (os[i] - lo_[i]) * inv_brick;
    c[i] = std::clamp(floor_long(g[i] + t0 * d[i] * inv_brick), 0L, nb[i] - 1);
    step[i] = d[i] > 0.0 ? 1 : (d[i] < 0.0 ? -1 : 0);
    dt[i] = step[i] != 0 ? brick * std::abs(inv[i]) : kInf;
  }
  // The next brick face along axis i, as a ray parameter.
  auto face = [&](int i) {
    return step[i] == 0 ? kInf : (static_cast<double>(c[i] + (step[i] > 0 ? 1 : 0)) - g[i]) * brick * inv[i];
  };
  for (int i = 0; i < 3; ++i) t_next[i] = face(i);
  long index = (c[2] * nby_ + c[1]) * nbx_ + c[0];
  double t = t0;
  for (;;) {
    const unsigned reach = reach_[static_cast<std::size_t>(index)];
    if (reach > 1) {
      // Every brick within r of this one is empty: leave that cube through its far faces.
      const long r = static_cast<long>(reach) - 1;
      double t_jump = kInf;
      int axis = 0;
      for (int i = 0; i < 3; ++i) {
        if (step[i] == 0) continue;
        const long edge = step[i] > 0 ? c[i] + r + 1 : c[i] - r;
        const double ti = (static_cast<double>(edge) - g[i]) * brick * inv[i];
        if (ti < t_jump) t_jump = ti, axis = i;
      }
      if (t_jump >= t1) return std::nullopt;
      for (int i = 0; i < 3; ++i) {
        if (i == axis) continue;
        c[i] = std::clamp(floor_long(g[i] + t_jump * d[i] * inv_brick), c[i] - r, c[i] + r);
      }
      c[axis] += step[axis] * (r + 1);
      for (int i = 0; i < 3; ++i) {
        if (c[i] < 0 || c[i] >= nb[i]) return std::nullopt;
        t_next[i] = face(i);
      }
      index = (c[2] * nby_ + c[1]) * nbx_ + c[0];
      t = t_jump;
      continue;
    }
    const int axis =
        t_next[0] < t_next[1] ? (t_next[0] < t_next[2] ? 0 : 2) : (t_next[1] < t_next[2] ? 1 : 2);
    if (reach == 0) {
      if (const auto hit = brick_hit(c, os, d, t, std::min(t_next[axis], t1))) {
        if (*hit > max_range) return std::nullopt;
        return hit;
      }
    }
    if (t_next[axis] >= t1) return std::nullopt;
    t = t_next[axis];
    c[axis] += step[axis];
    if (c[axis] < 0 || c[axis] >= nb[axis]) return std::nullopt;
    index += step[axis] * stride[axis];
    t_next[axis] += dt[axis];
  }
}

namespace {

// range_mask[a][b]: the bits of a 4^3 brick word whose coordinate along one axis (bit shift 0,
// 2 or 4 for x, y, z) lies in [a, b].
struct RangeMasks {
  std::uint64_t m[3][4][4] = {};
  RangeMasks() {
    for (int axis = 0; axis < 3; ++axis)
      for (int a = 0; a < 4; ++a)
        for (int b = a; b < 4; ++b)
          for (unsigned bit = 0; bit < 64; ++bit) {
            const int v = static_cast<int>((bit >> (2 * axis)) & 3u);
            if (v >= a && v <= b) m[axis][a][b] |= std::uint64_t{1} << bit;
          }
  }
};
const RangeMasks kRangeMasks;

}  // namespace

std::optional<double> OctreeLayer::brick_hit(const long b[3], const Vec3d& os, const Vec3d& d, double t_in,
                                             double t_out) const {
  const std::uint64_t word = bits_[brick_index(b[0], b[1], b[2])];
  const double inv_res = 1.0 / res_;
  double base[3], pin[3];
  std::uint64_t box = ~std::uint64_t{0};
  // The voxels of the segment's bounding box (a hair wider than rounding): none occupied, no hit.
  for (int i = 0; i < 3; ++i) {
    base[i] = lo_[i] + static_cast<double>(b[i] * kBrick) * res_;
    pin[i] = (os[i] + t_in * d[i] - base[i]) * inv_res;
    const double pout = (os[i] + t_out * d[i] - base[i]) * inv_res;
    const long a = std::clamp(floor_long(std::min(pin[i], pout) - 1e-6), 0L, kBrick - 1);
    const long z = std::clamp(floor_long(std::max(pin[i], pout) + 1e-6), 0L, kBrick - 1);
    box &= kRangeMasks.m[i][a][z];
  }
  if ((word & box) == 0) return std::nullopt;
  // The voxels inside the brick, in order: the first occupied one's cube is the hit.
  const Vec3d lo(base[0], base[1], base[2]);
  const long n[3] = {kBrick, kBrick, kBrick};
  std::optional<double> hit;
  walk_cells(os, d, t_in, t_out, lo, res_, n, [&](long x, long y, long z, double t, double) {
    if (!((word >> ((z << 4) | (y << 2) | x)) & 1u)) return false;
    const Vec3d c0 =
        lo + res_ * Vec3d(static_cast<double>(x), static_cast<double>(y), static_cast<double>(z));
    const auto entry = ray_aabb(os, d, c0, c0 + Vec3d::Constant(res_));
    hit = entry ? *entry : t;
    return true;
  });
  return hit;
}

bool OctreeLayer::cast_frame(const Vec3d& o, double c, double s, const std::vector<Vec3d>& d,
                             const std::vector<double>& col_tan, const std::vector<double>& row_tan,
                             double min_fwd, double max_range, std::vector<double>& t) const {
  if (nx_ == 0) return false;
  const std::size_t cols = col_tan.size(), rows = row_tan.size();
  const Vec3d os = o - offset_;
  const double brick = res_ * kBrick;
  const long nb[3] = {nbx_, nby_, nbz_};
  long b0[3], b1[3];
  for (int i = 0; i < 3; ++i) {
    b0[i] = std::max(0L, floor_long((os[i] - max_range - lo_[i]) / brick));
    b1[i] = std::min(nb[i] - 1, floor_long((os[i] + max_range - lo_[i]) / brick));
    if (b0[i] > b1[i]) return true;
  }
  // The occupied bricks within range and in the frustum, nearest first; a brick none of whose
  // pixels still waits for a hit nearer than the brick is passed over.
  struct Near {
    double dist;
    long b[3];
  };
  thread_local std::vector<Near> bricks;
  bricks.clear();
  // A ray's entry into a cube is no nearer than the distance to it, up to rounding: a cube or a
  // pixel is passed over only when it is beyond by more than that.
  const double below = 1.0 - 1e-9;
  // The four side planes of the frustum through o (inward normals, world frame), from the
  // outermost tangents: a box wholly outside one of them meets no pixel's ray.
  const double tl = col_tan.front(), tr = col_tan.back(), tt = row_tan.front(), tb = row_tan.back();
  const Vec3d side[4] = {Vec3d(tl, -1, 0), Vec3d(-tr, 1, 0), Vec3d(tt, 0, -1), Vec3d(-tb, 0, 1)};
  Vec3d plane[4], plane_abs[4];
  for (int k = 0; k < 4; ++k) {
    plane[k] = Vec3d(c * side[k].x() - s * side[k].y(), s * side[k].x() + c * side[k].y(), side[k].z());
    plane_abs[k] = plane[k].cwiseAbs();
  }
  auto outside = [&](const Vec3d& centre, double half) {
    const Vec3d w = centre - os;
    for (int k = 0; k < 4; ++k) {
      const double near = plane[k].dot(w),
                   spread = half * (plane_abs[k].x() + plane_abs[k].y() + plane_abs[k].z());
      if (near + spread < -1e-9 * (std::abs(near) + spread + 1.0)) return true;
    }
    return false;
  };
  for (long bz = b0[2]; bz <= b1[2]; ++bz)
    for (long by = b0[1]; by <= b1[1]; ++by)
      for (long bx = b0[0]; bx <= b1[0]; ++bx) {
        if (bits_[brick_index(bx, by, bz)] == 0) continue;
        const Vec3d blo =
            lo_ + brick * Vec3d(static_cast<double>(bx), static_cast<double>(by), static_cast<double>(bz));
        if (outside(blo + Vec3d::Constant(0.5 * brick), 0.5 * brick)) continue;
        const double dist = aabb_distance(os, blo, blo + Vec3d::Constant(brick));
        if (dist * below <= max_range) bricks.push_back({dist, {bx, by, bz}});
      }
  std::sort(bricks.begin(), bricks.end(), [](const Near& a, const Near& b) { return a.dist < b.dist; });
  // (The scan frame is the world's translated: the camera's yaw turns both alike.)
  for (const Near& nbk : bricks) {
    const long* b = nbk.b;
    // The voxel corners exactly as the ray walk forms them (the same cube, the same entry).
    double base[3];
    for (int i = 0; i < 3; ++i) base[i] = lo_[i] + static_cast<double>(b[i] * kBrick) * res_;
    const Vec3d blo(base[0], base[1], base[2]);
    TanSpan span;
    if (!project_bounds(blo, blo + Vec3d::Constant(brick), os, c, s, nbk.dist, min_fwd, span)) continue;
    std::size_t u0 = 0, u1 = cols, v0 = 0, v1 = rows;
    if (!span.whole) {
      falling_span(col_tan, span.u_lo, span.u_hi, u0, u1);
      falling_span(row_tan, span.v_lo, span.v_hi, v0, v1);
    }
    bool waiting = false;
    for (std::size_t v = v0; v < v1 && !waiting; ++v)
      for (std::size_t u = u0; u < u1; ++u)
        if (t[v * cols + u] > nbk.dist * below) {
          waiting = true;
          break;
        }
    if (!waiting) continue;
    // The voxels from the camera's side of the brick first (each axis walked away from it), so
    // that more of the later ones find their pixels already nearer.
    const Vec3d mid = blo + Vec3d::Constant(0.5 * brick);
    const unsigned flip[3] = {os.x() > mid.x() ? 3u : 0u, os.y() > mid.y() ? 3u : 0u,
                              os.z() > mid.z() ? 3u : 0u};
    std::uint64_t word = mirror_brick(bits_[brick_index(b[0], b[1], b[2])], flip);
    while (word != 0) {
      const auto bit = static_cast<unsigned>(__builtin_ctzll(word));
      word &= word - 1;
      const Vec3d c0 = blo + res_ * Vec3d(static_cast<double>((bit & 3u) ^ flip[0]),
                                          static_cast<double>(((bit >> 2) & 3u) ^ flip[1]),
                                          static_cast<double>((bit >> 4) ^ flip[2]));
      const Vec3d c1 = c0 + Vec3d::Constant(res_);
      if (outside(c0 + Vec3d::Constant(0.5 * res_), 0.5 * res_)) continue;
      const double dist = aabb_distance(os, c0, c1);
      if (dist * below > max_range) continue;
      TanSpan vs;
      if (!project_bounds(c0, c1, os, c, s, dist, min_fwd, vs)) continue;
      std::size_t x0 = 0, x1 = cols, y0 = 0, y1 = rows;
      if (!vs.whole) {
        falling_span(col_tan, vs.u_lo, vs.u_hi, x0, x1);
        falling_span(row_tan, vs.v_lo, vs.v_hi, y0, y1);
      }
      for (std::size_t v = y0; v < y1; ++v)
        for (std::size_t u = x0; u < x1; ++u) {
          const std::size_t i = v * cols + u;
          if (!(t[i] > dist * below)) continue;
          const auto h = ray_aabb(os, d[i], c0, c1);
          if (h && *h < t[i] && *h <= max_range) t[i] = *h;
        }
    }
  }
  return true;
}

std::optional<double> OctreeLayer::raycast_octomap(const Vec3d& o, const Vec3d& d, double max_range) const {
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
  if (nx_ > 0) {
    // Over the bricks of the box around p: empty ones and ones farther than the best so far are
    // passed over, the occupied voxels of the rest measured (a leaf's cube is the union of its
    // voxels' cubes).
    const double brick = res_ * kBrick;
    const long nb[3] = {nbx_, nby_, nbz_};
    long b0[3], b1[3];
    for (int i = 0; i < 3; ++i) {
      b0[i] = std::max(0L, floor_long((ps[i] - cap - lo_[i]) / brick));
      b1[i] = std::min(nb[i] - 1, floor_long((ps[i] + cap - lo_[i]) / brick));
      if (b0[i] > b1[i]) return cap;
    }
    double best = cap;
    for (long bz = b0[2]; bz <= b1[2]; ++bz)
      for (long by = b0[1]; by <= b1[1]; ++by)
        for (long bx = b0[0]; bx <= b1[0]; ++bx) {
          std::uint64_t word = bits_[brick_index(bx, by, bz)];
          if (word == 0) continue;
          const Vec3d blo =
              lo_ + brick * Vec3d(static_cast<double>(bx), static_cast<double>(by), static_cast<double>(bz));
          if (aabb_distance(ps, blo, blo + Vec3d::Constant(brick)) >= best) continue;
          while (word != 0) {
            const auto bit = static_cast<unsigned>(__builtin_ctzll(word));
            word &= word - 1;
            const Vec3d vlo =
                blo + res_ * Vec3d(static_cast<double>(bit & 3u), static_cast<double>((bit >> 2) & 3u),
                                   static_cast<double>(bit >> 4));
            best = std::min(best, aabb_distance(ps, vlo, vlo + Vec3d::Constant(res_)));
          }
        }
    return best;
  }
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

void World::add_beam(double x1, double y1, double x2, double y2, double z, double width, double depth) {
  Box b;
  const double len = std::hypot(x2 - x1, y2 - y1);
  b.center = Vec3d(0.5 * (x1 + x2), 0.5 * (y1 + y2), z);
  b.half_size = Vec3d(0.5 * len, 0.5 * width, 0.5 * depth);
  b.yaw = std::atan2(y2 - y1, x2 - x1);
  boxes.push_back(b);
}

void World::add_door_frame(double x, double y, double yaw, double width, double height, double thickness,
                           double z0) {
  // The frame's plane runs across the opening's facing direction.
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Vec3d across(-s, c, 0.0);
  const double off = 0.5 * (width + thickness);
  for (const double side : {-1.0, 1.0}) {
    Box post;
    post.center = Vec3d(x, y, z0 + 0.5 * (height + thickness)) + side * off * across;
    post.half_size = Vec3d(0.5 * thickness, 0.5 * thickness, 0.5 * (height + thickness));
    post.yaw = yaw;
    boxes.push_back(post);
  }
  Box lintel;
  lintel.center = Vec3d(x, y, z0 + height + 0.5 * thickness);
  lintel.half_size = Vec3d(0.5 * thickness, 0.5 * width, 0.5 * thickness);
  lintel.yaw = yaw;
  boxes.push_back(lintel);
}

std::optional<double> World::raycast(const Vec3d& o, const Vec3d& d, double max_range) const {
  std::optional<double> best;
  for (const auto& b : boxes) keep_nearest(best, ray_box(b, o, d));
  for (const auto& c : cylinders) keep_nearest(best, ray_cylinder(c, o, d));
  for (const auto& w : wires) keep_nearest(best, ray_wire(w, o, d));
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
  for (const auto& w : wires) best = std::min(best, wire_distance(w, p));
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
  for (const auto& x : wires) {
    if (wire_distance(x, p) <= range) w.wires.push_back(x);
  }
  return w;
}

std::uint64_t World::fingerprint() const {
  std::uint64_t h = 0xCBF29CE484222325ull;
  h = fnv(h, boxes.data(), boxes.size() * sizeof(Box));
  h = fnv(h, cylinders.data(), cylinders.size() * sizeof(Cylinder));
  h = fnv(h, wires.data(), wires.size() * sizeof(Wire));
  const std::size_t n[3] = {boxes.size(), cylinders.size(), wires.size()};
  h = fnv(h, n, sizeof n);
  const double g = ground_z ? *ground_z : kInf;
  h = fnv(h, &g, sizeof g);
  const void* layers[2] = {grid.get(), octree.get()};
  return fnv(h, layers, sizeof layers);
}

const RayCaster& World::caster() const {
  const std::uint64_t print = fingerprint();
  if (!caster_ || print != caster_print_) {
    caster_ = std::make_shared<const RayCaster>(*this);
    caster_print_ = print;
  }
  return *caster_;
}

// ---------------------------------------------------------------------------------------------
// RayCaster

RayCaster::RayCaster(const World& w)
    : boxes_(w.boxes),
      cylinders_(w.cylinders),
      wires_(w.wires),
      ground_z_(w.ground_z),
      grid_(w.grid),
      octree_(w.octree) {
  for (const Box& b : boxes_) box_cs_.emplace_back(std::cos(b.yaw), std::sin(b.yaw));
  std::vector<std::pair<Bounds, Ref>> items;
  for (std::size_t i = 0; i < boxes_.size(); ++i)
    items.push_back({box_bounds(boxes_[i]), {0, std::uint32_t(i)}});
  for (std::size_t i = 0; i < cylinders_.size(); ++i)
    items.push_back({cylinder_bounds(cylinders_[i]), {1, std::uint32_t(i)}});
  for (std::size_t i = 0; i < wires_.size(); ++i)
    items.push_back({wire_bounds(wires_[i]), {2, std::uint32_t(i)}});
  if (items.empty()) return;
  Bounds all;
  for (auto& [b, r] : items) {
    // A hair of padding: a hit on a cell face is binned on both sides.
    b.min -= Vec3d::Constant(1e-9);
    b.max += Vec3d::Constant(1e-9);
    all.grow(b.min);
    all.grow(b.max);
  }
  items_ = items;
  // 1 m cells (a sensor's ray crosses a handful), coarser when the world is large.
  const Vec3d ext = all.max - all.min;
  cell_ = 1.0;
  while ((ext.x() / cell_ + 1) * (ext.y() / cell_ + 1) * (ext.z() / cell_ + 1) > 4e6) cell_ *= 2;
  lo_ = all.min;
  nx_ = static_cast<long>(std::floor(ext.x() / cell_)) + 1;
  ny_ = static_cast<long>(std::floor(ext.y() / cell_)) + 1;
  nz_ = static_cast<long>(std::floor(ext.z() / cell_)) + 1;
  const auto ncells = static_cast<std::size_t>(nx_ * ny_ * nz_);
  auto span = [&](const Bounds& b, int axis, long n) {
    const long a = std::clamp(static_cast<long>(std::floor((b.min[axis] - lo_[axis]) / cell_)), 0L, n - 1);
    const long z = std::clamp(static_cast<long>(std::floor((b.max[axis] - lo_[axis]) / cell_)), 0L, n - 1);
    return std::pair<long, long>(a, z);
  };
  std::vector<std::uint32_t> count(ncells + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& [b, r] : items) {
      const auto [x0, x1] = span(b, 0, nx_);
      const auto [y0, y1] = span(b, 1, ny_);
      const auto [z0, z1] = span(b, 2, nz_);
      for (long z = z0; z <= z1; ++z)
        for (long y = y0; y <= y1; ++y)
          for (long x = x0; x <= x1; ++x) {
            const auto c = static_cast<std::size_t>((z * ny_ + y) * nx_ + x);
            if (pass == 0) {
              ++count[c];
            } else {
              refs_[start_[c] + count[c]++] = r;
            }
          }
    }
    if (pass == 0) {
      start_.assign(ncells + 1, 0);
      for (std::size_t c = 0; c < ncells; ++c) start_[c + 1] = start_[c] + count[c];
      refs_.resize(start_[ncells]);
      std::fill(count.begin(), count.end(), 0);
    }
  }
}

std::optional<double> RayCaster::hit(const Ref& r, const Vec3d& o, const Vec3d& d) const {
  switch (r.kind) {
    case 0:
      return ray_box(boxes_[r.index], box_cs_[r.index].first, box_cs_[r.index].second, o, d);
    case 1:
      return ray_cylinder(cylinders_[r.index], o, d);
    default:
      return ray_wire(wires_[r.index], o, d);
  }
}

std::optional<double> RayCaster::raycast(const Vec3d& o, const Vec3d& d, double max_range) const {
  std::optional<double> best;
  // The ground first: its hit bounds the walk.
  if (ground_z_) {
    if (o.z() <= *ground_z_) return 0.0;
    if (d.z() < 0.0) best = (*ground_z_ - o.z()) / d.z();
  }
  const double reach = best ? std::min(*best, max_range) : max_range;
  if (nx_ > 0) {
    const Vec3d hi =
        lo_ + cell_ * Vec3d(static_cast<double>(nx_), static_cast<double>(ny_), static_cast<double>(nz_));
    const auto enter = ray_aabb(o, d, lo_, hi);
    if (enter && *enter <= reach) {
      double t_exit = kInf;
      for (int i = 0; i < 3; ++i) {
        if (d[i] > 0.0) t_exit = std::min(t_exit, (hi[i] - o[i]) / d[i]);
        if (d[i] < 0.0) t_exit = std::min(t_exit, (lo_[i] - o[i]) / d[i]);
      }
      const long n[3] = {nx_, ny_, nz_};
      // A primitive spans several cells: each is tested once per ray (the last few remembered).
      Ref seen[8];
      std::size_t seen_n = 0;
      walk_cells(o, d, *enter, std::min(t_exit, reach), lo_, cell_, n,
                 [&](long x, long y, long z, double, double t_out) {
                   const auto c = static_cast<std::size_t>((z * ny_ + y) * nx_ + x);
                   for (std::uint32_t k = start_[c]; k < start_[c + 1]; ++k) {
                     const Ref r = refs_[k];
                     bool again = false;
                     for (std::size_t j = 0; j < std::min<std::size_t>(seen_n, 8); ++j)
                       again |= seen[j].kind == r.kind && seen[j].index == r.index;
                     if (again) continue;
                     seen[seen_n++ % 8] = r;
                     keep_nearest(best, hit(r, o, d));
                   }
                   return best && *best <= t_out;
                 });
    }
  }
  if (grid_) keep_nearest(best, grid_->raycast(o, d, best ? std::min(*best, max_range) : max_range));
  if (octree_) keep_nearest(best, octree_->raycast(o, d, best ? std::min(*best, max_range) : max_range));
  if (best && *best > max_range) return std::nullopt;
  return best;
}

void RayCaster::cast_frame(const Vec3d& o, double yaw, const std::vector<Vec3d>& dirs,
                           const std::vector<double>& col_tan, const std::vector<double>& row_tan,
                           double max_range, std::vector<double>& t) const {
  const std::size_t cols = col_tan.size(), rows = row_tan.size(), n = dirs.size();
  const double c = std::cos(yaw), s = std::sin(yaw);
  t.assign(n, kInf);
  thread_local std::vector<Vec3d> d;
  d.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d& r = dirs[i];
    d[i] = Vec3d(c * r.x() - s * r.y(), s * r.x() + c * r.y(), r.z());  // as the sensors turn them
  }
  if (ground_z_) {
    const double g = *ground_z_;
    for (std::size_t i = 0; i < n; ++i) {
      if (o.z() <= g) {
        t[i] = 0.0;
      } else if (d[i].z() < 0.0) {
        t[i] = (g - o.z()) / d[i].z();
      }
    }
  }
  // Each primitive near enough: its bounds projected into the image give the pixels it may cover.
  thread_local std::vector<unsigned char> col_in, row_in;
  col_in.resize(cols);
  row_in.resize(rows);
  double min_fwd = kInf;
  for (const Vec3d& r : dirs) min_fwd = std::min(min_fwd, r.x());
  for (const auto& [b, ref] : items_) {
    const double dist = aabb_distance(o, b.min, b.max);
    if (dist > max_range) continue;
    TanSpan span;
    if (!project_bounds(b.min, b.max, o, c, s, dist, min_fwd, span)) continue;
    const bool whole = span.whole;
    for (std::size_t u = 0; u < cols; ++u) col_in[u] = whole || tan_in(col_tan[u], span.u_lo, span.u_hi);
    for (std::size_t v = 0; v < rows; ++v) row_in[v] = whole || tan_in(row_tan[v], span.v_lo, span.v_hi);
    for (std::size_t v = 0; v < rows; ++v) {
      if (!row_in[v]) continue;
      for (std::size_t u = 0; u < cols; ++u) {
        if (!col_in[u]) continue;
        const std::size_t i = v * cols + u;
        const auto h = hit(ref, o, d[i]);
        if (h && *h < t[i]) t[i] = *h;
      }
    }
  }
  // The scan by projecting its voxels when the tables are a pinhole's, else ray by ray.
  const bool scan_frame = octree_ && n == cols * rows && falling(col_tan) && falling(row_tan) &&
                          octree_->cast_frame(o, c, s, d, col_tan, row_tan, min_fwd, max_range, t);
  for (std::size_t i = 0; i < n; ++i) {
    std::optional<double> best;
    if (t[i] < kInf) best = t[i];
    if (grid_) keep_nearest(best, grid_->raycast(o, d[i], best ? std::min(*best, max_range) : max_range));
    if (octree_ && !scan_frame)
      keep_nearest(best, octree_->raycast(o, d[i], best ? std::min(*best, max_range) : max_range));
    t[i] = best && *best <= max_range ? *best : -1.0;
  }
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
  for (const auto& w : wires) {
    const Bounds x = wire_bounds(w);
    b.grow(x.min);
    b.grow(x.max);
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
