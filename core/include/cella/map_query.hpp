// What the planner asks of a map. cella::VoxelRing (voxel_ring.hpp) answers these; tests
// and baselines may bring other maps with the same member functions:
//
//   Occupancy at(const Vec3& p) const;                            // one voxel; Unknown outside the window
//   Occupancy around(const Vec3& p, float radius) const;          // worst voxel within radius of p
//   Occupancy along(const Vec3& a, const Vec3& b, float r) const; // worst voxel within r of segment ab
//   float resolution() const;                                     // voxel edge, m
//   bool in_window(const Vec3& p) const;                          // p lies inside the map's window
//
// "Worst" orders Occupied > Unknown > Free: a query answers Free only when every voxel it
// covers is known free, so the planner picks its own policy for unknown space.
#pragma once

#include <cstdint>

namespace cella {

enum class Occupancy : std::uint8_t { Free = 0, Unknown = 1, Occupied = 2 };

/// The worse of two answers (Occupied > Unknown > Free). O(1).
[[nodiscard]] constexpr Occupancy worst(Occupancy a, Occupancy b) {
  return static_cast<std::uint8_t>(a) > static_cast<std::uint8_t>(b) ? a : b;
}

}  // namespace cella
