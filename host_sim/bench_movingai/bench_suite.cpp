#include "bench_suite.hpp"

#include "cella/baselines/cell_astar_planner.hpp"
#include "cella/baselines/hybrid_astar_planner.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace cella::bench {

using namespace cella::baselines;

const std::vector<SuiteSpec>& default_suites() {
  static const std::vector<SuiteSpec> suites = {
      {"random",
       {"movingai-2d/grid/random512-10-0.map.scen", "movingai-2d/grid/random512-40-0.map.scen",
        "movingai-2d/mapf/random-64-64-20-even-10.scen"}},
      {"street",
       {"movingai-2d/mapf/Berlin_1_256-even-10.scen", "movingai-2d/mapf/Boston_0_256-even-10.scen",
        "movingai-2d/grid/Milan_1_1024.map.scen"}},
      {"dao",
       {"movingai-2d/grid/arena.map.scen", "movingai-2d/grid/lak507d.map.scen",
        "movingai-2d/mapf/den312d-even-10.scen", "movingai-2d/mapf/den520d-even-1.scen",
        "movingai-2d/mapf/lak303d-even-10.scen", "movingai-2d/mapf/ost003d-even-1.scen"}},
      {"rooms",
       {"movingai-2d/mapf/room-32-32-4-even-10.scen", "movingai-2d/mapf/room-64-64-8-even-1.scen",
        "movingai-2d/grid/legacy/8room_000.map.scen"}},
      {"mazes",
       {"movingai-2d/mapf/maze-32-32-2-even-10.scen", "movingai-2d/mapf/maze-128-128-2-even-1.scen",
        "movingai-2d/grid/maze512-32-9.map.scen"}},
      {"warframe3d",
       {"movingai-3d/Simple.3dmap.3dscen", "movingai-3d/Complex.3dmap.3dscen", "movingai-3d/DA1.3dmap.3dscen",
        "movingai-3d/BC1.3dmap.3dscen", "movingai-3d/A1.3dmap.3dscen"}},
  };
  return suites;
}

std::vector<Problem> spread_subset(const std::vector<Problem>& problems, std::size_t per_map) {
  std::vector<Problem> usable;
  for (const Problem& p : problems)
    if (p.start != p.goal) usable.push_back(p);
  if (per_map == 0 || per_map >= usable.size()) return usable;
  std::vector<Problem> out;
  for (std::size_t i = 0; i < per_map; ++i)
    out.push_back(usable[std::size_t((double(i) + 0.5) * double(usable.size()) / double(per_map))]);
  return out;
}

ProgressBar::ProgressBar(std::string label, std::size_t total) : label_(std::move(label)), total_(total) {}

void ProgressBar::update(std::size_t done, const std::string& detail) {
  const double now =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  if (done < total_ && now - last_ < 0.1) return;
  last_ = now;
  const double f = total_ ? double(done) / double(total_) : 1.0;
  const int width = 30, filled = int(f * width + 0.5);
  std::string bar(std::size_t(filled), '#');
  bar.append(std::size_t(width - filled), '-');
  std::fprintf(stderr, "\r%-14s [%s] %3d%% %zu/%zu %-28.28s", label_.c_str(), bar.c_str(),
               int(f * 100.0 + 0.5), done, total_, detail.c_str());
  std::fflush(stderr);
}

void ProgressBar::finish() {
  last_ = -1.0;
  update(total_);
  std::fprintf(stderr, "\n");
}

std::vector<std::string> known_planners() {
  return {"cell_astar", "dstar_lite", "astar_replan", "hybrid_astar"};
}

namespace {
std::size_t hybrid_expansions = 64;
}

void set_hybrid_budget(std::size_t expansions) {
  hybrid_expansions = expansions;
}

std::size_t hybrid_budget() {
  return hybrid_expansions;
}

PlannerFactory planner_factory(const std::string& name) {
  if (name == "hybrid_astar") {
    return [](const KnownGrid& known) -> std::unique_ptr<OnlinePlanner> {
      if (known.truth().three_d()) return nullptr;  // a car planner
      return std::make_unique<HybridAStarPlanner>(known, hybrid_expansions);
    };
  }
  if (name == "dstar_lite" || name == "astar_replan" || name == "cell_astar" || name == "cell_astar_paper") {
    return [name](const KnownGrid& known) { return make_grid_planner(name, known); };
  }
  return {};
}

bool run_suite_file(const std::string& map_path, const std::string& scen_path, std::size_t per_map,
                    const std::vector<std::string>& planners, const OnlineOptions& options,
                    std::vector<std::vector<OnlineRun>>& runs, std::string& error, ProgressBar* bar,
                    std::size_t& done) {
  Grid grid;
  std::vector<Problem> all;
  if (!read_any_map(map_path, grid, error) || !read_any_scen(scen_path, all, error)) return false;
  for (const Problem& p : all) {
    if (!grid.inside(p.start) || !grid.inside(p.goal)) {
      error = scen_path + ":" + std::to_string(p.line) + ": start or goal outside the map";
      return false;
    }
  }
  const std::vector<Problem> chosen = spread_subset(all, per_map);
  KnownGrid known(grid);
  GridAStar oracle(grid);
  runs.resize(planners.size());
  for (std::size_t k = 0; k < planners.size(); ++k) {
    const PlannerFactory make = planner_factory(planners[k]);
    if (!make) {
      error = "unknown planner '" + planners[k] + "'";
      return false;
    }
    auto planner = make(known);
    if (!planner) {  // not for this kind of map (hybrid_astar on 3-D): no runs
      done += chosen.size();
      continue;
    }
    for (const Problem& p : chosen) {
      runs[k].push_back(run_online(*planner, known, oracle, p.start, p.goal, options));
      const OnlineRun& r = runs[k].back();
      if (options.print_failures && r.failure != FailureKind::None) {
        std::fprintf(
            stderr,
            "\nfailed: %s %s line %zu (%d,%d,%d)->(%d,%d,%d) %s: optimal %.1f (%zu moves), %zu steps, "
            "%zu held, %zu cells, late %zu moves over %zu cells, closest %.1f\n",
            planners[k].c_str(), basename_of(scen_path).c_str(), p.line, p.start.x, p.start.y, p.start.z,
            p.goal.x, p.goal.y, p.goal.z, failure_name(r.failure), r.optimal, r.optimal_moves, r.steps,
            r.holds, r.distinct_cells, r.late_moves, r.late_distinct, r.closest_to_goal);
      }
      ++done;
      if (bar) bar->update(done, basename_of(map_path) + " " + planners[k]);
    }
  }
  return true;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string summary_json(const OnlineSummary& s, const OnlineOptions& options) {
  std::ostringstream o;
  // Cell A* runs the TX2 UAV's planner type (as published: paper_uav); the baselines have none.
  const std::string profile = s.planner == "cell_astar"         ? CellAStarPlanner::kProfile
                              : s.planner == "cell_astar_paper" ? profile::PaperUav::kName
                                                                : "baseline";
  o << "{\"suite\": " << json_string(s.suite) << ", \"planner\": " << json_string(s.planner)
    << ", \"profile\": " << json_string(profile) << ", \"problems\": " << s.problems
    << ", \"reachable\": " << s.reachable << ", \"successes\": " << s.successes
    << ", \"success_rate\": " << json_number(s.success_rate)
    << ", \"length_ratio_mean\": " << json_number(s.length_ratio_mean)
    << ", \"length_ratio_median\": " << json_number(s.length_ratio_median)
    << ", \"length_ratio_all_mean\": " << json_number(s.length_ratio_all_mean)
    << ", \"step_us_p50\": " << json_number(s.step_us_p50)
    << ", \"step_us_p99\": " << json_number(s.step_us_p99)
    << ", \"step_us_max\": " << json_number(s.step_us_max)
    << ", \"nodes_per_step\": " << json_number(s.nodes_per_step) << ", \"memory_bytes\": " << s.memory_bytes
    << ", \"revisits_mean\": " << json_number(s.revisits_mean) << ", \"collisions\": " << s.collisions
    << ", \"false_no_path\": " << s.false_no_path << ", \"out_of_steps\": " << s.out_of_steps
    << ", \"holds\": " << s.holds << ", \"stalls\": " << s.stalls << ", \"oscillations\": " << s.oscillations
    << ", \"timeouts\": " << s.timeouts << ", \"legit_failures\": " << s.legit_failures
    << ", \"steps\": " << s.steps << ", \"sensor_radius\": " << json_number(options.sensor_radius)
    << ", \"step_budget_factor\": " << json_number(options.step_budget_factor) << "}";
  return o.str();
}

}  // namespace cella::bench
