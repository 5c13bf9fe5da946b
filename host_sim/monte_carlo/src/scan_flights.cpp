// Flights over real scans (monte_carlo.hpp): pairs drawn in a scan's free space, checked
// reachable on the scan itself, flown as any scenario is.
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <sstream>
#include <stdexcept>

#include "cella/baselines/astar.hpp"
#include "cella/baselines/grid.hpp"
#include "cella/monte_carlo/monte_carlo.hpp"
#include "cella/sim/local_planner.hpp"
#include "cella/sim/run.hpp"
#include "cella/sim/scenario.hpp"

namespace cella::monte_carlo {
namespace {

using sim::Vec3d;

constexpr double kReachCell = 0.2;  ///< the reachability grid's cell, m (no finer than the scans)

struct Band {
  double low, high;      ///< flight height above the local floor, m
  double near_m, far_m;  ///< start-goal distance
};

Band band_of(const Scan& s) {
  return s.indoor ? Band{0.8, 2.0, 3.0, 15.0} : Band{1.0, 4.0, 5.0, 25.0};
}

// Height of p above the first occupied leaf straight below it (nullopt: none within reach).
std::optional<double> height_above_floor(const sim::OctreeLayer& layer, const Vec3d& p, double reach) {
  return layer.raycast(p, Vec3d(0, 0, -1), reach);
}

// The stack every flight flies, as a scenario (its planner and vehicle defaults).
const sim::Scenario& flown_stack() {
  static const sim::Scenario s = sim::parse_scenario(
      std::string("vehicle: uav\nstart: [0, 0, 2]\ngoal: [1, 0, 2]\nworld: {ground: 0}\n") + uav_stack_yaml(),
      "stack.yaml");
  return s;
}

// Whether no occupied leaf of the scan reaches into the start spot around p: the column the
// stack marks free at its first pose, grown by `grow` (a map voxel whose centre lies in the
// column is marked free as a whole).
bool start_spot_clear(const sim::OctreeLayer& layer, const Vec3d& p, const sim::StartSpot& spot,
                      double grow) {
  const octomap::OcTree& tree = layer.tree();
  const Vec3d q = p - layer.offset();
  const double r = spot.radius + grow;
  const Vec3d lo = q - Vec3d(r, r, spot.below + grow), hi = q + Vec3d(r, r, spot.above + grow);
  const octomap::point3d a(static_cast<float>(lo.x()), static_cast<float>(lo.y()),
                           static_cast<float>(lo.z()));
  const octomap::point3d b(static_cast<float>(hi.x()), static_cast<float>(hi.y()),
                           static_cast<float>(hi.z()));
  for (auto it = tree.begin_leafs_bbx(a, b), end = tree.end_leafs_bbx(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double h = 0.5 * it.getSize();
    const double dx = std::max(0.0, std::fabs(it.getX() - q.x()) - h);
    const double dy = std::max(0.0, std::fabs(it.getY() - q.y()) - h);
    if (dx * dx + dy * dy <= r * r && it.getZ() + h >= lo.z() && it.getZ() - h <= hi.z()) return false;
  }
  return true;
}

// Whether the scan saw p and saw it free.
bool known_free(const sim::OctreeLayer& layer, const Vec3d& p) {
  const Vec3d q = p - layer.offset();
  const octomap::OcTreeNode* n = layer.tree().search(q.x(), q.y(), q.z());
  return n != nullptr && !layer.tree().isNodeOccupied(n);
}

}  // namespace

std::vector<Scan> shipped_scans(const std::string& folder) {
  // Absolute: a written scenario names its scan wherever it is replayed from.
  const std::string dir = std::filesystem::absolute(folder).lexically_normal().string();
  return {{"fr_078_tidyup", dir + "/fr_078_tidyup.bt", true},
          {"fr_079", dir + "/fr_079.bt", true},
          {"geb079", dir + "/geb079.bt", true},
          {"fr_campus", dir + "/fr_campus.bt", false},
          {"new_college", dir + "/new_college.bt", false}};
}

double scan_inflation() {
  const sim::Scenario& s = flown_stack();
  return s.uav.radius + s.planner.safety_margin;
}

ScanReach::ScanReach(const sim::OctreeLayer& scan, const sim::Bounds& box, double cell, double inflation,
                     double max_height)
    : lo_(box.min), cell_(cell) {
  const Vec3d ext = box.max - box.min;
  grid_.resize(std::max(1, static_cast<int>(std::ceil(ext.x() / cell))),
               std::max(1, static_cast<int>(std::ceil(ext.y() / cell))),
               std::max(1, static_cast<int>(std::ceil(ext.z() / cell))));
  const int nx = grid_.nx, ny = grid_.ny, nz = grid_.nz;
  const auto n = static_cast<std::size_t>(grid_.cells());
  std::vector<std::uint8_t> seen(n, 0), occ(n, 0);
  std::vector<std::uint8_t>& blocked = grid_.blocked;
  auto idx = [&](int x, int y, int z) { return static_cast<std::size_t>(grid_.index({x, y, z})); };
  // Every leaf marks the cells its cube overlaps as seen, an occupied one as occupied too.
  const octomap::OcTree& tree = scan.tree();
  const Vec3d a = box.min - scan.offset(), b = box.max - scan.offset();
  for (auto it = tree.begin_leafs_bbx(octomap::point3d(a.x(), a.y(), a.z()),
                                      octomap::point3d(b.x(), b.y(), b.z())),
            end = tree.end_leafs_bbx();
       it != end; ++it) {
    const double h = 0.5 * it.getSize();
    const Vec3d c = Vec3d(it.getX(), it.getY(), it.getZ()) + scan.offset();
    const bool o = tree.isNodeOccupied(*it);
    int r0[3], r1[3];
    for (int i = 0; i < 3; ++i) {
      const int nn = i == 0 ? nx : (i == 1 ? ny : nz);
      r0[i] = std::clamp(static_cast<int>(std::floor((c[i] - h - lo_[i]) / cell + 1e-9)), 0, nn - 1);
      r1[i] = std::clamp(static_cast<int>(std::ceil((c[i] + h - lo_[i]) / cell - 1e-9)) - 1, 0, nn - 1);
    }
    for (int z = r0[2]; z <= r1[2]; ++z)
      for (int y = r0[1]; y <= r1[1]; ++y)
        for (int x = r0[0]; x <= r1[0]; ++x) {
          seen[idx(x, y, z)] = 1;
          if (o) occ[idx(x, y, z)] = 1;
        }
  }
  for (std::size_t i = 0; i < n; ++i) blocked[i] = !seen[i] || occ[i];
  // The inflation: every cell whose centre lies within `inflation` plus half a cell diagonal of
  // an occupied cell's, so that no occupied leaf (anywhere in its cell) lies within `inflation`
  // of an open cell's centre.
  const double reach = inflation + 0.5 * std::sqrt(3.0) * cell;
  const int k = static_cast<int>(std::floor(reach / cell));
  std::vector<int> off;
  for (int dz = -k; dz <= k; ++dz)
    for (int dy = -k; dy <= k; ++dy)
      for (int dx = -k; dx <= k; ++dx)
        if (std::sqrt(double(dx * dx + dy * dy + dz * dz)) * cell <= reach)
          off.insert(off.end(), {dx, dy, dz});
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        if (!occ[idx(x, y, z)]) continue;
        for (std::size_t j = 0; j < off.size(); j += 3) {
          const baselines::Cell c{x + off[j], y + off[j + 1], z + off[j + 2]};
          if (grid_.inside(c)) blocked[grid_.index(c)] = 1;
        }
      }
  // The band: a cell more than max_height above the occupied cell below it (or with none) is shut.
  const int levels = static_cast<int>(std::ceil(max_height / cell));
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      int floor_z = -1 - levels - 1;
      for (int z = 0; z < nz; ++z) {
        if (occ[idx(x, y, z)]) floor_z = z;
        if (z - floor_z > levels) blocked[idx(x, y, z)] = 1;
      }
    }
}

baselines::Cell ScanReach::cell_of(const Vec3d& p) const {
  const Vec3d q = (p - lo_) / cell_;
  return baselines::Cell{static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
                         static_cast<int>(std::floor(q.z()))};
}

bool ScanReach::open(const Vec3d& p) const {
  return !grid_.is_blocked(cell_of(p));
}

std::optional<double> ScanReach::path_length(const Vec3d& a, const Vec3d& b) const {
  if (!open(a) || !open(b)) return std::nullopt;
  baselines::GridAStar astar(grid_);
  const baselines::PathResult r = astar.plan(cell_of(a), cell_of(b), false);
  if (!r.found) return std::nullopt;
  return r.length * cell_;
}

ScanPair scan_pair(const Scan& scan, const sim::OctreeLayer& layer, std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 0x5343ull);  // "SC"
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const Band band = band_of(scan);
  const double inflation = scan_inflation();
  // The start keeps the stack's start spot clear, as an operator keeps the take-off area clear.
  const sim::StartSpot spot = sim::start_spot(flown_stack());
  const double spot_grow = 0.71 * flown_stack().planner.map_resolution;
  const sim::Bounds all = layer.occupied_bounds();
  // A point in the band: seen free, band.low..band.high above the occupied leaf below it, and
  // clear of the scan by the inflation plus a map voxel's diagonal and 0.1 m of depth noise: the
  // planner arrives only on a node its map queries find clear of the inflation, and a voxel is
  // occupied by a hit anywhere in its cube.
  const double clear = inflation + std::sqrt(3.0) * flown_stack().planner.map_resolution + 0.1;
  auto in_band = [&](const Vec3d& p) {
    if (!known_free(layer, p)) return false;
    const auto h = height_above_floor(layer, p, band.high + 0.01);
    if (!h || *h < band.low || *h > band.high) return false;
    return layer.clearance(p, clear) >= clear;
  };
  ScanPair pair;
  for (int draw = 0; draw < 2000; ++draw) {
    Vec3d s;
    bool found = false;
    for (int k = 0; k < 20000 && !found; ++k) {
      s = Vec3d(uni(all.min.x(), all.max.x()), uni(all.min.y(), all.max.y()), uni(all.min.z(), all.max.z()));
      found = in_band(s) && start_spot_clear(layer, s, spot, spot_grow);
    }
    if (!found) break;
    Vec3d g;
    found = false;
    for (int k = 0; k < 2000 && !found; ++k) {
      const double r = uni(band.near_m, band.far_m), phi = uni(-M_PI, M_PI);
      g = s + Vec3d(r * std::cos(phi), r * std::sin(phi), uni(-1.5, 1.5));
      found = in_band(g);
    }
    if (!found) continue;
    sim::Bounds box;
    box.grow(s.cwiseMin(g) - Vec3d(8, 8, band.high + 1.0));
    box.grow(s.cwiseMax(g) + Vec3d(8, 8, 2.0));
    const ScanReach reach(layer, box, kReachCell, inflation, band.high + kReachCell);
    if (const auto len = reach.path_length(s, g)) {
      pair.start = s;
      pair.goal = g;
      pair.reference_m = *len;
      return pair;
    }
    ++pair.unreachable_drawn;
  }
  throw std::runtime_error(scan.name + ": no reachable start/goal pair in 2000 draws (seed " +
                           std::to_string(seed) + ")");
}

std::string scan_yaml(const Scan& scan, const ScanPair& pair, std::uint64_t seed) {
  std::ostringstream y;
  y.setf(std::ios::fixed);
  y.precision(3);
  y << "# A flight over the " << (scan.indoor ? "indoor" : "outdoor") << " scan " << scan.name
    << "; the search on the scan finds a path of " << pair.reference_m << " m for the inflated body.\n";
  y << "name: scan_" << scan.name << "_" << seed << "\nvehicle: uav\nseed: " << seed << "\n";
  y << "start: [" << pair.start.x() << ", " << pair.start.y() << ", " << pair.start.z() << "]\n";
  y << "goal: [" << pair.goal.x() << ", " << pair.goal.y() << ", " << pair.goal.z() << "]\n";
  // Time for the reference path at a third of the cruise speed, and to look around.
  y << "goal_tolerance: 0.4\ntime_limit: " << std::ceil(60.0 + 3.0 * pair.reference_m) << "\n";
  y << "world:\n  octomap: {file: " << scan.file << "}\n" << uav_stack_yaml();
  return y.str();
}

ScanFlight run_scan_flight(const Scan& scan, const sim::OctreeLayer& layer, std::uint64_t seed) {
  ScanFlight f;
  f.scan = scan.name;
  f.seed = seed;
  f.pair = scan_pair(scan, layer, seed);
  const sim::Scenario s = sim::parse_scenario(scan_yaml(scan, f.pair, seed), scan.name + ".yaml");
  const auto t0 = std::chrono::steady_clock::now();
  const sim::RunResult r = sim::run_scenario(s, seed, sim::RunOptions{});
  f.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  f.profile = s.planner.profile;
  if (r.outcome == "refused") f.detail = "the navigator refused the goal: " + r.refused_why;
  f.outcome = r.outcome;
  f.success = r.success;
  f.collisions = r.collisions;
  f.min_clearance_m = r.min_clearance_m;
  f.path_length_m = r.path_length_m;
  f.mission_time_s = r.mission_time_s;
  f.final_error_m = r.final_error_m;
  if (!f.success) f.failure = r.collisions > 0 ? "collision" : r.outcome;
  return f;
}

}  // namespace cella::monte_carlo
