// Host-test helpers shared by the planner unit tests: the wall world on the test's heap, the UAV
// navigator tuning they fly with, and the U-shaped trap.
#pragma once

#include <memory>

#include "cella/navigator.hpp"
#include "scenario.hpp"

namespace cella::test {

// Big objects live on the heap of the test (not of the code under test), created before any guard.
template <class T>
std::unique_ptr<T> make_world() {
  return std::make_unique<T>(wall_world_origin(), 0.2f);
}

// The planner tests' UAV limits: the wall scenario's (scenario.hpp).
inline UavNavigatorConfig uav_config() {
  return scenario_uav_config();
}

// A U-shaped trap opening toward the start: greedy Cell A* runs into the cup.
template <class Map>
void add_u_trap(Map& map) {
  map.add_box(Vec3(4.0f, -2.0f, -1.0f), Vec3(4.4f, 2.0f, 6.0f));  // bottom of the cup
  map.add_box(Vec3(1.6f, 1.8f, -1.0f), Vec3(4.4f, 2.2f, 6.0f));   // arms
  map.add_box(Vec3(1.6f, -2.2f, -1.0f), Vec3(4.4f, -1.8f, 6.0f));
}

}  // namespace cella::test
