#include "cella/baselines/online.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <unordered_set>

#include "cella/baselines/cell_astar_planner.hpp"
#include "cella/baselines/hybrid_astar_planner.hpp"

namespace cella::baselines {

void DStarLitePlanner::reset(const KnownGrid&, const Cell& start, const Cell& goal) {
  dstar_.reset(start, goal);
  first_ = true;
}

StepOutcome DStarLitePlanner::step(const KnownGrid&, const Cell& current,
                                   const std::vector<Cell>& newly_blocked) {
  StepOutcome out;
  const std::size_t before = dstar_.expanded();
  if (first_) {
    // Cells revealed before the first plan are already in the map: plain initial search.
    dstar_.cells_changed(current, {});
    first_ = false;
  } else {
    dstar_.cells_changed(current, newly_blocked);
  }
  const bool ok = dstar_.compute();
  out.nodes = dstar_.expanded() - before;
  if (ok) out.has_move = dstar_.next(out.next);
  return out;
}

void AStarReplanPlanner::reset(const KnownGrid&, const Cell&, const Cell& goal) {
  path_.clear();
  at_ = 0;
  goal_ = goal;
  peak_bytes_ = 0;
}

StepOutcome AStarReplanPlanner::step(const KnownGrid& known, const Cell& current,
                                     const std::vector<Cell>& newly_blocked) {
  StepOutcome out;
  bool replan = path_.empty() || at_ >= path_.size() || path_[at_] != current;
  if (!replan && !newly_blocked.empty()) {
    // Still legal on what is known now?
    const auto& ms = moves(known.assumed().three_d());
    for (std::size_t i = at_; i + 1 < path_.size() && !replan; ++i) {
      const Cell& a = path_[i];
      const Cell& b = path_[i + 1];
      for (const Move& m : ms) {
        if (a.x + m.dx == b.x && a.y + m.dy == b.y && a.z + m.dz == b.z) {
          if (!move_allowed(known.assumed(), a, m)) replan = true;
          break;
        }
      }
    }
  }
  if (replan) {
    PathResult r = astar_.plan(current, goal_, true);
    out.nodes = r.expanded;
    peak_bytes_ = std::max(peak_bytes_, r.bytes);
    if (!r.found || r.path.size() < 2) return out;
    path_ = std::move(r.path);
    at_ = 0;
  }
  out.has_move = true;
  out.next = path_[++at_];
  return out;
}

OnlineRun run_online(OnlinePlanner& planner, KnownGrid& known, GridAStar& oracle, const Cell& start,
                     const Cell& goal, const OnlineOptions& options) {
  OnlineRun run;
  const PathResult best = oracle.plan(start, goal, true);
  run.reachable = best.found;
  run.optimal = best.length;
  run.optimal_moves = best.found ? best.path.size() - 1 : 0;
  // Unreachable goals: enough steps to find that out (a planner must then say "no path").
  const std::size_t budget = run.reachable
                                 ? std::size_t(std::ceil(options.step_budget_factor *
                                                         double(std::max<std::size_t>(run.optimal_moves, 1))))
                                 : std::size_t(std::min<CellIndex>(known.truth().cells(), 1000000));
  run.step_budget = budget;
  known.reset();
  std::vector<Cell> newly_blocked;
  known.reveal(start, options.sensor_radius, nullptr);
  planner.reset(known, start, goal);
  std::unordered_set<CellIndex> visited;
  const Grid& truth = known.truth();
  visited.insert(truth.index(start));
  Cell cur = start;
  const auto& ms = moves(truth.three_d());
  // Second-half bookkeeping for classify_failure (the budget is known up front).
  const std::size_t late_from = budget / 2;
  std::unordered_set<CellIndex> late;
  run.closest_to_goal = octile(start, goal);
  while (cur != goal && run.steps < budget) {
    const bool is_late = run.steps >= late_from;
    const auto t0 = std::chrono::steady_clock::now();
    const StepOutcome s = planner.step(known, cur, newly_blocked);
    const auto t1 = std::chrono::steady_clock::now();
    run.step_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    run.nodes += s.nodes;
    run.peak_bytes = std::max(run.peak_bytes, planner.memory_bytes());
    ++run.steps;
    if (!s.has_move && s.hold) {
      ++run.holds;
      if (is_late) ++run.late_holds;
      newly_blocked.clear();
      continue;
    }
    if (!s.has_move) {
      run.no_path_claimed = true;
      break;
    }
    const Move* mv = nullptr;
    for (const Move& m : ms)
      if (cur.x + m.dx == s.next.x && cur.y + m.dy == s.next.y && cur.z + m.dz == s.next.z) mv = &m;
    if (mv == nullptr || !move_allowed(truth, cur, *mv)) {
      if (std::getenv("CELLA_BENCH_DEBUG"))
        std::fprintf(stderr, "collision: %s (%d,%d,%d) -> (%d,%d,%d) %s, target %s\n", planner.name(), cur.x,
                     cur.y, cur.z, s.next.x, s.next.y, s.next.z, mv ? "illegal move" : "not a neighbour",
                     truth.is_blocked(s.next) ? "blocked" : "free");
      run.collided = true;
      break;
    }
    run.walked += mv->cost;
    cur = s.next;
    if (!visited.insert(truth.index(cur)).second) ++run.revisits;
    if (is_late) {
      ++run.late_moves;
      late.insert(truth.index(cur));
    }
    run.closest_to_goal = std::min(run.closest_to_goal, octile(cur, goal));
    newly_blocked.clear();
    known.reveal(cur, options.sensor_radius, &newly_blocked);
  }
  run.success = cur == goal;
  run.distinct_cells = visited.size();
  run.late_distinct = late.size();
  run.failure = classify_failure(run);
  return run;
}

const char* failure_name(FailureKind k) {
  switch (k) {
    case FailureKind::None:
      return "none";
    case FailureKind::Collision:
      return "collision";
    case FailureKind::FalseNoPath:
      return "false_no_path";
    case FailureKind::Stall:
      return "stall";
    case FailureKind::Oscillation:
      return "oscillation";
    case FailureKind::Timeout:
      return "timeout";
    case FailureKind::LegitNoPath:
      return "legit_no_path";
  }
  return "?";
}

FailureKind classify_failure(const OnlineRun& r) {
  if (r.success) return FailureKind::None;
  if (r.collided) return FailureKind::Collision;
  if (!r.reachable) return r.no_path_claimed ? FailureKind::LegitNoPath : FailureKind::Timeout;
  if (r.no_path_claimed) return FailureKind::FalseNoPath;
  if (r.late_holds > r.late_moves) return FailureKind::Stall;
  if (5 * r.late_distinct < r.late_moves) return FailureKind::Oscillation;
  return FailureKind::Timeout;
}

namespace {
double percentile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}
}  // namespace

OnlineSummary summarize(const std::string& suite, const std::string& planner,
                        const std::vector<OnlineRun>& runs) {
  OnlineSummary s;
  s.suite = suite;
  s.planner = planner;
  s.problems = runs.size();
  std::vector<double> times, ratios;
  double revisits = 0.0, nodes = 0.0, all_ratios = 0.0;
  for (const OnlineRun& r : runs) {
    times.insert(times.end(), r.step_us.begin(), r.step_us.end());
    s.steps += r.steps;
    nodes += double(r.nodes);
    revisits += double(r.revisits);
    s.memory_bytes = std::max(s.memory_bytes, r.peak_bytes);
    if (r.collided) ++s.collisions;
    if (!r.reachable) {
      if (r.no_path_claimed) ++s.legit_failures;
      continue;
    }
    ++s.reachable;
    s.holds += r.holds;
    if (!r.success && !r.collided) ++(r.no_path_claimed ? s.false_no_path : s.out_of_steps);
    if (r.failure == FailureKind::Stall) ++s.stalls;
    if (r.failure == FailureKind::Oscillation) ++s.oscillations;
    if (r.failure == FailureKind::Timeout) ++s.timeouts;
    if (r.success) {
      ++s.successes;
      ratios.push_back(r.optimal > 0.0 ? r.walked / r.optimal : 1.0);
      all_ratios += ratios.back();
    } else {
      all_ratios += double(r.step_budget) / double(std::max<std::size_t>(r.optimal_moves, 1));
    }
  }
  s.success_rate = s.reachable ? double(s.successes) / double(s.reachable) : 1.0;
  if (s.reachable) s.length_ratio_all_mean = all_ratios / double(s.reachable);
  if (!ratios.empty()) {
    double sum = 0.0;
    for (double x : ratios) sum += x;
    s.length_ratio_mean = sum / double(ratios.size());
    s.length_ratio_median = percentile(ratios, 0.5);
  }
  s.step_us_p50 = percentile(times, 0.5);
  s.step_us_p99 = percentile(times, 0.99);
  s.step_us_max = times.empty() ? 0.0 : *std::max_element(times.begin(), times.end());
  s.nodes_per_step = s.steps ? nodes / double(s.steps) : 0.0;
  s.revisits_mean = runs.empty() ? 0.0 : revisits / double(runs.size());
  return s;
}

std::unique_ptr<OnlinePlanner> make_grid_planner(const std::string& name, const KnownGrid& known) {
  if (name == "dstar_lite") return std::make_unique<DStarLitePlanner>(known);
  if (name == "astar_replan") return std::make_unique<AStarReplanPlanner>(known);
  if (name == "cell_astar") return std::make_unique<CellAStarPlanner>(known);
  if (name == "cell_astar_paper") return std::make_unique<CellAStarPlanner>(known, true);
  if (name == "hybrid_astar" && !known.truth().three_d()) return std::make_unique<HybridAStarPlanner>(known);
  return nullptr;
}

}  // namespace cella::baselines
