// Local hybrid A* on the bicycle model (Dolgov et al.; the baseline of the paper's car table):
// states (x, y, theta), successors are arcs of length `step` for `steer_samples` steering
// angles in [-max_steer, +max_steer], forward and (penalised) reverse; the closed set is binned
// by (x, y, heading). "Local": at most `budget` expansions per call and no expansion beyond
// `horizon` from the start, as the paper ran it (search steps limited so that it visits about as
// many nodes as Cell A*). When the goal is not reached within the budget, the plan leads to the
// generated node closest to the goal. Collision checks go through a caller's segment test, so
// the same search runs on the benchmark's KnownGrid (cell units) and the simulator's VoxelRing
// (metres). Host only (heap).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace cella::baselines {

struct Pose2 {
  double x = 0.0, y = 0.0, theta = 0.0;  // rear-axle position and heading (rad)
};

struct HybridAStarConfig {
  double step = 1.0;             // arc length of one primitive
  double wheelbase = 1.0;        // same unit as step
  double max_steer = 0.6;        // rad
  int steer_samples = 5;         // odd, >= 3: -max .. +max
  bool reverse = true;           // also drive backwards (cost x reverse_penalty)
  double reverse_penalty = 2.0;  // multiplies a reverse primitive's length
  double steer_penalty = 0.1;    // added per primitive per rad of steering
  double xy_bin = 1.0;           // closed-set bin edge
  int heading_bins = 16;
  std::size_t budget = 64;  // node expansions per plan() call
  double goal_tolerance = 0.5;
  double horizon = 0.0;          // > 0: nodes farther than this from the start are not expanded
  double collision_step = 0.25;  // primitives are checked piece by piece of this length
};

struct HybridPlan {
  bool reached_goal = false;
  /// Primitive end poses from the start's first successor to the target (empty: no successor).
  std::vector<Pose2> path;
  std::vector<double> steer;  // per primitive
  std::vector<int> dir;       // +1 forward, -1 reverse, per primitive
  /// Poses every collision_step along the whole path (its start excluded).
  std::vector<Pose2> samples;
  std::size_t expanded = 0, generated = 0;
  std::size_t bytes = 0;  // containers' capacity this call
};

class HybridAStar {
 public:
  /// True when the vehicle may move from a to b (a short piece of a primitive).
  using SegmentFree = std::function<bool(const Pose2& a, const Pose2& b)>;

  explicit HybridAStar(const HybridAStarConfig& config) : cfg_(config) {}
  [[nodiscard]] const HybridAStarConfig& config() const { return cfg_; }

  /// Plans from `start` toward (gx, gy). O(budget * successors * step / collision_step) segment
  /// tests, plus O(budget log budget) for the open list.
  HybridPlan plan(const Pose2& start, double gx, double gy, const SegmentFree& free) const;

  /// Integrates one primitive in pieces of collision_step; returns false at the first piece
  /// `free` rejects. `samples` (if set) receives the piece ends. O(step / collision_step).
  bool simulate(const Pose2& from, double steer, int dir, const SegmentFree& free, Pose2& end,
                std::vector<Pose2>* samples) const;

 private:
  HybridAStarConfig cfg_;
};

}  // namespace cella::baselines
