// Run outputs: summary.json (one object per scenario), and per run a folder with the
// trajectory CSV, the world's geometry near the run (world.json, world_voxels.csv), what the
// map learned (map.csv), for the plot script (host_sim/plot/plot_run.py).
#pragma once

#include <string>
#include <vector>

#include "cella/sim/run.hpp"

namespace cella::sim {

/// One scenario's summary as a JSON object (no trailing newline). `with_timing` false leaves
/// out the host-time fields (plan_step_us, wall_time_s), for comparing runs.
std::string summary_json(const RunResult& r, bool with_timing = true);

/// Writes `dir`/summary.json: {"scenarios": [...], "seed": ...}.
void write_summary(const std::string& dir, const std::vector<RunResult>& runs, const std::string& seed_text);

/// Writes the run folder (`dir`, created): trajectory.csv, world.json, world_voxels.csv, map.csv.
void write_run_files(const std::string& dir, const Scenario& s, const RunResult& r);

}  // namespace cella::sim
