// Local hybrid A* (hybrid_astar.hpp) in the online grid harness: a car-like vehicle of
// wheelbase 1 cell on the 2-D KnownGrid, in cell units. The planner keeps the car's continuous
// pose (x, y, heading) inside the harness's current cell. Each step it plans from that pose on
// known.assumed() (unknown cells free, the same freespace assumption as D* Lite) and drives along
// its first primitive to the first cell the primitive enters; the pose there is the new pose. A primitive
// piece may cross only legal moves (no corner cutting) into cells not known blocked; the committed cell must
// be known free. 2-D only. Host only (heap).
#pragma once

#include "cella/baselines/hybrid_astar.hpp"
#include "cella/baselines/online.hpp"

namespace cella::baselines {

class HybridAStarPlanner final : public OnlinePlanner {
 public:
  /// The grid configuration with `budget` expansions per step.
  static HybridAStarConfig grid_config(std::size_t budget);
  explicit HybridAStarPlanner(const KnownGrid& known, std::size_t budget = 64);
  const char* name() const override { return "hybrid_astar"; }
  void reset(const KnownGrid& known, const Cell& start, const Cell& goal) override;
  StepOutcome step(const KnownGrid& known, const Cell& current,
                   const std::vector<Cell>& newly_blocked) override;
  std::size_t memory_bytes() const override { return bytes_; }
  [[nodiscard]] double heading() const { return theta_; }

 private:
  HybridAStar search_;
  Cell goal_;
  Pose2 pose_;
  double theta_ = 0.0;
  std::size_t bytes_ = 0;
};

}  // namespace cella::baselines
