// The navigators: the mission around the Cell A* planners.
//
//   UavNavigator<Search>  (Search = CellSearch<...>): output position + velocity + yaw
//   CarNavigator<Search>  (Search = CarSearch<...>):  output speed + steering angle
//
// Call set_goal() once (or whenever the goal changes) and update() every control period
// with the latest pose estimate, the map and the current time (microseconds, the caller's
// clock; core never reads a clock). States (mission.hpp): Idle -> [TakeOff, UAV only] ->
// Navigate -> Arrived, and Hold (failsafe) from any active state, each transition with a
// TransitionReason. A NaN, stale or jumping pose puts the mission in Hold (the UAV hovers at
// the last good position, the car brakes); after resume_good_poses good estimates it resumes
// where it was. A planner step without a committed node (boxed in) is Hold(NoPath): the
// setpoint brakes to a stop within the acceleration limit, the planner keeps trying and
// Navigate resumes with PathFound. While the dead-end escape search runs (PlanMode::Escape
// with an empty path) the state stays Navigate and the setpoint brakes the same way.
//
// Setpoints are shaped: speed <= max_speed, |change of velocity| <= max_accel * dt, yaw rate
// (UAV) or steering rate (car) <= its limit, steering <= the planner's max_steer. dt is the
// time since the previous update(), clamped to [0, max_dt_us]. Outputs are always finite.
// Everything is in the object: no heap; update() costs one planner step plus O(path).
//
// Usage (UAV; the car is the same with CarNavigator / CarSetpoint):
//
//   static cella::UavNavigator<cella::CellSearch<7>> nav;   // ~50 KB: static storage, not the stack
//   cella::UavNavigatorConfig cfg;                           // limits, planner tuning, pose watchdog
//   cfg.search.vehicle_radius = 0.35f;
//   nav.configure(cfg);
//   nav.update(pose, map, now_us);                           // at least one good pose first
//   if (nav.set_goal(goal, map, now_us) != cella::GoalError::None) { /* refused, say why */ }
//   every period:
//     const auto step = nav.update(pose, map, now_us);
//     send(step.setpoint);                                   // position + velocity + yaw, ENU
//     log(step.state, step.reason, step.plan.mode, step.plan.nodes_evaluated);
#pragma once

#include <cmath>
#include <cstdint>

#include "cella/car_search.hpp"
#include "cella/cell_search.hpp"
#include "cella/float_math.hpp"
#include "cella/geometry.hpp"
#include "cella/map_query.hpp"
#include "cella/mission.hpp"

namespace cella {

/// Goal checks shared by both navigators.
struct GoalLimits {
  float max_goal_distance = 500.0f;  ///< m from the current pose
  float min_z = -1.0e4f;             ///< m, the allowed altitude band (UAV); ignored by the car
  float max_z = 1.0e4f;
};

/// Fills a navigator step's state, transitioned flag and reason after an update: the reason
/// of this update's transition, or in Hold why it holds. O(1).
template <class Step>
void report_state(const MissionMachine& machine, std::uint32_t transitions_before, Step& out) {
  out.state = machine.state();
  out.transitioned = machine.transitions() != transitions_before;
  if (out.transitioned) out.reason = machine.last_transition().reason;
  if (out.state == MissionState::Hold) out.reason = machine.hold_reason();
}

// ----------------------------------------------------------------------------------------
// UAV

struct UavNavigatorConfig {
  CellSearchConfig search{};
  PoseWatchConfig pose{};
  GoalLimits goal{};
  float max_speed = 1.0f;         ///< m/s of the setpoint
  float max_accel = 1.0f;         ///< m/s^2 of the setpoint
  float max_yaw_rate = 1.0f;      ///< rad/s
  float takeoff_altitude = 0.0f;  ///< m (world z); 0 disables the take-off phase
  float takeoff_tolerance = 0.15f;
  float position_gain = 2.0f;  ///< 1/s: desired velocity = gain * (carrot - setpoint)
  float lookahead = 0.0f;      ///< m along the committed path to the carrot; 0 means big_step
  float max_lead = 0.8f;       ///< m the position setpoint may run ahead of the pose
  /// Share of max_accel assumed for stopping: the setpoint speed is capped so that braking at
  /// stop_accel_fraction * max_accel ends within the committed path (the vehicle lags its
  /// setpoint, so it brakes later than the setpoint does). In (0, 1].
  float stop_accel_fraction = 0.5f;
  float yaw_min_speed = 0.2f;  ///< m/s below which the yaw is held
  /// rad/s: while it stops without a committed path (NoPath, escape search running) the UAV
  /// turns on the spot at this rate, so a forward-looking camera maps the space beside and
  /// behind it (committed segments must be known free). 0 holds the yaw; at most max_yaw_rate.
  float look_around_yaw_rate = 0.8f;
  std::uint64_t max_dt_us = 100000;
};

struct UavSetpoint {
  Vec3 position = Vec3::Zero();  ///< m, ENU
  Vec3 velocity = Vec3::Zero();  ///< m/s feed-forward, ENU
  float yaw = 0.0f;              ///< rad from +x
};

/// What one UavNavigator::update() did.
template <class Plan>
struct UavStep {
  UavSetpoint setpoint{};
  MissionState state = MissionState::Idle;
  /// The reason of the transition made in this update, or in Hold why it holds; else None.
  TransitionReason reason = TransitionReason::None;
  bool transitioned = false;
  bool planned = false;  ///< the planner ran (plan is meaningful)
  Plan plan{};           ///< the planner step: mode, nodes_evaluated, map_queries, path
};

template <class Search = CellSearch<>>
class UavNavigator {
 public:
  using Plan = typename Search::Plan;
  using Step = UavStep<Plan>;

  /// Sets the limits; refuses non-positive limits (returns false, nothing changed). Resets to
  /// Idle. O(1).
  bool configure(const UavNavigatorConfig& config) {
    if (!(config.max_speed > 0.0f) || !(config.max_accel > 0.0f) || !(config.max_yaw_rate > 0.0f) ||
        !(config.position_gain > 0.0f) || !(config.max_lead > 0.0f) || !(config.takeoff_altitude >= 0.0f) ||
        !(config.lookahead >= 0.0f) || !(config.goal.max_goal_distance > 0.0f) ||
        !(config.look_around_yaw_rate >= 0.0f) || !(config.stop_accel_fraction > 0.0f) ||
        !(config.stop_accel_fraction <= 1.0f)) {
      return false;
    }
    cfg_ = config;
    machine_ = MissionMachine{};
    watch_.reset();
    have_good_ = false;
    period_.reset();
    return true;
  }

  /// Accepts a goal (from Idle, Navigate, Arrived or Hold) or says why not; a refused goal
  /// leaves the mission as it was. Checks: finite, a good pose exists, within
  /// max_goal_distance and the altitude band, and (if the goal is inside the map's window)
  /// not occupied within the vehicle radius. O(one map query + planner reset).
  template <class Map>
  GoalError set_goal(const Vec3& goal, const Map& map, std::uint64_t now_us) {
    if (!all_finite(goal)) return GoalError::NotFinite;
    if (!have_good_) return GoalError::NoPose;
    if ((goal - good_.position).norm() > cfg_.goal.max_goal_distance || goal.z() < cfg_.goal.min_z ||
        goal.z() > cfg_.goal.max_z) {
      return GoalError::OutOfReach;
    }
    if (map.in_window(goal) && map.around(goal, cfg_.search.vehicle_radius) == Occupancy::Occupied) {
      return GoalError::InsideObstacle;
    }
    const bool climb = cfg_.takeoff_altitude > 0.0f && machine_.state() == MissionState::Idle &&
                       good_.position.z() < cfg_.takeoff_altitude - cfg_.takeoff_tolerance;
    if (!climb && search_.reset(good_.position, goal, cfg_.search) != PlanError::None) {
      return GoalError::PlannerRejected;
    }
    goal_ = goal;
    have_goal_ = true;
    takeoff_point_ = Vec3(good_.position.x(), good_.position.y(), cfg_.takeoff_altitude);
    const MissionState next = climb ? MissionState::TakeOff : MissionState::Navigate;
    if (machine_.state() == MissionState::Hold) {
      machine_.set_resume(next);
    } else {
      (void)machine_.go(next, TransitionReason::GoalAccepted, now_us);
    }
    return GoalError::None;
  }

  /// Drops the goal: Idle, holding the current setpoint. O(1).
  void cancel(std::uint64_t now_us) {
    have_goal_ = false;
    hold_position_ = sp_.position;
    (void)machine_.go(MissionState::Idle, TransitionReason::Cancelled, now_us);
  }

  /// One control period. `pose`: latest estimate; `map`: the local map (map_query.hpp);
  /// `now_us`: current time. Never blocks, no heap; cost: one planner step
  /// (Search::kMaxNodesPerStep) plus O(MaxCellSize).
  template <class Map>
  Step update(const PoseEstimate& pose, const Map& map, std::uint64_t now_us) {
    Step out;
    const std::uint32_t transitions_before = machine_.transitions();
    const float dt = period_.tick(now_us, cfg_.max_dt_us);

    const TransitionReason why = watch_.check(pose, now_us, cfg_.pose);
    if (why == TransitionReason::None) {
      if (!have_good_) {  // first good estimate: the setpoint starts where the vehicle is
        sp_.position = pose.position;
        sp_.yaw = fmath::wrap_angle(pose.yaw);
        hold_position_ = pose.position;
      }
      good_ = pose;
      have_good_ = true;
    }

    const MissionState s = machine_.state();
    if (why != TransitionReason::None) {
      if (s == MissionState::TakeOff || s == MissionState::Navigate || s == MissionState::Arrived ||
          s == MissionState::Hold) {
        if (s != MissionState::Hold || !is_pose_reason(machine_.hold_reason()))
          hold_position_ = good_.position;
        machine_.hold(why, now_us);
      }
      hold(dt);
    } else if (s == MissionState::Hold && is_pose_reason(machine_.hold_reason())) {
      if (watch_.good_run() >= cfg_.pose.resume_good_poses) {
        sp_.position = pose.position;  // the estimate may have been relocalised
        sp_.velocity = Vec3::Zero();
        (void)machine_.go(machine_.resume_state(), TransitionReason::PoseRecovered, now_us);
      }
      hold(dt);
    } else {
      run(s, pose, map, now_us, dt, out);
    }

    report_state(machine_, transitions_before, out);
    sanitize();
    out.setpoint = sp_;
    return out;
  }

  [[nodiscard]] MissionState state() const { return machine_.state(); }
  [[nodiscard]] const Transition& last_transition() const { return machine_.last_transition(); }
  /// Why the mission is in Hold (meaningful in Hold).
  [[nodiscard]] TransitionReason hold_reason() const { return machine_.hold_reason(); }
  [[nodiscard]] const UavSetpoint& setpoint() const { return sp_; }
  [[nodiscard]] const Search& search() const { return search_; }
  [[nodiscard]] const UavNavigatorConfig& config() const { return cfg_; }
  [[nodiscard]] const Vec3& goal() const { return goal_; }

 private:
  template <class Map>
  void run(MissionState s, const PoseEstimate& pose, const Map& map, std::uint64_t now_us, float dt,
           Step& out) {
    switch (s) {
      case MissionState::Idle:
        hold(dt);
        return;
      case MissionState::TakeOff: {
        if (std::fabs(pose.position.z() - cfg_.takeoff_altitude) <= cfg_.takeoff_tolerance) {
          if (search_.reset(pose.position, goal_, cfg_.search) != PlanError::None) {
            hold_position_ = pose.position;
            machine_.hold(TransitionReason::NoPath, now_us);
            hold(dt);
            return;
          }
          (void)machine_.go(MissionState::Navigate, TransitionReason::TakeOffDone, now_us);
        } else {
          track(takeoff_point_, pose, dt);
          return;
        }
        break;
      }
      case MissionState::Arrived:
        track(goal_, pose, dt);
        return;
      case MissionState::Navigate:
      case MissionState::Hold:  // Hold(NoPath): keep planning
        break;
    }
    out.plan = search_.step(map, pose.position);
    out.planned = true;
    const Plan& plan = out.plan;
    if (plan.mode == PlanMode::Arrived) {
      if (machine_.state() == MissionState::Hold) machine_.set_resume(MissionState::Arrived);
      (void)machine_.go(MissionState::Arrived, TransitionReason::GoalReached, now_us);
      track(goal_, pose, dt);
      return;
    }
    if (plan.path.empty()) {
      if (plan.mode == PlanMode::Escape) {  // escape search running: stop and wait for it
        if (machine_.state() == MissionState::Hold)
          (void)machine_.go(MissionState::Navigate, TransitionReason::PathFound, now_us);
        brake(pose, dt);
        return;
      }
      if (machine_.state() != MissionState::Hold) machine_.hold(TransitionReason::NoPath, now_us);
      brake(pose, dt);
      return;
    }
    if (machine_.state() == MissionState::Hold) {
      (void)machine_.go(MissionState::Navigate, TransitionReason::PathFound, now_us);
    }
    // Carrot: the point `lookahead` along pose -> path[0] -> path[1] ...
    const float look = cfg_.lookahead > 0.0f ? cfg_.lookahead : cfg_.search.big_step;
    Vec3 carrot = plan.path.back();
    Vec3 from = pose.position;
    float left = look;
    float committed = 0.0f;  // length of the committed path from the pose
    bool found = false;
    for (const Vec3& node : plan.path) {
      const float seg = (node - from).norm();
      if (!found && seg >= left) {
        carrot = from + (node - from) * (left / seg);
        found = true;
      }
      left -= seg;
      committed += seg;
      from = node;
    }
    // The UAV must be able to stop within what is committed (the next step may commit nothing):
    // speed <= sqrt(2 * stop_accel * committed length).
    track(carrot, pose, dt, std::sqrt(2.0f * cfg_.stop_accel_fraction * cfg_.max_accel * committed));
  }

  // Moves the setpoint toward `carrot` within the speed (and `speed_cap`), acceleration and
  // yaw-rate limits.
  void track(const Vec3& carrot, const PoseEstimate& pose, float dt, float speed_cap = 1.0e9f) {
    const Vec3 err = carrot - sp_.position;
    const float dist = err.norm();
    Vec3 v_des = Vec3::Zero();
    if (dist > 1e-6f) {
      float speed = cfg_.position_gain * dist;
      const float brake = std::sqrt(2.0f * cfg_.max_accel * dist);
      if (brake < speed) speed = brake;
      if (cfg_.max_speed < speed) speed = cfg_.max_speed;
      if (speed_cap < speed) speed = speed_cap;
      v_des = err * (speed / dist);
    }
    limit_velocity_change(v_des, dt);
    sp_.position += sp_.velocity * dt;
    const Vec3 lead = sp_.position - pose.position;
    const float lead_n = lead.norm();
    if (lead_n > cfg_.max_lead) sp_.position = pose.position + lead * (cfg_.max_lead / lead_n);
    const float vxy2 = sp_.velocity.x() * sp_.velocity.x() + sp_.velocity.y() * sp_.velocity.y();
    if (vxy2 > cfg_.yaw_min_speed * cfg_.yaw_min_speed) {
      const float want = fmath::atan2(sp_.velocity.y(), sp_.velocity.x());
      float dyaw = fmath::wrap_angle(want - sp_.yaw);
      const float max_d = cfg_.max_yaw_rate * dt;
      if (dyaw > max_d) dyaw = max_d;
      if (dyaw < -max_d) dyaw = -max_d;
      sp_.yaw = fmath::wrap_angle(sp_.yaw + dyaw);
    }
  }

  // Stop along the current direction within the acceleration limit (escape search, NoPath),
  // turning to look around.
  void brake(const PoseEstimate& pose, float dt) {
    limit_velocity_change(Vec3::Zero(), dt);
    const float rate =
        cfg_.look_around_yaw_rate < cfg_.max_yaw_rate ? cfg_.look_around_yaw_rate : cfg_.max_yaw_rate;
    sp_.yaw = fmath::wrap_angle(sp_.yaw + rate * dt);
    sp_.position += sp_.velocity * dt;
    const Vec3 lead = sp_.position - pose.position;
    const float lead_n = lead.norm();
    if (lead_n > cfg_.max_lead) sp_.position = pose.position + lead * (cfg_.max_lead / lead_n);
    hold_position_ = sp_.position;
  }

  // Hover at hold_position_ (pose failures: the last good position; Idle: where it stopped):
  // the feed-forward velocity decays within the acceleration limit.
  void hold(float dt) {
    limit_velocity_change(Vec3::Zero(), dt);
    sp_.position = hold_position_;
  }

  void limit_velocity_change(const Vec3& v_des, float dt) {
    Vec3 dv = v_des - sp_.velocity;
    const float max_dv = cfg_.max_accel * dt;
    const float n = dv.norm();
    if (n > max_dv) dv *= (n > 0.0f ? max_dv / n : 0.0f);
    sp_.velocity += dv;
    const float v = sp_.velocity.norm();
    if (v > cfg_.max_speed) sp_.velocity *= cfg_.max_speed / v;
  }

  // NaN/Inf never leave the navigator: fall back to hovering at the last good position.
  void sanitize() {
    if (!all_finite(sp_.position)) sp_.position = have_good_ ? good_.position : Vec3::Zero();
    if (!all_finite(sp_.velocity)) sp_.velocity = Vec3::Zero();
    if (!std::isfinite(sp_.yaw)) sp_.yaw = 0.0f;
  }

  UavNavigatorConfig cfg_{};
  Search search_{};
  MissionMachine machine_{};
  PoseWatch watch_{};
  PoseEstimate good_{};
  bool have_good_ = false;
  bool have_goal_ = false;
  PeriodTimer period_;
  Vec3 goal_ = Vec3::Zero();
  Vec3 takeoff_point_ = Vec3::Zero();
  Vec3 hold_position_ = Vec3::Zero();
  UavSetpoint sp_{};
};

// ----------------------------------------------------------------------------------------
// Car

struct CarNavigatorConfig {
  CarSearchConfig search{};
  PoseWatchConfig pose{};
  GoalLimits goal{};
  float max_speed = 1.0f;       ///< m/s, forward and reverse
  float max_accel = 1.0f;       ///< m/s^2
  float max_brake = 3.0f;       ///< m/s^2 when holding or arrived
  float max_steer_rate = 1.5f;  ///< rad/s
  std::uint64_t max_dt_us = 100000;
};

struct CarSetpoint {
  float speed = 0.0f;  ///< m/s, negative when reversing
  float steer = 0.0f;  ///< rad, |steer| <= max_steer, positive turns left
};

template <class Plan>
struct CarStep {
  CarSetpoint setpoint{};
  MissionState state = MissionState::Idle;
  TransitionReason reason = TransitionReason::None;
  bool transitioned = false;
  bool planned = false;
  Plan plan{};
};

template <class Search = CarSearch<>>
class CarNavigator {
 public:
  using Plan = typename Search::Plan;
  using Step = CarStep<Plan>;

  /// Sets the limits; refuses non-positive ones (false, nothing changed). Resets to Idle. O(1).
  bool configure(const CarNavigatorConfig& config) {
    if (!(config.max_speed > 0.0f) || !(config.max_accel > 0.0f) || !(config.max_brake > 0.0f) ||
        !(config.max_steer_rate > 0.0f) || !(config.goal.max_goal_distance > 0.0f)) {
      return false;
    }
    cfg_ = config;
    machine_ = MissionMachine{};
    watch_.reset();
    have_good_ = false;
    period_.reset();
    sp_ = CarSetpoint{};
    return true;
  }

  /// As UavNavigator::set_goal (the altitude band is not checked; the goal's z is the plane's).
  template <class Map>
  GoalError set_goal(const Vec3& goal, const Map& map, std::uint64_t now_us) {
    if (!all_finite(goal)) return GoalError::NotFinite;
    if (!have_good_) return GoalError::NoPose;
    const Vec3 g(goal.x(), goal.y(), good_.position.z());
    if ((g - good_.position).norm() > cfg_.goal.max_goal_distance) return GoalError::OutOfReach;
    if (map.in_window(g) && map.around(g, cfg_.search.vehicle_radius) == Occupancy::Occupied) {
      return GoalError::InsideObstacle;
    }
    if (search_.reset(good_.position, g, cfg_.search) != PlanError::None) return GoalError::PlannerRejected;
    goal_ = g;
    if (machine_.state() == MissionState::Hold) {
      machine_.set_resume(MissionState::Navigate);
    } else {
      (void)machine_.go(MissionState::Navigate, TransitionReason::GoalAccepted, now_us);
    }
    return GoalError::None;
  }

  /// Drops the goal: Idle, braking. O(1).
  void cancel(std::uint64_t now_us) {
    (void)machine_.go(MissionState::Idle, TransitionReason::Cancelled, now_us);
  }

  /// One control period, as UavNavigator::update. Cost: one planner step
  /// (Search::kMaxNodesPerStep) plus O(1).
  template <class Map>
  Step update(const PoseEstimate& pose, const Map& map, std::uint64_t now_us) {
    Step out;
    const std::uint32_t transitions_before = machine_.transitions();
    const float dt = period_.tick(now_us, cfg_.max_dt_us);
    const TransitionReason why = watch_.check(pose, now_us, cfg_.pose);
    if (why == TransitionReason::None) {
      good_ = pose;
      have_good_ = true;
    }
    const MissionState s = machine_.state();
    if (why != TransitionReason::None) {
      if (s != MissionState::Idle) machine_.hold(why, now_us);
      brake(dt);
    } else if (s == MissionState::Hold && is_pose_reason(machine_.hold_reason())) {
      if (watch_.good_run() >= cfg_.pose.resume_good_poses) {
        (void)machine_.go(machine_.resume_state(), TransitionReason::PoseRecovered, now_us);
      }
      brake(dt);
    } else if (s == MissionState::Idle || s == MissionState::Arrived) {
      brake(dt);
    } else {
      out.plan = search_.step(map, pose.position, pose.yaw);
      out.planned = true;
      const Plan& plan = out.plan;
      if (plan.mode == PlanMode::Arrived) {
        (void)machine_.go(MissionState::Arrived, TransitionReason::GoalReached, now_us);
        brake(dt);
      } else if (plan.path.empty()) {
        if (s != MissionState::Hold) machine_.hold(TransitionReason::NoPath, now_us);
        brake(dt);
      } else {
        if (s == MissionState::Hold)
          (void)machine_.go(MissionState::Navigate, TransitionReason::PathFound, now_us);
        drive(plan.path[0], pose, dt);
      }
    }
    report_state(machine_, transitions_before, out);
    if (!std::isfinite(sp_.speed)) sp_.speed = 0.0f;
    if (!std::isfinite(sp_.steer)) sp_.steer = 0.0f;
    out.setpoint = sp_;
    return out;
  }

  [[nodiscard]] MissionState state() const { return machine_.state(); }
  [[nodiscard]] const Transition& last_transition() const { return machine_.last_transition(); }
  [[nodiscard]] TransitionReason hold_reason() const { return machine_.hold_reason(); }
  [[nodiscard]] const CarSetpoint& setpoint() const { return sp_; }
  [[nodiscard]] const Search& search() const { return search_; }
  [[nodiscard]] const CarNavigatorConfig& config() const { return cfg_; }
  [[nodiscard]] const Vec3& goal() const { return goal_; }

 private:
  // Steering toward the first primitive's angle (rate-limited); speed toward d * max_speed,
  // capped by the braking distance to the goal (acceleration-limited). Changing direction
  // passes through zero speed first.
  void drive(const CarNode& first, const PoseEstimate& pose, float dt) {
    steer_toward(first.steer, dt);
    const float to_goal = (goal_ - pose.position).norm();
    float v = std::sqrt(2.0f * cfg_.max_accel * to_goal);
    if (v > cfg_.max_speed) v = cfg_.max_speed;
    const float want = static_cast<float>(first.direction) * v;
    float dv = want - sp_.speed;
    const bool braking = (sp_.speed > 0.0f && dv < 0.0f) || (sp_.speed < 0.0f && dv > 0.0f);
    const float max_dv = (braking ? cfg_.max_brake : cfg_.max_accel) * dt;
    if (dv > max_dv) dv = max_dv;
    if (dv < -max_dv) dv = -max_dv;
    sp_.speed += dv;
  }

  void brake(float dt) {
    const float max_dv = cfg_.max_brake * dt;
    if (sp_.speed > max_dv) {
      sp_.speed -= max_dv;
    } else if (sp_.speed < -max_dv) {
      sp_.speed += max_dv;
    } else {
      sp_.speed = 0.0f;
    }
  }

  void steer_toward(float want, float dt) {
    const float lim = cfg_.search.max_steer;
    if (want > lim) want = lim;
    if (want < -lim) want = -lim;
    float d = want - sp_.steer;
    const float max_d = cfg_.max_steer_rate * dt;
    if (d > max_d) d = max_d;
    if (d < -max_d) d = -max_d;
    sp_.steer += d;
    if (sp_.steer > lim) sp_.steer = lim;
    if (sp_.steer < -lim) sp_.steer = -lim;
  }

  CarNavigatorConfig cfg_{};
  Search search_{};
  MissionMachine machine_{};
  PoseWatch watch_{};
  PoseEstimate good_{};
  bool have_good_ = false;
  PeriodTimer period_;
  Vec3 goal_ = Vec3::Zero();
  CarSetpoint sp_{};
};

}  // namespace cella
