// Readers for the Moving AI benchmark files (shared/datasets/README.md describes the formats):
// 2-D `.map` (octile header + rows) and `.scen` (version 1, 9 TAB-separated columns; legacy
// files carry a directory in the map column), 3-D `.3dmap` (`voxel X Y Z` + one occupied voxel
// per line) and `.3dscen` (version 1, map name, then start, goal, length, ratio). Errors are
// values: a reader returns false and fills `error` with file:line and what was wrong.
// Host only. Every reader is O(file size).
#pragma once

#include <string>
#include <vector>

#include "cella/baselines/grid.hpp"

namespace cella::baselines {

/// One benchmark problem. `optimal` is the scenario's length (0 with start != goal means the
/// goal is unreachable in the GPPC-2012 rmtst01 file; see unreachable()).
struct Problem {
  int bucket = 0;   // 2-D only; -1 for 3-D
  std::string map;  // the map column, as written
  Cell start, goal;
  double optimal = 0.0;
  int line = 0;  // line number in the scenario file, for messages
  [[nodiscard]] bool unreachable_record() const { return optimal == 0.0 && start != goal; }
};

/// Reads a 2-D `.map`: '.', 'G', 'S' passable, everything else ('@', 'O', 'T', 'W') blocked.
bool read_map(const std::string& path, Grid& grid, std::string& error);
/// Reads a `.map.scen` / MAPF `-even-N.scen` file.
bool read_scen(const std::string& path, std::vector<Problem>& problems, std::string& error);
/// Reads a `.3dmap` voxel file.
bool read_3dmap(const std::string& path, Grid& grid, std::string& error);
/// Reads a `.3dmap.3dscen` file.
bool read_3dscen(const std::string& path, std::vector<Problem>& problems, std::string& error);

/// Reads a map by extension (`.3dmap` -> 3-D, otherwise 2-D), and its scenario likewise.
bool read_any_map(const std::string& path, Grid& grid, std::string& error);
bool read_any_scen(const std::string& path, std::vector<Problem>& problems, std::string& error);

/// The last path component ("maps/dao/arena.map" -> "arena.map").
std::string basename_of(const std::string& path);

}  // namespace cella::baselines
