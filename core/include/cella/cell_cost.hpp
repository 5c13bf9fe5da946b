// The node cost of Cell A*, shared by the 3-D (CellSearch) and the car (CarSearch) planners:
//
//   J(P) = w1 * H(P) + s * w2 * L(P)
//
// H: distance to the goal; L: distance to the segment from line_start to the goal. (The paper
// measures L to the whole line through them. Beyond either end that makes driving straight
// away along it free of L, and a car facing away from its goal, whose every turn leaves the
// line, drives on for ever: past the start, or past a missed goal, L is the distance to that
// end.) s flips to -1 while the way ahead is blocked, with hysteresis: it returns
// to +1 only after `clear_steps` consecutive clear steps (0 or 1: the paper's rule, s follows
// each step's answer). With `keep_side` (beyond the paper), while s = -1 and a side has been
// chosen, L is replaced by the signed offset toward that side, so leaving the line is
// rewarded on the chosen side only and the vehicle does not hesitate between left and right.
#pragma once

#include <cstdint>

#include "cella/geometry.hpp"

namespace cella {

class CellCost {
 public:
  /// New line and goal, s = +1, no side. O(1).
  void reset(const Vec3& line_start, const Vec3& goal, float w1, float w2, std::uint8_t clear_steps,
             bool keep_side = true) {
    keep_side_ = keep_side;
    line_start_ = line_start;
    goal_ = goal;
    w1_ = w1;
    w2_ = w2;
    clear_steps_ = clear_steps;
    restore();
  }
  /// Moves the line's start (after a dead-end escape) and restores s = +1. O(1).
  void reanchor(const Vec3& line_start) {
    line_start_ = line_start;
    restore();
  }
  /// Aims at `goal` along the line from `line_start` (a route's sub-goal moved): keeps s and
  /// its hysteresis, chooses the side again. O(1).
  void aim(const Vec3& line_start, const Vec3& goal) {
    line_start_ = line_start;
    goal_ = goal;
    side_ = Vec3::Zero();
  }
  /// Feeds this step's way-ahead answer into the hysteresis. O(1).
  void observe(bool blocked) {
    if (blocked) {
      sign_ = -1;
      clear_count_ = 0;
    } else if (sign_ < 0) {
      if (clear_count_ < 0xFFu) ++clear_count_;
      if (clear_count_ >= clear_steps_) restore();
    }
  }
  /// While s = -1 and no side is chosen yet, takes the side of `pick` (if it is off the line).
  /// O(1).
  void choose_side(const Vec3& pick) {
    if (!keep_side_ || sign_ > 0 || side_.squaredNorm() > 0.0f) return;
    const Vec3 off = lateral(pick);
    const float n = off.norm();
    if (n > 1e-3f) side_ = off / n;
  }
  /// J at p. O(1).
  [[nodiscard]] float operator()(const Vec3& p) const {
    const float h = (p - goal_).norm();
    if (sign_ > 0) return w1_ * h + w2_ * distance_to_segment(p, line_start_, goal_);
    if (side_.squaredNorm() > 0.0f) return w1_ * h - w2_ * lateral(p).dot(side_);
    return w1_ * h - w2_ * distance_to_segment(p, line_start_, goal_);
  }
  /// Component of p - line_start perpendicular to the line (zero for a degenerate line). O(1).
  [[nodiscard]] Vec3 lateral(const Vec3& p) const {
    const Vec3 ab = goal_ - line_start_;
    const float len2 = ab.squaredNorm();
    const Vec3 ap = p - line_start_;
    if (!(len2 > 0.0f)) return Vec3::Zero();
    return ap - (ap.dot(ab) / len2) * ab;
  }

  [[nodiscard]] std::int8_t sign() const { return sign_; }
  [[nodiscard]] const Vec3& side() const { return side_; }
  [[nodiscard]] const Vec3& line_start() const { return line_start_; }
  [[nodiscard]] const Vec3& goal() const { return goal_; }

 private:
  void restore() {
    sign_ = 1;
    clear_count_ = 0;
    side_ = Vec3::Zero();
  }

  Vec3 line_start_ = Vec3::Zero();
  Vec3 goal_ = Vec3::Zero();
  Vec3 side_ = Vec3::Zero();
  float w1_ = 1.0f;
  float w2_ = 0.0f;
  std::uint8_t clear_steps_ = 1;
  std::uint8_t clear_count_ = 0;
  std::int8_t sign_ = 1;
  bool keep_side_ = true;
};

}  // namespace cella
