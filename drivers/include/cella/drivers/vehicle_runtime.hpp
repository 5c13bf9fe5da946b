// VehicleRuntime<Profile>: the companion computer's runtime, the one loop that cella_node (the
// TX2 daemon) and the simulator's linked runs (cella-sim with uav.link: mavlink) both run. It
// wires a VehicleStack (map + navigator + per-period policy) to the platform's devices, which
// the platform's main owns and hands in:
//
//   clock         port::Clock (POSIX on the TX2, the virtual clock in the simulator)
//   link          OffboardLink on a serial stream to the autopilot: the pose in, setpoints out
//   actuation     CarActuation on a CAN bus (a car driving its ESC and servo itself), optional
//   point sources up to kMaxPointSources PointSource (UDP depth points, OBSTACLE_DISTANCE, the
//                 simulator's camera)
//
// The task table is static data (kTaskTable, AP_Scheduler style): name, rate, budget.
//   link    every tick     OffboardLink::poll (MAVLink in/out), CarActuation::poll (CAN)
//   points  every tick     up to kBatchesPerTick batches per source -> VehicleStack::sense
//   plan    plan period    pose from the link -> VehicleStack::update -> setpoint out. The goal
//                          goes to the stack once the vehicle follows (the link Active, or a
//                          car on CAN); until then the navigator holds where the vehicle is,
//                          which is what the link streams before it asks for OFFBOARD. When
//                          the vehicle stops following (a pilot took over) the mission ends.
//                          While the autopilot climbs by itself (ArduCopter's NAV_TAKEOFF,
//                          OffboardLink::climb_pending) the stack does not run: its first
//                          pose and setpoint are the top of the climb, not the ground.
//   status  5 s            RuntimeObserver::on_status (a platform's log line); a failed
//                          mission download is tried again
// At the goal the mission ends as configured (RuntimeConfig::mission_end, or the downloaded
// mission's last NAV_LAND / NAV_RETURN_TO_LAUNCH): hold, land or return to launch (the link
// sends the command and stops streaming), or stop and disarm a car; the same when the planner
// gives up (RuntimeConfig::give_up_after_s without progress).
// With a MissionClient (set_mission_client) the link task also runs the mission protocol: the
// autopilot's mission is downloaded once the autopilot is up and flown in place of the
// requested one, its progress reported back (MISSION_CURRENT, MISSION_ITEM_REACHED); a ground
// station's go-to replaces whatever is flown while the mission has not ended, or has ended in
// a hold.
// The base tick is the plan period split into ticks of at most kMaxTickUs.
//
// What a platform wants to know (log lines, a trajectory) it learns through RuntimeObserver.
// No heap, no exceptions; sizeof(VehicleRuntime) holds one batch of PointFeed::kMaxPoints.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "cella/drivers/car_actuation.hpp"
#include "cella/drivers/mission_client.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "cella/drivers/point_feed.hpp"
#include "cella/drivers/point_source.hpp"
#include "cella/drivers/vehicle_output.hpp"
#include "cella/port/clock.hpp"
#include "cella/scheduler.hpp"
#include "cella/vehicle_stack.hpp"

namespace cella::drivers {

struct RuntimeConfig {
  float plan_rate_hz = 20.0f;  ///< 1 .. 1000 Hz: plan period and setpoint rate
  float max_speed = 1.0f;      ///< car on CAN: m/s at throttle 1
  float max_steer = 0.45f;     ///< car on CAN: rad at steering 1
  /// At the goal: hold there (streaming), land or return to launch (UAV), stop and disarm
  /// (car). A UAV may not disarm in the air, a car cannot land: configure() refuses those.
  MissionEnd mission_end = MissionEnd::Hold;
  /// The planner gives up (and the mission ends as configured) when, while the vehicle follows,
  /// its distance to the waypoint flown to has not shrunk by kGiveUpProgress for this long:
  /// boxed in, or circling a goal it cannot reach. 0: never (it keeps trying); else 1 .. 3600 s.
  float give_up_after_s = 0.0f;
};

enum class RuntimeError : std::uint8_t {
  None = 0,
  BadRate = 1,        ///< plan_rate_hz outside 1 .. 1000 or not finite
  BadCarLimits = 2,   ///< a car's max_speed or max_steer not positive and finite
  BadMissionEnd = 3,  ///< Land / ReturnToLaunch for a car, Disarm for a UAV
  BadGiveUp = 4,      ///< give_up_after_s not 0 and not in 1 .. 3600
};

struct RuntimeCounters {
  std::uint64_t point_batches = 0;  ///< batches integrated into the map
  std::uint64_t points = 0;         ///< points in them
  std::uint64_t map_errors = 0;     ///< batches the map refused (origin outside the window, ...)
  std::uint64_t plan_steps = 0;     ///< plan periods with a pose
  std::uint64_t goal_refusals = 0;  ///< periods the navigator refused the requested goal
  std::uint64_t setpoints_refused = 0;
};

/// One plan period, as the observer sees it.
struct PlanReport {
  /// The vehicle follows (link Active, or a car driving its own actuators); otherwise the
  /// autopilot flies itself and the navigator holds (Idle).
  bool following = false;
  LinkState link = LinkState::WaitingForAutopilot;
  PoseEstimate pose{};
  MissionState state = MissionState::Idle;
  TransitionReason reason = TransitionReason::None;  ///< of the last transition
  bool transitioned = false;
  bool planned = false;  ///< the planner ran (mode and nodes are meaningful)
  PlanMode mode = PlanMode::NoPath;
  std::uint32_t nodes_evaluated = 0;
  /// Where the vehicle is sent: a UAV's position setpoint, a car's next path node (its pose
  /// when it has none).
  Vec3 target = Vec3::Zero();
  std::uint8_t waypoint = 0;   ///< the mission's waypoint flown to (0-based)
  bool final_waypoint = true;  ///< it is the goal: arriving there ends the mission
};

/// What happened to the mission at run time (MissionClient), for the platform's log.
struct MissionNote {
  enum class Kind : std::uint8_t {
    Downloaded,      ///< the autopilot's mission: `count` waypoints, `end`
    DownloadFailed,  ///< `error`; tried again at the next status period
    GoTo,            ///< a ground station's destination `position`, flown now
    GoToRefused,     ///< `position` not finite, or the mission ended in a landing / disarm
    GaveUp,          ///< no progress toward `position` for give_up_after_s: the mission ends
  };
  Kind kind = Kind::Downloaded;
  std::size_t count = 0;
  MissionEnd end = MissionEnd::Hold;
  MissionClientError error = MissionClientError::None;
  Vec3 position = Vec3::Zero();
};

/// What the runtime tells its platform. Every hook is optional (the defaults do nothing) and is
/// called from inside a task, so it must be short and must not allocate.
class RuntimeObserver {
 public:
  virtual void on_link_event(const LinkEvent& /*event*/) {}
  virtual void on_link_state(LinkState /*from*/, LinkState /*to*/) {}
  /// The requested goal was accepted, or (first refusal only) refused with `error`.
  virtual void on_goal(const Vec3& /*goal*/, bool /*accepted*/, GoalError /*error*/) {}
  /// Right before and after the stack's update in a plan period (timing, logs).
  virtual void on_plan_begin() {}
  virtual void on_plan(const PlanReport& /*report*/) {}
  virtual void on_status() {}
  virtual void on_mission(const MissionNote& /*note*/) {}

 protected:
  ~RuntimeObserver() = default;
};

template <class Profile>
class VehicleRuntime {
 public:
  using Stack = VehicleStack<Profile>;
  static constexpr bool kCar = Stack::kCar;
  static constexpr std::size_t kMaxPointSources = 2;
  static constexpr std::size_t kBatchesPerTick = 4;   ///< per source and tick
  static constexpr std::uint32_t kMaxTickUs = 10000;  ///< the longest base tick
  static constexpr std::uint32_t kStatusPeriodUs = 5000000;
  static constexpr std::size_t kTaskCount = 4;
  static constexpr std::size_t kMaxWaypoints = 16;  ///< a mission's waypoints, the goal included
  static constexpr float kGiveUpProgress = 0.5f;    ///< m closer that counts as progress
  static_assert(MissionClient::kMaxWaypoints <= kMaxWaypoints, "a downloaded mission fits");

  /// How often a task of the table runs.
  enum class TaskRate : std::uint8_t { EveryTick, PlanPeriod, StatusPeriod };
  struct TaskEntry {
    const char* name;
    TaskRate rate;
    std::uint8_t budget_percent;  ///< of one base tick
    void (*run)(void* runtime);
  };

  /// The devices stay the caller's and must outlive the runtime. O(1).
  VehicleRuntime(port::Clock& clock, Stack& stack, OffboardLink& link, CarActuation* actuation)
      : clock_(clock), stack_(stack), link_(link), actuation_(actuation) {}
  VehicleRuntime(const VehicleRuntime&) = delete;
  VehicleRuntime& operator=(const VehicleRuntime&) = delete;

  /// Builds the schedule for `config.plan_rate_hz` from kTaskTable. On error nothing changes.
  /// O(tasks^2).
  RuntimeError configure(const RuntimeConfig& config) {
    if (!(config.plan_rate_hz >= 1.0f) || !(config.plan_rate_hz <= 1000.0f)) return RuntimeError::BadRate;
    if (kCar && actuation_ != nullptr &&
        (!(config.max_speed > 0.0f) || !(config.max_steer > 0.0f) || !std::isfinite(config.max_speed) ||
         !std::isfinite(config.max_steer))) {
      return RuntimeError::BadCarLimits;
    }
    if (kCar ? (config.mission_end == MissionEnd::Land || config.mission_end == MissionEnd::ReturnToLaunch)
             : config.mission_end == MissionEnd::Disarm) {
      return RuntimeError::BadMissionEnd;
    }
    if (config.give_up_after_s != 0.0f &&
        !(config.give_up_after_s >= 1.0f && config.give_up_after_s <= 3600.0f))
      return RuntimeError::BadGiveUp;
    const auto plan_period =
        static_cast<std::uint32_t>(std::lround(1.0e6 / static_cast<double>(config.plan_rate_hz)));
    const std::uint32_t per_plan = (plan_period + kMaxTickUs - 1u) / kMaxTickUs;
    const std::uint32_t tick = plan_period / per_plan;
    const std::uint32_t status_ticks = (kStatusPeriodUs + tick / 2u) / tick;
    for (std::size_t i = 0; i < kTaskCount; ++i) {
      const TaskEntry& e = kTaskTable[i];
      const std::uint32_t ticks = e.rate == TaskRate::EveryTick    ? 1u
                                  : e.rate == TaskRate::PlanPeriod ? per_plan
                                                                   : status_ticks;
      const std::uint32_t budget = tick * e.budget_percent / 100u;
      tasks_[i] = SchedulerTask{e.name, tick * ticks, budget > 0u ? budget : 1u, e.run, this};
    }
    if (scheduler_.configure(tasks_, kTaskCount, tick) != SchedulerError::None) return RuntimeError::BadRate;
    config_ = config;
    mission_end_ = config.mission_end;
    return RuntimeError::None;
  }

  /// Runs `client` (which must also be one of the link's frame sinks) in the link task: go-to
  /// always; with `download` the autopilot's mission replaces the requested one. O(1).
  void set_mission_client(MissionClient* client, bool download) {
    mission_ = client;
    download_ = download;
  }

  /// Adds a source the points task polls; false when kMaxPointSources are taken. O(1).
  bool add_point_source(PointSource& source) {
    if (source_count_ == kMaxPointSources) return false;
    sources_[source_count_++] = &source;
    return true;
  }
  void set_observer(RuntimeObserver* observer) { observer_ = observer; }

  /// Asks the autopilot to follow (OFFBOARD / GUIDED and armed) unless a car drives its own
  /// actuators on CAN. O(1).
  void start() {
    if (!kCar || actuation_ == nullptr) link_.engage();
  }

  /// The goal (ENU), handed to the stack once the vehicle follows: the link is Active, or a
  /// car drives its own actuators. A mission of one waypoint. O(1).
  void request_goal(const Vec3& goal) { (void)request_mission(&goal, 1); }

  /// A mission: the waypoints (ENU) in order, the last one the goal; each is handed to the
  /// stack when the vehicle has arrived at the one before, and the mission ends (as configured)
  /// at the last. It replaces the one flown, also one that ended in a hold. false, and nothing
  /// changes, when `count` is 0, above kMaxWaypoints, a waypoint is not finite, or the mission
  /// ended in a landing, a return or a disarm. O(count).
  bool request_mission(const Vec3* waypoints, std::size_t count) {
    if (waypoints == nullptr || count == 0 || count > kMaxWaypoints) return false;
    for (std::size_t i = 0; i < count; ++i)
      if (!all_finite(waypoints[i])) return false;
    if (ended_ && mission_end_ != MissionEnd::Hold) return false;  // landed, returning or disarmed
    ended_ = false;
    from_autopilot_ = false;
    for (std::size_t i = 0; i < count; ++i) waypoints_[i] = waypoints[i];
    waypoint_count_ = count;
    waypoint_ = 0;
    goal_wanted_ = true;
    goal_handed_ = false;
    return true;
  }
  /// The waypoint flown to now (0-based) and how many the mission has. O(1).
  [[nodiscard]] std::size_t waypoint() const { return waypoint_; }
  [[nodiscard]] std::size_t waypoint_count() const { return waypoint_count_; }

  /// Ends the mission now as configured (the goal reached, or the platform shutting down):
  /// from here on nothing but the end is sent (a car on CAN gets neutral commands). Hold
  /// changes nothing. O(1).
  void end_mission() {
    if (ended_) return;
    ended_ = true;
    if (mission_ != nullptr) {
      mission_->finish();
      mission_->set_goto_allowed(mission_end_ == MissionEnd::Hold);
    }
    if (mission_end_ == MissionEnd::Hold) return;
    if (!kCar || actuation_ == nullptr) link_.end_mission(mission_end_);
  }
  [[nodiscard]] bool mission_ended() const { return ended_; }
  /// How the mission ends: the configured end, or the downloaded mission's. O(1).
  [[nodiscard]] MissionEnd mission_end() const { return mission_end_; }

  /// Runs the schedule until `end_us` on the runtime's clock (blocks in its sleep). No heap.
  void run_until_us(port::Micros end_us) { scheduler_.run_until_us(clock_, end_us); }

  /// The latest pose from the link with the runtime's yaw; false until the autopilot sent one.
  /// O(1).
  bool pose(PoseEstimate& out) const {
    const VehiclePose& p = link_.pose();
    if (!p.valid) return false;
    out.stamp_us = p.stamp_us;  // the autopilot's sample time, in our clock once TIMESYNC runs
    out.position = p.position;
    out.yaw = yaw_;
    return true;
  }
  [[nodiscard]] float yaw() const { return yaw_; }
  [[nodiscard]] bool have_yaw() const { return have_yaw_; }
  [[nodiscard]] const RuntimeCounters& counters() const { return counters_; }
  [[nodiscard]] const Scheduler<kTaskCount>& scheduler() const { return scheduler_; }
  [[nodiscard]] std::uint32_t tick_us() const { return scheduler_.tick_us(); }
  [[nodiscard]] const RuntimeConfig& config() const { return config_; }
  [[nodiscard]] MissionState mission_state() const { return stack_.navigator().state(); }

 private:
  template <void (VehicleRuntime::*Fn)()>
  static void call(void* self) {
    (static_cast<VehicleRuntime*>(self)->*Fn)();
  }

  void poll_links() {
    link_.poll();
    if (actuation_ != nullptr) actuation_->poll();
    LinkEvent e;
    while (link_.next_event(e)) {
      if (observer_ != nullptr) observer_->on_link_event(e);
    }
    if (link_.state() != last_link_state_) {
      if (observer_ != nullptr) observer_->on_link_state(last_link_state_, link_.state());
      last_link_state_ = link_.state();
    }
    if (mission_ != nullptr) run_mission_client();
  }

  void run_mission_client() {
    mission_->poll();
    if (download_ && !download_asked_ && mission_->download() == MissionClientError::None)
      download_asked_ = true;
    MissionNote note;
    Vec3 wp[MissionClient::kMaxWaypoints];
    std::size_t n = 0;
    MissionClient::End end = MissionClient::End::None;
    if (mission_->take_mission(wp, n, end)) {
      if (request_mission(wp, n)) {
        from_autopilot_ = true;
        // The mission's own end where the vehicle can do it (a car neither lands nor returns).
        if (!kCar && end == MissionClient::End::Land) mission_end_ = MissionEnd::Land;
        if (!kCar && end == MissionClient::End::ReturnToLaunch) mission_end_ = MissionEnd::ReturnToLaunch;
      }
      note.kind = MissionNote::Kind::Downloaded;
      note.count = n;
      note.end = mission_end_;
      if (observer_ != nullptr) observer_->on_mission(note);
    } else if (download_asked_ && !download_failure_told_ &&
               mission_->state() == MissionDownloadState::Failed) {
      download_failure_told_ = true;
      note.kind = MissionNote::Kind::DownloadFailed;
      note.error = mission_->error();
      if (observer_ != nullptr) observer_->on_mission(note);
    }
    Vec3 dest;
    if (mission_->take_goto(dest)) {
      const bool taken = request_mission(&dest, 1);
      if (taken) mission_->finish();  // the downloaded mission is no longer flown
      note.kind = taken ? MissionNote::Kind::GoTo : MissionNote::Kind::GoToRefused;
      note.position = dest;
      if (observer_ != nullptr) observer_->on_mission(note);
    }
  }

  void integrate_points() {
    for (std::size_t s = 0; s < source_count_; ++s) {
      for (std::size_t k = 0; k < kBatchesPerTick; ++k) {
        PointBatchHeader h;
        const PointSource::Poll r = sources_[s]->poll(h, batch_, PointFeed::kMaxPoints);
        if (r == PointSource::Poll::Nothing) break;
        if (r == PointSource::Poll::Dropped || h.count > PointFeed::kMaxPoints) continue;
        if (stack_.sense(h.origin, batch_, h.count).has_value()) {
          ++counters_.point_batches;
          counters_.points += h.count;
        } else {
          ++counters_.map_errors;
        }
      }
    }
  }

  void update_yaw() {
    const VehiclePose& vp = link_.pose();
    if (vp.has_yaw) {
      yaw_ = vp.yaw;
      have_yaw_ = true;
    } else if (vp.has_attitude) {
      const Quat& q = vp.attitude;
      yaw_ = std::atan2(2.0f * (q.w * q.z + q.x * q.y), 1.0f - 2.0f * (q.y * q.y + q.z * q.z));
      have_yaw_ = true;
    } else if (kCar && vp.velocity.head<2>().norm() > 0.3f) {
      yaw_ = std::atan2(vp.velocity.y(), vp.velocity.x());  // no attitude: the car's track
      have_yaw_ = true;
    }
  }

  void plan() {
    const port::Micros now = clock_.now_us();
    update_yaw();
    PoseEstimate p;
    if (!pose(p)) return;  // nothing to plan from until the autopilot reports a pose
    PlanReport r;
    r.pose = p;
    r.link = link_.state();
    r.following = (kCar && actuation_ != nullptr) || r.link == LinkState::Active;
    ++counters_.plan_steps;
    if (!r.following && link_.climb_pending()) {
      if (observer_ != nullptr) observer_->on_plan(r);  // Idle: the autopilot takes off
      return;
    }
    if (r.following && goal_wanted_ && !goal_handed_) {
      stack_.request_goal(waypoints_[waypoint_]);
      goal_handed_ = true;
    }
    // A pilot (or a failsafe) took the vehicle: the mission ends, nothing re-engages.
    if (followed_ && !r.following) stack_.cancel(now);
    followed_ = r.following;
    if (observer_ != nullptr) observer_->on_plan_begin();
    const auto u = stack_.update(p, now);
    const Vec3& goal = waypoints_[waypoint_];
    if (u.goal_accepted) {
      if (observer_ != nullptr) observer_->on_goal(goal, true, GoalError::None);
    } else if (u.goal_error != GoalError::None && counters_.goal_refusals++ == 0) {
      if (observer_ != nullptr) observer_->on_goal(goal, false, u.goal_error);
    }
    r.waypoint = static_cast<std::uint8_t>(waypoint_);
    r.final_waypoint = waypoint_ + 1 >= waypoint_count_;
    if (u.step.state == MissionState::Arrived && goal_handed_ && !stack_.goal_pending() && !ended_) {
      if (from_autopilot_) mission_->reached(waypoint_);
      if (r.final_waypoint) {
        end_mission();
      } else {
        ++waypoint_;  // on to the next: the stack takes it in the next period
        stack_.request_goal(waypoints_[waypoint_]);
        if (from_autopilot_) mission_->set_current(waypoint_);
      }
    }
    watch_progress(r.following && !ended_ && goal_handed_, p.position, now);
    if (!ended_ || mission_end_ == MissionEnd::Hold) {
      send(u.step.setpoint);
    } else if (kCar && actuation_ != nullptr) {
      (void)actuation_->command(0.0f, 0.0f);  // stopped: neutral until the platform stops
    }
    if (observer_ != nullptr) {
      r.state = u.step.state;
      r.reason = stack_.navigator().last_transition().reason;
      r.transitioned = u.step.transitioned;
      r.planned = u.step.planned;
      r.mode = u.step.plan.mode;
      r.nodes_evaluated = u.step.plan.nodes_evaluated;
      if constexpr (kCar) {
        r.target = u.step.planned && !u.step.plan.path.empty() ? u.step.plan.path[0].position : p.position;
      } else {
        r.target = u.step.setpoint.position;
      }
      observer_->on_plan(r);
    }
  }

  template <class Setpoint>
  void send(const Setpoint& sp) {
    if constexpr (kCar) {
      if (actuation_ != nullptr) {
        const UnitCommand cmd = car_unit_command(sp, config_.max_speed, config_.max_steer);
        if (actuation_->command(cmd.throttle, cmd.steering) != ActuationError::None)
          ++counters_.setpoints_refused;
        return;
      }
      if (link_.set_setpoint(rover_link_setpoint(sp, yaw_)) != SetpointError::None)
        ++counters_.setpoints_refused;
    } else {
      if (link_.set_setpoint(uav_link_setpoint(sp)) != SetpointError::None) ++counters_.setpoints_refused;
    }
  }

  // The give-up watch: the least distance to the waypoint flown to, and when it last shrank by
  // kGiveUpProgress. A new waypoint, or not following, starts it again. O(1).
  void watch_progress(bool watching, const Vec3& position, port::Micros now) {
    if (!watching || config_.give_up_after_s <= 0.0f) {
      watch_waypoint_ = kNoWaypoint;
      return;
    }
    const float d = (waypoints_[waypoint_] - position).norm();
    if (watch_waypoint_ != waypoint_ || d <= best_distance_ - kGiveUpProgress) {
      watch_waypoint_ = waypoint_;
      best_distance_ = d;
      progress_at_ = now;
      return;
    }
    const auto limit = static_cast<port::Micros>(static_cast<double>(config_.give_up_after_s) * 1e6);
    if (now - progress_at_ < limit) return;
    MissionNote note;
    note.kind = MissionNote::Kind::GaveUp;
    note.position = waypoints_[waypoint_];
    note.end = mission_end_;
    if (observer_ != nullptr) observer_->on_mission(note);
    end_mission();
  }

  void status() {
    if (observer_ != nullptr) observer_->on_status();
    if (download_failure_told_) {  // try the download again
      download_asked_ = false;
      download_failure_told_ = false;
    }
  }

  static constexpr TaskEntry kTaskTable[kTaskCount] = {
      {"link", TaskRate::EveryTick, 10, &call<&VehicleRuntime::poll_links>},
      {"points", TaskRate::EveryTick, 40, &call<&VehicleRuntime::integrate_points>},
      {"plan", TaskRate::PlanPeriod, 40, &call<&VehicleRuntime::plan>},
      {"status", TaskRate::StatusPeriod, 10, &call<&VehicleRuntime::status>},
  };

  port::Clock& clock_;
  Stack& stack_;
  OffboardLink& link_;
  CarActuation* actuation_;
  PointSource* sources_[kMaxPointSources] = {};
  std::size_t source_count_ = 0;
  RuntimeObserver* observer_ = nullptr;
  RuntimeConfig config_{};
  RuntimeCounters counters_{};
  Vec3 waypoints_[kMaxWaypoints] = {};
  std::size_t waypoint_count_ = 0, waypoint_ = 0;
  bool goal_wanted_ = false, goal_handed_ = false;
  bool followed_ = false;  ///< the vehicle followed in the last plan period
  bool ended_ = false;     ///< end_mission() ran
  MissionEnd mission_end_ = MissionEnd::Hold;
  MissionClient* mission_ = nullptr;
  bool download_ = false, download_asked_ = false, download_failure_told_ = false;
  bool from_autopilot_ = false;  ///< the mission flown is the downloaded one (progress is reported)
  static constexpr std::size_t kNoWaypoint = ~std::size_t{0};
  std::size_t watch_waypoint_ = kNoWaypoint;  ///< the give-up watch's waypoint
  float best_distance_ = 0.0f;
  port::Micros progress_at_ = 0;
  float yaw_ = 0.0f;
  bool have_yaw_ = false;
  LinkState last_link_state_ = LinkState::WaitingForAutopilot;
  SchedulerTask tasks_[kTaskCount];
  Scheduler<kTaskCount> scheduler_;
  Vec3 batch_[PointFeed::kMaxPoints];
};

}  // namespace cella::drivers
