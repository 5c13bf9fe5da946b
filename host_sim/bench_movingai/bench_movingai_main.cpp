// bench_movingai: the Moving AI part of `make bench`. Writes ONE JSON object with the keys
//   astar_oracle  {problems, mismatches, unreachable, ...}: A* vs every scenario length
//   online        [{suite, planner, sensor_radius, problems, success_rate, length_ratio_mean,
//                   length_ratio_all_mean, step_us_p50, step_us_p99, memory_bytes, revisits_mean, ...}]
//                 one object per suite, sensor radius and planner, in that order
//   paper_tables  the paper's three tables re-run on our own worlds, beside the paper's figures
// and regenerates the marked block of BENCHMARKS.md. Options (a subset for quick runs):
//   --suites random,street,dao,rooms,mazes,warframe3d   --planners dstar_lite,astar_replan
//   --per-map K (default 5)   --sensor-radius R[,R...] (default 5,10: each radius runs every suite
//   and planner)   --oracle full|2d|none (default full)
//   --oracle-stride-2d N (default 10: every 10th 2-D problem)   --oracle-stride-3d N (default 500: 20
//   per 3-D file; 1 = all 50,000, hours on A1)   --hybrid-budget N (default 64)   --markdown FILE|none
//   (default: the repo's BENCHMARKS.md)
//   --full (or CELLA_BENCH_FULL=1 in the environment, as `CELLA_BENCH_FULL=1 make bench`): every 2-D
//   problem in the oracle (44,542, about 40 min), 3-D stride 20, 10 problems per map online.
//   Later options override --full's values.
// Ends with one "goal missed: ..." line per goal below and sensor radius that the run misses (or
// "every goal checked is met"); a goal whose suite or planners were not run is not checked. Exit status 0
// either way; 1 when a dataset cannot be read or the results cannot be written, 2 a bad command line.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bench_suite.hpp"
#include "paper_tables.hpp"

using namespace cella::baselines;
using namespace cella::bench;

namespace {

// The goals, for Cell A* (planner cell_astar) against the baselines of the same run.
struct SuccessGoal {
  const char* suite;
  double rate;
};
constexpr SuccessGoal kSuccessGoals[] = {{"random", 0.99}, {"street", 0.99}, {"dao", 0.97},
                                         {"rooms", 0.97},  {"mazes", 0.97},  {"warframe3d", 1.0}};
constexpr double kLengthRatioGoal = 1.15;  // walked / optimal, mean over the successes, every suite
constexpr double kStepRatioGoal = 10.0;    // D* Lite's step p99 over Cell A*'s, every suite
constexpr std::size_t kOracleMismatchGoal = 0;
// The route-guidance goal compares the planners at both sensor ranges (cells).
constexpr double kSensorRadii[] = {5.0, 10.0};

// One online summary and the sensor radius of its runs.
struct RadiusSummary {
  double sensor_radius;
  OnlineSummary summary;
};

// Prints one "goal missed:" line per goal and sensor radius the online summaries miss, and for the
// oracle; returns how many.
int print_missed_goals(const std::vector<RadiusSummary>& online, bool oracle_ran, std::size_t mismatches) {
  int missed = 0;
  auto find = [&](const std::string& suite, const char* planner, double radius) -> const OnlineSummary* {
    for (const auto& o : online)
      if (o.summary.suite == suite && o.summary.planner == planner && o.sensor_radius == radius)
        return &o.summary;
    return nullptr;
  };
  for (const auto& ro : online) {
    const OnlineSummary& o = ro.summary;
    if (o.planner != "cell_astar") continue;
    const double radius = ro.sensor_radius;
    for (const SuccessGoal& g : kSuccessGoals) {
      if (o.suite == g.suite && o.success_rate < g.rate) {
        std::printf(
            "goal missed: Moving AI %s (sensor radius %g) success %.1f %% < %.0f %% (%zu of %zu reachable)\n",
            g.suite, radius, 100.0 * o.success_rate, 100.0 * g.rate, o.successes, o.reachable);
        ++missed;
      }
    }
    if (o.length_ratio_mean > kLengthRatioGoal) {
      std::printf("goal missed: Moving AI %s (sensor radius %g) walked/optimal mean %.3f > %.2f\n",
                  o.suite.c_str(), radius, o.length_ratio_mean, kLengthRatioGoal);
      ++missed;
    }
    if (const OnlineSummary* d = find(o.suite, "dstar_lite", radius)) {
      const double ratio = o.step_us_p99 > 0.0 ? d->step_us_p99 / o.step_us_p99 : 0.0;
      if (ratio < kStepRatioGoal) {
        std::printf(
            "goal missed: Moving AI %s (sensor radius %g) D* Lite p99 / Cell A* p99 %.1fx < %.0fx "
            "(%.1f / %.1f us)\n",
            o.suite.c_str(), radius, ratio, kStepRatioGoal, d->step_us_p99, o.step_us_p99);
        ++missed;
      }
    }
  }
  if (oracle_ran && mismatches > kOracleMismatchGoal) {
    std::printf("goal missed: A* oracle %zu mismatches > %zu\n", mismatches, kOracleMismatchGoal);
    ++missed;
  }
  return missed;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string run_command(const char* cmd) {
  std::string out;
  if (FILE* p = popen(cmd, "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

std::string machine() {
  std::string cpu = run_command("grep -m1 'model name' /proc/cpuinfo | cut -d: -f2");
  if (!cpu.empty() && cpu[0] == ' ') cpu.erase(0, 1);
  return cpu + ", " + run_command("nproc") + " cores, load " + run_command("cut -d' ' -f1-3 /proc/loadavg");
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  std::string json, markdown = CELLA_SOURCE_DIR "/BENCHMARKS.md", oracle_mode = "full";
  std::string shared = CELLA_SHARED_DIR;
  std::vector<std::string> suites, planners = known_planners();
  std::size_t per_map = 5, stride2d = 10, stride3d = 500;
  const char* full_env = std::getenv("CELLA_BENCH_FULL");
  auto set_full = [&] { per_map = 10, stride2d = 1, stride3d = 20; };
  if (full_env && std::string(full_env) == "1") set_full();
  OnlineOptions options;
  std::vector<double> radii(std::begin(kSensorRadii), std::end(kSensorRadii));
  for (const auto& s : default_suites()) suites.push_back(s.name);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_movingai: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--json")
      json = value();
    else if (a == "--suites")
      suites = split(value());
    else if (a == "--planners")
      planners = split(value());
    else if (a == "--per-map")
      per_map = std::size_t(std::atol(value().c_str()));
    else if (a == "--hybrid-budget")
      set_hybrid_budget(std::size_t(std::atol(value().c_str())));
    else if (a == "--sensor-radius") {
      radii.clear();
      for (const auto& r : split(value())) radii.push_back(std::atof(r.c_str()));
    } else if (a == "--oracle")
      oracle_mode = value();
    else if (a == "--full")
      set_full();
    else if (a == "--oracle-stride-2d")
      stride2d = std::size_t(std::atol(value().c_str()));
    else if (a == "--oracle-stride-3d")
      stride3d = std::size_t(std::atol(value().c_str()));
    else if (a == "--markdown")
      markdown = value();
    else if (a == "--shared")
      shared = value();
    else {
      std::fprintf(stderr, "bench_movingai: unknown option %s (see the header of bench_movingai_main.cpp)\n",
                   a.c_str());
      return 2;
    }
  }
  if (json.empty()) {
    std::fprintf(stderr, "usage: bench_movingai --json OUT [options]\n");
    return 2;
  }
  for (double r : radii) {
    if (!(r >= 2.0)) {
      std::fprintf(stderr,
                   "bench_movingai: --sensor-radius takes radii >= 2 cells, comma separated (the planners "
                   "must see every cell of a move)\n");
      return 2;
    }
  }
  if (radii.empty()) {
    std::fprintf(stderr, "bench_movingai: --sensor-radius needs at least one radius\n");
    return 2;
  }
  const auto t_start = std::chrono::steady_clock::now();
  std::string error;
  std::ostringstream md;

  // --- astar_oracle
  std::string oracle_json = "{\"skipped\": true}";
  std::size_t oracle_mismatches = 0;
  if (oracle_mode != "none") {
    std::vector<std::string> files;
    for (const auto& f : list_scenarios(shared)) {
      const bool is3d = f.size() > 7 && f.compare(f.size() - 7, 7, ".3dscen") == 0;
      if (!is3d || oracle_mode == "full") files.push_back(f);
    }
    if (files.empty()) {
      std::fprintf(
          stderr,
          "bench_movingai: no Moving AI scenario files under %s/datasets: the oracle has nothing to check\n",
          shared.c_str());
      return 1;
    }
    std::size_t total = 0;
    for (const auto& f : files) {
      std::vector<Problem> ps;
      if (!read_any_scen(f, ps, error)) {
        std::fprintf(stderr, "bench_movingai: %s\n", error.c_str());
        return 1;
      }
      const bool is3d = f.size() > 7 && f.compare(f.size() - 7, 7, ".3dscen") == 0;
      const std::size_t st = std::max<std::size_t>(is3d ? stride3d : stride2d, 1);
      total += (ps.size() + st - 1) / st;
    }
    ProgressBar bar("astar_oracle", total);
    std::size_t done = 0, problems = 0, mismatches = 0, unreachable = 0, confirmed = 0, p2 = 0, p3 = 0;
    double seconds = 0.0, max_err = 0.0;
    std::ostringstream per_file;
    md << "### A* oracle\n\n| scenario file | problems checked | mismatches | unreachable (confirmed) | max "
          "rel. error | s |\n"
          "|---|---|---|---|---|---|\n";
    for (const auto& f : files) {
      const bool is3d = f.size() > 7 && f.compare(f.size() - 7, 7, ".3dscen") == 0;
      OracleFileResult r;
      const std::size_t base = done;
      if (!check_oracle_file(f, std::max<std::size_t>(is3d ? stride3d : stride2d, 1), r, error,
                             [&](std::size_t d, std::size_t) { bar.update(base + d, basename_of(f)); })) {
        std::fprintf(stderr, "\nbench_movingai: %s\n", error.c_str());
        return 1;
      }
      done = base + r.checked;
      problems += r.checked;
      (is3d ? p3 : p2) += r.checked;
      mismatches += r.mismatches;
      unreachable += r.unreachable;
      confirmed += r.unreachable_confirmed;
      seconds += r.seconds;
      max_err = std::max(max_err, r.max_rel_error);
      for (const auto& m : r.messages) std::fprintf(stderr, "\nmismatch: %s", m.c_str());
      md << "| " << f.substr(f.find("movingai-")) << " | " << r.checked << " of " << r.problems << " | "
         << r.mismatches << " | " << r.unreachable << " (" << r.unreachable_confirmed << ") | "
         << fmt("%.1e", r.max_rel_error) << " | " << fmt("%.1f", r.seconds) << " |\n";
    }
    bar.finish();
    oracle_mismatches = mismatches;
    oracle_json =
        "{\"problems\": " + std::to_string(problems) + ", \"mismatches\": " + std::to_string(mismatches) +
        ", \"unreachable\": " + std::to_string(unreachable) +
        ", \"unreachable_confirmed\": " + std::to_string(confirmed) +
        ", \"problems_2d\": " + std::to_string(p2) + ", \"problems_3d\": " + std::to_string(p3) +
        ", \"stride_2d\": " + std::to_string(stride2d) + ", \"stride_3d\": " + std::to_string(stride3d) +
        ", \"files\": " + std::to_string(files.size()) + ", \"max_rel_error\": " + json_number(max_err) +
        ", \"seconds\": " + json_number(seconds) + "}";
    md << "\nTotal: " << problems << " problems (" << p2 << " 2-D, " << p3 << " 3-D; every " << stride2d
       << ". 2-D and every " << stride3d << ". 3-D record"
       << "), " << mismatches << " mismatches, " << unreachable << " unreachable records (" << confirmed
       << " confirmed without a path by A*), " << fmt("%.0f", seconds) << " s.\n\n";
  }

  // --- online
  std::vector<const SuiteSpec*> chosen;
  for (const auto& name : suites) {
    const SuiteSpec* found = nullptr;
    for (const auto& s : default_suites())
      if (s.name == name) found = &s;
    if (!found) {
      std::fprintf(stderr, "bench_movingai: unknown suite '%s'\n", name.c_str());
      return 2;
    }
    chosen.push_back(found);
  }
  for (const auto& p : planners) {
    if (!planner_factory(p)) {
      std::fprintf(stderr, "bench_movingai: unknown planner '%s'\n", p.c_str());
      return 2;
    }
  }
  std::size_t total = 0;
  for (const SuiteSpec* s : chosen) {
    for (const auto& f : s->scenarios) {
      std::vector<Problem> ps;
      if (!read_any_scen(shared + "/datasets/" + f, ps, error)) {
        std::fprintf(stderr, "bench_movingai: %s\n", error.c_str());
        return 1;
      }
      total += spread_subset(ps, per_map).size() * planners.size() * radii.size();
    }
  }
  ProgressBar bar("online", total);
  std::size_t done = 0;
  std::string online_json = "[";
  std::vector<RadiusSummary> summaries;
  std::string radius_list;
  for (double r : radii) radius_list += (radius_list.empty() ? "" : ", ") + fmt("%g", r);
  md << "### Online navigation (" << per_map << " problems per map, sensor radius " << radius_list
     << " cells)\n\nWalked/optimal over all problems counts a failed run at its step budget, "
     << fmt("%g", options.step_budget_factor) << "x the optimal moves.\n\n"
     << "| suite | sensor radius (cells) | planner | problems | success | walked/optimal mean (median) | "
        "walked/optimal all problems | step p50 us | step p99 us | nodes/step | peak memory B | "
        "revisits/problem | failures: stall / oscillation / timeout / other |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const SuiteSpec* s : chosen) {
    for (double radius : radii) {
      options.sensor_radius = radius;
      std::vector<std::vector<OnlineRun>> runs(planners.size());
      for (const auto& f : s->scenarios) {
        const std::string scen = shared + "/datasets/" + f;
        std::vector<Problem> ps;
        read_any_scen(scen, ps, error);
        const std::string map = find_map_for(scen, ps.front().map);
        std::vector<std::vector<OnlineRun>> file_runs;
        if (!run_suite_file(map, scen, per_map, planners, options, file_runs, error, &bar, done)) {
          std::fprintf(stderr, "\nbench_movingai: %s\n", error.c_str());
          return 1;
        }
        for (std::size_t k = 0; k < planners.size(); ++k)
          runs[k].insert(runs[k].end(), file_runs[k].begin(), file_runs[k].end());
      }
      for (std::size_t k = 0; k < planners.size(); ++k) {
        if (runs[k].empty()) continue;  // the planner does not run on this suite (hybrid_astar: 2-D only)
        const OnlineSummary sum = summarize(s->name, planners[k], runs[k]);
        summaries.push_back({radius, sum});
        online_json += (online_json.size() > 1 ? ", " : "") + summary_json(sum, options);
        md << "| " << s->name << " | " << fmt("%g", radius) << " | " << planners[k] << " | " << sum.problems
           << " | " << fmt("%.1f%%", 100.0 * sum.success_rate) << " | " << fmt("%.3f", sum.length_ratio_mean)
           << " (" << fmt("%.3f", sum.length_ratio_median) << ") | " << fmt("%.3f", sum.length_ratio_all_mean)
           << " | " << fmt("%.1f", sum.step_us_p50) << " | " << fmt("%.1f", sum.step_us_p99) << " | "
           << fmt("%.1f", sum.nodes_per_step) << " | " << sum.memory_bytes << " | "
           << fmt("%.2f", sum.revisits_mean) << " | " << sum.stalls << " / " << sum.oscillations << " / "
           << sum.timeouts << " / "
           << (sum.reachable - sum.successes - sum.stalls - sum.oscillations - sum.timeouts) << " |\n";
      }
    }
  }
  bar.finish();
  online_json += "]";
  md << "\n";

  // --- paper_tables
  std::string paper_json, paper_md;
  run_paper_tables(planners, paper_json, paper_md);
  md << paper_md;

  std::ofstream out(json);
  out << "{\"astar_oracle\": " << oracle_json << ",\n \"online\": " << online_json
      << ",\n \"paper_tables\": " << paper_json << "}\n";
  if (!out) {
    std::fprintf(stderr, "bench_movingai: cannot write %s\n", json.c_str());
    return 1;
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  if (markdown != "none") {
    char date[64];
    const std::time_t now = std::time(nullptr);
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    const std::string commit =
        run_command("git -C " CELLA_SOURCE_DIR " describe --always --dirty 2>/dev/null");
    std::ostringstream block;
    block << "<!-- bench:begin (generated by bench_movingai; edit outside this block) -->\n"
          << "Machine: " << machine() << ". Date: " << date << ". Commit: " << commit << ". Run time "
          << fmt("%.0f", secs) << " s. Command: `";
    for (int i = 0; i < argc; ++i) block << (i ? " " : "") << basename_of(argv[i]);
    block << "`.\n\n" << md.str() << "<!-- bench:end -->";
    std::string text;
    {
      std::ifstream in(markdown);
      std::stringstream ss;
      ss << in.rdbuf();
      text = ss.str();
    }
    const auto b = text.find("<!-- bench:begin"), e = text.find("<!-- bench:end -->");
    if (b != std::string::npos && e != std::string::npos && e > b) {
      text.replace(b, e + std::string("<!-- bench:end -->").size() - b, block.str());
    } else {
      text += "\n" + block.str() + "\n";
    }
    std::ofstream mo(markdown);
    mo << text;
    std::fprintf(stderr, "bench_movingai: wrote %s and %s\n", json.c_str(), markdown.c_str());
  }
  if (print_missed_goals(summaries, oracle_mode != "none", oracle_mismatches) == 0)
    std::printf("bench_movingai: every goal checked is met\n");
  return 0;
}
