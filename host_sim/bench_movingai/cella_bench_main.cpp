// cella-bench: run any Moving AI benchmark (2-D .map/.scen or 3-D .3dmap/.3dscen) with the online
// planners, the user's own maps included.
//   cella-bench movingai --map FILE.map --scen FILE.map.scen [--planner NAME|all]
//               [--sensor-radius R] [--problems K] [--oracle] [--json OUT]
// Prints one line per planner and writes {"online": [...]} (plus "astar_oracle" with --oracle),
// the same per-suite objects as bench_movingai, suite = the map's file name.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "bench_suite.hpp"

using namespace cella::baselines;
using namespace cella::bench;

namespace {

int usage() {
  std::fprintf(
      stderr,
      "usage: cella-bench movingai --map FILE --scen FILE [--planner NAME|all] [--sensor-radius R]\n"
      "                            [--problems K] [--oracle] [--failures] [--hybrid-budget N] [--json OUT]\n"
      "planners:");
  for (const auto& p : known_planners()) std::fprintf(stderr, " %s", p.c_str());
  std::fprintf(stderr, "\n--problems K: K problems evenly spread over the file (default: all)\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) != "movingai") return usage();
  std::string map, scen, json, planner = "all";
  OnlineOptions options;
  std::size_t per_map = 0;
  bool oracle = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "cella-bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--map")
      map = value();
    else if (a == "--scen")
      scen = value();
    else if (a == "--planner")
      planner = value();
    else if (a == "--hybrid-budget")
      set_hybrid_budget(std::size_t(std::atol(value().c_str())));
    else if (a == "--sensor-radius")
      options.sensor_radius = std::atof(value().c_str());
    else if (a == "--problems")
      per_map = std::size_t(std::atol(value().c_str()));
    else if (a == "--json")
      json = value();
    else if (a == "--oracle")
      oracle = true;
    else if (a == "--failures")
      options.print_failures = true;
    else
      return usage();
  }
  if (map.empty() || scen.empty()) return usage();
  if (!(options.sensor_radius >= 2.0)) {
    std::fprintf(
        stderr,
        "cella-bench: --sensor-radius must be >= 2 cells (the planners must see every cell of a move)\n");
    return 2;
  }
  std::vector<std::string> planners = planner == "all" ? known_planners() : std::vector<std::string>{planner};
  for (const auto& p : planners) {
    if (!planner_factory(p)) {
      std::fprintf(stderr, "cella-bench: unknown planner '%s'\n", p.c_str());
      return usage();
    }
  }
  std::vector<std::vector<OnlineRun>> runs;
  std::string error;
  std::vector<Problem> all;
  if (!read_any_scen(scen, all, error)) {
    std::fprintf(stderr, "cella-bench: %s\n", error.c_str());
    return 1;
  }
  const std::size_t total = spread_subset(all, per_map).size() * planners.size();
  ProgressBar bar("online", total);
  std::size_t done = 0;
  if (!run_suite_file(map, scen, per_map, planners, options, runs, error, &bar, done)) {
    std::fprintf(stderr, "\ncella-bench: %s\n", error.c_str());
    return 1;
  }
  bar.finish();
  std::string out = "{\"online\": [";
  const std::string suite = basename_of(map);
  std::printf("%-16s %-13s %8s %9s %10s %10s %10s %10s %12s %9s\n", "suite", "planner", "problems", "success",
              "walked/opt", "all/opt", "step p50us", "step p99us", "memory B", "revisits");
  std::printf(
      "%16s %-13s (walked/opt: successes; all/opt: every reachable problem, a failure at its budget)\n", "",
      "");
  std::printf("%16s %-13s (failures: collided / said no path / out of steps; steps held)\n", "", "");
  for (std::size_t k = 0; k < planners.size(); ++k) {
    if (runs[k].empty()) {
      std::printf("%-16s %-13s skipped (2-D only)\n", suite.c_str(), planners[k].c_str());
      continue;
    }
    const OnlineSummary s = summarize(suite, planners[k], runs[k]);
    std::printf("%-16s %-13s %8zu %8.1f%% %10.3f %10.3f %10.1f %10.1f %12zu %9.2f\n", suite.c_str(),
                planners[k].c_str(), s.problems, 100.0 * s.success_rate, s.length_ratio_mean,
                s.length_ratio_all_mean, s.step_us_p50, s.step_us_p99, s.memory_bytes, s.revisits_mean);
    std::printf(
        "%16s %-13s failures %zu / %zu / %zu (stall %zu, oscillation %zu, timeout %zu); held %zu of %zu "
        "steps\n",
        "", "", s.collisions, s.false_no_path, s.out_of_steps, s.stalls, s.oscillations, s.timeouts, s.holds,
        s.steps);
    out += (out.back() == '[' ? "" : ", ") + summary_json(s, options);
  }
  out += "]";
  if (oracle) {
    OracleFileResult r;
    // The scenario's map column names the map, but the user said which map: check that one.
    if (!check_oracle_file(scen, 1, r, error, {}, map)) {
      std::fprintf(stderr, "cella-bench: %s\n", error.c_str());
      return 1;
    }
    std::printf("astar_oracle: %zu problems, %zu mismatches, %zu unreachable (%zu confirmed)\n", r.checked,
                r.mismatches, r.unreachable, r.unreachable_confirmed);
    for (const auto& m : r.messages) std::printf("  %s\n", m.c_str());
    out += ", \"astar_oracle\": {\"problems\": " + std::to_string(r.checked) +
           ", \"mismatches\": " + std::to_string(r.mismatches) +
           ", \"unreachable\": " + std::to_string(r.unreachable) + "}";
  }
  out += "}\n";
  if (!json.empty()) {
    std::ofstream f(json);
    f << out;
    if (!f) {
      std::fprintf(stderr, "cella-bench: cannot write %s\n", json.c_str());
      return 1;
    }
  }
  return 0;
}
