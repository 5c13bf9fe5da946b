// Cell A* (cella::CellSearch from core) in the online harness, on the same KnownGrid the grid
// baselines use: the vehicle stands at its cell's centre, the lattice spacing and the fast-mode
// step are one cell, so every committed node is a neighbouring cell centre, and the map query
// concept applies the no-corner-cutting rule (a diagonal segment touches both side cells'
// corners). Each step follows the first committed node and replans, as on the vehicle. Holding
// (a running escape search, or no valid node this step) is a step without a move. Host only.
#pragma once

#include "cella/baselines/online.hpp"
#include "cella/cell_search.hpp"
#include "cella/profiles.hpp"
#include "cella/route_guidance.hpp"

namespace cella::baselines {

class CellAStarPlanner final : public OnlinePlanner {
 public:
  /// 8192 visit slots (8 KiB): well above the cells one benchmark problem visits; 8192 slots
  /// of learned escape cost (16 KiB).
  using Search = profile::Tx2Uav::Search;      // the planner the TX2 UAV flies
  using Guidance = profile::Tx2Uav::Guidance;  // and its route guidance (cell_astar only)
  static constexpr const char* kProfile = profile::Tx2Uav::kName;
  /// Visit-memory weight used on grids, in cells per recorded visit (CellSearchConfig::visit_weight).
  static constexpr float kVisitWeightCells = 0.5f;
  /// The configuration used on grids of `resolution` metres per cell (2-D planar or 3-D). The
  /// environment variable CELLA_BENCH_VISIT_WEIGHT (cells per visit; 0 = off) overrides
  /// kVisitWeightCells, and CELLA_BENCH_ESCAPE=frontier turns escape_through_unknown off (the
  /// known-free frontier escape), for before/after runs of the benchmark.
  static CellSearchConfig grid_config(float resolution, bool planar);
  /// grid_config() with the paper's rules (apply_paper_rules: no escape, no visit memory,
  /// unsigned L, no goal approach): the planner as published, for the paper tables.
  static CellSearchConfig paper_grid_config(float resolution, bool planar);
  /// The route guidance on grids: one grid cell per coarse cell, the cells within 6 cells
  /// (the sensor's 5 and one) refreshed every step, one altitude level on 2-D grids and three
  /// on 3-D ones. The environment variable CELLA_BENCH_GUIDANCE=off turns it off (before/after
  /// runs); the paper's planner never has it.
  static RouteGuidanceConfig guidance_config(float resolution, bool planar);

  /// `paper`: the planner as published (name "cell_astar_paper", profile paper_uav).
  explicit CellAStarPlanner(const KnownGrid& known, bool paper = false);
  /// With an explicit configuration (tests, before/after experiments).
  CellAStarPlanner(const KnownGrid& known, const CellSearchConfig& config);
  const char* name() const override { return paper_ ? "cell_astar_paper" : "cell_astar"; }
  void reset(const KnownGrid& known, const Cell& start, const Cell& goal) override;
  StepOutcome step(const KnownGrid& known, const Cell& current,
                   const std::vector<Cell>& newly_blocked) override;
  /// Constant: the whole planner state is the CellSearch object and, for cell_astar, its
  /// route guidance (no heap).
  std::size_t memory_bytes() const override { return sizeof(Search) + (paper_ ? 0 : sizeof(Guidance)); }
  /// The planner itself and the mode of its last step (for tracing tools). O(1).
  const Search& search() const { return search_; }
  PlanMode last_mode() const { return last_mode_; }

 private:
  Search search_;
  Guidance guidance_;
  CellSearchConfig config_;
  bool guided_ = false;
  PlanMode last_mode_ = PlanMode::NoPath;
  bool paper_ = false;
};

}  // namespace cella::baselines
