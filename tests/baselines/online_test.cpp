// The sensor-revealed known map, D* Lite and the online harness on generated and shipped worlds.
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "cella/baselines/cell_astar_planner.hpp"
#include "cella/baselines/dstar_lite.hpp"
#include "cella/baselines/known_grid.hpp"
#include "cella/baselines/movingai.hpp"
#include "cella/baselines/online.hpp"

namespace {

using namespace cella::baselines;
using cella::Occupancy;
using cella::Vec3;

Grid random_grid(int nx, int ny, int nz, double density, unsigned seed) {
  Grid g;
  g.resize(nx, ny, nz);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (auto& b : g.blocked) b = u(rng) < density ? 1 : 0;
  return g;
}

TEST(KnownGrid, RevealsOnlyWithinTheSensorRadius) {
  Grid g;
  g.resize(20, 20, 1);
  g.blocked[g.index({10, 13, 0})] = 1;
  g.blocked[g.index({10, 16, 0})] = 1;
  KnownGrid k(g);
  EXPECT_EQ(k.state({10, 10, 0}), Occupancy::Unknown);
  std::vector<Cell> blocked;
  k.reveal({10, 10, 0}, 3.0, &blocked);
  ASSERT_EQ(blocked.size(), 1u);  // (10,13) at distance 3, (10,16) beyond
  EXPECT_EQ(blocked[0], (Cell{10, 13, 0}));
  EXPECT_EQ(k.state({10, 13, 0}), Occupancy::Occupied);
  EXPECT_EQ(k.state({13, 10, 0}), Occupancy::Free);
  EXPECT_EQ(k.state({13, 11, 0}), Occupancy::Unknown);  // sqrt(10) > 3
  EXPECT_EQ(k.state({10, 16, 0}), Occupancy::Unknown);
  EXPECT_TRUE(k.assumed().is_blocked({10, 13, 0}));
  EXPECT_FALSE(k.assumed().is_blocked({10, 16, 0}));  // unknown is assumed free
  blocked.clear();
  k.reveal({10, 10, 0}, 3.0, &blocked);
  EXPECT_TRUE(blocked.empty());                         // nothing new
  EXPECT_EQ(k.state({-1, 0, 0}), Occupancy::Occupied);  // the border is a known wall
}

TEST(KnownGrid, AnswersTheMapQueryConcept) {
  Grid g;
  g.resize(10, 10, 1);
  g.blocked[g.index({5, 4, 0})] = 1;
  KnownGrid k(g, 0.5f);  // 0.5 m cells
  k.reveal({4, 4, 0}, 4.0, nullptr);
  EXPECT_FLOAT_EQ(k.resolution(), 0.5f);
  EXPECT_EQ(k.at(Vec3(2.7f, 2.2f, 0.0f)), Occupancy::Occupied);  // cell (5,4)
  EXPECT_EQ(k.at(Vec3(2.2f, 2.2f, 0.0f)), Occupancy::Free);
  EXPECT_EQ(k.at(Vec3(4.9f, 4.9f, 0.0f)), Occupancy::Unknown);
  EXPECT_TRUE(k.in_window(Vec3(4.9f, 4.9f, 0.0f)));
  EXPECT_FALSE(k.in_window(Vec3(5.1f, 1.0f, 0.0f)));
  EXPECT_EQ(k.at(Vec3(5.1f, 1.0f, 0.0f)), Occupancy::Occupied);
  // around: (2.25, 2.25) is the centre of (4,4); its east neighbour is blocked 0.25 m away.
  EXPECT_EQ(k.around(Vec3(2.25f, 2.25f, 0.0f), 0.2f), Occupancy::Free);
  EXPECT_EQ(k.around(Vec3(2.25f, 2.25f, 0.0f), 0.3f), Occupancy::Occupied);
  // along: the diagonal (4,3)->(5,2) passes the corners of (5,3) and (4,2), both free.
  EXPECT_EQ(k.along(k.centre({4, 3, 0}), k.centre({5, 2, 0}), 0.0f), Occupancy::Free);
  // (4,4)->(5,3) touches the corner of the blocked (5,4): corner cutting, so Occupied.
  EXPECT_EQ(k.along(k.centre({4, 4, 0}), k.centre({5, 3, 0}), 0.0f), Occupancy::Occupied);
  // (4,3)->(4,5) runs 0.25 m west of the blocked cell's box.
  EXPECT_EQ(k.along(k.centre({4, 3, 0}), k.centre({4, 5, 0}), 0.0f), Occupancy::Free);
  EXPECT_EQ(k.along(k.centre({4, 3, 0}), k.centre({4, 5, 0}), 0.3f), Occupancy::Occupied);
  EXPECT_EQ(k.along(k.centre({3, 6, 0}), k.centre({3, 9, 0}), 0.0f), Occupancy::Unknown);
}

// D* Lite with everything known equals A* (integer costs round sqrt2/sqrt3 to 1.414/1.732).
TEST(DStarLite, MatchesAStarWithFullKnowledge) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const bool three_d = seed > 14;
    const Grid g = three_d ? random_grid(16, 16, 8, 0.25, seed) : random_grid(40, 30, 1, 0.3, seed);
    const Cell s{0, 0, 0}, t{g.nx - 1, g.ny - 1, g.nz - 1};
    Grid open = g;
    open.blocked[open.index(s)] = open.blocked[open.index(t)] = 0;
    GridAStar a(open);
    DStarLite d(open);
    d.reset(s, t);
    const PathResult r = a.plan(s, t, false);
    const bool found = d.compute();
    ASSERT_EQ(found, r.found) << seed;
    if (!found) continue;
    EXPECT_NEAR(double(d.g_start()) / 1000.0, r.length, 4e-4 * r.length) << seed;
  }
}

// The incremental repair must give the same g(start) as a fresh search on the same map.
TEST(DStarLite, RepairEqualsAFreshSearch) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const bool three_d = seed > 4;
    const Grid g = three_d ? random_grid(20, 20, 10, 0.2, seed) : random_grid(60, 60, 1, 0.3, seed);
    Grid truth = g;
    const Cell s{1, 1, 0}, t{g.nx - 2, g.ny - 2, three_d ? g.nz - 2 : 0};
    truth.blocked[truth.index(s)] = truth.blocked[truth.index(t)] = 0;
    KnownGrid known(truth);
    known.reveal(s, 3.0, nullptr);
    DStarLite d(known.assumed());
    d.reset(s, t);
    Cell cur = s;
    std::vector<Cell> changed;
    for (int step = 0; step < 400 && cur != t; ++step) {
      d.cells_changed(cur, changed);
      if (!d.compute()) break;
      DStarLite fresh(known.assumed());
      fresh.reset(cur, t);
      ASSERT_TRUE(fresh.compute());
      ASSERT_EQ(d.g_start(), fresh.g_start()) << "seed " << seed << " step " << step;
      Cell next;
      ASSERT_TRUE(d.next(next));
      cur = next;
      changed.clear();
      known.reveal(cur, 3.0, &changed);
    }
  }
}

TEST(OnlineHarness, GridPlannersReachTheGoalWithoutCollisions) {
  for (const std::string name : {"dstar_lite", "astar_replan"}) {
    for (unsigned seed = 1; seed <= 10; ++seed) {
      Grid g = random_grid(50, 50, 1, 0.25, seed);
      const Cell s{2, 2, 0}, t{47, 45, 0};
      g.blocked[g.index(s)] = g.blocked[g.index(t)] = 0;
      KnownGrid known(g);
      GridAStar oracle(g);
      auto planner = make_grid_planner(name, known);
      ASSERT_NE(planner, nullptr);
      const OnlineRun r = run_online(*planner, known, oracle, s, t, OnlineOptions{});
      EXPECT_FALSE(r.collided) << name << " " << seed;
      if (!r.reachable) {
        EXPECT_TRUE(r.no_path_claimed) << name << " " << seed;
        continue;
      }
      EXPECT_TRUE(r.success) << name << " " << seed;
      EXPECT_GE(r.walked, r.optimal - 1e-9);
      EXPECT_EQ(r.step_us.size(), r.steps);
    }
  }
}

TEST(OnlineHarness, UnreachableGoalIsReportedAsNoPath) {
  Grid g;
  g.resize(30, 30, 1);
  for (int x = 20; x <= 24; ++x)
    for (int y = 20; y <= 24; ++y)
      if (x == 20 || x == 24 || y == 20 || y == 24) g.blocked[g.index({x, y, 0})] = 1;
  KnownGrid known(g);
  GridAStar oracle(g);
  for (const std::string name : {"dstar_lite", "astar_replan"}) {
    auto planner = make_grid_planner(name, known);
    const OnlineRun r = run_online(*planner, known, oracle, {2, 2, 0}, {22, 22, 0}, OnlineOptions{});
    EXPECT_FALSE(r.reachable);
    EXPECT_FALSE(r.success);
    EXPECT_TRUE(r.no_path_claimed) << name;
    EXPECT_FALSE(r.collided);
  }
}

// Never moves and never gives up: every reachable problem fails at its step budget.
class HoldingPlanner final : public OnlinePlanner {
 public:
  const char* name() const override { return "holding"; }
  void reset(const KnownGrid&, const Cell&, const Cell&) override {}
  StepOutcome step(const KnownGrid&, const Cell&, const std::vector<Cell>&) override {
    StepOutcome out;
    out.hold = true;
    return out;
  }
  std::size_t memory_bytes() const override { return 0; }
};

// length_ratio_all_mean: successes at walked/optimal, failures at step budget / optimal moves,
// unreachable problems left out; length_ratio_mean stays over the successes only.
TEST(OnlineSummary, AllProblemsRatioCountsAFailureAtItsStepBudget) {
  Grid g;
  g.resize(8, 8, 1);
  for (int x = 4; x <= 6; ++x)  // a closed box around (5,5): unreachable
    for (int y = 4; y <= 6; ++y)
      if (x != 5 || y != 5) g.blocked[g.index({x, y, 0})] = 1;
  KnownGrid known(g);
  GridAStar oracle(g);
  OnlineOptions options;
  options.step_budget_factor = 2.5;
  const Cell start{1, 1, 0}, goal{4, 1, 0};  // 3 straight moves, length 3
  auto dstar = make_grid_planner("dstar_lite", known);
  HoldingPlanner holding;
  std::vector<OnlineRun> runs;
  runs.push_back(run_online(*dstar, known, oracle, start, goal, options));
  runs.push_back(run_online(holding, known, oracle, start, goal, options));
  runs.push_back(run_online(holding, known, oracle, start, {5, 5, 0}, options));
  ASSERT_TRUE(runs[0].success);
  EXPECT_DOUBLE_EQ(runs[0].walked, 3.0);
  ASSERT_FALSE(runs[1].success);
  EXPECT_EQ(runs[1].step_budget, 8u);  // ceil(2.5 * 3)
  EXPECT_EQ(runs[1].steps, 8u);
  ASSERT_FALSE(runs[2].reachable);
  const OnlineSummary s = summarize("box", "mixed", runs);
  EXPECT_EQ(s.reachable, 2u);
  EXPECT_EQ(s.successes, 1u);
  EXPECT_DOUBLE_EQ(s.length_ratio_mean, 1.0);
  EXPECT_DOUBLE_EQ(s.length_ratio_all_mean, (1.0 + 8.0 / 3.0) / 2.0);
  // Only failures: every reachable one at its budget ratio; nothing reachable: 0.
  const OnlineSummary f = summarize("box", "holding", {runs[1], runs[1]});
  EXPECT_DOUBLE_EQ(f.length_ratio_all_mean, 8.0 / 3.0);
  EXPECT_DOUBLE_EQ(f.length_ratio_mean, 0.0);
  EXPECT_DOUBLE_EQ(summarize("box", "holding", {runs[2]}).length_ratio_all_mean, 0.0);
}

// On a shipped map: the walked length is never below the scenario's optimum.
TEST(OnlineHarness, ShippedMazeWalkedLengthIsAtLeastOptimal) {
  const std::string dir = std::string(CELLA_SHARED_DIR) + "/datasets/movingai-2d/mapf/";
  Grid g;
  std::vector<Problem> ps;
  std::string err;
  ASSERT_TRUE(read_map(dir + "maze-32-32-2.map", g, err)) << err;
  ASSERT_TRUE(read_scen(dir + "maze-32-32-2-even-10.scen", ps, err)) << err;
  KnownGrid known(g);
  GridAStar oracle(g);
  auto planner = make_grid_planner("dstar_lite", known);
  for (std::size_t i = 0; i < ps.size(); i += 13) {
    const OnlineRun r = run_online(*planner, known, oracle, ps[i].start, ps[i].goal, OnlineOptions{});
    ASSERT_TRUE(r.reachable);
    EXPECT_TRUE(r.success) << i;
    EXPECT_NEAR(r.optimal, ps[i].optimal, 1e-4 * std::max(1.0, ps[i].optimal));
    EXPECT_GE(r.walked, ps[i].optimal - 1e-6);
  }
}

}  // namespace

namespace {

// Cell A* through the same harness: it never makes an illegal move, reaches a goal across an
// open grid on a straight line, and its memory is constant in the map size.
TEST(CellAStarInHarness, NoIllegalMovesAndConstantMemory) {
  std::size_t reached = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    cella::baselines::Grid g = random_grid(60, 60, 1, 0.1, seed);
    const cella::baselines::Cell s{2, 2, 0}, t{55, 50, 0};
    g.blocked[g.index(s)] = g.blocked[g.index(t)] = 0;
    cella::baselines::KnownGrid known(g);
    cella::baselines::GridAStar oracle(g);
    auto planner = cella::baselines::make_grid_planner("cell_astar", known);
    ASSERT_NE(planner, nullptr);
    const auto r =
        cella::baselines::run_online(*planner, known, oracle, s, t, cella::baselines::OnlineOptions{});
    EXPECT_FALSE(r.collided) << seed;
    reached += r.success;
  }
  EXPECT_GE(reached, 8u);  // 10 % clutter: Cell A* should nearly always get through
  cella::baselines::Grid open;
  open.resize(40, 40, 1);
  cella::baselines::KnownGrid known(open);
  cella::baselines::GridAStar oracle(open);
  auto planner = cella::baselines::make_grid_planner("cell_astar", known);
  const auto r = cella::baselines::run_online(*planner, known, oracle, {1, 1, 0}, {38, 1, 0}, {});
  ASSERT_TRUE(r.success);
  EXPECT_NEAR(r.walked, 37.0, 1e-9);  // straight along the start-goal line
  cella::baselines::Grid big;
  big.resize(400, 400, 1);
  cella::baselines::KnownGrid known_big(big);
  EXPECT_EQ(cella::baselines::make_grid_planner("cell_astar", known_big)->memory_bytes(),
            planner->memory_bytes());
}

}  // namespace

namespace {

// The dead-end escape on shipped Moving AI problems that the known-free frontier escape
// (escape_through_unknown off) loses to stalls: a diagonal wall across a Boston street and a
// den520d corridor. Through Unknown, with learning, Cell A* arrives within the benchmark's 10x
// step budget; with the frontier escape it runs out.
TEST(CellAStarEscape, ShippedStallsArriveThroughUnknownAndNotWithTheFrontierEscape) {
  struct Case {
    const char* map;
    const char* scen;
    int line;
  };
  const Case cases[] = {{"mapf/Boston_0_256.map", "mapf/Boston_0_256-even-10.scen", 902},
                        {"mapf/den520d.map", "mapf/den520d-even-1.scen", 378}};
  const std::string dir = std::string(CELLA_SHARED_DIR) + "/datasets/movingai-2d/";
  for (const Case& c : cases) {
    Grid g;
    std::vector<Problem> ps;
    std::string err;
    ASSERT_TRUE(read_map(dir + c.map, g, err)) << err;
    ASSERT_TRUE(read_scen(dir + c.scen, ps, err)) << err;
    const Problem* p = nullptr;
    for (const Problem& q : ps)
      if (q.line == c.line) p = &q;
    ASSERT_NE(p, nullptr) << c.scen << " line " << c.line;
    KnownGrid known(g);
    GridAStar oracle(g);
    cella::CellSearchConfig cfg = CellAStarPlanner::grid_config(known.resolution(), true);
    cfg.escape_through_unknown = true;
    // On the heap: the planner holds the TX2 profile's route guidance (28 MiB).
    auto now = std::make_unique<CellAStarPlanner>(known, cfg);
    const OnlineRun r = run_online(*now, known, oracle, p->start, p->goal, OnlineOptions{});
    std::printf("%s line %d through unknown: success %d steps %zu held %zu walked %.1f optimal %.1f\n", c.map,
                c.line, r.success, r.steps, r.holds, r.walked, r.optimal);
    EXPECT_TRUE(r.success) << c.map << " line " << c.line;
    EXPECT_FALSE(r.collided);
    EXPECT_LT(r.walked, 3.0 * r.optimal);
    cfg.escape_through_unknown = false;
    auto before = std::make_unique<CellAStarPlanner>(known, cfg);
    const OnlineRun b = run_online(*before, known, oracle, p->start, p->goal, OnlineOptions{});
    std::printf("%s line %d frontier escape: success %d steps %zu held %zu\n", c.map, c.line, b.success,
                b.steps, b.holds);
    EXPECT_FALSE(b.success) << c.map << " line " << c.line;
    EXPECT_FALSE(b.collided);
    EXPECT_GT(b.holds, b.steps / 2);  // it stalled: held more than it moved
  }
}

}  // namespace
