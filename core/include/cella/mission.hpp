// The mission state machine shared by the UAV and the car navigators (navigator.hpp): states,
// transition reasons, and the pose-estimate watchdog (NaN, stale, jumping). Time comes in
// as microsecond values from the caller; nothing here reads a clock.
#pragma once

#include <cmath>
#include <cstdint>

#include "cella/geometry.hpp"

namespace cella {

/// A pose estimate from the localisation (SLAM, GPS, simulator). ENU, SI units.
struct PoseEstimate {
  std::uint64_t stamp_us = 0;    ///< when the estimate was valid, same clock as `now_us`
  Vec3 position = Vec3::Zero();  ///< m
  float yaw = 0.0f;              ///< rad from +x (east), counter-clockwise
};

enum class MissionState : std::uint8_t {
  Idle = 0,      ///< no goal; the setpoint holds
  TakeOff = 1,   ///< UAV only: climbing to the take-off altitude
  Navigate = 2,  ///< following Cell A*
  Arrived = 3,   ///< within the goal tolerance; holding at the goal
  Hold = 4,      ///< failsafe: UAV hovers at the last good position, car brakes
};

/// Why the mission changed state. Every transition carries one.
enum class TransitionReason : std::uint8_t {
  None = 0,
  GoalAccepted = 1,   ///< set_goal() accepted a goal
  TakeOffDone = 2,    ///< reached the take-off altitude
  GoalReached = 3,    ///< within goal tolerance
  PoseNotFinite = 4,  ///< the estimate has NaN/Inf
  PoseStale = 5,      ///< the estimate is older than pose_timeout_us (or from the future)
  PoseJump = 6,       ///< the estimate moved farther than the vehicle can
  PoseRecovered = 7,  ///< resume_good_poses good estimates in a row after a pose failure
  NoPath = 8,         ///< the planner found no committed node (boxed in); it keeps trying
  PathFound = 9,      ///< the planner found a path again after NoPath
  Cancelled = 10,     ///< cancel() was called
};

/// Why set_goal() refused a goal. The mission is left unchanged.
enum class GoalError : std::uint8_t {
  None = 0,
  NotFinite = 1,        ///< NaN/Inf in the goal
  NoPose = 2,           ///< no good pose estimate yet, so the goal cannot be checked
  OutOfReach = 3,       ///< farther than max_goal_distance, or outside [min_z, max_z]
  InsideObstacle = 4,   ///< the map knows the body would touch an obstacle at the goal
  PlannerRejected = 5,  ///< the planner refused the start/goal or its config
};

/// Returns a short constant name ("PoseStale", ...) for logs. O(1).
[[nodiscard]] inline const char* to_string(TransitionReason r) {
  switch (r) {
    case TransitionReason::None:
      return "None";
    case TransitionReason::GoalAccepted:
      return "GoalAccepted";
    case TransitionReason::TakeOffDone:
      return "TakeOffDone";
    case TransitionReason::GoalReached:
      return "GoalReached";
    case TransitionReason::PoseNotFinite:
      return "PoseNotFinite";
    case TransitionReason::PoseStale:
      return "PoseStale";
    case TransitionReason::PoseJump:
      return "PoseJump";
    case TransitionReason::PoseRecovered:
      return "PoseRecovered";
    case TransitionReason::NoPath:
      return "NoPath";
    case TransitionReason::PathFound:
      return "PathFound";
    case TransitionReason::Cancelled:
      return "Cancelled";
  }
  return "?";
}
[[nodiscard]] inline const char* to_string(MissionState s) {
  switch (s) {
    case MissionState::Idle:
      return "Idle";
    case MissionState::TakeOff:
      return "TakeOff";
    case MissionState::Navigate:
      return "Navigate";
    case MissionState::Arrived:
      return "Arrived";
    case MissionState::Hold:
      return "Hold";
  }
  return "?";
}
[[nodiscard]] inline const char* to_string(GoalError e) {
  switch (e) {
    case GoalError::None:
      return "None";
    case GoalError::NotFinite:
      return "NotFinite";
    case GoalError::NoPose:
      return "NoPose";
    case GoalError::OutOfReach:
      return "OutOfReach";
    case GoalError::InsideObstacle:
      return "InsideObstacle";
    case GoalError::PlannerRejected:
      return "PlannerRejected";
  }
  return "?";
}

/// One state change.
struct Transition {
  MissionState from = MissionState::Idle;
  MissionState to = MissionState::Idle;
  TransitionReason reason = TransitionReason::None;
  std::uint64_t at_us = 0;
};

/// True for the reasons a pose estimate puts the mission in Hold (not finite, stale, jump). O(1).
[[nodiscard]] constexpr bool is_pose_reason(TransitionReason r) {
  return r == TransitionReason::PoseNotFinite || r == TransitionReason::PoseStale ||
         r == TransitionReason::PoseJump;
}

/// The time between two control periods, for the setpoint shapers: 0 on the first call and
/// when time stands still or runs backwards, at most max_dt_us. O(1).
class PeriodTimer {
 public:
  void reset() { have_time_ = false; }
  /// Seconds since the previous call (clamped as above); remembers now_us.
  float tick(std::uint64_t now_us, std::uint64_t max_dt_us) {
    float dt = 0.0f;
    if (have_time_ && now_us > last_now_) {
      const std::uint64_t d = now_us - last_now_ < max_dt_us ? now_us - last_now_ : max_dt_us;
      dt = static_cast<float>(d) * 1e-6f;
    }
    last_now_ = now_us;
    have_time_ = true;
    return dt;
  }

 private:
  bool have_time_ = false;
  std::uint64_t last_now_ = 0;
};

/// Limits of the pose watchdog.
struct PoseWatchConfig {
  std::uint64_t pose_timeout_us = 200000;     ///< older estimates are stale
  std::uint64_t future_tolerance_us = 20000;  ///< estimates this far ahead of now are accepted
  float max_vehicle_speed = 6.0f;             ///< m/s the vehicle can really move (for jumps)
  float jump_margin = 0.3f;                   ///< m of estimate noise allowed on top
  std::uint8_t resume_good_poses = 3;         ///< good estimates in a row needed to resume
};

/// Checks each pose estimate against the previous one. O(1) per call, no heap.
class PoseWatch {
 public:
  /// Forgets history. O(1).
  void reset() {
    have_prev_ = false;
    good_run_ = 0;
  }
  /// None when `pose` is usable at `now_us`, else why not. Remembers finite estimates so a
  /// relocalised (jumped) estimate is accepted once the following ones agree with it.
  TransitionReason check(const PoseEstimate& pose, std::uint64_t now_us, const PoseWatchConfig& cfg) {
    TransitionReason why = TransitionReason::None;
    if (!all_finite(pose.position) || !std::isfinite(pose.yaw)) {
      why = TransitionReason::PoseNotFinite;
    } else if ((now_us > pose.stamp_us && now_us - pose.stamp_us > cfg.pose_timeout_us) ||
               (pose.stamp_us > now_us && pose.stamp_us - now_us > cfg.future_tolerance_us)) {
      why = TransitionReason::PoseStale;
    } else if (have_prev_) {
      const std::uint64_t dt_us = pose.stamp_us > prev_.stamp_us ? pose.stamp_us - prev_.stamp_us : 0;
      const float dt = static_cast<float>(dt_us) * 1e-6f;
      const float allowed = cfg.max_vehicle_speed * dt + cfg.jump_margin;
      if ((pose.position - prev_.position).norm() > allowed) why = TransitionReason::PoseJump;
    }
    if (why != TransitionReason::PoseNotFinite) {
      prev_ = pose;
      have_prev_ = true;
    }
    if (why == TransitionReason::None) {
      if (good_run_ < 0xFFu) ++good_run_;
    } else {
      good_run_ = 0;
    }
    return why;
  }
  /// Good estimates in a row so far (saturates at 255).
  [[nodiscard]] std::uint8_t good_run() const { return good_run_; }

 private:
  PoseEstimate prev_{};
  bool have_prev_ = false;
  std::uint8_t good_run_ = 0;
};

/// The state machine itself: current state, the state to resume after a Hold, and the last
/// transition. O(1) everything.
class MissionMachine {
 public:
  /// Moves to `to` for `reason` (no-op when already there with nothing to say). Returns true
  /// when the state changed.
  bool go(MissionState to, TransitionReason reason, std::uint64_t now_us) {
    if (to == state_) return false;
    last_ = Transition{state_, to, reason, now_us};
    state_ = to;
    ++transitions_;
    return true;
  }
  /// Enters Hold for `reason`, remembering where to resume. Re-entering Hold only updates the
  /// reason shown by hold_reason().
  void hold(TransitionReason reason, std::uint64_t now_us) {
    if (state_ != MissionState::Hold) {
      resume_ = state_;
      (void)go(MissionState::Hold, reason, now_us);
    }
    hold_reason_ = reason;
  }
  void set_resume(MissionState s) { resume_ = s; }
  [[nodiscard]] MissionState state() const { return state_; }
  [[nodiscard]] MissionState resume_state() const { return resume_; }
  [[nodiscard]] TransitionReason hold_reason() const { return hold_reason_; }
  [[nodiscard]] const Transition& last_transition() const { return last_; }
  [[nodiscard]] std::uint32_t transitions() const { return transitions_; }

 private:
  MissionState state_ = MissionState::Idle;
  MissionState resume_ = MissionState::Idle;
  TransitionReason hold_reason_ = TransitionReason::None;
  Transition last_{};
  std::uint32_t transitions_ = 0;
};

}  // namespace cella
