// Shared by cella-bench and bench_movingai: the documented benchmark selection, one online
// suite run (map + scenario file + planners), the oracle sweep, a progress bar on stderr and a
// small JSON writer. Host only.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "cella/baselines/movingai.hpp"
#include "cella/baselines/online.hpp"
#include "cella/baselines/oracle.hpp"

namespace cella::bench {

/// A family of the online benchmark and the scenario files it draws from (paths relative to
/// shared/datasets/).
struct SuiteSpec {
  std::string name;
  std::vector<std::string> scenarios;
};

/// The documented selection (BENCHMARKS.md): random, street, dao, rooms, mazes, warframe3d.
const std::vector<SuiteSpec>& default_suites();

/// `per_map` problems of `problems`, evenly spread over the file (which Moving AI sorts by
/// length bucket): indices floor((i + 0.5) * n / per_map), skipping start == goal records.
/// per_map == 0: all of them. O(n).
std::vector<baselines::Problem> spread_subset(const std::vector<baselines::Problem>& problems,
                                              std::size_t per_map);

/// Progress bar on stderr ("[#####-----]  50% label"), redrawn at most every 1/10 s.
class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total);
  void update(std::size_t done, const std::string& detail = {});
  void finish();

 private:
  std::string label_;
  std::size_t total_;
  double last_ = -1.0;
};

/// Makes any planner the benches know by name (the grid baselines, and Cell A* once built).
using PlannerFactory = std::function<std::unique_ptr<baselines::OnlinePlanner>(const baselines::KnownGrid&)>;
PlannerFactory planner_factory(const std::string& name);
std::vector<std::string> known_planners();
/// Node expansions per step of hybrid_astar, on grids and in the simulator's car table (default
/// 64). Not thread safe; set before runs.
void set_hybrid_budget(std::size_t expansions);
std::size_t hybrid_budget();

/// Runs every planner on the selected problems of one map + scenario file, pooling the runs
/// into `runs[planner]`. False (with `error`) when a file cannot be read.
bool run_suite_file(const std::string& map_path, const std::string& scen_path, std::size_t per_map,
                    const std::vector<std::string>& planners, const baselines::OnlineOptions& options,
                    std::vector<std::vector<baselines::OnlineRun>>& runs, std::string& error,
                    ProgressBar* bar, std::size_t& done);

/// Minimal JSON text building.
std::string json_string(const std::string& s);
std::string json_number(double v);
/// One `online` object: the summary's figures plus the run's sensor radius and step budget factor.
std::string summary_json(const baselines::OnlineSummary& s, const baselines::OnlineOptions& options);

}  // namespace cella::bench
