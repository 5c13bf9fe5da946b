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

#include "cella/geometry.hpp"

namespace cella {

enum class Occupancy : std::uint8_t { Free = 0, Unknown = 1, Occupied = 2 };

/// The worse of two answers (Occupied > Unknown > Free). O(1).
[[nodiscard]] constexpr Occupancy worst(Occupancy a, Occupancy b) {
  return static_cast<std::uint8_t>(a) > static_cast<std::uint8_t>(b) ? a : b;
}

/// The radius the segments leaving `p` are checked with when the vehicle is already inside the
/// inflated obstacles (tracking overshoot, a jump of the estimate, an obstacle seen late):
/// `full` when `p` clears it, else the largest of 3/4, 1/2 and 1/4 of `full` that `p` still
/// clears, else 0. Moving deeper in is then refused (the segment's radius), and a segment must
/// end one level further out (recovery_exit_radius), so each step backs out by a level instead
/// of needing the full radius at once. `queries` counts the map queries made: one when `p`
/// clears `full`, at most four.
template <class Map>
[[nodiscard]] float recovery_radius(const Map& map, const Vec3& p, float full, std::uint16_t& queries) {
  for (int k = 4; k >= 1; --k) {
    const float r = full * 0.25f * static_cast<float>(k);
    if (queries < 0xFFFFu) ++queries;
    if (map.around(p, r) != Occupancy::Occupied) return r;
  }
  return 0.0f;
}

/// The clearance a recovering segment's end must have: one level (1/4 of `full`) beyond the
/// start's recovery_radius `from`, at most `full`. O(1).
[[nodiscard]] inline float recovery_exit_radius(float from, float full) {
  const float r = from + 0.25f * full;
  return r < full ? r : full;
}

}  // namespace cella
