#include "cella/drivers/offboard_link.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "cella/float_math.hpp"

namespace cella::drivers {

namespace {
constexpr std::uint8_t kMavCompIdAutopilot1 = 1;
constexpr std::uint8_t kMavFrameLocalNedChild = 1;
constexpr std::uint8_t kPx4MainModeOffboard = 6;
constexpr std::uint8_t kArduCopterGuided = 4;
constexpr std::uint8_t kArduRoverGuided = 15;
constexpr float kCarStillSpeed = 0.05f;              ///< m/s: a car this slow has stopped
constexpr port::Micros kCarStopTimeoutUs = 5000000;  ///< disarm anyway after this long stopping
constexpr float kClimbDoneSpeed = 0.3f;              ///< m/s upwards at most: the take-off climb is over
constexpr std::int64_t kTimesyncResetUs = 500000;    ///< a sample this far off: the autopilot restarted
constexpr std::uint16_t kStreamIds[] = {mavlink::LocalPositionNed::kId, mavlink::Attitude::kId};

// POSITION_TARGET_TYPEMASK: a set bit means "ignore".
constexpr std::uint16_t kIgnorePosition = 0x0007, kIgnoreVelocity = 0x0038, kIgnoreAccel = 0x01C0;
constexpr std::uint16_t kIgnoreYaw = 0x0400, kIgnoreYawRate = 0x0800, kIgnoreZ = 0x0004, kIgnoreVz = 0x0020;

std::uint32_t custom_mode_value(AutopilotProfile p) {
  switch (p) {
    case AutopilotProfile::Px4:
      return kPx4MainModeOffboard;
    case AutopilotProfile::ArduCopter:
      return kArduCopterGuided;
    default:
      return kArduRoverGuided;
  }
}
}  // namespace

mavlink::SetPositionTargetLocalNed position_target_message(const SetpointEnu& sp, AutopilotProfile profile,
                                                           std::uint32_t time_boot_ms,
                                                           std::uint8_t target_system,
                                                           std::uint8_t target_component) {
  mavlink::SetPositionTargetLocalNed m;
  m.time_boot_ms = time_boot_ms;
  m.target_system = target_system;
  m.target_component = target_component;
  m.coordinate_frame = mavlink::kFrameLocalNed;
  const Vec3 ned = enu_to_ned(sp.value);
  std::uint16_t mask = kIgnoreAccel;
  if (sp.kind == SetpointEnu::Kind::PositionYaw) {
    m.x = ned.x(), m.y = ned.y(), m.z = ned.z();
    if (sp.has_velocity_ff) {
      const Vec3 v = enu_to_ned(sp.velocity_ff);
      m.vx = v.x(), m.vy = v.y(), m.vz = v.z();
      mask = static_cast<std::uint16_t>(mask | kIgnoreYawRate);
      if (sp.has_accel_ff) {
        const Vec3 a = enu_to_ned(sp.accel_ff);
        m.afx = a.x(), m.afy = a.y(), m.afz = a.z();
        mask = static_cast<std::uint16_t>(mask & ~kIgnoreAccel);
      }
    } else {
      mask = static_cast<std::uint16_t>(mask | kIgnoreVelocity | kIgnoreYawRate);
    }
    if (sp.use_yaw) {
      m.yaw = yaw_enu_to_ned(sp.yaw);
    } else {
      mask = static_cast<std::uint16_t>(mask | kIgnoreYaw);
    }
  } else {
    m.vx = ned.x(), m.vy = ned.y(), m.vz = ned.z();
    mask = static_cast<std::uint16_t>(mask | kIgnorePosition | kIgnoreYaw);
    if (sp.use_yaw) {
      m.yaw_rate = yaw_rate_enu_to_ned(sp.yaw_rate);
    } else {
      mask = static_cast<std::uint16_t>(mask | kIgnoreYawRate);
    }
  }
  if (profile == AutopilotProfile::ArduRover) {
    // Rover: 2-D, heading follows the path (ArduPilot's documented z-ignoring masks).
    mask = static_cast<std::uint16_t>(mask | kIgnoreZ | kIgnoreVz | kIgnoreYaw | kIgnoreYawRate);
  }
  m.type_mask = mask;
  return m;
}

mavlink::SetPositionTargetLocalNed rover_target_message(const SetpointEnu& sp, bool yaw_known, float yaw,
                                                        std::uint32_t time_boot_ms,
                                                        std::uint8_t target_system,
                                                        std::uint8_t target_component) {
  mavlink::SetPositionTargetLocalNed m;
  m.time_boot_ms = time_boot_ms;
  m.target_system = target_system;
  m.target_component = target_component;
  const float ve = sp.value.x(), vn = sp.value.y();
  const float speed = std::sqrt(ve * ve + vn * vn);
  if (!(speed >= kRoverStopSpeed) || !yaw_known || !std::isfinite(yaw)) {
    // Rover: velocity and yaw rate used, yaw ignored -> turn rate 0, speed 0: still, no steering.
    m.coordinate_frame = mavlink::kFrameLocalNed;
    m.type_mask = static_cast<std::uint16_t>(kIgnorePosition | kIgnoreVz | kIgnoreAccel | kIgnoreYaw);
    return m;
  }
  float s = 0.0f, c = 1.0f;
  fmath::sin_cos(yaw, s, c);
  const float forward = ve * c + vn * s;
  const float left = -ve * s + vn * c;
  // The nose points along the velocity going forward, against it reversing.
  const float travel = fmath::atan2(vn, ve);
  const float nose = forward >= 0.0f ? travel : fmath::wrap_angle(travel + 3.14159265f);
  const float turn_enu = fmath::wrap_angle(nose - yaw);
  m.coordinate_frame = mavlink::kFrameBodyNed;
  m.vx = forward;
  m.vy = -left;       // FRD: right
  m.yaw = -turn_enu;  // NED headings turn clockwise
  m.type_mask = static_cast<std::uint16_t>(kIgnorePosition | kIgnoreVz | kIgnoreAccel | kIgnoreYawRate);
  return m;
}

const char* to_string(LinkEvent::Kind k) {
  switch (k) {
    case LinkEvent::Kind::StatusText:
      return "StatusText";
    case LinkEvent::Kind::CommandAck:
      return "CommandAck";
    case LinkEvent::Kind::StreamRefused:
      return "StreamRefused";
    case LinkEvent::Kind::StreamUnanswered:
      return "StreamUnanswered";
    default:
      return "AutopilotMismatch";
  }
}

const char* mav_result_name(std::uint8_t result) {
  static constexpr const char* kNames[] = {"ACCEPTED", "TEMPORARILY_REJECTED", "DENIED",   "UNSUPPORTED",
                                           "FAILED",   "IN_PROGRESS",          "CANCELLED"};
  return result < sizeof kNames / sizeof kNames[0] ? kNames[result] : "UNKNOWN";
}

const char* to_string(LinkState s) {
  switch (s) {
    case LinkState::WaitingForAutopilot:
      return "WaitingForAutopilot";
    case LinkState::Standby:
      return "Standby";
    case LinkState::PreStreaming:
      return "PreStreaming";
    case LinkState::RequestingMode:
      return "RequestingMode";
    case LinkState::Arming:
      return "Arming";
    case LinkState::TakingOff:
      return "TakingOff";
    case LinkState::Active:
      return "Active";
    case LinkState::Failed:
      return "Failed";
    default:
      return "LinkLost";
  }
}

OffboardLink::OffboardLink(port::SerialStream& serial, port::Clock& clock, const OffboardConfig& config)
    : serial_(serial),
      clock_(clock),
      config_(config),
      signed_link_(config.signing_key != nullptr),
      signing_key_(config.signing_key != nullptr ? *config.signing_key : MavlinkSigningKey{}),
      verifier_(signing_key_) {
  config_.signing_key = nullptr;  // signing_key_ holds the copy
}

bool OffboardLink::accept(const mavlink::Frame& f) {
  if (!signed_link_) return true;
  std::uint8_t wire[mavlink::kMaxFrameLen];
  const std::size_t n = f.to_wire(wire, sizeof wire);
  return verifier_.verify(wire, n) == SignatureCheck::Ok;
}

mavlink::SigningContext OffboardLink::next_signing() {
  mavlink::SigningContext c;
  if (!signed_link_) return c;
  std::uint64_t ts = config_.signing_epoch_units + clock_.now_us() / 10u;
  if (ts <= sign_ts_) ts = sign_ts_ + 1u;
  if (ts <= verifier_.local_timestamp()) ts = verifier_.local_timestamp() + 1u;
  sign_ts_ = ts & MavlinkSignature::kTimestampMask;
  c.key = &signing_key_;
  c.link_id = config_.signing_link_id;
  c.timestamp = sign_ts_;
  return c;
}

void OffboardLink::engage() {
  engage_requested_ = true;
  if (state_ == LinkState::Standby || state_ == LinkState::Failed)
    enter(LinkState::PreStreaming, clock_.now_us());
}

const char* to_string(MissionEnd e) {
  switch (e) {
    case MissionEnd::Hold:
      return "hold";
    case MissionEnd::Land:
      return "land";
    case MissionEnd::ReturnToLaunch:
      return "rtl";
    case MissionEnd::Disarm:
      return "disarm";
  }
  return "?";
}

bool mission_end_from_name(const char* name, MissionEnd& out) {
  for (const MissionEnd e :
       {MissionEnd::Hold, MissionEnd::Land, MissionEnd::ReturnToLaunch, MissionEnd::Disarm}) {
    if (std::strcmp(name, to_string(e)) == 0) {
      out = e;
      return true;
    }
  }
  return false;
}

void OffboardLink::end_mission(MissionEnd end) {
  if (end == MissionEnd::Hold) return;
  const bool car =
      config_.profile == AutopilotProfile::ArduRover || vehicle_type_ == mavlink::kMavTypeGroundRover;
  if (end == MissionEnd::Disarm && car && state_ == LinkState::Active) {
    // Stop first: a disarmed car's output is neutral and it would roll on. The stream goes on
    // with stops (no fresh setpoint) until the car is still; run_end_command() then disarms.
    stopping_ = true;
    stop_deadline_ = clock_.now_us() + kCarStopTimeoutUs;
    have_setpoint_ = false;
  } else {
    disengage();
  }
  end_command_ = end == MissionEnd::Land             ? mavlink::kCmdNavLand
                 : end == MissionEnd::ReturnToLaunch ? mavlink::kCmdNavReturnToLaunch
                                                     : mavlink::kCmdComponentArmDisarm;
  end_attempts_ = 0;
  end_accepted_ = false;
  end_deadline_ = 0;  // the first one goes out in the next poll()
}

void OffboardLink::run_end_command(port::Micros now) {
  if (stopping_) {
    const float speed = pose_.velocity.head<2>().norm();
    const bool still = pose_.valid && speed < kCarStillSpeed;
    if (!still && now < stop_deadline_ && state_ == LinkState::Active) return;
    stopping_ = false;
    disengage();
  }
  if (end_command_ == 0 || end_accepted_ || target_sysid_ == 0 || now < end_deadline_) return;
  if (end_attempts_ >= config_.max_attempts) return;
  mavlink::CommandLong cmd;
  cmd.target_system = target_sysid_;
  cmd.target_component = target_compid_;
  cmd.command = end_command_;
  cmd.confirmation = end_attempts_;
  if (end_command_ == mavlink::kCmdNavLand || end_command_ == mavlink::kCmdNavReturnToLaunch) {
    // NAV_LAND's params 5..7 (lat, lon, alt) NaN: land where the vehicle is (the spec's "current").
    cmd.param[4] = cmd.param[5] = cmd.param[6] = std::numeric_limits<float>::quiet_NaN();
  }
  send_message(cmd);
  ++counters_.commands_sent;
  ++end_attempts_;
  end_deadline_ = now + config_.ack_timeout_us;
}

void OffboardLink::disengage() {
  engage_requested_ = false;
  if (state_ != LinkState::WaitingForAutopilot && state_ != LinkState::LinkLost) {
    enter(LinkState::Standby, clock_.now_us());
  }
}

SetpointError OffboardLink::set_setpoint(const SetpointEnu& sp) {
  if (!all_finite(sp.value) || !std::isfinite(sp.yaw) || !std::isfinite(sp.yaw_rate) ||
      (sp.has_velocity_ff && !all_finite(sp.velocity_ff)) || (sp.has_accel_ff && !all_finite(sp.accel_ff))) {
    ++counters_.setpoints_rejected;
    return SetpointError::NotFinite;
  }
  setpoint_ = sp;
  have_setpoint_ = true;
  setpoint_time_ = clock_.now_us();
  holding_ = false;
  return SetpointError::None;
}

void OffboardLink::enter(LinkState s, port::Micros now) {
  state_ = s;
  switch (s) {
    case LinkState::PreStreaming:
      streaming_ = false;  // the prestream clock starts with the first setpoint sent
      break;
    case LinkState::RequestingMode:
    case LinkState::Arming:
    case LinkState::TakingOff:
      start_request(now);
      break;
    case LinkState::Active:
      climbed_ = true;
      break;
    default:
      break;
  }
}

// The request in flight (mode, arm, take-off): sent again when its retry is due, its ack did not
// come, or the HEARTBEAT never showed what was accepted. O(1).
void OffboardLink::retry_request(port::Micros now) {
  if (retry_at_ != 0 && now >= retry_at_) {
    send_request(now);
  } else if (awaiting_ack_ && now >= request_deadline_) {
    ++counters_.ack_timeouts;
    send_request(now);
  } else if (ack_accepted_ && now >= request_deadline_) {
    ++counters_.confirm_timeouts;
    send_request(now);
  }
}

void OffboardLink::poll() {
  const port::Micros now = clock_.now_us();
  std::uint8_t in[kMaxReadPerPoll];
  const port::SerialIo io = serial_.read(in, sizeof in);
  if (io.status != port::SerialStatus::Ok) ++counters_.serial_errors;
  parser_.push(in, io.bytes, [&](const mavlink::Frame& f, mavlink::ParseResult r) {
    if (r != mavlink::ParseResult::Frame || !accept(f)) return;
    handle(f, now);
    for (std::size_t i = 0; i < sink_count_; ++i) frame_sinks_[i]->on_frame(f);
  });
  run_state(now);
  run_end_command(now);
  emit(now);
  if (tx_.flush(serial_) != port::SerialStatus::Ok) ++counters_.serial_errors;
}

void OffboardLink::handle(const mavlink::Frame& f, port::Micros now) {
  const bool from_target = target_sysid_ != 0 && f.sysid == target_sysid_ && f.compid == target_compid_;
  mavlink::Heartbeat hb;
  if (mavlink::decode_message(f, hb)) {
    const bool is_autopilot = hb.autopilot != mavlink::kMavAutopilotInvalid &&
                              hb.type != mavlink::kMavTypeGcs && f.compid == kMavCompIdAutopilot1;
    if (!(from_target || (target_sysid_ == 0 && is_autopilot) ||
          (state_ == LinkState::WaitingForAutopilot && is_autopilot))) {
      return;
    }
    target_sysid_ = f.sysid;
    target_compid_ = f.compid;
    last_autopilot_hb_ = now;
    autopilot_custom_mode_ = hb.custom_mode;
    autopilot_base_mode_ = hb.base_mode;
    autopilot_kind_ = hb.autopilot;
    vehicle_type_ = hb.type;
    ++counters_.autopilot_heartbeats;
    if (state_ == LinkState::WaitingForAutopilot) {
      on_autopilot_up(now);
      enter(engage_requested_ ? LinkState::PreStreaming : LinkState::Standby, now);
    } else if (state_ == LinkState::LinkLost) {
      on_autopilot_up(now);
      enter(LinkState::Standby, now);
    }
    return;
  }
  // STATUSTEXT may come from any component of the autopilot's system (a camera, a gimbal).
  mavlink::Statustext st;
  if (target_sysid_ != 0 && f.sysid == target_sysid_ && mavlink::decode_message(f, st)) {
    ++counters_.statustexts;
    LinkEvent e;
    e.kind = LinkEvent::Kind::StatusText;
    e.time_us = now;
    e.severity = st.severity;
    std::size_t n = 0;
    while (n < mavlink::Statustext::kTextLen && st.text[n] != '\0') ++n;
    std::memcpy(e.text, st.text, n);
    e.text[n] = '\0';
    push_event(e);
    return;
  }
  if (!from_target) return;
  mavlink::CommandAck ack;
  if (mavlink::decode_message(f, ack)) {
    handle_ack(ack, now);
    return;
  }
  mavlink::Timesync ts;
  if (mavlink::decode_message(f, ts)) {
    handle_timesync(ts, f, now);
    return;
  }
  mavlink::Attitude att;
  if (mavlink::decode_message(f, att)) {
    if (!std::isfinite(att.roll) || !std::isfinite(att.pitch) || !std::isfinite(att.yaw)) return;
    // Euler 3-2-1 (yaw, pitch, roll) of body FRD in NED, as a quaternion.
    float sr = 0, cr = 1, sp = 0, cp = 1, sy = 0, cy = 1;
    fmath::sin_cos(0.5f * att.roll, sr, cr);
    fmath::sin_cos(0.5f * att.pitch, sp, cp);
    fmath::sin_cos(0.5f * att.yaw, sy, cy);
    const Quat q{cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                 cr * cp * sy - sr * sp * cy};
    pose_.has_attitude = true;
    pose_.attitude = quat_ned_frd_to_enu_flu(q);
    pose_.has_yaw = true;
    pose_.yaw = yaw_ned_to_enu(att.yaw);
    pose_.attitude_received_us = now;
    streams_[1].seen = true;
    ++counters_.attitudes;
    return;
  }
  mavlink::LocalPositionNed lp;
  if (mavlink::decode_message(f, lp)) {
    const Vec3 p(lp.x, lp.y, lp.z), v(lp.vx, lp.vy, lp.vz);
    if (!all_finite(p) || !all_finite(v)) return;
    pose_.position = ned_to_enu(p);
    pose_.velocity = ned_to_enu(v);
    pose_.valid = true;
    pose_.received_us = now;
    pose_.stamp_us = to_local_time(static_cast<std::uint64_t>(lp.time_boot_ms) * 1000u, now);
    pose_.stamp_synced = time_synced_;
    streams_[0].seen = true;
    ++counters_.poses;
    return;
  }
  mavlink::Odometry od;
  if (mavlink::decode_message(f, od)) {
    const Vec3 p(od.x, od.y, od.z);
    Vec3 v(od.vx, od.vy, od.vz);
    const Quat q{od.q[0], od.q[1], od.q[2], od.q[3]};
    if (!all_finite(p) || !all_finite(v) || !std::isfinite(q.w) || !std::isfinite(q.x) ||
        !std::isfinite(q.y) || !std::isfinite(q.z)) {
      return;
    }
    if (od.child_frame_id != kMavFrameLocalNedChild) v = rotate(q, v);  // body-frame velocity
    pose_.position = ned_to_enu(p);
    pose_.velocity = ned_to_enu(v);
    pose_.has_attitude = true;
    pose_.attitude = quat_ned_frd_to_enu_flu(q);
    const Quat& a = pose_.attitude;
    pose_.has_yaw = true;
    pose_.yaw = fmath::atan2(2.0f * (a.w * a.z + a.x * a.y), 1.0f - 2.0f * (a.y * a.y + a.z * a.z));
    pose_.attitude_received_us = now;
    pose_.valid = true;
    pose_.received_us = now;
    pose_.stamp_us = to_local_time(od.time_usec, now);
    pose_.stamp_synced = time_synced_;
    streams_[0].seen = streams_[1].seen = true;
    ++counters_.poses;
  }
}

void OffboardLink::handle_ack(const mavlink::CommandAck& ack, port::Micros now) {
  // Truncated extensions read as 0 = "any"; otherwise the ack must be addressed to us.
  if (ack.target_system != 0 && ack.target_system != config_.sysid) return;
  if (ack.target_component != 0 && ack.target_component != config_.compid) return;
  const auto result = static_cast<mavlink::MavResult>(ack.result);
  const bool ends = end_command_ != 0 && ack.command == end_command_ && state_ == LinkState::Standby;
  if (ends || ack.command == mavlink::kCmdDoSetMode || ack.command == mavlink::kCmdComponentArmDisarm ||
      ack.command == mavlink::kCmdSetMessageInterval || ack.command == mavlink::kCmdNavTakeoff) {
    LinkEvent e;
    e.kind = LinkEvent::Kind::CommandAck;
    e.time_us = now;
    e.command = ack.command;
    e.result = ack.result;
    push_event(e);
  }
  if (ends) {
    if (result == mavlink::MavResult::Accepted) end_accepted_ = true;
    return;
  }
  if (ack.command == mavlink::kCmdSetMessageInterval) {
    if (stream_in_flight_ < 0) return;
    StreamRequest& r = streams_[static_cast<std::size_t>(stream_in_flight_)];
    if (result == mavlink::MavResult::InProgress) {
      stream_deadline_ = now + config_.ack_timeout_us;
      return;
    }
    if (result == mavlink::MavResult::TemporarilyRejected) {
      stream_deadline_ = now + config_.retry_delay_us;
      stream_retry_ = true;
      return;
    }
    if (result == mavlink::MavResult::Accepted) {
      ++counters_.stream_requests_accepted;
    } else {
      ++counters_.stream_requests_refused;
      LinkEvent e;
      e.kind = LinkEvent::Kind::StreamRefused;
      e.time_us = now;
      e.command = ack.command;
      e.result = ack.result;
      e.message_id = r.message_id;
      push_event(e);
    }
    r.done = true;
    stream_in_flight_ = -1;
    return;
  }
  const bool ours = (state_ == LinkState::RequestingMode && ack.command == mavlink::kCmdDoSetMode) ||
                    (state_ == LinkState::Arming && ack.command == mavlink::kCmdComponentArmDisarm) ||
                    (state_ == LinkState::TakingOff && ack.command == mavlink::kCmdNavTakeoff);
  if (!ours || !awaiting_ack_) return;
  if (result == mavlink::MavResult::InProgress) {
    request_deadline_ = now + config_.ack_timeout_us;
    return;
  }
  awaiting_ack_ = false;
  if (result == mavlink::MavResult::Accepted) {
    ++counters_.acks_accepted;
    ack_accepted_ = true;
    request_deadline_ =
        now + (state_ == LinkState::TakingOff ? config_.takeoff_timeout_us : config_.confirm_timeout_us);
  } else {
    ++counters_.acks_rejected;
    retry_at_ = now + config_.retry_delay_us;
  }
}

void OffboardLink::handle_timesync(const mavlink::Timesync& ts, const mavlink::Frame& f, port::Micros now) {
  const auto now_ns = static_cast<std::int64_t>(now) * 1000;
  if (ts.tc1 == 0) {
    // A request: our time in tc1, theirs echoed in ts1 (MAVLink's TIMESYNC protocol).
    mavlink::Timesync answer;
    answer.tc1 = now_ns > 0 ? now_ns : 1;  // tc1 == 0 would read as another request
    answer.ts1 = ts.ts1;
    answer.target_system = f.sysid;
    answer.target_component = f.compid;
    if (send_message(answer)) ++counters_.timesync_answered;
    return;
  }
  if (ts.target_system != 0 && ts.target_system != config_.sysid) return;
  if (timesync_sent_ns_ < 0 || ts.ts1 != timesync_sent_ns_) return;  // not the answer to our last one
  timesync_sent_ns_ = -1;
  const std::int64_t rtt_ns = now_ns - ts.ts1;
  if (rtt_ns < 0 || rtt_ns > static_cast<std::int64_t>(config_.timesync_max_rtt_us) * 1000) return;
  // The autopilot read its clock (tc1) half-way through the round trip.
  const std::int64_t sample_us = (ts.ts1 + rtt_ns / 2 - ts.tc1) / 1000;
  if (!time_synced_ || std::llabs(sample_us - time_offset_us_) > kTimesyncResetUs) {
    if (time_synced_) ++counters_.timesync_resets;
    time_offset_us_ = sample_us;
    time_synced_ = true;
  } else {
    time_offset_us_ += (sample_us - time_offset_us_) / 8;  // smooths the jitter of one round trip
  }
  ++counters_.timesync_samples;
}

port::Micros OffboardLink::to_local_time(std::uint64_t ap_us, port::Micros fallback) const {
  if (!time_synced_) return fallback;
  const std::int64_t t = static_cast<std::int64_t>(ap_us) + time_offset_us_;
  if (t < 0) return 0;
  return static_cast<port::Micros>(t) > fallback ? fallback : static_cast<port::Micros>(t);
}

port::Micros OffboardLink::pose_age_us(port::Micros now) const {
  if (!pose_.valid) return UINT64_MAX;
  return now > pose_.stamp_us ? now - pose_.stamp_us : 0;
}

bool OffboardLink::next_event(LinkEvent& out) {
  if (event_count_ == 0) return false;
  out = events_[event_head_];
  event_head_ = (event_head_ + 1) % kEventCapacity;
  --event_count_;
  return true;
}

void OffboardLink::push_event(const LinkEvent& e) {
  if (event_count_ == kEventCapacity) {
    ++counters_.events_dropped;
    return;
  }
  events_[(event_head_ + event_count_) % kEventCapacity] = e;
  ++event_count_;
}

void OffboardLink::on_autopilot_up(port::Micros now) {
  // A new link-up may be a rebooted autopilot: streams and clock offset start over.
  for (std::size_t i = 0; i < kStreamCount; ++i) {
    streams_[i] = StreamRequest{};
    streams_[i].message_id = kStreamIds[i];
  }
  streams_planned_ = false;
  stream_in_flight_ = -1;
  streams_plan_at_ =
      autopilot_kind_ == mavlink::kMavAutopilotArdupilotmega ? now : now + config_.stream_wait_us;
  time_synced_ = false;
  timesync_sent_ns_ = -1;
  next_timesync_ = now;
  const bool ardupilot = autopilot_kind_ == mavlink::kMavAutopilotArdupilotmega;
  const bool px4 = autopilot_kind_ == mavlink::kMavAutopilotPx4;
  if ((ardupilot && !profile_is_ardupilot()) || (px4 && profile_is_ardupilot())) {
    LinkEvent e;
    e.kind = LinkEvent::Kind::AutopilotMismatch;
    e.time_us = now;
    e.autopilot = autopilot_kind_;
    push_event(e);
  }
}

void OffboardLink::run_streams(port::Micros now) {
  if (!streams_planned_) {
    if (now < streams_plan_at_) return;
    const bool ardupilot = autopilot_kind_ == mavlink::kMavAutopilotArdupilotmega;
    for (StreamRequest& r : streams_) r.wanted = ardupilot || !r.seen;
    streams_planned_ = true;
  }
  if (stream_in_flight_ >= 0) {
    if (now < stream_deadline_) return;
    StreamRequest& r = streams_[static_cast<std::size_t>(stream_in_flight_)];
    if (!stream_retry_) ++counters_.stream_request_timeouts;
    if (r.attempts >= config_.max_attempts) {
      LinkEvent e;
      e.kind = LinkEvent::Kind::StreamUnanswered;
      e.time_us = now;
      e.command = mavlink::kCmdSetMessageInterval;
      e.message_id = r.message_id;
      push_event(e);
      r.done = true;
      stream_in_flight_ = -1;
      return;
    }
    send_stream_request(now);
    return;
  }
  for (std::size_t i = 0; i < kStreamCount; ++i) {
    if (streams_[i].wanted && !streams_[i].done) {
      stream_in_flight_ = static_cast<int>(i);
      send_stream_request(now);
      return;
    }
  }
}

void OffboardLink::send_stream_request(port::Micros now) {
  StreamRequest& r = streams_[static_cast<std::size_t>(stream_in_flight_)];
  mavlink::CommandLong cmd;
  cmd.target_system = target_sysid_;
  cmd.target_component = target_compid_;
  cmd.command = mavlink::kCmdSetMessageInterval;
  cmd.confirmation = r.attempts;
  cmd.param[0] = static_cast<float>(r.message_id);
  cmd.param[1] = static_cast<float>(config_.stream_interval_us);
  send_message(cmd);
  ++counters_.commands_sent;
  ++counters_.stream_requests_sent;
  ++r.attempts;
  stream_retry_ = false;
  stream_deadline_ = now + config_.ack_timeout_us;
}

bool OffboardLink::mode_shown() const {
  if (config_.profile == AutopilotProfile::Px4) {
    return ((autopilot_custom_mode_ >> 16) & 0xFFu) == kPx4MainModeOffboard;
  }
  return autopilot_custom_mode_ == custom_mode_value(config_.profile);
}

bool OffboardLink::armed_shown() const {
  return (autopilot_base_mode_ & mavlink::kModeFlagSafetyArmed) != 0;
}

bool OffboardLink::needs_takeoff() const {
  if (!climb_pending()) return false;
  // There, and the climb over: a target while ArduCopter still climbs would end the climb.
  return !(pose_.valid && pose_.position.z() >= config_.takeoff_altitude - config_.takeoff_tolerance &&
           std::fabs(pose_.velocity.z()) <= kClimbDoneSpeed);
}

void OffboardLink::enter_following(port::Micros now) {
  if (needs_takeoff()) {
    enter(LinkState::TakingOff, now);
  } else {
    enter(LinkState::Active, now);
  }
}

void OffboardLink::start_request(port::Micros now) {
  attempts_ = 0;
  awaiting_ack_ = false;
  ack_accepted_ = false;
  retry_at_ = 0;
  send_request(now);
}

void OffboardLink::send_request(port::Micros now) {
  if (attempts_ >= config_.max_attempts) {
    enter(LinkState::Failed, now);
    return;
  }
  mavlink::CommandLong cmd;
  cmd.target_system = target_sysid_;
  cmd.target_component = target_compid_;
  cmd.confirmation = attempts_;  // 0 first, then one more per retransmission
  if (state_ == LinkState::TakingOff) {
    // NAV_TAKEOFF: param7 the altitude (m above home); params 5, 6 (lat, lon) unused.
    cmd.command = mavlink::kCmdNavTakeoff;
    cmd.param[6] = config_.takeoff_altitude;
    ++counters_.takeoff_attempts;
  } else if (state_ == LinkState::RequestingMode) {
    cmd.command = mavlink::kCmdDoSetMode;
    cmd.param[0] = static_cast<float>(mavlink::kModeFlagCustomModeEnabled);
    cmd.param[1] = static_cast<float>(custom_mode_value(config_.profile));
    ++counters_.mode_attempts;
  } else {
    cmd.command = mavlink::kCmdComponentArmDisarm;
    cmd.param[0] = 1.0f;
    ++counters_.arm_attempts;
  }
  send_message(cmd);
  ++counters_.commands_sent;
  ++attempts_;
  awaiting_ack_ = true;
  ack_accepted_ = false;
  retry_at_ = 0;
  request_deadline_ = now + config_.ack_timeout_us;
}

void OffboardLink::run_state(port::Micros now) {
  const bool connected = state_ != LinkState::WaitingForAutopilot && state_ != LinkState::LinkLost;
  if (connected && now - last_autopilot_hb_ > config_.link_timeout_us) {
    ++counters_.link_losses;
    engage_requested_ = false;
    enter(LinkState::LinkLost, now);
    return;
  }
  if (connected) run_streams(now);
  switch (state_) {
    case LinkState::PreStreaming:
      if (streaming_ && now - stream_started_ >= config_.prestream_us) {
        if (mode_shown()) {
          if (config_.arm) {
            enter(LinkState::Arming, now);
          } else {
            enter_following(now);
          }
        } else {
          enter(LinkState::RequestingMode, now);
        }
      }
      break;
    case LinkState::RequestingMode:
    case LinkState::Arming: {
      const bool done = state_ == LinkState::RequestingMode ? mode_shown() : armed_shown() && mode_shown();
      if (done) {
        awaiting_ack_ = false;
        if (state_ == LinkState::RequestingMode && config_.arm && !armed_shown()) {
          enter(LinkState::Arming, now);
        } else {
          enter_following(now);
        }
        break;
      }
      if (state_ == LinkState::Arming && !mode_shown() && attempts_ > 0 && !awaiting_ack_ && !ack_accepted_) {
        // The mode fell back while arming: ask for it again.
        enter(LinkState::RequestingMode, now);
        break;
      }
      retry_request(now);
      break;
    }
    case LinkState::TakingOff:
      if (!mode_shown() || !armed_shown()) {
        // Disarmed on the ground (DISARM_DELAY) or out of GUIDED before the climb: again.
        enter(mode_shown() ? LinkState::Arming : LinkState::RequestingMode, now);
        break;
      }
      if (!needs_takeoff()) {
        awaiting_ack_ = false;
        holding_ = false;  // a hold begins at the top of the climb, not on the ground
        enter(LinkState::Active, now);
        break;
      }
      retry_request(now);
      break;
    case LinkState::Active:
      if (!mode_shown() || (config_.arm && !armed_shown())) {
        ++counters_.mode_exits;
        engage_requested_ = false;
        enter(LinkState::Standby, now);
      }
      break;
    default:
      break;
  }
}

bool OffboardLink::px4_rover_drives(const SetpointEnu& sp) {
  const float ve = sp.value.x(), vn = sp.value.y();
  if (!(std::sqrt(ve * ve + vn * vn) >= kRoverStopSpeed) || !pose_.has_yaw) return false;
  float s = 0.0f, c = 1.0f;
  fmath::sin_cos(pose_.yaw, s, c);
  if (ve * c + vn * s >= 0.0f) return true;
  ++counters_.rover_reverse_held;
  return false;
}

bool OffboardLink::stream_setpoint(port::Micros now) {
  const auto time_boot_ms = static_cast<std::uint32_t>(now / 1000u);
  const bool fresh = have_setpoint_ && now - setpoint_time_ <= config_.setpoint_timeout_us;
  if (config_.profile == AutopilotProfile::ArduRover &&
      (!fresh || setpoint_.kind == SetpointEnu::Kind::VelocityYawRate)) {
    // A car: a stop needs no pose, so the stream (and GUIDED) does not wait for one.
    SetpointEnu stop;
    stop.kind = SetpointEnu::Kind::VelocityYawRate;
    const SetpointEnu& sp = fresh ? setpoint_ : stop;
    send_message(
        rover_target_message(sp, pose_.has_yaw, pose_.yaw, time_boot_ms, target_sysid_, target_compid_));
    ++counters_.setpoints_sent;
    return true;
  }
  SetpointEnu sp;
  if (fresh && config_.profile == AutopilotProfile::Px4 && vehicle_type_ == mavlink::kMavTypeGroundRover &&
      setpoint_.kind == SetpointEnu::Kind::VelocityYawRate && !px4_rover_drives(setpoint_)) {
    // PX4's rover offboard mode drives |v| forward along atan2(v): a stop or a reverse is
    // held as a position target where the car is instead.
    if (!pose_.valid) return false;
    if (!car_stopped_) {
      car_stopped_ = true;
      car_stop_position_ = pose_.position;
    }
    sp.kind = SetpointEnu::Kind::PositionYaw;
    sp.value = car_stop_position_;
    sp.use_yaw = false;
  } else if (fresh) {
    car_stopped_ = false;
    sp = setpoint_;
  } else if (pose_.valid && pose_age_us(now) <= config_.link_timeout_us) {
    // No fresh setpoint from above: hold where the vehicle was when the hold began.
    if (!holding_) {
      hold_position_ = pose_.position;
      holding_ = true;
    }
    sp.kind = SetpointEnu::Kind::PositionYaw;
    sp.value = hold_position_;
    sp.use_yaw = false;
  } else {
    return false;
  }
  const mavlink::SetPositionTargetLocalNed m =
      position_target_message(sp, config_.profile, time_boot_ms, target_sysid_, target_compid_);
  send_message(m);
  ++counters_.setpoints_sent;
  return true;
}

void OffboardLink::emit(port::Micros now) {
  if (now >= next_heartbeat_) {
    mavlink::Heartbeat hb;
    hb.type = mavlink::kMavTypeOnboardController;
    hb.autopilot = mavlink::kMavAutopilotInvalid;
    hb.system_status = mavlink::kMavStateActive;
    send_message(hb);
    ++counters_.heartbeats_sent;
    next_heartbeat_ += config_.heartbeat_period_us;
    if (next_heartbeat_ <= now)
      next_heartbeat_ = now + config_.heartbeat_period_us;  // no bursts after a stall
  }
  const bool connected = state_ != LinkState::WaitingForAutopilot && state_ != LinkState::LinkLost;
  if (connected && now >= next_timesync_) {
    mavlink::Timesync req;  // tc1 = 0: a request; the answer's ts1 is this stamp again
    req.ts1 = static_cast<std::int64_t>(now) * 1000;
    req.target_system = target_sysid_;
    req.target_component = target_compid_;
    if (send_message(req)) timesync_sent_ns_ = req.ts1;
    next_timesync_ = now + config_.timesync_period_us;
  }
  // TakingOff streams nothing: a GUIDED target would end ArduCopter's climb.
  const bool stream = state_ == LinkState::PreStreaming || state_ == LinkState::RequestingMode ||
                      state_ == LinkState::Arming || state_ == LinkState::Active;
  if (stream && now >= next_setpoint_) {
    if (stream_setpoint(now)) {
      if (state_ == LinkState::PreStreaming && !streaming_) {
        streaming_ = true;
        stream_started_ = now;
      }
    } else {
      ++counters_.stream_gaps;
      if (state_ == LinkState::PreStreaming) streaming_ = false;  // the proof of life must be unbroken
    }
    next_setpoint_ += config_.setpoint_period_us;
    if (next_setpoint_ <= now) next_setpoint_ = now + config_.setpoint_period_us;
  }
}

}  // namespace cella::drivers
