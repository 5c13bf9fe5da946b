// Local hybrid A* (cella/baselines/hybrid_astar.hpp) as the car's planner in the simulator's
// closed loop, for the paper's car table: the same world, range scanner and map (a VoxelRing
// fed like the firmware's, the car's plane a few voxels thick) as Cell A*'s CarNavigator; only
// the planner differs. Each planning period it searches from the estimated pose (budget
// expansions, horizon = the scanner's range, unknown space free as Cell A*'s unknown_is_free)
// and commands the first primitive's steering and direction at the car's speed limit (slower
// near the goal). Host only.
#pragma once

#include <cstddef>
#include <memory>

#include "cella/sim/local_planner.hpp"

namespace cella::bench {

/// A hybrid A* car planner for `scenario` (a car scenario) with `budget` expansions per period.
std::unique_ptr<sim::LocalPlanner> make_sim_hybrid_car(const sim::Scenario& scenario, std::size_t budget);

}  // namespace cella::bench
