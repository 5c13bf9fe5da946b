// Closed-loop planner scenarios shared by the host/tx2 gtests and the Cortex-M image: a
// GridMap world, a vehicle that follows the navigator's setpoint with a first-order lag (UAV)
// or the bicycle model (car), and an FNV-1a hash over the bits of every setpoint, so the
// three targets can be compared against one stored value (expected_hash.hpp).
#pragma once

#include <cstdint>
#include <cstring>

#include "cella/float_math.hpp"
#include "cella/navigator.hpp"
#include "grid_map.hpp"

namespace cella::test {

/// The paper's wall-test space: x -2..9, y -5..5, z 0..5 at 0.2 m.
using WallWorld = GridMap<55, 50, 25>;
inline Vec3 wall_world_origin() {
  return Vec3(-2.0f, -5.0f, 0.0f);
}

/// The wall between (0, 0, 2.5) and (7, 0, 2.5): 0.4 m thick, 4 m wide, full height.
template <class Map>
void add_paper_wall(Map& map) {
  map.add_box(Vec3(3.3f, -2.0f, -1.0f), Vec3(3.7f, 2.0f, 6.0f));
}

struct Fnv1a {
  std::uint32_t h = 2166136261u;
  void add(float f) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &f, sizeof bits);
    for (int i = 0; i < 4; ++i) {
      h ^= (bits >> (8 * i)) & 0xFFu;
      h *= 16777619u;
    }
  }
  void add(const Vec3& v) {
    add(v.x());
    add(v.y());
    add(v.z());
  }
};

struct UavRun {
  bool arrived = false;
  int steps = 0;
  std::uint32_t hash = 0;
  float min_clearance = 1e9f;  ///< over the vehicle positions (truth)
  float max_speed = 0.0f;      ///< of the velocity setpoint
  float max_accel = 0.0f;      ///< of the velocity setpoint
  int heading_reversals = 0;   ///< sign changes of the lateral (y) setpoint velocity above 0.05 m/s
  int fast_steps = 0, avoid_steps = 0, escape_steps = 0, nopath_steps = 0;
  unsigned max_nodes = 0;
  float path_length = 0.0f;
};

/// Flies `nav` from `start` toward `goal` at 20 Hz for at most max_steps. The vehicle moves
/// 35 % of the way to the position setpoint each period. reveal_radius > 0: the map learns the
/// truth within that radius every period; else it is fully known from the start.
template <class Nav, class Map>
UavRun fly(Nav& nav, Map& map, const Vec3& start, const Vec3& goal, int max_steps, float reveal_radius,
           float clearance_limit = 1.0f) {
  UavRun run;
  Fnv1a hash;
  if (reveal_radius <= 0.0f) map.fill_known();
  Vec3 p = start;
  std::uint64_t now = 1000000;
  PoseEstimate pose;
  pose.stamp_us = now;
  pose.position = p;
  if (reveal_radius > 0.0f) (void)map.reveal(p, reveal_radius);
  (void)nav.update(pose, map, now);
  if (nav.set_goal(goal, map, now) != GoalError::None) return run;
  Vec3 last_v = Vec3::Zero();
  int last_lat_sign = 0;
  for (int i = 0; i < max_steps; ++i) {
    now += 50000;
    pose.stamp_us = now;
    pose.position = p;
    if (reveal_radius > 0.0f) (void)map.reveal(p, reveal_radius);
    const auto step = nav.update(pose, map, now);
    ++run.steps;
    hash.add(step.setpoint.position);
    hash.add(step.setpoint.velocity);
    hash.add(step.setpoint.yaw);
    if (step.planned) {
      if (step.plan.nodes_evaluated > run.max_nodes) run.max_nodes = step.plan.nodes_evaluated;
      switch (step.plan.mode) {
        case PlanMode::Fast:
          ++run.fast_steps;
          break;
        case PlanMode::Avoid:
          ++run.avoid_steps;
          break;
        case PlanMode::Escape:
          ++run.escape_steps;
          break;
        case PlanMode::NoPath:
          ++run.nopath_steps;
          break;
        default:
          break;
      }
    }
    const float v = step.setpoint.velocity.norm();
    if (v > run.max_speed) run.max_speed = v;
    const float a = (step.setpoint.velocity - last_v).norm() / 0.05f;
    if (a > run.max_accel) run.max_accel = a;
    last_v = step.setpoint.velocity;
    const float vy = step.setpoint.velocity.y();
    const int lat = vy > 0.05f ? 1 : (vy < -0.05f ? -1 : 0);
    if (lat != 0) {
      if (last_lat_sign != 0 && lat != last_lat_sign) ++run.heading_reversals;
      last_lat_sign = lat;
    }
    const Vec3 before = p;
    p += (step.setpoint.position - p) * 0.35f;
    run.path_length += (p - before).norm();
    const float c = map.clearance(p, clearance_limit);
    if (c < run.min_clearance) run.min_clearance = c;
    if (step.state == MissionState::Arrived) {
      run.arrived = true;
      break;
    }
  }
  run.hash = hash.h;
  return run;
}

struct CarRun {
  bool arrived = false;
  int steps = 0;
  std::uint32_t hash = 0;
  float min_clearance = 1e9f;
  float max_abs_steer = 0.0f;
  int reverse_steps = 0;
};

/// Drives `nav` at 20 Hz: the car follows the speed/steering setpoint exactly with the
/// bicycle model (fmath, deterministic). The map is fully known.
template <class Nav, class Map>
CarRun drive(Nav& nav, Map& map, const Vec3& start, float yaw, const Vec3& goal, int max_steps,
             float clearance_limit = 1.0f) {
  CarRun run;
  Fnv1a hash;
  map.fill_known();
  Vec3 p = start;
  float theta = yaw;
  std::uint64_t now = 1000000;
  PoseEstimate pose;
  pose.stamp_us = now;
  pose.position = p;
  pose.yaw = theta;
  (void)nav.update(pose, map, now);
  if (nav.set_goal(goal, map, now) != GoalError::None) return run;
  const float wheelbase = nav.config().search.wheelbase;
  for (int i = 0; i < max_steps; ++i) {
    now += 50000;
    pose.stamp_us = now;
    pose.position = p;
    pose.yaw = theta;
    const auto step = nav.update(pose, map, now);
    ++run.steps;
    hash.add(step.setpoint.speed);
    hash.add(step.setpoint.steer);
    const float as = step.setpoint.steer < 0.0f ? -step.setpoint.steer : step.setpoint.steer;
    if (as > run.max_abs_steer) run.max_abs_steer = as;
    if (step.setpoint.speed < 0.0f) ++run.reverse_steps;
    const float dl = step.setpoint.speed * 0.05f;
    float s = 0.0f, c = 0.0f;
    fmath::sin_cos(theta, s, c);
    float ss = 0.0f, cs = 0.0f;
    fmath::sin_cos(step.setpoint.steer, ss, cs);
    p += Vec3(dl * c, dl * s, 0.0f);
    theta = fmath::wrap_angle(theta + dl * (ss / cs) / wheelbase);
    const float cl = map.clearance(p, clearance_limit);
    if (cl < run.min_clearance) run.min_clearance = cl;
    if (step.state == MissionState::Arrived) {
      run.arrived = true;
      break;
    }
  }
  run.hash = hash.h;
  return run;
}

/// The planner types of the fixed scenarios (the benchmark's sizes).
using ScenarioSearch = CellSearch<>;
using ScenarioCarSearch = CarSearch<>;

inline UavNavigatorConfig scenario_uav_config() {
  UavNavigatorConfig c;
  c.search.vehicle_radius = 0.35f;
  c.search.grid = 0.3f;
  c.search.big_step = 0.6f;
  c.max_speed = 1.0f;
  c.max_accel = 1.5f;
  c.max_yaw_rate = 1.0f;
  return c;
}

inline CarNavigatorConfig scenario_car_config() {
  CarNavigatorConfig c;
  c.search.wheelbase = 0.33f;
  c.search.max_steer = 0.45f;
  c.search.vehicle_radius = 0.3f;
  c.max_speed = 1.0f;
  c.max_accel = 1.0f;
  c.max_steer_rate = 1.5f;
  return c;
}

/// The fixed UAV scenario of the cross-target hash: the paper's wall test, (0, 0, 2.5) to
/// (7, 0, 2.5), map fully known.
template <class Nav, class Map>
UavRun run_wall_scenario(Nav& nav, Map& world) {
  world.clear();
  add_paper_wall(world);
  if (!nav.configure(scenario_uav_config())) return UavRun{};
  return fly(nav, world, Vec3(0.0f, 0.0f, 2.5f), Vec3(7.0f, 0.0f, 2.5f), 1200, 0.0f);
}

/// The fixed car scenario: plane z = 1 (the swept checks stay inside the window), a 1.2 m x 2 m block between
/// (0, 0) and (7, 0.5).
template <class Map>
void add_car_block(Map& world) {
  world.add_box(Vec3(3.0f, -1.0f, -1.0f), Vec3(3.6f, 1.2f, 6.0f));
}
template <class Nav, class Map>
CarRun run_car_scenario(Nav& nav, Map& world) {
  world.clear();
  add_car_block(world);
  if (!nav.configure(scenario_car_config())) return CarRun{};
  return drive(nav, world, Vec3(0.0f, 0.0f, 1.0f), 0.0f, Vec3(7.0f, 0.5f, 1.0f), 1200);
}

}  // namespace cella::test
