#include "node_loop.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "node_devices.hpp"
#include "obstacle_distance.hpp"

namespace cella::node {
namespace {

using drivers::LinkState;

// The configuration's keys as the settings every configuration file carries (the same
// meanings as a scenario's YAML keys).
VehicleSettings settings_of(const NodeConfig& c) {
  VehicleSettings v;
  v.body_radius = static_cast<float>(c.radius_m);
  v.safety_margin = static_cast<float>(c.safety_margin_m);
  v.map_resolution = static_cast<float>(c.map_resolution_m);
  v.sensor_range = static_cast<float>(c.map_max_range_m);
  v.grid = static_cast<float>(c.grid_m);
  v.big_step = static_cast<float>(c.big_step_m);
  v.cell_size = c.cell_size;
  v.avoidance_range = static_cast<float>(c.avoidance_range_m);
  v.goal_tolerance = static_cast<float>(c.goal_tolerance_m);
  v.w1 = static_cast<float>(c.w1);
  v.w2 = static_cast<float>(c.w2);
  v.visit_weight = static_cast<float>(c.visit_weight);
  v.max_speed = static_cast<float>(c.max_speed_mps);
  v.max_accel = static_cast<float>(c.max_accel_mps2);
  v.max_yaw_rate = static_cast<float>(c.max_yaw_rate_rps);
  v.view_half_angle = static_cast<float>(c.view_half_angle_rad);
  v.wheelbase = static_cast<float>(c.wheelbase_m);
  v.max_steer = static_cast<float>(c.max_steer_rad);
  v.max_steer_rate = static_cast<float>(c.max_steer_rate_rps);
  v.max_brake = static_cast<float>(c.max_brake_mps2);
  v.plane_z = static_cast<float>(c.map_plane_z_m);
  v.stall_steps = static_cast<std::uint16_t>(c.stall_steps);
  v.escape_z_levels = static_cast<std::uint8_t>(c.escape_z_levels);
  v.route_guidance = c.route_guidance;
  v.takeoff_altitude = static_cast<float>(c.takeoff_altitude_m);  // PX4's climb in OFFBOARD
  return v;
}

const char* stack_error_text(StackError e) {
  switch (e) {
    case StackError::None:
      return "ok";
    case StackError::BadMap:
      return "[map] resolution / max_range: refused by the map";
    case StackError::BadNavigator:
      return "[vehicle] / [planner] limits: refused by the navigator";
    case StackError::BadGeometry:
      return "[vehicle] radius / [planner] safety_margin: refused by the stack";
  }
  return "?";
}

}  // namespace

void log_line(const char* format, ...) {
  char buf[320];
  const int prefix = std::snprintf(buf, sizeof buf, "cella_node: ");
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(buf + prefix, sizeof buf - static_cast<std::size_t>(prefix) - 1, format, args);
  va_end(args);
  std::size_t len = static_cast<std::size_t>(prefix) + (n < 0 ? 0u : static_cast<std::size_t>(n));
  if (len > sizeof buf - 2) len = sizeof buf - 2;
  buf[len++] = '\n';
  (void)!::write(STDERR_FILENO, buf, len);
}

std::unique_ptr<NodeLoop> NodeLoop::open(const NodeConfig& c, OpenError& error, const NodeDevices& devices) {
  auto fail = [&](ExitCode code, const std::string& message) {
    error.code = code;
    error.message = message;
    return std::unique_ptr<NodeLoop>();
  };
  const bool uav = c.vehicle == VehicleType::Uav;
  if (uav && !c.can_interface.empty())
    return fail(ExitCode::BadConfig, "[can] interface: only a car (type = car) is driven over CAN");
  std::unique_ptr<NodeLoop> n(new NodeLoop());
  n->config_ = c;
  if (devices.clock != nullptr) n->clock_ = devices.clock;

  // The vehicle's stack (it cannot refuse a validated config, but say so if it does).
  StackError stack_error = StackError::None;
  if (uav) {
    n->uav_ = std::make_unique<UavStack>();
    stack_error = n->uav_->configure(stack_config<UavStack>(settings_of(c)), Vec3::Zero());
  } else {
    n->car_ = std::make_unique<CarStack>();
    stack_error = n->car_->configure(stack_config<CarStack>(settings_of(c)), Vec3::Zero());
  }
  if (stack_error != StackError::None) return fail(ExitCode::BadConfig, stack_error_text(stack_error));

  // Serial link to the autopilot (the pose comes from it for both vehicles).
  port::SerialStream* serial = devices.serial;
  if (serial == nullptr) {
    const auto se = n->serial_.open(c.mavlink_device.c_str(), c.mavlink_baud);
    if (se != port::linux_port::SerialOpenError::None) {
      const int err = errno;
      return fail(ExitCode::DeviceError, "[mavlink] device: " + c.mavlink_device + ": " +
                                             serial_error_text(se) +
                                             (se == port::linux_port::SerialOpenError::OpenFailed
                                                  ? std::string(" (") + std::strerror(err) + ")"
                                                  : std::string()));
    }
    serial = &n->serial_;
  }
  const drivers::OffboardConfig oc = offboard_config(c, *n->clock_);
  n->link_ = std::make_unique<drivers::OffboardLink>(*serial, *n->clock_, oc);
  n->link_->add_frame_sink(&n->obstacle_points_);
  n->mission_ = std::make_unique<drivers::MissionClient>(*n->link_, *n->clock_);
  drivers::MissionClientConfig mc;
  mc.sysid = oc.sysid;
  mc.compid = oc.compid;
  if (n->mission_->configure(mc) != drivers::MissionClientError::None)
    return fail(ExitCode::BadConfig, "[mavlink] sysid/compid: the mission client refuses them");
  n->link_->add_frame_sink(n->mission_.get());

  // CAN actuation (car only).
  port::CanBus* can = devices.can;
  if (!c.can_interface.empty() || can != nullptr) {
    if (can == nullptr) {
      const auto ce = n->can_.open(c.can_interface.c_str());
      if (ce != port::linux_port::CanOpenError::None)
        return fail(ExitCode::DeviceError, "[can] interface: " + c.can_interface + ": " + can_error_text(ce));
      can = &n->can_;
    }
    const drivers::CarActuationConfig ac = actuation_config(c);
    const drivers::ConfigError ce = drivers::check(ac);
    if (ce != drivers::ConfigError::None)
      return fail(ExitCode::BadConfig, std::string("[can] ") + drivers::describe(ce));
    n->actuation_ = std::make_unique<drivers::CarActuation>(*can, *n->clock_, ac);
  }

  // The depth points: the UDP feed, or the given source.
  drivers::PointSource* points = devices.points;
  if (points == nullptr) {
    UdpPointSourceConfig pc;
    pc.bind_address = c.points_bind;
    pc.port = c.points_port;
    pc.allow_from = c.points_allow_from;
    std::string perr;
    n->udp_ = UdpPointSource::open(pc, perr);
    if (!n->udp_) return fail(ExitCode::DeviceError, "[points] " + perr.substr(perr.find(' ') + 1));
    points = n->udp_.get();
  }

  // The runtime: its task table on the plan rate; then ask the autopilot to follow.
  drivers::RuntimeConfig rc;
  rc.plan_rate_hz = static_cast<float>(c.rate_hz);
  rc.max_speed = static_cast<float>(c.max_speed_mps);
  rc.max_steer = static_cast<float>(c.max_steer_rad);
  rc.mission_end = c.mission_end;
  rc.give_up_after_s = static_cast<float>(c.give_up_after_s);
  static_assert(
      kMaxMissionWaypoints == UavRuntime::kMaxWaypoints && kMaxMissionWaypoints == CarRuntime::kMaxWaypoints,
      "[mission] waypoints' limit is the runtime's");
  Vec3 mission[kMaxMissionWaypoints];
  std::size_t count = 0;
  for (const auto& w : c.waypoints)
    mission[count++] = Vec3(static_cast<float>(w[0]), static_cast<float>(w[1]), static_cast<float>(w[2]));
  if (c.goal_set)
    mission[count++] =
        Vec3(static_cast<float>(c.goal_x), static_cast<float>(c.goal_y), static_cast<float>(c.goal_z));
  const bool from_autopilot = c.mission_source == NodeConfig::MissionSource::Autopilot;
  auto start = [&](auto& rt) {
    rt->add_point_source(*points);
    rt->add_point_source(n->obstacle_points_);
    rt->set_observer(&n->observer_);
    rt->set_mission_client(n->mission_.get(), from_autopilot);
    if (!from_autopilot && !rt->request_mission(mission, count)) return false;
    if (rt->configure(rc) != drivers::RuntimeError::None) return false;
    rt->start();
    return true;
  };
  bool scheduled = false;
  if (uav) {
    n->uav_rt_ = std::make_unique<UavRuntime>(*n->clock_, *n->uav_, *n->link_, nullptr);
    scheduled = start(n->uav_rt_);
  } else {
    n->car_rt_ = std::make_unique<CarRuntime>(*n->clock_, *n->car_, *n->link_, n->actuation_.get());
    scheduled = start(n->car_rt_);
  }
  if (!scheduled) return fail(ExitCode::BadConfig, "[node] rate_hz: no schedule fits it");
  const std::uint32_t tick = n->tick_us();
  char points_at[96] = "the given source";
  if (n->udp_)
    std::snprintf(points_at, sizeof points_at, "udp %s:%u", c.points_bind.c_str(), n->point_port());
  log_line("vehicle %s, MAVLink on %s at %u baud%s%s, points from %s, plan at %.1f Hz (tick %u us)",
           uav ? "uav" : "car", devices.serial ? "the given stream" : c.mavlink_device.c_str(),
           static_cast<unsigned>(c.mavlink_baud), c.can_interface.empty() ? "" : ", CAN on ",
           c.can_interface.c_str(), points_at, c.rate_hz, static_cast<unsigned>(tick));
  return n;
}

NodeLoop::~NodeLoop() = default;

void NodeLoop::run(const volatile std::sig_atomic_t& stop) {
  while (stop == 0) run_until_us(clock_->now_us() + 50000u);
}

void NodeLoop::run_for_us(std::uint64_t duration_us) {
  run_until_us(clock_->now_us() + duration_us);
}

void NodeLoop::run_until_us(port::Micros end_us) {
  if (uav_rt_) uav_rt_->run_until_us(end_us);
  if (car_rt_) car_rt_->run_until_us(end_us);
}

NodeCounters NodeLoop::counters() const {
  NodeCounters out = counters_;
  static_cast<drivers::RuntimeCounters&>(out) = uav_rt_ ? uav_rt_->counters() : car_rt_->counters();
  return out;
}

void NodeLoop::Log::on_link_event(const drivers::LinkEvent& e) {
  // What the autopilot said or refused, in its own words.
  switch (e.kind) {
    case drivers::LinkEvent::Kind::StatusText:
      log_line("autopilot says (severity %u): %s", static_cast<unsigned>(e.severity), e.text);
      break;
    case drivers::LinkEvent::Kind::CommandAck:
      log_line("autopilot: command %u %s", static_cast<unsigned>(e.command),
               drivers::mav_result_name(e.result));
      break;
    case drivers::LinkEvent::Kind::StreamRefused:
      log_line("autopilot refused to stream message %u (%s): set its stream rates",
               static_cast<unsigned>(e.message_id), drivers::mav_result_name(e.result));
      break;
    case drivers::LinkEvent::Kind::StreamUnanswered:
      log_line("autopilot never answered the stream request for message %u",
               static_cast<unsigned>(e.message_id));
      break;
    case drivers::LinkEvent::Kind::AutopilotMismatch:
      log_line("autopilot type %u does not match [mavlink] autopilot", static_cast<unsigned>(e.autopilot));
      break;
  }
}

void NodeLoop::Log::on_link_state(LinkState from, LinkState to) {
  log_line("link %s -> %s", drivers::to_string(from), drivers::to_string(to));
}

void NodeLoop::Log::on_goal(const Vec3& goal, bool accepted, GoalError e) {
  if (accepted) {
    log_line("goal (%.2f, %.2f, %.2f) accepted", static_cast<double>(goal.x()), static_cast<double>(goal.y()),
             static_cast<double>(goal.z()));
  } else {
    log_line("goal refused: %s (retrying every period)", to_string(e));
  }
}

void NodeLoop::Log::on_plan(const drivers::PlanReport& r) {
  last_plan = r;
  ++plan_periods;
  if (r.transitioned || r.state != last_state_) {
    log_line("mission %s -> %s (%s) at (%.2f, %.2f, %.2f)", to_string(last_state_), to_string(r.state),
             to_string(r.reason), static_cast<double>(r.pose.position.x()),
             static_cast<double>(r.pose.position.y()), static_cast<double>(r.pose.position.z()));
    last_state_ = r.state;
  }
}

void NodeLoop::Log::on_status() {
  loop_.status();
}

void NodeLoop::Log::on_mission(const drivers::MissionNote& m) {
  using Kind = drivers::MissionNote::Kind;
  const auto x = static_cast<double>(m.position.x()), y = static_cast<double>(m.position.y()),
             z = static_cast<double>(m.position.z());
  switch (m.kind) {
    case Kind::Downloaded:
      log_line("the autopilot's mission: %zu waypoints, then %s", m.count, drivers::to_string(m.end));
      break;
    case Kind::DownloadFailed:
      log_line("mission download failed: %s (trying again in 5 s)", drivers::to_string(m.error));
      break;
    case Kind::GoTo:
      log_line("go to (%.2f, %.2f, %.2f) from the ground station", x, y, z);
      break;
    case Kind::GoToRefused:
      log_line("go to (%.2f, %.2f, %.2f) refused: the mission has ended", x, y, z);
      break;
    case Kind::GaveUp:
      log_line("giving up on (%.2f, %.2f, %.2f): no progress in [mission] give_up_after; ending with %s", x,
               y, z, drivers::to_string(m.end));
      break;
  }
}

bool NodeLoop::pose(PoseEstimate& out) const {
  return uav_rt_ ? uav_rt_->pose(out) : car_rt_->pose(out);
}

void NodeLoop::ObstaclePoints::on_frame(const drivers::mavlink::Frame& frame) {
  drivers::mavlink::ObstacleDistance m;
  if (frame.sysid != loop_.link_->autopilot_sysid() || !drivers::mavlink::decode_message(frame, m)) return;
  PoseEstimate p;
  if (!loop_.pose(p)) {
    ++loop_.counters_.obstacle_rejected;
    return;
  }
  if (pending_) ++loop_.counters_.obstacle_overwritten;
  const bool have_yaw = loop_.uav_rt_ ? loop_.uav_rt_->have_yaw() : loop_.car_rt_->have_yaw();
  if (obstacle_distance_points(m, p.position, p.yaw, have_yaw, points_, count_) !=
      ObstacleDistanceError::None) {
    ++loop_.counters_.obstacle_rejected;
    pending_ = false;
    return;
  }
  origin_ = p.position;
  pending_ = true;
}

drivers::PointSource::Poll NodeLoop::ObstaclePoints::poll(drivers::PointBatchHeader& header, Vec3* points,
                                                          std::size_t capacity) {
  if (!pending_) return Poll::Nothing;
  pending_ = false;
  ++loop_.counters_.obstacle_messages;
  if (count_ == 0) return Poll::Nothing;  // every sector out of range: nothing to mark
  if (count_ > capacity) return Poll::Dropped;
  header = drivers::PointBatchHeader{};
  header.origin = origin_;
  header.count = static_cast<std::uint16_t>(count_);
  for (std::size_t i = 0; i < count_; ++i) points[i] = points_[i];
  return Poll::Batch;
}

MissionState NodeLoop::mission_state() const {
  return uav_ ? uav_->navigator().state() : car_->navigator().state();
}

void NodeLoop::watch_vesc_status() {
  const bool missing = actuation_ != nullptr && config_.actuation == CarActuation::VescAndDroneCanServo &&
                       actuation_->vesc_status_missing();
  if (missing && !vesc_status_missing_) {
    ++counters_.vesc_status_warnings;
    log_line(
        "warning: no VESC status from controller %u: status frames are off on a default VESC, so speed and "
        "faults go unseen (VESC Tool: App Settings > General > CAN Status Message Mode, STATUS 1)",
        static_cast<unsigned>(config_.vesc_id));
  } else if (!missing && vesc_status_missing_) {
    log_line("VESC status from controller %u again", static_cast<unsigned>(config_.vesc_id));
  }
  vesc_status_missing_ = missing;
}

void NodeLoop::status() {
  watch_vesc_status();
  const UdpPointCounters u = point_counters();
  const SchedulerStats& s = scheduler().stats();
  const drivers::VehiclePose& vp = link_->pose();
  const NodeCounters k = counters();
  log_line(
      "status: link %s, mission %s, pose (%.2f, %.2f, %.2f)%s; map batches %llu points %llu errors %llu; "
      "udp accepted %llu foreign %llu oversized %llu malformed %llu; obstacle_distance %llu; load %u "
      "permille",
      drivers::to_string(link_->state()), to_string(mission_state()), static_cast<double>(vp.position.x()),
      static_cast<double>(vp.position.y()), static_cast<double>(vp.position.z()),
      vp.valid ? "" : " (none yet)", static_cast<unsigned long long>(k.point_batches),
      static_cast<unsigned long long>(k.points), static_cast<unsigned long long>(k.map_errors),
      static_cast<unsigned long long>(u.accepted), static_cast<unsigned long long>(u.disallowed_source),
      static_cast<unsigned long long>(u.oversized), static_cast<unsigned long long>(u.malformed),
      static_cast<unsigned long long>(k.obstacle_messages), static_cast<unsigned>(s.load_permille));
}

void NodeLoop::begin_shutdown() {
  const bool uav = config_.vehicle == VehicleType::Uav;
  const drivers::MissionEnd end = config_.mission_end;
  stop_.active = true;
  stop_.by_link = false;
  if (end != drivers::MissionEnd::Hold) {
    // The configured end: the autopilot lands / returns / disarms; the stream stops first.
    log_line("stopping: mission end '%s'", drivers::to_string(end));
    if (uav_rt_) uav_rt_->end_mission();
    if (car_rt_) car_rt_->end_mission();
    stop_.by_link = uav || !actuation_;
    stop_.deadline_us = clock_->now_us() + (stop_.by_link ? 2000000u : 300000u);
    return;
  }
  PoseEstimate p;
  const bool have_pose = pose(p);
  stop_.hold = drivers::SetpointEnu{};
  if (uav) {
    stop_.hold.kind = drivers::SetpointEnu::Kind::PositionYaw;  // hover where it is now
    stop_.hold.value = have_pose ? p.position : uav_->navigator().setpoint().position;
    stop_.hold.use_yaw = false;
    log_line("stopping: holding position at (%.2f, %.2f, %.2f)", static_cast<double>(stop_.hold.value.x()),
             static_cast<double>(stop_.hold.value.y()), static_cast<double>(stop_.hold.value.z()));
  } else {
    stop_.hold.kind = drivers::SetpointEnu::Kind::VelocityYawRate;  // zero velocity (ArduRover)
    stop_.hold.use_yaw = false;
    log_line("stopping: zero throttle, steering centred");
  }
  // Long enough for several setpoint periods (20 Hz MAVLink, 50 Hz CAN) to reach the vehicle.
  stop_.deadline_us = clock_->now_us() + 300000u;
}

bool NodeLoop::shutdown_step() {
  if (!stop_.active) return false;
  const bool hold = config_.mission_end == drivers::MissionEnd::Hold;
  const bool accepted = stop_.by_link && link_->end_command_accepted();
  if (clock_->now_us() >= stop_.deadline_us || accepted) {
    if (stop_.by_link && !accepted)
      log_line("the autopilot did not accept '%s': its own failsafe takes over",
               drivers::to_string(config_.mission_end));
    stop_.active = false;
    status();
    log_line("stopped: %llu setpoints sent, %llu plan steps",
             static_cast<unsigned long long>(link_->counters().setpoints_sent),
             static_cast<unsigned long long>(counters().plan_steps));
    return false;
  }
  if (hold && (config_.vehicle == VehicleType::Uav || !actuation_)) (void)link_->set_setpoint(stop_.hold);
  if (actuation_) (void)actuation_->command(0.0f, 0.0f);
  link_->poll();
  if (actuation_) actuation_->poll();
  return true;
}

void NodeLoop::shutdown() {
  begin_shutdown();
  while (shutdown_step()) clock_->sleep_until_us(clock_->now_us() + kShutdownStepUs);
}

}  // namespace cella::node
