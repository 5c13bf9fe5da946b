// The paper's tables (shared/docs/cell-astar.md section 6) re-run on our own worlds, since the
// paper's maps are not published, printed beside the paper's figures. Host only.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace cella::bench {

/// Runs the tables for the planners available; fills the `paper_tables` JSON value and a
/// markdown section. O(a few online runs).
void run_paper_tables(const std::vector<std::string>& planners, std::string& json, std::string& markdown);

}  // namespace cella::bench
