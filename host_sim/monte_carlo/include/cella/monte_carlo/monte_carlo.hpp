// Monte Carlo over seeded random worlds: for each seed a world of random boxes and cylinders
// (a UAV's, in a seeded share of the worlds, with thin and overhead obstacles as well: poles,
// beams and wires above the flight altitude, door frames) between a start and a goal, flown (UAV) or driven
// (car) by the firmware's planning stack in the closed-loop simulator, and every failure classified with an
// oracle: grid A* (host_sim/ baselines) on the fully known world, obstacles inflated by the vehicle radius.
// No path there: "no_path_exists"; a path there: "planner_failed". Host only.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cella::monte_carlo {

enum class Vehicle { Uav, Car };

/// The share of UAV worlds with thin and overhead obstacles.
inline constexpr double kThinShare = 0.5;

/// Whether UAV world `seed` holds thin and overhead obstacles (a seeded draw, kThinShare of them).
bool thin_share(std::uint64_t seed);

/// The scenario YAML of world `seed` (the same text every time; cella-sim can run it). A UAV
/// flies the simulator's default depth camera (320 x 240, stereo noise).
std::string world_yaml(Vehicle v, std::uint64_t seed);

struct WorldRun {
  std::uint64_t seed = 0;
  bool thin = false;    ///< the world holds thin and overhead obstacles
  std::string profile;  ///< the vehicle stack's profile it flew (profiles.hpp)
  std::string outcome;  ///< arrived, timeout, gave_up
  bool success = false;
  int collisions = 0;
  bool oracle_path = false;  ///< grid A* finds a path on the known, inflated world
  std::string failure;       ///< "", "no_path_exists" or "planner_failed"
  double mission_time_s = 0.0, path_length_m = 0.0, straight_line_m = 0.0;
  double min_clearance_m = 0.0;  ///< least body clearance of the run (truth; negative in contact)
};

/// Runs world `seed` and classifies it. O(one simulated run + one grid A*).
WorldRun run_world(Vehicle v, std::uint64_t seed);

/// True when grid A* at `cell` m finds a path from start to goal of `scenario_yaml` with every
/// obstacle inflated by the vehicle radius (2-D at the start's height: the obstacles are
/// taller than the UAV can climb to). O(cells * obstacles + A*).
bool oracle_path_exists(const std::string& scenario_yaml, double cell = 0.1);

}  // namespace cella::monte_carlo
