#include "cella/baselines/oracle.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "cella/baselines/astar.hpp"

namespace cella::baselines {

namespace fs = std::filesystem;

namespace {
bool has_suffix(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

std::vector<std::string> list_scenarios(const std::string& shared_dir) {
  std::vector<std::string> out;
  for (const char* sub : {"datasets/movingai-2d", "datasets/movingai-3d"}) {
    const fs::path root = fs::path(shared_dir) / sub;
    std::error_code ec;
    if (!fs::is_directory(root, ec)) continue;
    for (auto it = fs::recursive_directory_iterator(root, ec); it != fs::recursive_directory_iterator();
         it.increment(ec)) {
      const std::string p = it->path().string();
      if (it->is_regular_file(ec) && (has_suffix(p, ".scen") || has_suffix(p, ".3dscen"))) out.push_back(p);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string find_map_for(const std::string& scen_path, const std::string& map_column) {
  const fs::path dir = fs::path(scen_path).parent_path();
  const std::string base = basename_of(map_column);
  std::error_code ec;
  for (const fs::path& p : {dir / base, dir.parent_path() / base}) {
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  return {};
}

bool check_oracle_file(const std::string& scen_path, std::size_t stride, OracleFileResult& out,
                       std::string& error, const std::function<void(std::size_t, std::size_t)>& progress,
                       const std::string& map_override) {
  const auto t0 = std::chrono::steady_clock::now();
  out = OracleFileResult{};
  out.scen = scen_path;
  std::vector<Problem> problems;
  if (!read_any_scen(scen_path, problems, error)) return false;
  out.problems = problems.size();
  if (stride == 0) stride = 1;
  const std::string map_path =
      map_override.empty() ? find_map_for(scen_path, problems.front().map) : map_override;
  if (map_path.empty()) {
    error = scen_path + ": map '" + problems.front().map + "' not found";
    return false;
  }
  Grid grid;
  if (!read_any_map(map_path, grid, error)) return false;
  GridAStar astar(grid);
  const std::size_t total = (problems.size() + stride - 1) / stride;
  for (std::size_t i = 0; i < problems.size(); i += stride) {
    const Problem& p = problems[i];
    if (basename_of(p.map) != basename_of(problems.front().map) && map_override.empty()) {
      error = scen_path + ":" + std::to_string(p.line) + ": a second map in one file is not supported";
      return false;
    }
    ++out.checked;
    const PathResult r = astar.plan(p.start, p.goal, false);
    if (p.unreachable_record()) {
      ++out.unreachable;
      if (!r.found) ++out.unreachable_confirmed;
    } else {
      const double err = r.found ? std::fabs(r.length - p.optimal) / std::max(p.optimal, 1.0) : 1.0;
      out.max_rel_error = std::max(out.max_rel_error, err);
      if (!r.found || err > kOracleTolerance) {
        ++out.mismatches;
        if (out.messages.size() < 20) {
          out.messages.push_back(scen_path + ":" + std::to_string(p.line) + ": scenario " +
                                 std::to_string(p.optimal) + ", A* " +
                                 (r.found ? std::to_string(r.length) : std::string("no path")));
        }
      }
    }
    if (progress) progress(out.checked, total);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return true;
}

}  // namespace cella::baselines
