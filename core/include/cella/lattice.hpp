// The 26 directions of the cubic lattice that Cell A* and its dead-end escape move on, in one
// fixed order (the first 8 are the planar ones), so ties in J break alike on every target.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/geometry.hpp"

namespace cella {

/// One lattice step, in lattice units.
struct LatticeOffset {
  std::int8_t x, y, z;
};

/// Directions on a plane (the first ones of lattice_direction) and in space.
inline constexpr std::size_t kPlanarDirections = 8;
inline constexpr std::size_t kSpaceDirections = 26;

/// Direction i (i < 26). O(1).
[[nodiscard]] inline const LatticeOffset& lattice_direction(std::size_t i) {
  static constexpr LatticeOffset kDirs[kSpaceDirections] = {
      {1, 0, 0},   {-1, 0, 0}, {0, 1, 0},   {0, -1, 0},  {1, 1, 0},   {1, -1, 0},  {-1, 1, 0},
      {-1, -1, 0}, {0, 0, 1},  {0, 0, -1},  {1, 0, 1},   {-1, 0, 1},  {0, 1, 1},   {0, -1, 1},
      {1, 1, 1},   {1, -1, 1}, {-1, 1, 1},  {-1, -1, 1}, {1, 0, -1},  {-1, 0, -1}, {0, 1, -1},
      {0, -1, -1}, {1, 1, -1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, -1}};
  return kDirs[i];
}

/// The offset as a vector in lattice units. O(1).
[[nodiscard]] inline Vec3 to_vec(const LatticeOffset& o) {
  return Vec3(static_cast<float>(o.x), static_cast<float>(o.y), static_cast<float>(o.z));
}

}  // namespace cella
