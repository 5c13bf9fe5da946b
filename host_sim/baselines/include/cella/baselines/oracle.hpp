// The optimality check that validates the harness: grid A* on the full map against the
// optimal length of every problem of a Moving AI scenario file (within 1e-4 relative).
// Length-0 records with start != goal (the rmtst01 "no path" records) count as unreachable and
// must have no path. Host only.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "cella/baselines/grid.hpp"
#include "cella/baselines/movingai.hpp"

namespace cella::baselines {

inline constexpr double kOracleTolerance = 1e-4;

struct OracleFileResult {
  std::string scen;                       // the scenario file
  std::size_t problems = 0;               // records in the file
  std::size_t checked = 0;                // records run (problems / stride, rounded up)
  std::size_t mismatches = 0;             // reachable records whose A* length is off, or no path found
  std::size_t unreachable = 0;            // checked length-0 records with start != goal
  std::size_t unreachable_confirmed = 0;  // ... of which A* also found no path
  double max_rel_error = 0.0;
  double seconds = 0.0;
  std::vector<std::string> messages;  // one per mismatch (first 20)
};

/// Every scenario file under shared/datasets/movingai-2d and movingai-3d, sorted. O(files).
std::vector<std::string> list_scenarios(const std::string& shared_dir);

/// The map file a scenario record names: the basename of the map column, looked up beside the
/// scenario file and then one folder up (legacy files live in grid/legacy/). Empty if none.
std::string find_map_for(const std::string& scen_path, const std::string& map_column);

/// Runs A* on records 0, stride, 2*stride, ... of `scen_path` (stride 1: all). `progress`, if
/// set, is called after each record with (done, total). `map_path` overrides find_map_for().
/// O(records * A*). False on a read error.
bool check_oracle_file(const std::string& scen_path, std::size_t stride, OracleFileResult& out,
                       std::string& error, const std::function<void(std::size_t, std::size_t)>& progress = {},
                       const std::string& map_path = {});

}  // namespace cella::baselines
