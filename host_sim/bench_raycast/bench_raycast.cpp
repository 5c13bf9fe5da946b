// bench_raycast: rays per second of the simulator's ray casting, for a dense depth camera.
//   bench_raycast --json OUT [--frames N] [--scan FILE.bt] [--path X0,Y0,Z0,X1,Y1,Z1]
// Worlds: Monte Carlo UAV worlds (boxes, cylinders, poles, beams, wires, door frames, a ground)
// and an OctoMap scan (default ../shared/datasets/octomap/fr_campus.bt beside the clone; poses
// along --path, by default the campus flight's line 5 cm off its voxel faces, where float and
// double walks may pick either side).
// Casts N frames of 320 x 240 rays (timed: the best of three passes) from poses along each
// world's start-goal line through World::caster() (the indexed caster the sensors use) and
// through the reference (World::raycast: every primitive per ray; OctreeLayer::raycast_octomap:
// OctoMap's castRay), counts the rays whose hits differ by more than 1e-9 m (primitives) or
// 1e-3 m (scan: castRay walks in float) and the frame rays whose hit is not bit for bit the
// ray-by-ray caster's (`frame_differ`), and writes
// {"raycast": {"primitives": {...}, "scan": {...}}}. Exit 0; 1 when OUT cannot be written or the
// scan cannot be read; 2 a bad command line.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include "cella/monte_carlo/monte_carlo.hpp"
#include "cella/sim/scenario.hpp"
#include "cella/sim/world.hpp"

namespace sim = cella::sim;

namespace {

struct Measure {
  double frame_rays_per_s = 0, indexed_rays_per_s = 0, reference_rays_per_s = 0;
  long rays = 0, hits = 0, differ = 0, frame_differ = 0;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The camera's rays (sensor frame) as DepthCamera builds them, and their tangents.
struct Rays {
  std::vector<sim::Vec3d> dirs;
  std::vector<double> col_tan, row_tan;
};
Rays camera_rays(const sim::DepthCameraConfig& c) {
  Rays r;
  const double tx = std::tan(0.5 * c.fov_h_deg * M_PI / 180.0),
               ty = std::tan(0.5 * c.fov_v_deg * M_PI / 180.0);
  for (int v = 0; v < c.height; ++v) {
    const double py = (2.0 * (v + 0.5) / c.height - 1.0) * ty;
    for (int u = 0; u < c.width; ++u) {
      const double px = (2.0 * (u + 0.5) / c.width - 1.0) * tx;
      r.dirs.push_back(sim::Vec3d(1.0, -px, -py).normalized());
      if (v == 0) r.col_tan.push_back(-px);
    }
    r.row_tan.push_back(-py);
  }
  return r;
}

template <class Ref>
Measure measure(const sim::World& w, const sim::Vec3d& a, const sim::Vec3d& b, int frames, double range,
                double tol, Ref&& reference) {
  const Rays cam = camera_rays(sim::DepthCameraConfig{});
  const auto& rays = cam.dirs;
  std::vector<double> got, want, frame_got, depth;
  Measure m;
  auto poses = [&](int k, sim::Vec3d& p, double& yaw) {
    const double s = frames > 1 ? static_cast<double>(k) / (frames - 1) : 0.0;
    p = a + s * (b - a);
    yaw = std::atan2(b.y() - a.y(), b.x() - a.x()) + 0.3 * std::sin(k);
  };
  const sim::RayCaster& caster = w.caster();
  // Frames are quick: the best of three passes, which a machine shared with other work disturbs
  // least.
  for (int pass = 0; pass < 3; ++pass) {
    frame_got.clear();
    const auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < frames; ++k) {
      sim::Vec3d p;
      double yaw;
      poses(k, p, yaw);
      caster.cast_frame(p, yaw, rays, cam.col_tan, cam.row_tan, range, depth);
      frame_got.insert(frame_got.end(), depth.begin(), depth.end());
    }
    m.frame_rays_per_s =
        std::max(m.frame_rays_per_s, static_cast<double>(frame_got.size()) / seconds_since(start));
  }
  auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < frames; ++k) {
    sim::Vec3d p;
    double yaw;
    poses(k, p, yaw);
    const double c = std::cos(yaw), s = std::sin(yaw);
    for (const auto& r : rays) {
      const sim::Vec3d d(c * r.x() - s * r.y(), s * r.x() + c * r.y(), r.z());
      const auto t = caster.raycast(p, d, range);
      got.push_back(t ? *t : -1.0);
    }
  }
  m.indexed_rays_per_s = static_cast<double>(got.size()) / seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < frames; ++k) {
    sim::Vec3d p;
    double yaw;
    poses(k, p, yaw);
    const double c = std::cos(yaw), s = std::sin(yaw);
    const sim::World local = w.near(p, range);  // what a frame cast against before the index
    for (const auto& r : rays) {
      const sim::Vec3d d(c * r.x() - s * r.y(), s * r.x() + c * r.y(), r.z());
      const auto t = reference(local, p, d, range);
      want.push_back(t ? *t : -1.0);
    }
  }
  m.reference_rays_per_s = static_cast<double>(want.size()) / seconds_since(t0);
  m.rays = static_cast<long>(got.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    m.hits += want[i] >= 0;
    m.differ += (got[i] < 0) != (want[i] < 0) || std::abs(got[i] - want[i]) > tol;
    m.differ += (frame_got[i] < 0) != (want[i] < 0) || std::abs(frame_got[i] - want[i]) > tol;
    m.frame_differ += frame_got[i] != got[i];
  }
  return m;
}

std::string json(const char* name, const Measure& m) {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "\"%s\": {\"rays\": %ld, \"hits\": %ld, \"differ\": %ld, \"frame_rays_per_s\": %.0f, "
                "\"indexed_rays_per_s\": %.0f, \"reference_rays_per_s\": %.0f, \"speedup\": %.1f, "
                "\"frame_differ\": %ld}",
                name, m.rays, m.hits, m.differ, m.frame_rays_per_s, m.indexed_rays_per_s,
                m.reference_rays_per_s, m.frame_rays_per_s / m.reference_rays_per_s, m.frame_differ);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_path, scan = std::string(CELLA_SHARED_DIR) + "/datasets/octomap/fr_campus.bt";
  int frames = 20;
  sim::Vec3d from(0, -3, 2.05), to(35, -12, 2.05);  // the campus flight's line, 5 cm off voxel faces
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" && i + 1 < argc) {
      out_path = argv[++i];
    } else if (a == "--frames" && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else if (a == "--scan" && i + 1 < argc) {
      scan = argv[++i];
    } else if (a == "--path" && i + 1 < argc &&
               std::sscanf(argv[i + 1], "%lf,%lf,%lf,%lf,%lf,%lf", &from.x(), &from.y(), &from.z(), &to.x(),
                           &to.y(), &to.z()) == 6) {
      ++i;
    } else {
      out_path.clear();
      break;
    }
  }
  if (out_path.empty() || frames < 1) {
    std::cerr << "usage: bench_raycast --json OUT [--frames N] [--scan FILE.bt] [--path X0,Y0,Z0,X1,Y1,Z1]\n";
    return 2;
  }
  std::ofstream out(out_path);
  if (!out) {
    std::cerr << "bench_raycast: cannot write " << out_path << "\n";
    return 1;
  }
  // Primitive worlds: the Monte Carlo's, thin and overhead obstacles included.
  Measure prim;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const sim::Scenario s = sim::parse_scenario(
        cella::monte_carlo::world_yaml(cella::monte_carlo::Vehicle::Uav, seed), "mc.yaml");
    const Measure m = measure(s.world, s.start, s.goal, frames, 5.0, 1e-9,
                              [](const sim::World& w, const sim::Vec3d& o, const sim::Vec3d& d, double r) {
                                return w.raycast(o, d, r);
                              });
    prim.rays += m.rays;
    prim.hits += m.hits;
    prim.differ += m.differ;
    prim.frame_differ += m.frame_differ;
    prim.frame_rays_per_s += m.frame_rays_per_s / 5;
    prim.indexed_rays_per_s += m.indexed_rays_per_s / 5;
    prim.reference_rays_per_s += m.reference_rays_per_s / 5;
  }
  std::printf(
      "primitives: %.2f M rays/s by frame, %.2f M rays/s by ray, %.2f M rays/s reference, %ld of %ld rays "
      "differ, %ld frame rays differ from the ray-by-ray caster's\n",
      prim.frame_rays_per_s * 1e-6, prim.indexed_rays_per_s * 1e-6, prim.reference_rays_per_s * 1e-6,
      prim.differ, prim.rays, prim.frame_differ);
  sim::World w;
  try {
    w.octree = std::make_shared<sim::OctreeLayer>(scan, sim::Vec3d::Zero());
  } catch (const std::exception& e) {
    std::cerr << "bench_raycast: " << e.what() << "\n";
    return 1;
  }
  const Measure sm = measure(w, from, to, frames, 5.0, 1e-3,
                             [](const sim::World& x, const sim::Vec3d& o, const sim::Vec3d& d, double r) {
                               return x.octree->raycast_octomap(o, d, r);
                             });
  std::printf(
      "scan %s: %.2f M rays/s by frame, %.2f M rays/s by ray, %.2f M rays/s OctoMap castRay, %ld of %ld "
      "rays differ, %ld frame rays differ from the ray-by-ray caster's\n",
      scan.c_str(), sm.frame_rays_per_s * 1e-6, sm.indexed_rays_per_s * 1e-6, sm.reference_rays_per_s * 1e-6,
      sm.differ, sm.rays, sm.frame_differ);
  out << "{\"raycast\": {" << json("primitives", prim) << ",\n  " << json("scan", sm) << "}}\n";
  return out ? 0 : 1;
}
