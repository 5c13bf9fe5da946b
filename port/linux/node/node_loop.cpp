#include "node_loop.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "cella/drivers/vehicle_output.hpp"
#include "obstacle_distance.hpp"

namespace cella::node {
namespace {

// Signature time (10 us units since 2015-01-01 UTC) at monotonic clock time 0, from the
// wall clock, so signed timestamps move forward across restarts as the spec asks.
std::uint64_t signing_epoch_units(port::Micros monotonic_now_us) {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  constexpr std::int64_t kEpoch2015 = 1420070400;
  const std::int64_t units = (static_cast<std::int64_t>(ts.tv_sec) - kEpoch2015) * 100000 +
                             ts.tv_nsec / 10000 - static_cast<std::int64_t>(monotonic_now_us / 10u);
  return units > 0 ? static_cast<std::uint64_t>(units) : 0u;
}

using drivers::LinkState;

const char* serial_error_text(port::linux_port::SerialOpenError e) {
  using E = port::linux_port::SerialOpenError;
  switch (e) {
    case E::None:
      return "ok";
    case E::UnsupportedBaud:
      return "unsupported baud rate";
    case E::OpenFailed:
      return "cannot open";
    case E::NotATerminal:
      return "not a serial device (tty)";
    case E::ConfigFailed:
      return "cannot set raw 8N1";
  }
  return "?";
}

const char* can_error_text(port::linux_port::CanOpenError e) {
  using E = port::linux_port::CanOpenError;
  switch (e) {
    case E::None:
      return "ok";
    case E::BadName:
      return "bad interface name";
    case E::TooManyFilters:
      return "too many filters";
    case E::SocketFailed:
      return "no SocketCAN in this kernel (can, can-raw modules)";
    case E::NoSuchDevice:
      return "no such interface";
    case E::SetupFailed:
      return "socket setup failed";
  }
  return "?";
}

float yaw_of(const drivers::Quat& q) {
  return std::atan2(2.0f * (q.w * q.z + q.x * q.y), 1.0f - 2.0f * (q.y * q.y + q.z * q.z));
}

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

std::unique_ptr<NodeLoop> NodeLoop::open(const NodeConfig& c, OpenError& error, port::CanBus* can) {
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
  const bool signing = c.signing_key.has_value();
  if (signing) n->signing_key_ = *c.signing_key;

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
  const auto se = n->serial_.open(c.mavlink_device.c_str(), c.mavlink_baud);
  if (se != port::linux_port::SerialOpenError::None) {
    const int err = errno;
    return fail(ExitCode::DeviceError, "[mavlink] device: " + c.mavlink_device + ": " +
                                           serial_error_text(se) +
                                           (se == port::linux_port::SerialOpenError::OpenFailed
                                                ? std::string(" (") + std::strerror(err) + ")"
                                                : std::string()));
  }
  drivers::OffboardConfig oc;
  oc.profile = c.autopilot == AutopilotProfile::Px4 ? drivers::AutopilotProfile::Px4
               : uav                                ? drivers::AutopilotProfile::ArduCopter
                                                    : drivers::AutopilotProfile::ArduRover;
  oc.sysid = c.system_id;
  oc.compid = c.component_id;
  if (signing) {
    oc.signing_key = &n->signing_key_;
    oc.signing_epoch_units = signing_epoch_units(n->clock_.now_us());
  }
  n->link_ = std::make_unique<drivers::OffboardLink>(n->serial_, n->clock_, oc);
  n->link_->set_frame_sink(&n->obstacle_sink_);

  // CAN actuation (car only).
  if (!c.can_interface.empty() || can != nullptr) {
    if (can == nullptr) {
      const auto ce = n->can_.open(c.can_interface.c_str());
      if (ce != port::linux_port::CanOpenError::None)
        return fail(ExitCode::DeviceError, "[can] interface: " + c.can_interface + ": " + can_error_text(ce));
      can = &n->can_;
    }
    drivers::CarActuationConfig ac;
    ac.drive = c.actuation == CarActuation::VescAndDroneCanServo ? drivers::DriveBackend::Vesc
                                                                 : drivers::DriveBackend::DroneCanEsc;
    ac.vesc_controller_id = c.vesc_id;
    ac.steering_actuator_id = c.servo_actuator_id;
    ac.node_id = c.dronecan_node_id;
    const drivers::ConfigError ce = drivers::check(ac);
    if (ce != drivers::ConfigError::None)
      return fail(ExitCode::BadConfig, std::string("[can] ") + drivers::describe(ce));
    n->actuation_ = std::make_unique<drivers::CarActuation>(*can, n->clock_, ac);
  }

  // The UDP point feed.
  UdpPointSourceConfig pc;
  pc.bind_address = c.points_bind;
  pc.port = c.points_port;
  pc.allow_from = c.points_allow_from;
  std::string perr;
  n->points_ = UdpPointSource::open(pc, perr);
  if (!n->points_) return fail(ExitCode::DeviceError, "[points] " + perr.substr(perr.find(' ') + 1));

  // The schedule: ticks of at most 10 ms that divide the plan period exactly.
  const auto plan_period = static_cast<std::uint32_t>(std::lround(1e6 / c.rate_hz));
  const std::uint32_t per_plan = (plan_period + 9999u) / 10000u;
  const std::uint32_t tick = plan_period / per_plan;
  const std::uint32_t status_ticks = (5000000u + tick / 2u) / tick;
  n->tasks_[0] = SchedulerTask{"link", tick, tick / 10u + 1u, &NodeLoop::link_task, n.get()};
  n->tasks_[1] = SchedulerTask{"points", tick, tick * 4u / 10u, &NodeLoop::points_task, n.get()};
  n->tasks_[2] = SchedulerTask{"plan", tick * per_plan, tick * 4u / 10u, &NodeLoop::plan_task, n.get()};
  n->tasks_[3] = SchedulerTask{"status", tick * status_ticks, tick / 10u, &NodeLoop::status_task, n.get()};
  if (n->scheduler_.configure(n->tasks_, kTasks, tick) != SchedulerError::None)
    return fail(ExitCode::BadConfig, "[node] rate_hz: no schedule fits it");

  // PX4 / ArduCopter / a rover autopilot: ask for OFFBOARD / GUIDED and arm (a car on CAN
  // drives its ESC and servo directly).
  if (uav || !n->actuation_) n->link_->engage();
  log_line("vehicle %s, MAVLink on %s at %u baud%s%s, points on udp %s:%u, plan at %.1f Hz (tick %u us)",
           uav ? "uav" : "car", c.mavlink_device.c_str(), static_cast<unsigned>(c.mavlink_baud),
           c.can_interface.empty() ? "" : ", CAN on ", c.can_interface.c_str(), c.points_bind.c_str(),
           static_cast<unsigned>(n->points_->port()), 1e6 / (tick * per_plan), static_cast<unsigned>(tick));
  return n;
}

NodeLoop::~NodeLoop() = default;

void NodeLoop::run(const volatile std::sig_atomic_t& stop) {
  while (stop == 0) scheduler_.run_until_us(clock_, clock_.now_us() + 50000u);
}

void NodeLoop::run_for_us(std::uint64_t duration_us) {
  scheduler_.run_until_us(clock_, clock_.now_us() + duration_us);
}

void NodeLoop::link_task(void* self) {
  static_cast<NodeLoop*>(self)->poll_links();
}
void NodeLoop::points_task(void* self) {
  static_cast<NodeLoop*>(self)->integrate_points();
}
void NodeLoop::plan_task(void* self) {
  static_cast<NodeLoop*>(self)->plan();
}
void NodeLoop::status_task(void* self) {
  static_cast<NodeLoop*>(self)->status();
}

void NodeLoop::poll_links() {
  link_->poll();
  if (actuation_) actuation_->poll();
  // What the autopilot said or refused, in its own words.
  drivers::LinkEvent e;
  while (link_->next_event(e)) {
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
  if (link_->state() != last_link_state_) {
    log_line("link %s -> %s", drivers::to_string(last_link_state_), drivers::to_string(link_->state()));
    last_link_state_ = link_->state();
  }
}

bool NodeLoop::pose(PoseEstimate& out) const {
  const drivers::VehiclePose& p = link_->pose();
  if (!p.valid) return false;
  out.stamp_us = p.stamp_us;  // the autopilot's sample time, in our clock once TIMESYNC runs
  out.position = p.position;
  out.yaw = last_yaw_;
  return true;
}

void NodeLoop::ObstacleSink::on_frame(const drivers::mavlink::Frame& frame) {
  drivers::mavlink::ObstacleDistance m;
  if (frame.sysid == loop_.link_->autopilot_sysid() && drivers::mavlink::decode_message(frame, m))
    loop_.on_obstacle_distance(m);
}

void NodeLoop::on_obstacle_distance(const drivers::mavlink::ObstacleDistance& m) {
  PoseEstimate p;
  if (!pose(p)) {
    ++counters_.obstacle_rejected;
    return;
  }
  if (obstacle_pending_) ++counters_.obstacle_overwritten;
  if (obstacle_distance_points(m, p.position, last_yaw_, have_yaw_, obstacle_points_, obstacle_count_) !=
      ObstacleDistanceError::None) {
    ++counters_.obstacle_rejected;
    obstacle_pending_ = false;
    return;
  }
  obstacle_pending_ = true;
}

void NodeLoop::integrate_points() {
  auto insert = [&](const Vec3& origin, Vec3* pts, std::size_t count) {
    const bool ok =
        uav_ ? uav_->sense(origin, pts, count).has_value() : car_->sense(origin, pts, count).has_value();
    if (!ok) ++counters_.map_errors;
    return ok;
  };
  for (std::size_t k = 0; k < kDatagramsPerTick; ++k) {
    drivers::PointBatchHeader h;
    const UdpPointSource::Poll r = points_->poll(h, batch_, drivers::PointFeed::kMaxPoints);
    if (r == UdpPointSource::Poll::Nothing) break;
    if (r == UdpPointSource::Poll::Dropped) continue;
    if (insert(h.origin, batch_, h.count)) {
      ++counters_.point_batches;
      counters_.points += h.count;
    }
  }
  PoseEstimate p;
  if (obstacle_pending_ && pose(p)) {
    obstacle_pending_ = false;
    if (obstacle_count_ == 0 || insert(p.position, obstacle_points_, obstacle_count_))
      ++counters_.obstacle_messages;
  }
}

void NodeLoop::plan() {
  const port::Micros now = clock_.now_us();
  const drivers::VehiclePose& vp = link_->pose();
  if (vp.has_yaw) {
    last_yaw_ = vp.yaw;
    have_yaw_ = true;
  } else if (vp.has_attitude) {
    last_yaw_ = yaw_of(vp.attitude);
    have_yaw_ = true;
  } else if (config_.vehicle == VehicleType::Car && vp.velocity.head<2>().norm() > 0.3f) {
    last_yaw_ = std::atan2(vp.velocity.y(), vp.velocity.x());  // no attitude: the car's track
    have_yaw_ = true;
  }
  PoseEstimate p;
  if (!pose(p)) return;  // nothing to plan from until the autopilot reports a pose
  ++counters_.plan_steps;
  // The mission starts once the autopilot follows us (OFFBOARD / GUIDED and armed); a car on
  // CAN drives its actuators itself.
  const bool may_start = (car_ && actuation_) || link_->state() == LinkState::Active;
  if (!goal_requested_ && may_start) {
    const Vec3 goal(static_cast<float>(config_.goal_x), static_cast<float>(config_.goal_y),
                    static_cast<float>(config_.goal_z));
    if (uav_) uav_->request_goal(goal);
    if (car_) car_->request_goal(goal);
    goal_requested_ = true;
  }
  auto report_goal = [&](bool accepted, GoalError e) {
    if (accepted) {
      log_line("goal (%.2f, %.2f, %.2f) accepted", config_.goal_x, config_.goal_y, config_.goal_z);
    } else if (e != GoalError::None && counters_.goal_refusals++ == 0) {
      log_line("goal refused: %s (retrying every period)", to_string(e));
    }
  };
  MissionState state = MissionState::Idle;
  TransitionReason reason = TransitionReason::None;
  bool transitioned = false;
  if (uav_) {
    const auto u = uav_->update(p, now);
    report_goal(u.goal_accepted, u.goal_error);
    if (link_->set_setpoint(drivers::uav_link_setpoint(u.step.setpoint)) != drivers::SetpointError::None)
      ++counters_.setpoints_refused;
    state = u.step.state, reason = uav_->navigator().last_transition().reason,
    transitioned = u.step.transitioned;
  } else {
    const auto u = car_->update(p, now);
    report_goal(u.goal_accepted, u.goal_error);
    if (actuation_) {
      const drivers::UnitCommand cmd =
          drivers::car_unit_command(u.step.setpoint, static_cast<float>(config_.max_speed_mps),
                                    static_cast<float>(config_.max_steer_rad));
      if (actuation_->command(cmd.throttle, cmd.steering) != drivers::ActuationError::None)
        ++counters_.setpoints_refused;
    } else if (link_->set_setpoint(drivers::rover_link_setpoint(u.step.setpoint, last_yaw_)) !=
               drivers::SetpointError::None) {
      ++counters_.setpoints_refused;
    }
    state = u.step.state, reason = car_->navigator().last_transition().reason,
    transitioned = u.step.transitioned;
  }
  if (transitioned || state != last_state_) {
    log_line("mission %s -> %s (%s) at (%.2f, %.2f, %.2f)", to_string(last_state_), to_string(state),
             to_string(reason), static_cast<double>(p.position.x()), static_cast<double>(p.position.y()),
             static_cast<double>(p.position.z()));
    last_state_ = state;
  }
}

MissionState NodeLoop::mission_state() const {
  return uav_ ? uav_->navigator().state() : car_->navigator().state();
}

void NodeLoop::status() {
  const UdpPointCounters& u = points_->counters();
  const SchedulerStats& s = scheduler_.stats();
  const drivers::VehiclePose& vp = link_->pose();
  log_line(
      "status: link %s, mission %s, pose (%.2f, %.2f, %.2f)%s; map batches %llu points %llu errors %llu; "
      "udp accepted %llu foreign %llu oversized %llu malformed %llu; obstacle_distance %llu; load %u "
      "permille",
      drivers::to_string(link_->state()), to_string(mission_state()), static_cast<double>(vp.position.x()),
      static_cast<double>(vp.position.y()), static_cast<double>(vp.position.z()),
      vp.valid ? "" : " (none yet)", static_cast<unsigned long long>(counters_.point_batches),
      static_cast<unsigned long long>(counters_.points),
      static_cast<unsigned long long>(counters_.map_errors), static_cast<unsigned long long>(u.accepted),
      static_cast<unsigned long long>(u.disallowed_source), static_cast<unsigned long long>(u.oversized),
      static_cast<unsigned long long>(u.malformed),
      static_cast<unsigned long long>(counters_.obstacle_messages), static_cast<unsigned>(s.load_permille));
}

void NodeLoop::shutdown() {
  PoseEstimate p;
  const bool have_pose = pose(p);
  drivers::SetpointEnu hold;
  if (config_.vehicle == VehicleType::Uav) {
    hold.kind = drivers::SetpointEnu::Kind::PositionYaw;  // hover where it is now
    hold.value = have_pose ? p.position : uav_->navigator().setpoint().position;
    hold.use_yaw = false;
    log_line("stopping: holding position at (%.2f, %.2f, %.2f)", static_cast<double>(hold.value.x()),
             static_cast<double>(hold.value.y()), static_cast<double>(hold.value.z()));
  } else {
    hold.kind = drivers::SetpointEnu::Kind::VelocityYawRate;  // zero velocity (ArduRover)
    hold.use_yaw = false;
    log_line("stopping: zero throttle, steering centred");
  }
  // Long enough for several setpoint periods (20 Hz MAVLink, 50 Hz CAN) to reach the vehicle.
  const port::Micros end = clock_.now_us() + 300000u;
  while (clock_.now_us() < end) {
    if (config_.vehicle == VehicleType::Uav || !actuation_) (void)link_->set_setpoint(hold);
    if (actuation_) (void)actuation_->command(0.0f, 0.0f);
    link_->poll();
    if (actuation_) actuation_->poll();
    clock_.sleep_until_us(clock_.now_us() + 5000u);
  }
  status();
  log_line("stopped: %llu setpoints sent, %llu plan steps",
           static_cast<unsigned long long>(link_->counters().setpoints_sent),
           static_cast<unsigned long long>(counters_.plan_steps));
}

}  // namespace cella::node
