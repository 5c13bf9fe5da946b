#include "paper_tables.hpp"

#include <cstdio>
#include <sstream>

#include "bench_suite.hpp"
#include "cella/baselines/online.hpp"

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
  for (const std::string name : {"cell_astar", "dstar_lite"}) {
    bool wanted = false;
    for (const auto& p : planners) wanted |= p == name;
    if (!wanted) continue;
    const int row = name == "cell_astar" ? 0 : 1;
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
  js << "], \"cell_astar_vs_hybrid_astar\": {\"status\": \"not run: local hybrid A* is not built yet\", "
        "\"paper\": [{\"goal\": [6, 60], \"cell_astar\": [40.53, 80.01, 30.5], \"hybrid_astar\": [47.43, "
        "86.5, 31.1]}, "
        "{\"goal\": [15, 50], \"cell_astar\": [46.33, 91.93, 27.79], \"hybrid_astar\": \"failed\"}, "
        "{\"goal\": [30, 43], \"cell_astar\": [43.67, 87.08, 27.96], \"hybrid_astar\": [53.293, 91.5, "
        "29.56]}], "
        "\"columns\": [\"time_s\", \"path_length_m\", \"average_nodes\"]}, "
        "\"drone_runs\": {\"status\": \"not run here: see the simulator's flights (issue 7)\", "
        "\"paper\": [{\"run\": \"wall\", \"distance_m\": 7, \"time_s\": 22.2319, \"nodes\": 13000}, "
        "{\"run\": \"long distance\", \"distance_m\": 45.44, \"time_s\": 98.6619, \"nodes\": 91000}]}}";
  md << "\nCell A* vs local hybrid A* (car; goals (6,60), (15,50), (30,43)) and the drone runs: not run by "
        "this benchmark yet (no local hybrid A* baseline was built in time); the JSON carries the paper's "
        "figures.\n\n";
  json = js.str();
  markdown = md.str();
}

}  // namespace cella::bench
