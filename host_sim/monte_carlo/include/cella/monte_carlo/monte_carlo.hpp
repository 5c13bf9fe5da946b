// Monte Carlo over seeded random worlds: for each seed a world of random boxes and cylinders
// (a UAV's, in a seeded share of the worlds, with thin and overhead obstacles as well: poles,
// beams and wires above the flight altitude, door frames) between a start and a goal, flown (UAV) or driven
// (car) by the firmware's planning stack in the closed-loop simulator, and every failure classified with an
// oracle: grid A* (host_sim/ baselines) on the fully known world, obstacles inflated by the vehicle radius.
// No path there: "no_path_exists"; a path there: "planner_failed". Host only. Below them, flights
// over the real scans (Scan, run_scan_flight).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cella/baselines/grid.hpp"
#include "cella/sim/world.hpp"

namespace cella::monte_carlo {

enum class Vehicle { Uav, Car };

/// The share of UAV worlds with thin and overhead obstacles.
inline constexpr double kThinShare = 0.5;

/// Whether UAV world `seed` holds thin and overhead obstacles (a seeded draw, kThinShare of them).
bool thin_share(std::uint64_t seed);

/// The UAV's sensor, estimate, planner and vehicle lines of every Monte Carlo scenario: the
/// simulator's default depth camera and the default (tx2_uav) profile, flown in-process.
const char* uav_stack_yaml();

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

// ---------------------------------------------------------------------------------------------
// Flights over real scans: seeded start/goal pairs in an OctoMap scan's free space, each checked
// reachable for the inflated body by a search on the scan itself, flown by the same stack as the
// random worlds (the UAV's default profile and depth camera) through sim::run_scenario.

namespace cella::monte_carlo {

/// A scan flown over: its name, its .bt file and whether it is indoor (flights 0.8-2.0 m above
/// the local floor, 3-15 m apart) or outdoor (1-4 m above it, 5-25 m apart).
struct Scan {
  std::string name, file;
  bool indoor = true;
};

/// The five scans in `dir`: fr_078_tidyup, fr_079, geb079 (indoor), fr_campus, new_college
/// (outdoor). Names only; the files are read when flown.
std::vector<Scan> shipped_scans(const std::string& dir);

/// The inflation the reachability search gives the body: the UAV's radius plus the planner's
/// safety margin (the scenario defaults, as flown).
double scan_inflation();

/// Where the inflated body fits in a scan, on a grid of `cell` m over `box`: a cell is open when
/// the scan saw it (unknown space is blocked: paths stay where the scan saw free space), no
/// occupied leaf lies within `inflation` of its centre (no occupied cell's centre within
/// `inflation` plus half a cell diagonal), and an occupied cell lies below it
/// within `max_height` (the flight band's top plus a cell). Cost: O(leaves in the box + cells x
/// inflation^3 / cell^3 for occupied cells).
class ScanReach {
 public:
  ScanReach(const sim::OctreeLayer& scan, const sim::Bounds& box, double cell, double inflation,
            double max_height);
  [[nodiscard]] bool open(const sim::Vec3d& p) const;
  /// Length (m) of the shortest 26-connected path of open cells from a to b (grid A*);
  /// nullopt when a or b is not open or none connects them. O(A* over the box's cells).
  [[nodiscard]] std::optional<double> path_length(const sim::Vec3d& a, const sim::Vec3d& b) const;

 private:
  /// The grid cell holding p (outside the grid when p is).
  [[nodiscard]] baselines::Cell cell_of(const sim::Vec3d& p) const;
  sim::Vec3d lo_;
  double cell_;
  baselines::Grid grid_;  ///< blocked: unseen, occupied, within the inflation, or above the band
};

/// A start/goal pair of a scan with the reference (shortest open) path length between them.
struct ScanPair {
  sim::Vec3d start = sim::Vec3d::Zero(), goal = sim::Vec3d::Zero();
  double reference_m = 0.0;
  int unreachable_drawn = 0;  ///< pairs drawn before it that the search found unreachable
};

/// Pair `seed` of a scan: seeded rejection sampling of known-free points in the flight band,
/// clear of occupied leaves by the inflation plus a map voxel's diagonal and 0.1 m (the planner
/// arrives only on a node its voxel map finds clear of the inflation), the start spot clear of
/// them too, then the reachability search; throws
/// std::runtime_error when 2000 draws give no reachable pair. O(draws x (clearance + search)).
ScanPair scan_pair(const Scan& scan, const sim::OctreeLayer& layer, std::uint64_t seed);

/// The scenario YAML of a flight over `scan` from pair.start to pair.goal (cella-sim runs it).
std::string scan_yaml(const Scan& scan, const ScanPair& pair, std::uint64_t seed);

struct ScanFlight {
  std::string scan;
  std::uint64_t seed = 0;
  ScanPair pair;
  std::string profile, outcome;  ///< outcome: arrived, timeout, gave_up, refused
  bool success = false;
  int collisions = 0;
  /// "" when it arrived; else "collision" (it touched the scan), "gave_up" (the planner found
  /// no way), "timeout" (the time limit passed on the way) or "refused" (the time limit passed
  /// with the navigator refusing the goal, offered each period: its map holds it occupied;
  /// `detail` says why).
  std::string failure, detail;
  double min_clearance_m = 0.0, path_length_m = 0.0, mission_time_s = 0.0, final_error_m = 0.0;
  double wall_time_s = 0.0;
};

/// Draws pair `seed` of `scan` on `layer` (the scan's file, loaded once by the caller) and flies
/// it through sim::run_scenario. O(one pair + one simulated flight).
ScanFlight run_scan_flight(const Scan& scan, const sim::OctreeLayer& layer, std::uint64_t seed);

}  // namespace cella::monte_carlo
