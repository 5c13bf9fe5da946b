#include "paper_tables.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "bench_suite.hpp"
#include "cella/baselines/online.hpp"
#include "cella/profiles.hpp"
#include "cella/sim/run.hpp"
#include "cella/sim/scenario.hpp"
#include "sim_hybrid_car.hpp"

namespace cella::bench {

using namespace cella::baselines;

namespace {

// Our stand-in for the paper's unpublished MATLAB grid of the D* Lite comparison: 70 x 70
// cells, start (2, 2), walls with gaps and blocks, deterministic. Goals (15,25), (41,25),
// (55,65) are the paper's.
Grid dstar_table_world() {
  Grid g;
  g.resize(70, 70, 1);
  auto block = [&](int x0, int y0, int x1, int y1) {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) g.blocked[g.index({x, y, 0})] = 1;
  };
  block(0, 12, 20, 13);   // wall across the west side, open to the east
  block(8, 20, 30, 21);   // second wall, gap on the west
  block(35, 5, 36, 40);   // north-south wall, open at the north end
  block(20, 30, 60, 31);  // long east-west wall, gap on both ends
  block(45, 40, 46, 62);  // wall before the far goal
  block(50, 50, 64, 51);
  block(24, 45, 32, 53);  // blocks
  block(10, 40, 16, 46);
  block(55, 10, 60, 22);
  return g;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

namespace {

struct SimRow {
  std::string planner;
  sim::RunResult r;
};

// The paper limited hybrid A*'s search so that it visits about as many nodes as Cell A*: 3
// expansions generate about 30 nodes (Cell A*'s car evaluates 16-21 per step here).
constexpr std::size_t kMatchedExpansions = 3;

SimRow run_sim(const std::string& scenario_file, const std::string& planner) {
  const sim::Scenario s =
      sim::load_scenario(std::string(CELLA_SOURCE_DIR) + "/host_sim/scenarios/" + scenario_file);
  sim::RunOptions opt;
  if (planner == "hybrid_astar")
    opt.planner = [](const sim::Scenario& sc) { return make_sim_hybrid_car(sc, hybrid_budget()); };
  if (planner == "hybrid_astar_matched")
    opt.planner = [](const sim::Scenario& sc) { return make_sim_hybrid_car(sc, kMatchedExpansions); };
  sim::Scenario run = s;
  if (planner == "cell_astar_paper")
    run.planner.profile =
        run.vehicle == sim::VehicleKind::Car ? profile::PaperCar::kName : profile::PaperUav::kName;
  SimRow row{planner, sim::run_scenario(run, run.seed, opt)};
  row.r.planner = planner;
  return row;
}

double mean_nodes(const sim::RunResult& r) {
  return r.plan_steps ? double(r.nodes_evaluated) / double(r.plan_steps) : 0.0;
}

std::string outcome_of(const sim::RunResult& r) {
  return r.outcome + (r.collisions ? ", " + std::to_string(r.collisions) + " contacts" : std::string());
}

// The car table (the paper's three goals, our scenario worlds) and the drone runs, in the
// simulator's closed loop. Paper figures: docs/cell-astar.md section 6.
void sim_tables(const std::vector<std::string>& planners, std::ostringstream& js, std::ostringstream& md) {
  struct CarGoal {
    int x, y;
    const char* file;
    double paper_cell[3];
    double paper_hybrid[3];  // negative: failed
  };
  const CarGoal goals[3] = {{6, 60, "car_goal_6_60.yaml", {40.53, 80.01, 30.5}, {47.43, 86.5, 31.1}},
                            {15, 50, "car_goal_15_50.yaml", {46.33, 91.93, 27.79}, {-1, -1, -1}},
                            {30, 43, "car_goal_30_43.yaml", {43.67, 87.08, 27.96}, {53.293, 91.5, 29.56}}};
  md << "\n### Paper table: Cell A* vs local hybrid A* (car, simulator closed loop)\n\n"
        "host_sim/scenarios/car_goal_*.yaml (our obstacle fields; the paper's are not published), the "
        "firmware's CarNavigator (Cell A*) and local hybrid A* (host_sim/baselines/src/hybrid_astar.cpp, "
        "bicycle "
        "model, "
     << hybrid_budget() << " expansions per period; hybrid_astar_matched: " << kMatchedExpansions
     << ", about as many nodes per step as Cell A*, as the paper ran it; horizon = the scanner's range) on "
        "the "
        "same scanner and VoxelRing map. "
        "Time = mission (simulated) time; path = driven length; nodes = mean nodes evaluated per planning "
        "step. "
        "Paper: MATLAB.\n\n"
        "| goal | planner | outcome | time (s) | path (m) | nodes/step | paper: time (s) | paper: path (m) | "
        "paper: nodes |\n|---|---|---|---|---|---|---|---|---|\n";
  js << ", \"cell_astar_vs_hybrid_astar\": [";
  bool first = true;
  for (const CarGoal& g : goals) {
    for (const std::string name :
         {"cell_astar", "cell_astar_paper", "hybrid_astar", "hybrid_astar_matched"}) {
      const std::string base = name == "hybrid_astar_matched" ? "hybrid_astar"
                               : name == "cell_astar_paper"   ? "cell_astar"
                                                              : name;
      if (std::find(planners.begin(), planners.end(), base) == planners.end()) continue;
      const SimRow row = run_sim(g.file, name);
      const double* paper = name.rfind("cell_astar", 0) == 0 ? g.paper_cell : g.paper_hybrid;
      const bool paper_failed = paper[0] < 0.0;
      js << (first ? "" : ", ") << "{\"goal\": [" << g.x << ", " << g.y
         << "], \"planner\": " << json_string(name) << ", \"outcome\": " << json_string(row.r.outcome)
         << ", \"success\": " << (row.r.success ? "true" : "false")
         << ", \"collisions\": " << row.r.collisions << ", \"time_s\": " << json_number(row.r.mission_time_s)
         << ", \"path_length_m\": " << json_number(row.r.path_length_m)
         << ", \"average_nodes\": " << json_number(mean_nodes(row.r))
         << ", \"step_us_p99\": " << json_number(row.r.plan_step_us.p99) << ", \"paper\": "
         << (paper_failed ? std::string("\"failed\"")
                          : "[" + json_number(paper[0]) + ", " + json_number(paper[1]) + ", " +
                                json_number(paper[2]) + "]")
         << "}";
      first = false;
      md << "| (" << g.x << ", " << g.y << ") | " << name << " | " << outcome_of(row.r) << " | "
         << fmt("%.1f", row.r.mission_time_s) << " | " << fmt("%.1f", row.r.path_length_m) << " | "
         << fmt("%.1f", mean_nodes(row.r)) << " | "
         << (paper_failed ? std::string("failed (stuck)") : fmt("%.2f", paper[0])) << " | "
         << (paper_failed ? std::string("-") : fmt("%.2f", paper[1])) << " | "
         << (paper_failed ? std::string("-") : fmt("%.2f", paper[2])) << " |\n";
    }
  }
  js << "]";
  // Drone runs: Cell A* only (the paper has no baseline there).
  struct DroneRun {
    const char* name;
    const char* file;
    double paper_distance, paper_time, paper_nodes;
  };
  const DroneRun runs[2] = {{"wall", "wall.yaml", 7.0, 22.2319, 13000},
                            {"long distance", "long_distance.yaml", 45.44, 98.6619, 91000}};
  md << "\n### Paper table: drone runs (simulator closed loop, Cell A*)\n\n"
        "host_sim/scenarios/wall.yaml and long_distance.yaml, the firmware's UavNavigator on a VoxelRing fed "
        "by the "
        "simulated depth camera (the paper: Gazebo + PX4, stereo camera). Nodes = total nodes evaluated over "
        "the "
        "flight.\n\n"
        "| run | planner | outcome | straight line (m) | path (m) | time (s) | nodes | paper: distance (m) | "
        "paper: time (s) | paper: nodes |\n|---|---|---|---|---|---|---|---|---|---|\n";
  js << ", \"drone_runs\": [";
  first = true;
  if (std::find(planners.begin(), planners.end(), "cell_astar") != planners.end()) {
    for (const DroneRun& d : runs) {
      for (const std::string name : {"cell_astar_paper", "cell_astar"}) {
        const SimRow row = run_sim(d.file, name);
        js << (first ? "" : ", ") << "{\"run\": " << json_string(d.name)
           << ", \"planner\": " << json_string(name) << ", \"outcome\": " << json_string(row.r.outcome)
           << ", \"success\": " << (row.r.success ? "true" : "false")
           << ", \"collisions\": " << row.r.collisions
           << ", \"distance_m\": " << json_number(row.r.straight_line_m)
           << ", \"path_length_m\": " << json_number(row.r.path_length_m)
           << ", \"time_s\": " << json_number(row.r.mission_time_s)
           << ", \"nodes\": " << row.r.nodes_evaluated
           << ", \"paper\": {\"distance_m\": " << json_number(d.paper_distance)
           << ", \"time_s\": " << json_number(d.paper_time) << ", \"nodes\": " << json_number(d.paper_nodes)
           << "}}";
        first = false;
        md << "| " << d.name << " | " << name << " | " << outcome_of(row.r) << " | "
           << fmt("%.2f", row.r.straight_line_m) << " | " << fmt("%.1f", row.r.path_length_m) << " | "
           << fmt("%.1f", row.r.mission_time_s) << " | " << row.r.nodes_evaluated << " | " << d.paper_distance
           << " | " << d.paper_time << " | " << d.paper_nodes << " |\n";
      }
    }
  }
  js << "]";
  md << "\n";
}

}  // namespace

void run_paper_tables(const std::vector<std::string>& planners, std::string& json, std::string& markdown) {
  const Grid world = dstar_table_world();
  KnownGrid known(world);
  GridAStar oracle(world);
  const Cell start{2, 2, 0};
  const Cell goals[3] = {{15, 25, 0}, {41, 25, 0}, {55, 65, 0}};
  const double paper_time[2][3] = {{0.12, 0.13, 0.25}, {1.45, 6.12, 2.07}};
  const int paper_nodes[2][3] = {{115, 230, 403}, {110, 206, 331}};
  std::ostringstream js, md;
  md << "### Paper table: Cell A* vs D* Lite (2-D 8-connected grid)\n\n"
        "Our 70x70 stand-in world (host_sim/bench_movingai/paper_tables.cpp; the paper's map is not "
        "published), "
        "start (2,2), sensor radius 5 cells. Total search time = the sum of the planner's step times "
        "(compute only, this machine); the paper's are MATLAB. Path length = cells visited.\n\n"
        "| planner | goal | total search time (s) | path length (nodes) | optimal (nodes) | paper: time (s) "
        "| paper: nodes |\n"
        "|---|---|---|---|---|---|---|\n";
  js << "{\"cell_astar_vs_dstar_lite\": [";
  bool first = true;
  // cell_astar_paper: the planner as published (paper_uav), beside cella's (tx2_uav).
  for (const std::string name : {"cell_astar_paper", "cell_astar", "dstar_lite"}) {
    bool wanted = false;
    for (const auto& p : planners) wanted |= p == name || (name == "cell_astar_paper" && p == "cell_astar");
    if (!wanted) continue;
    const int row = name == "dstar_lite" ? 1 : 0;
    auto planner = planner_factory(name)(known);
    for (int k = 0; k < 3; ++k) {
      const OnlineRun r = run_online(*planner, known, oracle, start, goals[k], OnlineOptions{});
      double total = 0.0;
      for (double us : r.step_us) total += us;
      const PathResult best = oracle.plan(start, goals[k], true);
      js << (first ? "" : ", ") << "{\"planner\": " << json_string(name) << ", \"goal\": [" << goals[k].x
         << ", " << goals[k].y << "], \"success\": " << (r.success ? "true" : "false")
         << ", \"total_search_s\": " << json_number(total * 1e-6)
         << ", \"path_nodes\": " << (r.success ? r.steps - r.holds + 1 : 0)
         << ", \"optimal_nodes\": " << best.path.size()
         << ", \"paper_total_search_s\": " << json_number(paper_time[row][k])
         << ", \"paper_path_nodes\": " << paper_nodes[row][k] << "}";
      first = false;
      md << "| " << name << " | (" << goals[k].x << ", " << goals[k].y << ") | " << fmt("%.4f", total * 1e-6)
         << " | " << (r.success ? std::to_string(r.steps - r.holds + 1) : std::string("failed")) << " | "
         << best.path.size() << " | " << paper_time[row][k] << " | " << paper_nodes[row][k] << " |\n";
    }
  }
  js << "]";
  sim_tables(planners, js, md);
  js << "}";
  json = js.str();
  markdown = md.str();
}

}  // namespace cella::bench
