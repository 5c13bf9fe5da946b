// cella-sim: runs scenario files through the closed-loop simulator and writes summary.json,
// per-run trajectories and plots. Exit status: 0 every run succeeded, 1 a run failed (collision,
// timeout, gave up), 2 a bad command line or scenario file (nothing was run).
#include <CLI/CLI.hpp>

#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "cella/sim/output.hpp"
#include "cella/sim/run.hpp"
#include "cella/sim/scenario.hpp"

#ifndef CELLA_PLOT_SCRIPT
#define CELLA_PLOT_SCRIPT "host_sim/plot/plot_run.py"
#endif

namespace {

void progress(std::size_t done, std::size_t total, const std::string& what) {
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(kWidth * done / total);
  std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu %-40.40s", filled, "##############################",
               kWidth - filled, "", done, total, what.c_str());
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

std::string shell_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "cella-sim: fly (or drive) scenario files through the closed-loop simulator.\n"
      "The world, sensors, pose estimate and vehicle are simulated; the planning stack is the\n"
      "firmware's own, on a virtual clock, so a run is deterministic for its seed and runs much\n"
      "faster than real time. Scenario format: host_sim/README.md, section \"Scenario format\".\n\n"
      "Examples:\n"
      "  cella-sim run host_sim/scenarios/wall.yaml --out out/wall\n"
      "  cella-sim run host_sim/scenarios/*.yaml --out out/demo --seed 7\n"
      "  cella-sim check my_scenario.yaml\n\n"
      "Exit status: 0 every run succeeded, 1 a run failed (collision, timeout, no way),\n"
      "2 a bad command line or scenario file (then nothing is run)."};
  app.require_subcommand(1);

  std::vector<std::string> files;
  std::string out_dir;
  std::uint64_t seed = 0;
  bool no_plots = false, quiet = false;

  auto* run = app.add_subcommand("run",
                                 "Run scenarios; write DIR/summary.json and one folder per scenario\n"
                                 "(trajectory.csv, world.json, map.csv, top.png, side.png).");
  run->add_option("scenarios", files, "Scenario files (YAML)")->required()->check(CLI::ExistingFile);
  run->add_option("--out,-o", out_dir, "Output folder (created)")->required();
  auto* seed_opt =
      run->add_option("--seed,-s", seed, "Seed for every scenario (default: each file's own `seed`)");
  run->add_flag("--no-plots", no_plots, "Skip the matplotlib plots");
  run->add_flag("--quiet,-q", quiet, "No progress bar or per-run lines");

  auto* check =
      app.add_subcommand("check", "Only read and check scenario files (exit 2 on the first bad one)");
  check->add_option("scenarios", files, "Scenario files (YAML)")->required()->check(CLI::ExistingFile);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  std::vector<cella::sim::Scenario> scenarios;
  for (const auto& f : files) {
    try {
      scenarios.push_back(cella::sim::load_scenario(f));
    } catch (const cella::sim::ScenarioError& e) {
      std::cerr << "cella-sim: " << e.what() << "\n";
      return 2;
    }
  }
  if (check->parsed()) {
    for (const auto& s : scenarios) std::cout << s.file << ": ok (" << s.name << ")\n";
    return 0;
  }

  const bool bar = !quiet && scenarios.size() > 1;
  std::vector<cella::sim::RunResult> results;
  std::filesystem::create_directories(out_dir);
  bool all_ok = true;
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    const auto& s = scenarios[i];
    const std::string stem = std::filesystem::path(s.file).stem().string();
    if (bar) progress(i, scenarios.size(), stem);
    cella::sim::RunOptions opt;
    opt.capture_dir = out_dir + "/" + stem;
    cella::sim::RunResult r;
    try {
      r = cella::sim::run_scenario(s, seed_opt->count() ? seed : s.seed, opt);
      cella::sim::write_run_files(opt.capture_dir, s, r);
    } catch (const std::exception& e) {
      if (bar) std::fprintf(stderr, "\n");
      std::cerr << "cella-sim: " << e.what() << "\n";
      return 2;
    }
    if (!no_plots) {
      const std::string cmd =
          "/usr/bin/python3 " + shell_quote(CELLA_PLOT_SCRIPT) + " " + shell_quote(opt.capture_dir);
      if (std::system(cmd.c_str()) != 0) std::cerr << "cella-sim: warning: plotting " << stem << " failed\n";
    }
    all_ok = all_ok && r.success;
    if (!quiet) {
      if (bar) std::fprintf(stderr, "\r%*s\r", 120, "");
      std::fprintf(stderr, "%-28s %-8s %s  collisions %d  path %.1f m  time %.1f s  (%.0fx real time)\n",
                   stem.c_str(), r.outcome.c_str(), r.success ? "ok  " : "FAIL", r.collisions,
                   r.path_length_m, r.mission_time_s,
                   r.wall_time_s > 0 ? r.mission_time_s / r.wall_time_s : 0.0);
    }
    results.push_back(std::move(r));
    cella::sim::write_summary(out_dir, results, seed_opt->count() ? std::to_string(seed) : "per scenario");
  }
  if (bar) progress(scenarios.size(), scenarios.size(), "done");
  return all_ok ? 0 : 1;
}
