// The online navigation harness: a planner drives cell by cell from start to goal knowing only
// what the sensor (radius R cells) has revealed, on a KnownGrid. Each step: reveal around the
// vehicle, ask the planner for the next cell (timed), check the move against the TRUE map (a
// move into a blocked cell or across a blocked corner is a collision and ends the run), move.
// Success: the goal is reached within 10 x the optimal number of moves. When the oracle finds no
// path, the run has up to one step per cell and counts as a legitimate failure only if the planner
// says "no path". Host only.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "cella/baselines/astar.hpp"
#include "cella/baselines/dstar_lite.hpp"
#include "cella/baselines/known_grid.hpp"

namespace cella::baselines {

struct StepOutcome {
  bool has_move = false;  // false: the planner reports no path (or gives up), unless `hold`
  bool hold = false;      // no move this step, but the planner is still working (Cell A* escape)
  Cell next;
  std::size_t nodes = 0;  // nodes expanded / evaluated in this step
};

/// What the harness drives. Implementations see the world only through the KnownGrid.
class OnlinePlanner {
 public:
  virtual ~OnlinePlanner() = default;
  [[nodiscard]] virtual const char* name() const = 0;
  /// New problem on `known` (already revealed around start).
  virtual void reset(const KnownGrid& known, const Cell& start, const Cell& goal) = 0;
  /// One step from `current`; `newly_blocked` lists the cells found blocked since the last step.
  virtual StepOutcome step(const KnownGrid& known, const Cell& current,
                           const std::vector<Cell>& newly_blocked) = 0;
  /// Bytes of planner state now (containers' capacity); the harness keeps the peak.
  [[nodiscard]] virtual std::size_t memory_bytes() const = 0;
};

/// D* Lite on known.assumed() (integer costs). Replans only when cells turn out blocked.
class DStarLitePlanner final : public OnlinePlanner {
 public:
  explicit DStarLitePlanner(const KnownGrid& known) : dstar_(known.assumed()) {}
  const char* name() const override { return "dstar_lite"; }
  void reset(const KnownGrid& known, const Cell& start, const Cell& goal) override;
  StepOutcome step(const KnownGrid& known, const Cell& current,
                   const std::vector<Cell>& newly_blocked) override;
  std::size_t memory_bytes() const override { return dstar_.bytes(); }

 private:
  DStarLite dstar_;
  bool first_ = true;
};

/// Repeated A* on known.assumed(): plans from scratch when the current path meets a newly
/// blocked cell (or at the start), else follows it.
class AStarReplanPlanner final : public OnlinePlanner {
 public:
  explicit AStarReplanPlanner(const KnownGrid& known) : astar_(known.assumed()) {}
  const char* name() const override { return "astar_replan"; }
  void reset(const KnownGrid& known, const Cell& start, const Cell& goal) override;
  StepOutcome step(const KnownGrid& known, const Cell& current,
                   const std::vector<Cell>& newly_blocked) override;
  std::size_t memory_bytes() const override { return peak_bytes_ + path_.capacity() * sizeof(Cell); }

 private:
  GridAStar astar_;
  std::vector<Cell> path_;
  std::size_t at_ = 0;
  Cell goal_;
  std::size_t peak_bytes_ = 0;
};

struct OnlineOptions {
  double sensor_radius = 5.0;  // cells
  double step_budget_factor = 10.0;
  bool print_failures = false;  // run_suite_file: one stderr line per failed run
};

/// Why a run failed (classify_failure). The out-of-steps ones are told apart by what the
/// vehicle did in the second half of its step budget: Stall, it mostly held (no move);
/// Oscillation, it kept moving over a few cells (distinct cells < 1/5 of its moves there);
/// Timeout, it kept reaching new cells but not the goal in 10x the optimal moves.
enum class FailureKind { None, Collision, FalseNoPath, Stall, Oscillation, Timeout, LegitNoPath };
const char* failure_name(FailureKind k);

struct OnlineRun {
  bool reachable = true;  // the oracle found a path
  bool success = false;   // goal reached within budget
  bool no_path_claimed = false;
  bool collided = false;
  std::size_t steps = 0;
  std::size_t holds = 0;  // steps without a move
  std::size_t optimal_moves = 0;
  std::size_t step_budget = 0;  // steps allowed: ceil(step_budget_factor * optimal_moves) when reachable
  double walked = 0.0, optimal = 0.0;
  std::size_t revisits = 0;
  std::size_t distinct_cells = 0;  // cells ever occupied
  std::size_t late_moves = 0;      // moves in the second half of the steps
  std::size_t late_holds = 0;      // holds in the second half
  std::size_t late_distinct = 0;   // distinct cells occupied in the second half
  double closest_to_goal = 0.0;    // least octile distance to the goal reached, cells
  FailureKind failure = FailureKind::None;
  std::size_t nodes = 0;
  std::size_t peak_bytes = 0;
  std::vector<double> step_us;
};

/// Runs one problem with `planner`. `oracle` is full-knowledge A* on known.truth(). O(steps * plan).
OnlineRun run_online(OnlinePlanner& planner, KnownGrid& known, GridAStar& oracle, const Cell& start,
                     const Cell& goal, const OnlineOptions& options);

/// The FailureKind of a finished run (see FailureKind). O(1).
FailureKind classify_failure(const OnlineRun& r);

/// Aggregate of one suite and planner: the `online` objects of results.json.
struct OnlineSummary {
  std::string suite, planner;
  std::size_t problems = 0, reachable = 0, successes = 0, legit_failures = 0, collisions = 0;
  std::size_t false_no_path = 0;                           // reachable, but the planner said no path
  std::size_t out_of_steps = 0;                            // reachable, budget used up
  std::size_t holds = 0;                                   // steps without a move
  std::size_t stalls = 0, oscillations = 0, timeouts = 0;  // out_of_steps by FailureKind
  double success_rate = 0.0, length_ratio_mean = 0.0, length_ratio_median = 0.0;
  // walked / optimal over every reachable run, a failed one counted at its step budget
  // (step_budget / optimal_moves: the step_budget_factor).
  double length_ratio_all_mean = 0.0;
  double step_us_p50 = 0.0, step_us_p99 = 0.0, step_us_max = 0.0;
  double nodes_per_step = 0.0, revisits_mean = 0.0;
  std::size_t memory_bytes = 0;  // peak over the suite
  std::size_t steps = 0;
};

/// Folds runs into a summary: length_ratio_mean / _median over the successful runs,
/// length_ratio_all_mean over the reachable ones. O(steps log steps).
OnlineSummary summarize(const std::string& suite, const std::string& planner,
                        const std::vector<OnlineRun>& runs);

/// Makes a planner by name (cell_astar, dstar_lite, astar_replan, hybrid_astar), or nullptr
/// (also for hybrid_astar on a 3-D grid: it is a car planner).
std::unique_ptr<OnlinePlanner> make_grid_planner(const std::string& name, const KnownGrid& known);

}  // namespace cella::baselines
