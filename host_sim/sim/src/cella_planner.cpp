// The vehicle stack in the simulator's loop: cella::VehicleStack of the scenario's profile
// (planner.profile), as cella_node and the firmware compose it; in-process (link: direct,
// StackPlanner) or as the companion of a linked run in the shared VehicleRuntime.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <type_traits>

#include "cella/drivers/offboard_link.hpp"
#include "cella/drivers/vehicle_runtime.hpp"
#include "cella/navigator.hpp"
#include "cella/profiles.hpp"
#include "cella/sim/companion.hpp"
#include "cella/sim/local_planner.hpp"
#include "cella/vehicle_stack.hpp"
#include "cella/voxel_ring.hpp"

namespace cella::sim {
namespace {

Vec3 f(const Vec3d& v) {
  return v.cast<float>();
}

const char* state_name(MissionState s) {
  switch (s) {
    case MissionState::Idle:
      return "idle";
    case MissionState::TakeOff:
      return "takeoff";
    case MissionState::Navigate:
      return "navigate";
    case MissionState::Arrived:
      return "arrived";
    case MissionState::Hold:
      return "hold";
  }
  return "?";
}

const char* mode_name(PlanMode m) {
  switch (m) {
    case PlanMode::Fast:
      return "fast";
    case PlanMode::Avoid:
      return "avoid";
    case PlanMode::Escape:
      return "escape";
    case PlanMode::Arrived:
      return "arrived";
    case PlanMode::NoPath:
      return "nopath";
  }
  return "?";
}

const char* goal_error_name(GoalError e) {
  switch (e) {
    case GoalError::None:
      return "none";
    case GoalError::NotFinite:
      return "not finite";
    case GoalError::NoPose:
      return "no pose";
    case GoalError::OutOfReach:
      return "out of reach";
    case GoalError::InsideObstacle:
      return "inside an obstacle";
    case GoalError::PlannerRejected:
      return "rejected by the planner";
  }
  return "?";
}

// The altitude a UAV starting on the ground takes off to: its mission's first waypoint's (the
// goal's when it has none); 0 for one that starts in the air.
float takeoff_altitude(const Scenario& s) {
  if (s.vehicle != VehicleKind::Uav || !s.start_on_ground) return 0.0f;
  return static_cast<float>(s.waypoints.empty() ? s.goal.z() : s.waypoints.front().z());
}

// The scenario's planner, vehicle and sensor keys as the settings every configuration file
// carries (the same meanings as cella_node's INI keys).
VehicleSettings settings_of(const Scenario& s) {
  VehicleSettings v;
  const bool uav = s.vehicle == VehicleKind::Uav;
  v.body_radius = static_cast<float>(uav ? s.uav.radius : s.car.radius);
  v.safety_margin = static_cast<float>(s.planner.safety_margin);
  v.map_resolution = static_cast<float>(s.planner.map_resolution);
  v.sensor_range = static_cast<float>(uav ? s.camera.range : s.scanner.range);
  v.grid = static_cast<float>(s.planner.grid);
  v.big_step = static_cast<float>(s.planner.big_step);
  v.cell_size = s.planner.cell_size;
  v.avoidance_range = static_cast<float>(s.planner.avoidance_range);
  v.goal_tolerance = static_cast<float>(s.goal_tolerance);
  v.w1 = static_cast<float>(s.planner.w1);
  v.w2 = static_cast<float>(s.planner.w2);
  v.unknown_is_free = s.planner.unknown_is_free;
  v.visit_weight = static_cast<float>(s.planner.visit_weight);
  v.stall_steps = static_cast<std::uint16_t>(s.planner.stall_steps);
  v.escape_z_levels = static_cast<std::uint8_t>(s.planner.escape_z_levels);
  v.view_half_angle = static_cast<float>(s.camera.fov_h_deg * M_PI / 360.0);  // the depth camera's
  v.max_yaw_rate = static_cast<float>(s.uav.max_yaw_rate);
  v.wheelbase = static_cast<float>(s.car.wheelbase);
  v.max_steer = static_cast<float>(s.car.max_steer_deg * M_PI / 180.0);
  v.max_steer_rate = static_cast<float>(s.car.max_steer_rate_deg * M_PI / 180.0);
  v.max_brake =
      static_cast<float>(s.car.max_accel);  // the bicycle model brakes no harder than it accelerates
  v.plane_z = static_cast<float>(s.scanner.mount_height);
  v.max_speed = static_cast<float>(uav ? s.uav.max_speed_xy : s.car.max_speed);
  v.max_accel = static_cast<float>(uav ? s.planner.max_accel : s.car.max_accel);
  v.route_guidance = s.planner.route_guidance;
  v.takeoff_altitude = takeoff_altitude(s);
  return v;
}

// Centres of the map's occupied voxels (a car's on the ground plane), for plots.
template <class Stack>
std::vector<Vec3d> occupied_centres(const typename Stack::Map& map) {
  std::vector<Vec3d> out;
  using Map = typename Stack::Map;
  const VoxelKey o = map.window_origin();
  const double r = map.resolution();
  for (std::int32_t z = 0; z < static_cast<std::int32_t>(Map::size_z()); ++z)
    for (std::int32_t y = 0; y < static_cast<std::int32_t>(Map::size_y()); ++y)
      for (std::int32_t x = 0; x < static_cast<std::int32_t>(Map::size_x()); ++x) {
        const VoxelKey k{o.x + x, o.y + y, o.z + z};
        if (map.at_key(k) == Occupancy::Occupied) {
          out.emplace_back((k.x + 0.5) * r, (k.y + 0.5) * r, Stack::kCar ? 0.0 : (k.z + 0.5) * r);
        }
      }
  return out;
}

// The vehicle stack of profile P in the simulator's loop: sensor batches in, setpoints out.
template <class P>
class StackPlanner final : public LocalPlanner {
 public:
  using Stack = VehicleStack<P>;

  explicit StackPlanner(const Scenario& s) : s_(s), stack_(std::make_unique<Stack>()) {
    if (!s.waypoints.empty())
      throw std::runtime_error(
          s.file + ": waypoints: a mission is flown by the companion (uav.link: mavlink, car.link: can)");
    const bool uav = s.vehicle == VehicleKind::Uav;
    Vec3 centre = f(s.start);
    const StackError e = stack_->configure(stack_config<Stack>(settings_of(s)), centre);
    if (e == StackError::BadMap)
      throw std::runtime_error(s.file + ": the map refuses planner.map_resolution / the sensor range");
    if (e != StackError::None)
      throw std::runtime_error(s.file + ": the navigator refuses the planner/" + (uav ? "uav" : "car") +
                               " limits");
    stack_->request_goal(f(s.goal));
  }
  void insert(const PointBatch& b) override {
    frame_points(b, pts_);
    (void)stack_->sense(f(b.origin), pts_.data(), pts_.size());
  }
  PlanReply plan(const PlanRequest& r) override {
    const cella::PoseEstimate pose{static_cast<std::uint64_t>(std::llround(r.time_s * 1e6)), f(r.position),
                                   static_cast<float>(r.yaw)};
    const auto u = stack_->update(pose, pose.stamp_us);
    const auto& step = u.step;
    PlanReply out;
    // Refused: the stack offers the goal again each period, as on the vehicle (the map may
    // clear a noisy voxel near it); the run says why if it never takes it.
    if (stack_->goal_pending() && u.goal_error != GoalError::None)
      out.goal_refused = goal_error_name(u.goal_error);
    if constexpr (Stack::kCar) {
      out.car_speed = step.setpoint.speed;
      out.car_steer = step.setpoint.steer;
      out.has_car_command = true;
      out.setpoint = step.planned && !step.plan.path.empty()
                         ? step.plan.path[0].position.template cast<double>()
                         : r.position;
      out.setpoint.z() = 0.0;
      out.yaw = r.yaw;
    } else {
      out.setpoint = step.setpoint.position.template cast<double>();
      out.velocity = step.setpoint.velocity.template cast<double>();
      out.acceleration = step.setpoint.acceleration.template cast<double>();
      out.yaw = step.setpoint.yaw;
    }
    out.arrived = step.state == MissionState::Arrived;
    out.nodes = step.planned ? step.plan.nodes_evaluated : 0;
    out.state = plan_state_text(step.state, step.planned, step.plan.mode);
    return out;
  }
  std::vector<Vec3d> learned_occupied() const override { return occupied_centres<Stack>(stack_->map()); }
  double learned_resolution() const override { return s_.planner.map_resolution; }

 private:
  const Scenario& s_;
  std::unique_ptr<Stack> stack_;
  std::vector<Vec3> pts_;
};

// The link to the scenario's autopilot, as cella_node's [mavlink] autopilot and [mission]
// takeoff_altitude set it up.
drivers::OffboardConfig link_config(const Scenario& s) {
  drivers::OffboardConfig c;
  c.profile = s.autopilot == "px4"            ? drivers::AutopilotProfile::Px4
              : s.vehicle == VehicleKind::Uav ? drivers::AutopilotProfile::ArduCopter
                                              : drivers::AutopilotProfile::ArduRover;
  c.takeoff_altitude = takeoff_altitude(s);
  return c;
}

// A linked run's companion: the stack of profile P in the shared VehicleRuntime, on its own
// OffboardLink over the simulated serial line and (a car) its own CarActuation on the simulated
// CAN bus (the simulated VESC in RPM mode, 20,000 ERPM at car.max_speed), as cella_node
// composes it.
template <class P>
class RuntimeCompanion final : public Companion, private drivers::RuntimeObserver {
 public:
  using Stack = VehicleStack<P>;
  using Runtime = drivers::VehicleRuntime<P>;

  RuntimeCompanion(const Scenario& s, const CompanionLinks& l)
      : s_(s),
        stack_(std::make_unique<Stack>()),
        link_(l.mavlink, l.clock, link_config(s)),
        actuation_(Stack::kCar && l.can != nullptr
                       ? std::make_unique<drivers::CarActuation>(*l.can, l.clock, vesc_in_rpm_mode())
                       : nullptr),
        runtime_(std::make_unique<Runtime>(l.clock, *stack_, link_, actuation_.get())),
        mission_(link_, l.clock) {
    // Centred at the origin as cella_node's: the first depth frame moves the window to the vehicle.
    if (stack_->configure(stack_config<Stack>(settings_of(s)), Vec3::Zero()) != StackError::None)
      throw std::runtime_error(s.file + ": the vehicle stack refuses the planner/vehicle/sensor settings");
    drivers::RuntimeConfig rc;
    rc.plan_rate_hz = static_cast<float>(s.planner.rate_hz);
    rc.max_speed = static_cast<float>(s.car.max_speed);
    rc.max_steer = static_cast<float>(s.car.max_steer_deg * M_PI / 180.0);
    (void)drivers::mission_end_from_name(s.mission_end.c_str(), rc.mission_end);  // checked by the parser
    rc.give_up_after_s = static_cast<float>(s.give_up_after);
    if (runtime_->configure(rc) != drivers::RuntimeError::None)
      throw std::runtime_error(s.file + ": planner.rate_hz: no schedule fits it");
    runtime_->add_point_source(l.points);
    runtime_->set_observer(this);
    // The mission client as cella_node's: a ground station's go-to always, the autopilot's
    // mission with mission_source autopilot.
    (void)mission_.configure(drivers::MissionClientConfig{});
    link_.add_frame_sink(&mission_);
    const bool from_autopilot = s.mission_source == "autopilot";
    runtime_->set_mission_client(&mission_, from_autopilot);
    std::vector<Vec3> mission;
    for (const Vec3d& w : s.waypoints) mission.push_back(f(w));
    mission.push_back(f(s.goal));
    if (!from_autopilot && !runtime_->request_mission(mission.data(), mission.size()))
      throw std::runtime_error(s.file + ": the mission's waypoints are refused");
    runtime_->start();
  }
  static drivers::CarActuationConfig vesc_in_rpm_mode() {
    drivers::CarActuationConfig c;
    c.vesc_mode = drivers::VescDriveMode::Rpm;
    c.vesc_max_erpm = kSimVescErpmAtMaxSpeed;
    return c;
  }
  void run_until_us(port::Micros end_us) override { runtime_->run_until_us(end_us); }
  std::uint64_t plan_periods() const override { return periods_; }
  const drivers::PlanReport& last_plan() const override { return last_; }
  std::string goal_refused() const override { return goal_refused_; }
  std::vector<Vec3d> learned_occupied() const override { return occupied_centres<Stack>(stack_->map()); }
  double learned_resolution() const override { return s_.planner.map_resolution; }

 private:
  // The runtime offers a refused goal again each period (reported here once).
  void on_goal(const Vec3&, bool accepted, GoalError e) override {
    goal_refused_ = accepted ? std::string() : std::string(goal_error_name(e));
  }
  void on_plan_begin() override { t0_ = std::chrono::steady_clock::now(); }
  void on_plan(const drivers::PlanReport& r) override {
    if (r.following)
      plan_us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0_).count());
    last_ = r;
    ++periods_;
  }

  const Scenario& s_;
  std::unique_ptr<Stack> stack_;
  drivers::OffboardLink link_;
  std::unique_ptr<drivers::CarActuation> actuation_;
  std::unique_ptr<Runtime> runtime_;
  drivers::MissionClient mission_;
  drivers::PlanReport last_{};
  std::string goal_refused_;
  std::uint64_t periods_ = 0;
  std::chrono::steady_clock::time_point t0_{};
};

}  // namespace

std::string plan_state_text(MissionState state, bool planned, PlanMode mode) {
  return planned ? std::string(state_name(state)) + "/" + mode_name(mode) : std::string(state_name(state));
}

void frame_points(const PointBatch& b, std::vector<Vec3>& out) {
  out.clear();
  out.reserve(b.end.size());
  const Vec3 o = f(b.origin);
  for (std::size_t i = 0; i < b.end.size(); ++i) {
    Vec3 p = f(b.end[i]);
    if (!b.hit[i]) p = o + (p - o) * 1.05f;
    out.push_back(p);
  }
}

void SensorPoints::push(const PointBatch& frame) {
  thread_local std::vector<Vec3> all;  // a frame's points, kept between frames
  frame_points(frame, all);
  for (std::size_t i = 0; i < all.size(); i += drivers::PointFeed::kMaxPoints) {
    const std::size_t n = std::min(drivers::PointFeed::kMaxPoints, all.size() - i);
    queue_.push_back(
        Batch{f(frame.origin), std::vector<Vec3>(all.begin() + static_cast<std::ptrdiff_t>(i),
                                                 all.begin() + static_cast<std::ptrdiff_t>(i + n))});
  }
}

drivers::PointSource::Poll SensorPoints::poll(drivers::PointBatchHeader& header, Vec3* points,
                                              std::size_t capacity) {
  if (queue_.empty()) return Poll::Nothing;
  Batch b = std::move(queue_.front());
  queue_.pop_front();
  if (b.points.size() > capacity) return Poll::Dropped;
  header = drivers::PointBatchHeader{};
  header.sequence = sequence_++;
  header.origin = b.origin;
  header.count = static_cast<std::uint16_t>(b.points.size());
  std::copy(b.points.begin(), b.points.end(), points);
  return Poll::Batch;
}

static_assert(kMaxMissionWaypoints == drivers::VehicleRuntime<profile::Tx2Uav>::kMaxWaypoints,
              "the scenario's waypoint limit is the runtime's");

std::unique_ptr<Companion> make_companion(const Scenario& s, const CompanionLinks& links) {
  if (s.vehicle == VehicleKind::Car) {
    if (links.can == nullptr && s.car.link != "mavlink")
      throw std::runtime_error(s.file + ": a car's companion drives it on CAN or through ArduRover");
    if (s.planner.profile == profile::PaperCar::kName)
      return std::make_unique<RuntimeCompanion<profile::PaperCar>>(s, links);
    return std::make_unique<RuntimeCompanion<profile::Tx2Car>>(s, links);
  }
  if (s.planner.profile == profile::McuUav::kName)
    return std::make_unique<RuntimeCompanion<profile::McuUav>>(s, links);
  if (s.planner.profile == profile::PaperUav::kName)
    return std::make_unique<RuntimeCompanion<profile::PaperUav>>(s, links);
  return std::make_unique<RuntimeCompanion<profile::Tx2Uav>>(s, links);
}

StartSpot start_spot(const Scenario& s) {
  // The spot depends on the vehicle kind, not on the profile's capacities.
  auto of = [&](auto* type) {  // a type tag: a stack object holds its whole map
    using Stack = std::remove_pointer_t<decltype(type)>;
    const auto c = stack_config<Stack>(settings_of(s));
    const auto spot = Stack::start_spot(c, static_cast<float>(s.start.z()));
    return StartSpot{spot.radius, spot.below, spot.above};
  };
  if (s.vehicle == VehicleKind::Car) return of(static_cast<VehicleStack<profile::Tx2Car>*>(nullptr));
  return of(static_cast<VehicleStack<profile::Tx2Uav>*>(nullptr));
}

std::unique_ptr<LocalPlanner> make_cell_astar(const Scenario& s) {
  if (s.planner.profile == profile::McuUav::kName) return std::make_unique<StackPlanner<profile::McuUav>>(s);
  if (s.planner.profile == profile::PaperUav::kName)
    return std::make_unique<StackPlanner<profile::PaperUav>>(s);
  if (s.planner.profile == profile::PaperCar::kName)
    return std::make_unique<StackPlanner<profile::PaperCar>>(s);
  if (s.vehicle == VehicleKind::Uav) return std::make_unique<StackPlanner<profile::Tx2Uav>>(s);
  return std::make_unique<StackPlanner<profile::Tx2Car>>(s);
}

}  // namespace cella::sim
