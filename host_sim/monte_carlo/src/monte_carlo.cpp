#include "cella/monte_carlo/monte_carlo.hpp"

#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>

#include "cella/baselines/astar.hpp"
#include "cella/baselines/grid.hpp"
#include "cella/sim/run.hpp"
#include "cella/sim/scenario.hpp"

namespace cella::monte_carlo {
namespace {

constexpr std::uint64_t kSeedSalt = 0x4D43ull;  // "MC": world seeds differ from run seeds' uses

}  // namespace

const char* uav_stack_yaml() {
  return "sensor: {type: depth_camera, range: 5, rate_hz: 10}\n"
         "estimate: {noise_std: 0.01, drift_std: 0.01}\n"
         "planner: {kind: cell_astar, rate_hz: 10, grid: 0.25, big_step: 1.0, cell_size: 7, avoidance_range: "
         "3.0}\n"
         "uav: {radius: 0.35, max_speed_xy: 1.0, link: direct}\n";
}

bool thin_share(std::uint64_t seed) {
  // Its own stream: whether a world has thin obstacles does not shift the rest of its draws.
  std::mt19937_64 rng(seed * 0xD1B54A32D192ED03ull + 0x7417ull);
  return std::uniform_real_distribution<double>(0, 1)(rng) < kThinShare;
}

std::string world_yaml(Vehicle v, std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + kSeedSalt + (v == Vehicle::Car ? 1u : 0u));
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  std::ostringstream y;
  y.setf(std::ios::fixed);
  y.precision(2);
  const bool uav = v == Vehicle::Uav;
  // UAV: 14..18 m ahead at 2 m; car: 18..24 m ahead on the ground. Obstacles only in the band
  // between, clear of start and goal by 2.5 m, taller than any altitude the UAV would fly.
  const double gx = uav ? uni(14, 18) : uni(-4, 4), gy = uav ? uni(-4, 4) : uni(18, 24);
  y << "name: mc_" << (uav ? "uav_" : "car_") << seed << "\n";
  y << "vehicle: " << (uav ? "uav" : "car") << "\nseed: " << seed << "\n";
  if (uav) {
    y << "start: [0, 0, 2]\ngoal: [" << gx << ", " << gy << ", 2]\n";
  } else {
    y << "start: [0, 0]\nstart_yaw_deg: 90\ngoal: [" << gx << ", " << gy << "]\n";
  }
  y << "goal_tolerance: " << (uav ? "0.4" : "0.5") << "\ntime_limit: 90\nworld:\n";
  if (uav) y << "  ground: 0\n";
  y << "  primitives:\n";
  const int n = static_cast<int>(uni(4, 11));
  const double z1 = uav ? 20.0 : 1.0;
  for (int i = 0; i < n; ++i) {
    double cx, cy;
    for (;;) {  // along the way, away from both ends
      cx = uav ? uni(2.5, gx - 2.5) : uni(-6, 6);
      cy = uav ? uni(-6, 6) : uni(3, gy - 3);
      if (std::hypot(cx, cy) > 2.5 && std::hypot(cx - gx, cy - gy) > 2.5) break;
    }
    if (uni(0, 1) < 0.5) {
      y << "    - cylinder: {center: [" << cx << ", " << cy << "], radius: " << uni(0.3, 1.0) << ", z: [0, "
        << z1 << "]}\n";
    } else {
      y << "    - box: {center: [" << cx << ", " << cy << ", " << z1 / 2 << "], size: [" << uni(0.4, 2.5)
        << ", " << uni(0.4, 2.5) << ", " << z1 << "], yaw_deg: " << uni(-90, 90) << "}\n";
    }
  }
  if (uav && thin_share(seed)) {
    // Thin and overhead obstacles: poles 2-6 cm across, beams and wires above the flight
    // altitude (the body's top is at 2.35 m), a door frame whose opening the body fits.
    auto away = [&](double& cx, double& cy) {
      do {
        cx = uni(2.5, gx - 2.5);
        cy = uni(-6, 6);
      } while (std::hypot(cx, cy) <= 2.5 || std::hypot(cx - gx, cy - gy) <= 2.5);
    };
    double cx, cy;
    for (int i = 0, k = static_cast<int>(uni(1, 4)); i < k; ++i) {
      away(cx, cy);
      y << "    - pole: {center: [" << cx << ", " << cy << "], diameter: " << std::setprecision(3)
        << uni(0.02, 0.06) << std::setprecision(2) << ", z: [0, " << z1 << "]}\n";
    }
    for (int i = 0, k = static_cast<int>(uni(0, 3)); i < k; ++i) {
      const double x0 = uni(3, gx - 3), x1 = x0 + uni(-2, 2);
      y << "    - beam: {from: [" << x0 << ", -8], to: [" << x1 << ", 8], z: " << uni(2.6, 3.4)
        << ", width: " << uni(0.05, 0.15) << ", depth: " << uni(0.05, 0.15) << "}\n";
    }
    for (int i = 0, k = static_cast<int>(uni(0, 3)); i < k; ++i) {
      const double x0 = uni(3, gx - 3), x1 = x0 + uni(-3, 3);
      y << "    - wire: {from: [" << x0 << ", -8, " << uni(2.6, 4.0) << "], to: [" << x1 << ", 8, "
        << uni(2.6, 4.0) << "], diameter: " << std::setprecision(3) << uni(0.01, 0.03) << std::setprecision(2)
        << "}\n";
    }
    if (uni(0, 1) < 0.5) {
      away(cx, cy);
      y << "    - door_frame: {center: [" << cx << ", " << cy << "], yaw_deg: " << uni(-90, 90)
        << ", width: " << uni(1.2, 2.0) << ", height: 3.0, thickness: " << uni(0.05, 0.1) << "}\n";
    }
  }
  if (uav) {
    y << uav_stack_yaml();
  } else {
    y << "sensor: {type: range_scanner, beams: 181, fov_deg: 270, range: 10, rate_hz: 10, noise_std: 0.02,\n"
         "         dropout: 0.01, mount_height: 0.3}\n"
         "estimate: {noise_std: 0.02, drift_std: 0.01}\n"
         "car: {radius: 0.4, wheelbase: 0.5, max_steer_deg: 30, max_speed: 2.0, link: direct}\n";
  }
  return y.str();
}

bool oracle_path_exists(const std::string& scenario_yaml, double cell) {
  const sim::Scenario s = sim::parse_scenario(scenario_yaml, "oracle.yaml");
  const double radius = s.vehicle == sim::VehicleKind::Uav ? s.uav.radius : s.car.radius;
  const double z = s.vehicle == sim::VehicleKind::Uav ? s.start.z() : s.scanner.mount_height;
  const double x0 = std::min(s.start.x(), s.goal.x()) - 10, y0 = std::min(s.start.y(), s.goal.y()) - 10;
  const double x1 = std::max(s.start.x(), s.goal.x()) + 10, y1 = std::max(s.start.y(), s.goal.y()) + 10;
  baselines::Grid g;
  g.resize(static_cast<int>(std::ceil((x1 - x0) / cell)), static_cast<int>(std::ceil((y1 - y0) / cell)), 1);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const sim::Vec3d p(x0 + (i + 0.5) * cell, y0 + (j + 0.5) * cell, z);
      // A cell is blocked when the body centred on it touches an obstacle.
      if (s.world.clearance(p, radius + cell, /*with_ground=*/false) <= radius)
        g.blocked[g.index({i, j, 0})] = 1;
    }
  auto to_cell = [&](const sim::Vec3d& p) {
    return baselines::Cell{static_cast<int>((p.x() - x0) / cell), static_cast<int>((p.y() - y0) / cell), 0};
  };
  baselines::GridAStar astar(g);
  return astar.plan(to_cell(s.start), to_cell(s.goal), false).found;
}

WorldRun run_world(Vehicle v, std::uint64_t seed) {
  const std::string yaml = world_yaml(v, seed);
  const sim::Scenario s = sim::parse_scenario(yaml, "mc.yaml");
  const sim::RunResult r = sim::run_scenario(s, seed, sim::RunOptions{});
  WorldRun w;
  w.seed = seed;
  w.thin = v == Vehicle::Uav && thin_share(seed);
  w.profile = s.planner.profile;
  w.outcome = r.outcome;
  w.success = r.success;
  w.collisions = r.collisions;
  w.mission_time_s = r.mission_time_s;
  w.path_length_m = r.path_length_m;
  w.straight_line_m = r.straight_line_m;
  w.min_clearance_m = r.min_clearance_m;
  w.oracle_path = oracle_path_exists(yaml);
  if (!w.success) w.failure = w.oracle_path ? "planner_failed" : "no_path_exists";
  return w;
}

}  // namespace cella::monte_carlo
