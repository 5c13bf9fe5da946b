// The navigators: the mission around the Cell A* planners.
//
//   UavNavigator<Search>  (Search = CellSearch<...>): output position + velocity + yaw
//   CarNavigator<Search>  (Search = CarSearch<...>):  output speed + steering angle
//
// Call set_goal() once (or whenever the goal changes) and update() every control period
// with the latest pose estimate, the map and the current time (microseconds, the caller's
// clock; core never reads a clock). States (mission.hpp): Idle -> [TakeOff, UAV only] ->
// Navigate -> Arrived, and Hold (failsafe) from any active state, each transition with a
// TransitionReason. A NaN, stale or jumping pose puts the mission in Hold in the same update
// and brakes at once: the UAV setpoint decelerates at max_accel along its course and holds
// where it stopped (it never steers back to an older position), the car brakes at max_brake;
// after resume_good_poses good estimates it resumes where it was. A planner step without a
// committed node (boxed in) is Hold(NoPath): the setpoint brakes to a stop within the
// acceleration limit, the planner keeps trying and Navigate resumes with PathFound. While the
// dead-end escape search runs (PlanMode::Escape with an empty path) the state stays Navigate
// and the setpoint brakes the same way.
//
// Stopping: the next step may commit nothing, so the vehicle must be able to stop within
// what is committed now. The speed is capped so that braking (UAV: at stop_accel_fraction *
// max_accel from where the setpoint already is; car: at max_brake after response_time) ends
// within the committed path. Both also check the map every update: the way the vehicle would
// stop from its new setpoint (UAV: the straight segment along its velocity; car: the arc of
// its speed and steering) must be clear of Occupied within the planner's vehicle_radius, else
// it brakes instead (Step::guarded). The committed path comes from a fresh plan every step and
// the setpoint blends them, so this covers the way the vehicle really goes.
//
// Setpoints are shaped: speed <= max_speed, |change of velocity| <= max_accel * dt, yaw rate
// (UAV) or steering rate (car) <= its limit, steering <= the planner's max_steer. dt is the
// time since the previous update(), clamped to [0, max_dt_us]. Outputs are always finite.
// Everything is in the object: no heap; update() costs one planner step plus O(path) plus at
// most six map queries for the stopping check.
//
// Usage (UAV; the car is the same with CarNavigator / CarSetpoint):
//
//   static cella::UavNavigator<cella::CellSearch<>> nav;    // ~50 KB: static storage, not the stack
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
#include "cella/route_guidance.hpp"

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

/// Largest speed from which a stop, braking at `decel` m/s^2 after `latency` s, ends within
/// `distance` m: v * latency + v^2 / (2 * decel) <= distance. 0 when distance <= 0. O(1).
[[nodiscard]] inline float stopping_speed(float distance, float decel, float latency) {
  if (!(distance > 0.0f) || !(decel > 0.0f)) return 0.0f;
  return decel * (std::sqrt(latency * latency + 2.0f * distance / decel) - latency);
}

/// The radius the stopping checks sweep from `p`: `full` (the planner's inflation), or, when the
/// vehicle is already inside it (overshoot, estimate drift), the largest of the levels 2/3 and
/// 1/3 of the way from `body` to `full`, and `body` itself, that `p` still clears: moving deeper
/// in is then refused, backing out is not, and the stopping path never comes within `body` (the
/// vehicle's own radius) of an obstacle. 0 when `p` is within `body` of one already (nothing to
/// check; the planner backs out). At most four map queries, counted in `queries`.
template <class Map>
[[nodiscard]] float stop_check_radius(const Map& map, const Vec3& p, float full, float body,
                                      std::uint16_t& queries) {
  for (int k = 3; k >= 0; --k) {
    const float r = body + (full - body) * (static_cast<float>(k) / 3.0f);
    ++queries;
    if (map.around(p, r) != Occupancy::Occupied) return r;
  }
  return 0.0f;
}

/// The body radius the stopping checks keep clear: `body_radius` when set, else half of the
/// planner's inflation radius; never more than that. O(1).
[[nodiscard]] inline float stop_body_radius(float body_radius, float vehicle_radius) {
  const float b = body_radius > 0.0f ? body_radius : 0.5f * vehicle_radius;
  return b < vehicle_radius ? b : vehicle_radius;
}

/// The radius a goal must be clear of Occupied within to be accepted: the body's own
/// (`body_radius`) when set, else the planner's inflation radius. Only the body has to fit at
/// the goal: the safety margin keeps the path off obstacles, and a margin wide enough to hold a
/// stray depth hit near a wall seen from afar would refuse goals a body reaches. O(1).
[[nodiscard]] inline float goal_body_radius(float body_radius, float vehicle_radius) {
  return body_radius > 0.0f && body_radius < vehicle_radius ? body_radius : vehicle_radius;
}

/// What MissionGate::begin() found about this update's pose.
enum class PoseVerdict : std::uint8_t {
  Usable,     ///< good, and the mission is not holding for the pose: run the mission
  Lost,       ///< bad (NaN, stale, jump): the mission holds (unless it is Idle)
  Waiting,    ///< good again, fewer than resume_good_poses in a row: still holding
  Recovered,  ///< enough good poses: the mission resumed in this update (PoseRecovered)
};

/// The part of an update both navigators share: the period timer, the pose watchdog, the last
/// good pose and the mission machine's pose holds and resumes. O(1), no heap.
class MissionGate {
 public:
  /// Forgets everything: Idle, no good pose, no time. O(1).
  void reset() {
    machine_ = MissionMachine{};
    watch_.reset();
    have_good_ = false;
    period_.reset();
  }

  /// Starts an update: the period (clamped to max_dt_us), the pose check, and the pose holds
  /// (enters Hold for a bad pose from any state but Idle; resumes after resume_good_poses good
  /// ones). `first_good` is set when this is the first good pose since reset(). O(1).
  PoseVerdict begin(const PoseEstimate& pose, std::uint64_t now_us, const PoseWatchConfig& cfg,
                    std::uint64_t max_dt_us, float& dt, bool& first_good) {
    transitions_before_ = machine_.transitions();
    dt = period_.tick(now_us, max_dt_us);
    const TransitionReason why = watch_.check(pose, now_us, cfg);
    first_good = why == TransitionReason::None && !have_good_;
    if (why == TransitionReason::None) {
      good_ = pose;
      have_good_ = true;
    }
    const MissionState s = machine_.state();
    if (why != TransitionReason::None) {
      if (s != MissionState::Idle) machine_.hold(why, now_us);
      return PoseVerdict::Lost;
    }
    if (s != MissionState::Hold || !is_pose_reason(machine_.hold_reason())) return PoseVerdict::Usable;
    if (watch_.good_run() < cfg.resume_good_poses) return PoseVerdict::Waiting;
    (void)machine_.go(machine_.resume_state(), TransitionReason::PoseRecovered, now_us);
    return PoseVerdict::Recovered;
  }

  /// A goal was accepted: go to `next` (Navigate, or TakeOff), or from a Hold resume there
  /// once the hold's cause is gone. O(1).
  void accept_goal(MissionState next, std::uint64_t now_us) {
    if (machine_.state() == MissionState::Hold) {
      machine_.set_resume(next);
    } else {
      (void)machine_.go(next, TransitionReason::GoalAccepted, now_us);
    }
  }

  /// Fills the step's state, transitioned flag and reason for this update. O(1).
  template <class Step>
  void report(Step& out) const {
    report_state(machine_, transitions_before_, out);
  }

  [[nodiscard]] MissionMachine& machine() { return machine_; }
  [[nodiscard]] const MissionMachine& machine() const { return machine_; }
  [[nodiscard]] bool have_good() const { return have_good_; }
  /// The last good pose (meaningful when have_good()).
  [[nodiscard]] const PoseEstimate& good() const { return good_; }

 private:
  MissionMachine machine_{};
  PoseWatch watch_{};
  PoseEstimate good_{};
  bool have_good_ = false;
  PeriodTimer period_;
  std::uint32_t transitions_before_ = 0;
};

/// What both navigators hold and show: their limits, the planner, the route guidance above it
/// (Guidance: RouteGuidance<...>, or NoRouteGuidance), the mission gate, the goal and the
/// setpoint. Every accessor is O(1).
template <class Search, class Config, class Setpoint, class Guidance>
class NavigatorCore {
 public:
  /// The route guidance (meaningful when Guidance::kEnabled). O(1).
  [[nodiscard]] const Guidance& guidance() const { return guidance_; }
  [[nodiscard]] MissionState state() const { return gate_.machine().state(); }
  [[nodiscard]] const Transition& last_transition() const { return gate_.machine().last_transition(); }
  /// Why the mission is in Hold (meaningful in Hold).
  [[nodiscard]] TransitionReason hold_reason() const { return gate_.machine().hold_reason(); }
  [[nodiscard]] const Setpoint& setpoint() const { return sp_; }
  [[nodiscard]] const Search& search() const { return search_; }
  [[nodiscard]] const Config& config() const { return cfg_; }
  [[nodiscard]] const Vec3& goal() const { return goal_; }

 protected:
  // The limits both navigators need: positive speed, acceleration and goal distance. O(1).
  static bool shared_limits_ok(const Config& c) {
    bool guidance_ok = true;
    if constexpr (Guidance::kEnabled) guidance_ok = Guidance::valid(c.guidance);
    return c.max_speed > 0.0f && c.max_accel > 0.0f && c.goal.max_goal_distance > 0.0f && guidance_ok;
  }
  // configure(): a config that passed valid(); Idle with no pose, no time and a zero setpoint.
  bool adopt(const Config& c, bool ok) {
    if (!ok) return false;
    cfg_ = c;
    gate_.reset();
    sp_ = Setpoint{};
    if constexpr (Guidance::kEnabled) (void)guidance_.configure(c.guidance);
    return true;
  }
  // The planner took a new mission: the guidance routes to its goal. O(guidance cells).
  void route_to_goal() {
    if constexpr (Guidance::kEnabled) (void)guidance_.set_goal(search_.goal());
  }
  // One guidance period, and the planner aimed at its target (route_guidance.hpp, guide()).
  // Cost: RouteGuidance::step (nothing without guidance).
  template <class Map>
  GuidanceStep guide_planner(const Map& map, const Vec3& position) {
    if constexpr (Guidance::kEnabled) return guide(guidance_, search_, map, position);
    return GuidanceStep{};
  }

  Config cfg_{};
  Search search_{};
  MissionGate gate_{};
  Vec3 goal_ = Vec3::Zero();
  Setpoint sp_{};
  Guidance guidance_{};
};

// ----------------------------------------------------------------------------------------
// UAV

struct UavNavigatorConfig {
  CellSearchConfig search{};
  /// The route guidance above the planner (used when the navigator's Guidance has it).
  RouteGuidanceConfig guidance{};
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
  /// stop_accel_fraction * max_accel, from where the setpoint already is, ends within the
  /// committed path, and the stopping check (stop_guard) looks that far ahead. The vehicle lags
  /// its setpoint, so it brakes later than the setpoint does; the slack of braking at
  /// max_accel covers that lag. In (0, 1].
  float stop_accel_fraction = 0.5f;
  /// Check the map before moving on: the straight stopping segment from the pose along the new
  /// velocity must be clear of Occupied within search.vehicle_radius (or, inside that, the
  /// largest level down to body_radius the pose itself clears: stop_check_radius); else brake.
  bool stop_guard = true;
  /// m, the vehicle's own radius: the stopping check never accepts less clearance (0: half of
  /// search.vehicle_radius).
  float body_radius = 0.0f;
  float yaw_min_speed = 0.2f;  ///< m/s below which the yaw is held
  /// rad, half the depth sensor's horizontal field of view: while the horizontal course is
  /// further than this off the yaw setpoint, the camera does not see where the vehicle goes
  /// (the margin beside a committed segment may still be Unknown), so the horizontal speed is
  /// capped at blind_speed until the yaw has turned. pi or more: no cap.
  float view_half_angle = 0.75f;
  float blind_speed = 0.3f;  ///< m/s, see view_half_angle
  /// rad/s: while it stops without a committed path (NoPath, escape search running) the UAV
  /// turns on the spot at this rate, so a forward-looking camera maps the space beside and
  /// behind it (committed segments must be known free). 0 holds the yaw; at most max_yaw_rate.
  float look_around_yaw_rate = 0.8f;
  std::uint64_t max_dt_us = 100000;
};

struct UavSetpoint {
  Vec3 position = Vec3::Zero();  ///< m, ENU
  Vec3 velocity = Vec3::Zero();  ///< m/s feed-forward, ENU
  /// m/s^2 feed-forward, ENU: the velocity's change over the last update divided by its dt (so
  /// at most max_accel); zero when dt is 0 or the setpoint was reset. An autopilot that takes it
  /// (PX4: SET_POSITION_TARGET_LOCAL_NED with the acceleration bits cleared) follows braking
  /// and turns without the lag of its velocity loop.
  Vec3 acceleration = Vec3::Zero();
  float yaw = 0.0f;  ///< rad from +x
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
  /// The stopping check found an obstacle on the stopping segment and braked instead of
  /// following the path in this update.
  bool guarded = false;
  /// Map queries of the navigator's own stopping check in this update (beside
  /// plan.map_queries); at most UavNavigator::kMaxGuardQueries.
  std::uint16_t guard_queries = 0;
  /// The route guidance's period (target, expansions, map queries) when the planner ran.
  GuidanceStep guidance{};
  Plan plan{};  ///< the planner step: mode, nodes_evaluated, map_queries, path
};

template <class Search = CellSearch<>, class Guidance = NoRouteGuidance>
class UavNavigator : public NavigatorCore<Search, UavNavigatorConfig, UavSetpoint, Guidance> {
  using Core = NavigatorCore<Search, UavNavigatorConfig, UavSetpoint, Guidance>;
  using Core::cfg_, Core::search_, Core::gate_, Core::goal_, Core::sp_;

 public:
  using Plan = typename Search::Plan;
  using Step = UavStep<Plan>;
  /// Map queries of the stopping check per update, at most (Step::guard_queries).
  static constexpr std::uint16_t kMaxGuardQueries = 5;

  /// Sets the limits; refuses non-positive limits (returns false, nothing changed). Resets to
  /// Idle. O(1).
  bool configure(const UavNavigatorConfig& config) { return this->adopt(config, valid(config)); }

  /// Whether configure() would take `config` (changes nothing). O(1).
  [[nodiscard]] static bool valid(const UavNavigatorConfig& config) {
    return Core::shared_limits_ok(config) && config.max_yaw_rate > 0.0f && config.position_gain > 0.0f &&
           config.max_lead > 0.0f && config.takeoff_altitude >= 0.0f && config.lookahead >= 0.0f &&
           config.look_around_yaw_rate >= 0.0f && config.stop_accel_fraction > 0.0f &&
           config.stop_accel_fraction <= 1.0f && config.view_half_angle > 0.0f && config.blind_speed >= 0.0f;
  }

  /// Accepts a goal (from Idle, Navigate, Arrived or Hold) or says why not; a refused goal
  /// leaves the mission as it was. Checks: finite, a good pose exists, within
  /// max_goal_distance and the altitude band, and (if the goal is inside the map's window)
  /// not occupied within goal_body_radius(). O(one map query + planner reset).
  template <class Map>
  GoalError set_goal(const Vec3& goal, const Map& map, std::uint64_t now_us) {
    if (!all_finite(goal)) return GoalError::NotFinite;
    if (!gate_.have_good()) return GoalError::NoPose;
    const Vec3& at = gate_.good().position;
    if ((goal - at).norm() > cfg_.goal.max_goal_distance || goal.z() < cfg_.goal.min_z ||
        goal.z() > cfg_.goal.max_z) {
      return GoalError::OutOfReach;
    }
    if (map.in_window(goal) &&
        map.around(goal, goal_body_radius(cfg_.body_radius, cfg_.search.vehicle_radius)) ==
            Occupancy::Occupied) {
      return GoalError::InsideObstacle;
    }
    const bool climb = cfg_.takeoff_altitude > 0.0f && gate_.machine().state() == MissionState::Idle &&
                       at.z() < cfg_.takeoff_altitude - cfg_.takeoff_tolerance;
    if (!climb && search_.reset(at, goal, cfg_.search) != PlanError::None) {
      return GoalError::PlannerRejected;
    }
    if (!climb) this->route_to_goal();
    goal_ = goal;
    takeoff_point_ = Vec3(at.x(), at.y(), cfg_.takeoff_altitude);
    gate_.accept_goal(climb ? MissionState::TakeOff : MissionState::Navigate, now_us);
    return GoalError::None;
  }

  /// Drops the goal: Idle, holding the current setpoint. O(1).
  void cancel(std::uint64_t now_us) {
    hold_position_ = sp_.position;
    (void)gate_.machine().go(MissionState::Idle, TransitionReason::Cancelled, now_us);
  }

  /// One control period. `pose`: latest estimate; `map`: the local map (map_query.hpp);
  /// `now_us`: current time. Never blocks, no heap; cost: one route guidance period when the
  /// navigator has one (RouteGuidance::step: at most expansions_per_step expansions and
  /// refresh_per_step map queries), one planner step (Search::kMaxNodesPerStep) plus
  /// O(MaxCellSize) plus at most five map queries (stop_guard).
  template <class Map>
  Step update(const PoseEstimate& pose, const Map& map, std::uint64_t now_us) {
    Step out;
    float dt = 0.0f;
    bool first_good = false;
    const PoseVerdict verdict = gate_.begin(pose, now_us, cfg_.pose, cfg_.max_dt_us, dt, first_good);
    const Vec3 velocity_before = sp_.velocity;
    if (first_good) {  // the setpoint starts where the vehicle is
      sp_.position = pose.position;
      sp_.yaw = fmath::wrap_angle(pose.yaw);
      hold_position_ = pose.position;
    }
    switch (verdict) {
      case PoseVerdict::Lost:
      case PoseVerdict::Waiting:
        stop_blind(dt);
        break;
      case PoseVerdict::Recovered:  // the estimate may have been relocalised: start from it
        sp_.position = pose.position;
        sp_.velocity = Vec3::Zero();
        hold_position_ = pose.position;
        break;
      case PoseVerdict::Usable:
        run(gate_.machine().state(), pose, map, now_us, dt, out);
        break;
    }
    gate_.report(out);
    sanitize();
    const bool reset = first_good || verdict == PoseVerdict::Recovered || !(dt > 0.0f);
    sp_.acceleration = reset ? Vec3::Zero() : Vec3((sp_.velocity - velocity_before) / dt);
    if (!all_finite(sp_.acceleration)) sp_.acceleration = Vec3::Zero();
    out.setpoint = sp_;
    return out;
  }

 private:
  template <class Map>
  void run(MissionState s, const PoseEstimate& pose, const Map& map, std::uint64_t now_us, float dt,
           Step& out) {
    MissionMachine& machine = gate_.machine();
    switch (s) {
      case MissionState::Idle:
        hold(dt);
        return;
      case MissionState::TakeOff: {
        if (std::fabs(pose.position.z() - cfg_.takeoff_altitude) <= cfg_.takeoff_tolerance) {
          if (search_.reset(pose.position, goal_, cfg_.search) != PlanError::None) {
            hold_position_ = pose.position;
            machine.hold(TransitionReason::NoPath, now_us);
            hold(dt);
            return;
          }
          this->route_to_goal();
          (void)machine.go(MissionState::Navigate, TransitionReason::TakeOffDone, now_us);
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
    out.guidance = this->guide_planner(map, pose.position);
    out.plan = search_.step(map, pose.position);
    out.planned = true;
    const Plan& plan = out.plan;
    if (plan.mode == PlanMode::Arrived) {
      if (machine.state() == MissionState::Hold) machine.set_resume(MissionState::Arrived);
      (void)machine.go(MissionState::Arrived, TransitionReason::GoalReached, now_us);
      track(goal_, pose, dt);
      return;
    }
    if (plan.path.empty()) {
      if (plan.mode == PlanMode::Escape) {  // escape search running: stop and wait for it
        if (machine.state() == MissionState::Hold)
          (void)machine.go(MissionState::Navigate, TransitionReason::PathFound, now_us);
      } else if (machine.state() != MissionState::Hold) {
        machine.hold(TransitionReason::NoPath, now_us);
      }
      brake(pose, dt, true);
      return;
    }
    if (machine.state() == MissionState::Hold) {
      (void)machine.go(MissionState::Navigate, TransitionReason::PathFound, now_us);
    }
    // Carrot: the point `lookahead` along pose -> path[0] -> path[1] ... An escape path is
    // followed waypoint by waypoint (the planner moves on when one is reached), so there the
    // carrot is at most one lattice step ahead and does not cut the corners.
    float look = cfg_.lookahead > 0.0f ? cfg_.lookahead : cfg_.search.big_step;
    if (plan.mode == PlanMode::Escape && cfg_.search.grid < look) look = cfg_.search.grid;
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
    // The setpoint must be able to stop within what is committed (the next step may commit
    // nothing), counted from where the setpoint already is: it may lead the pose.
    const float room = committed - (sp_.position - pose.position).norm();
    const UavSetpoint before = sp_;
    track(carrot, pose, dt, stopping_speed(room, stop_accel(), 0.0f));
    if (cfg_.stop_guard && !stop_clear(map, pose, out.guard_queries)) {
      sp_ = before;
      brake(pose, dt, false);
      out.guarded = true;
    }
  }

  [[nodiscard]] float stop_accel() const { return cfg_.stop_accel_fraction * cfg_.max_accel; }

  // The stopping check: the segment from the pose to the setpoint's stopping point (braking at
  // stop_accel) is clear of Occupied within stop_check_radius. At most five map queries
  // (kMaxGuardQueries), counted in `queries`.
  template <class Map>
  bool stop_clear(const Map& map, const PoseEstimate& pose, std::uint16_t& queries) const {
    const float v = sp_.velocity.norm();
    const Vec3 stop = sp_.position + sp_.velocity * (v / (2.0f * stop_accel()));
    const float full = cfg_.search.vehicle_radius;
    const float r =
        stop_check_radius(map, pose.position, full, stop_body_radius(cfg_.body_radius, full), queries);
    if (!(r > 0.0f)) return true;
    ++queries;
    return map.along(pose.position, stop, r) != Occupancy::Occupied;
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
    cap_blind_course(v_des);
    limit_velocity_change(v_des, dt);
    advance(pose, dt);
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

  // Caps the horizontal part of v_des at blind_speed while its course is more than
  // view_half_angle off the yaw setpoint (the yaw the vehicle is turning to; estimates without
  // a yaw are common, so the setpoint's is the one always known).
  void cap_blind_course(Vec3& v_des) const {
    if (!(cfg_.view_half_angle < fmath::kPi)) return;
    const float vxy = std::sqrt(v_des.x() * v_des.x() + v_des.y() * v_des.y());
    if (!(vxy > cfg_.blind_speed)) return;
    const float off = fmath::wrap_angle(fmath::atan2(v_des.y(), v_des.x()) - sp_.yaw);
    if (!(std::fabs(off) > cfg_.view_half_angle)) return;
    v_des.x() *= cfg_.blind_speed / vxy;
    v_des.y() *= cfg_.blind_speed / vxy;
  }

  // The setpoint moves on by its velocity, at most max_lead ahead of the pose.
  void advance(const PoseEstimate& pose, float dt) {
    sp_.position += sp_.velocity * dt;
    const Vec3 lead = sp_.position - pose.position;
    const float lead_n = lead.norm();
    if (lead_n > cfg_.max_lead) sp_.position = pose.position + lead * (cfg_.max_lead / lead_n);
  }

  // Stop along the current direction within the acceleration limit (escape search, NoPath,
  // the stopping check), turning to look around when `look`.
  void brake(const PoseEstimate& pose, float dt, bool look) {
    limit_velocity_change(Vec3::Zero(), dt);
    if (look) {
      const float rate =
          cfg_.look_around_yaw_rate < cfg_.max_yaw_rate ? cfg_.look_around_yaw_rate : cfg_.max_yaw_rate;
      sp_.yaw = fmath::wrap_angle(sp_.yaw + rate * dt);
    }
    advance(pose, dt);
    hold_position_ = sp_.position;
  }

  // No usable pose: the same stop along the current direction, at max_accel, without the
  // pose (no lead limit, yaw held); it then holds where it stopped. The setpoint never steers
  // back to an older position, so the vehicle does not overshoot and come back.
  void stop_blind(float dt) {
    limit_velocity_change(Vec3::Zero(), dt);
    sp_.position += sp_.velocity * dt;
    hold_position_ = sp_.position;
  }

  // Hover at hold_position_ (Idle: where it stopped): the feed-forward velocity decays within
  // the acceleration limit.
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
    if (!all_finite(sp_.position)) sp_.position = gate_.have_good() ? gate_.good().position : Vec3::Zero();
    if (!all_finite(sp_.velocity)) sp_.velocity = Vec3::Zero();
    if (!std::isfinite(sp_.yaw)) sp_.yaw = 0.0f;
  }

  Vec3 takeoff_point_ = Vec3::Zero();
  Vec3 hold_position_ = Vec3::Zero();
};

// ----------------------------------------------------------------------------------------
// Car

struct CarNavigatorConfig {
  CarSearchConfig search{};
  /// The route guidance above the planner (used when the navigator's Guidance has it).
  RouteGuidanceConfig guidance{};
  PoseWatchConfig pose{};
  GoalLimits goal{};
  float max_speed = 1.0f;  ///< m/s, forward and reverse
  float max_accel = 1.0f;  ///< m/s^2
  /// m/s^2 when holding or arrived, and the deceleration the speed cap assumes: no more than
  /// the car really brakes at.
  float max_brake = 3.0f;
  /// s from a braking setpoint to the wheels braking (control period, bus, ESC): the speed is
  /// capped so that braking at max_brake after this delay ends within the committed path.
  float response_time = 0.15f;
  /// Check the map before moving on: the arc the car would stop on must be clear of Occupied
  /// (stop_check_radius); else brake.
  bool stop_guard = true;
  /// m, the car's own radius: the stopping check never accepts less clearance (0: half of
  /// search.vehicle_radius).
  float body_radius = 0.0f;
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
  bool guarded = false;  ///< the stopping check braked instead of following the path
  /// Map queries of the stopping check in this update (beside plan.map_queries); at most
  /// CarNavigator::kMaxGuardQueries.
  std::uint16_t guard_queries = 0;
  /// The route guidance's period (target, expansions, map queries) when the planner ran.
  GuidanceStep guidance{};
  Plan plan{};
};

template <class Search = CarSearch<>, class Guidance = NoRouteGuidance>
class CarNavigator : public NavigatorCore<Search, CarNavigatorConfig, CarSetpoint, Guidance> {
  using Core = NavigatorCore<Search, CarNavigatorConfig, CarSetpoint, Guidance>;
  using Core::cfg_, Core::search_, Core::gate_, Core::goal_, Core::sp_;

 public:
  using Plan = typename Search::Plan;
  using Step = CarStep<Plan>;
  /// Map queries of the stopping check per update, at most (Step::guard_queries).
  static constexpr std::uint16_t kMaxGuardQueries = 6;

  /// Sets the limits; refuses non-positive ones (false, nothing changed). Resets to Idle. O(1).
  bool configure(const CarNavigatorConfig& config) { return this->adopt(config, valid(config)); }

  /// Whether configure() would take `config` (changes nothing). O(1).
  [[nodiscard]] static bool valid(const CarNavigatorConfig& config) {
    return Core::shared_limits_ok(config) && config.max_brake > 0.0f && config.max_steer_rate > 0.0f &&
           config.response_time >= 0.0f;
  }

  /// As UavNavigator::set_goal (the altitude band is not checked; the goal's z is the plane's).
  template <class Map>
  GoalError set_goal(const Vec3& goal, const Map& map, std::uint64_t now_us) {
    if (!all_finite(goal)) return GoalError::NotFinite;
    if (!gate_.have_good()) return GoalError::NoPose;
    const Vec3& at = gate_.good().position;
    const Vec3 g(goal.x(), goal.y(), at.z());
    if ((g - at).norm() > cfg_.goal.max_goal_distance) return GoalError::OutOfReach;
    if (map.in_window(g) && map.around(g, goal_body_radius(cfg_.body_radius, cfg_.search.vehicle_radius)) ==
                                Occupancy::Occupied) {
      return GoalError::InsideObstacle;
    }
    if (search_.reset(at, g, cfg_.search) != PlanError::None) return GoalError::PlannerRejected;
    this->route_to_goal();
    goal_ = g;
    gate_.accept_goal(MissionState::Navigate, now_us);
    return GoalError::None;
  }

  /// Drops the goal: Idle, braking. O(1).
  void cancel(std::uint64_t now_us) {
    (void)gate_.machine().go(MissionState::Idle, TransitionReason::Cancelled, now_us);
  }

  /// One control period, as UavNavigator::update. Cost: one route guidance period when the
  /// navigator has one (RouteGuidance::step), one planner step (Search::kMaxNodesPerStep) plus
  /// O(MaxLayers) plus at most six map queries (stopping check).
  template <class Map>
  Step update(const PoseEstimate& pose, const Map& map, std::uint64_t now_us) {
    Step out;
    float dt = 0.0f;
    bool first_good = false;
    const PoseVerdict verdict = gate_.begin(pose, now_us, cfg_.pose, cfg_.max_dt_us, dt, first_good);
    MissionMachine& machine = gate_.machine();
    const MissionState s = machine.state();
    if (verdict != PoseVerdict::Usable || s == MissionState::Idle || s == MissionState::Arrived) {
      brake(dt);
    } else {
      out.guidance = this->guide_planner(map, pose.position);
      out.plan = search_.step(map, pose.position, pose.yaw);
      out.planned = true;
      const Plan& plan = out.plan;
      if (plan.mode == PlanMode::Arrived) {
        (void)machine.go(MissionState::Arrived, TransitionReason::GoalReached, now_us);
        brake(dt);
      } else if (plan.path.empty()) {
        if (s != MissionState::Hold) machine.hold(TransitionReason::NoPath, now_us);
        brake(dt);
      } else {
        if (s == MissionState::Hold)
          (void)machine.go(MissionState::Navigate, TransitionReason::PathFound, now_us);
        drive(plan, pose, map, dt, out);
      }
    }
    gate_.report(out);
    if (!std::isfinite(sp_.speed)) sp_.speed = 0.0f;
    if (!std::isfinite(sp_.steer)) sp_.steer = 0.0f;
    out.setpoint = sp_;
    return out;
  }

 private:
  // Steering toward the first primitive's angle (rate-limited); speed toward d * max_speed,
  // capped by the braking distance to the goal and by the stop within the committed
  // primitives of the first one's direction (acceleration-limited). Changing direction
  // passes through zero speed first. Then the stopping check: if the arc the car would stop
  // on (at the new speed and steering) is not clear, it brakes on its current arc instead.
  template <class Map>
  void drive(const Plan& plan, const PoseEstimate& pose, const Map& map, float dt, Step& out) {
    const CarNode& first = plan.path[0];
    const CarSetpoint before = sp_;
    steer_toward(first.steer, dt);
    float committed = 0.0f;  // chords: a little shorter than the arcs, so on the safe side
    Vec3 from = pose.position;
    for (const CarNode& node : plan.path) {
      if (node.direction != first.direction) break;
      committed += (node.position - from).norm();
      from = node.position;
    }
    float v = std::sqrt(2.0f * cfg_.max_accel * (goal_ - pose.position).norm());
    const float stop = stopping_speed(committed, cfg_.max_brake, cfg_.response_time);
    if (v > stop) v = stop;
    if (v > cfg_.max_speed) v = cfg_.max_speed;
    const float want = static_cast<float>(first.direction) * v;
    float dv = want - sp_.speed;
    const bool braking = (sp_.speed > 0.0f && dv < 0.0f) || (sp_.speed < 0.0f && dv > 0.0f);
    const float max_dv = (braking ? cfg_.max_brake : cfg_.max_accel) * dt;
    if (dv > max_dv) dv = max_dv;
    if (dv < -max_dv) dv = -max_dv;
    sp_.speed += dv;
    if (cfg_.stop_guard && !stop_clear(map, pose, out.guard_queries)) {
      sp_ = before;
      brake(dt);
      out.guarded = true;
    }
  }

  // The stopping check: the arc the car covers from `pose` at the setpoint's speed and steering
  // while it reacts (response_time) and brakes at max_brake, as two chords each swept by the
  // stopping radius (stop_check_radius) plus its sagitta, must be clear of Occupied. At most
  // six map queries (kMaxGuardQueries), counted in `queries`.
  template <class Map>
  bool stop_clear(const Map& map, const PoseEstimate& pose, std::uint16_t& queries) const {
    const float v = std::fabs(sp_.speed);
    if (!(v > 0.0f)) return true;
    const float full = cfg_.search.vehicle_radius;
    const float r =
        stop_check_radius(map, pose.position, full, stop_body_radius(cfg_.body_radius, full), queries);
    if (!(r > 0.0f)) return true;
    const float half = 0.5f * (v * cfg_.response_time + v * v / (2.0f * cfg_.max_brake));
    float s = 0.0f, c = 1.0f;
    fmath::sin_cos(sp_.steer, s, c);
    const float sagitta = half * half * std::fabs(s / c) / cfg_.search.wheelbase * 0.125f;
    const std::int8_t d = sp_.speed > 0.0f ? 1 : -1;
    CarNode at;
    at.position = pose.position;
    at.theta = pose.yaw;
    const CarNode mid = search_.primitive(at, sp_.steer, d, half);
    const CarNode end = search_.primitive(mid, sp_.steer, d, half);
    ++queries;
    if (map.along(at.position, mid.position, r + sagitta) == Occupancy::Occupied) return false;
    ++queries;
    return map.along(mid.position, end.position, r + sagitta) != Occupancy::Occupied;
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
};

}  // namespace cella
