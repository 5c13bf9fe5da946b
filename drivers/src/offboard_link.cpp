#include "cella/drivers/offboard_link.hpp"

#include <cmath>

namespace cella::drivers {

namespace {
constexpr std::uint8_t kMavCompIdAutopilot1 = 1;
constexpr std::uint8_t kMavFrameLocalNedChild = 1;
constexpr std::uint8_t kPx4MainModeOffboard = 6;
constexpr std::uint8_t kArduCopterGuided = 4;
constexpr std::uint8_t kArduRoverGuided = 15;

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
      start_request(now);
      break;
    default:
      break;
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
    if (frame_sink_ != nullptr) frame_sink_->on_frame(f);
  });
  run_state(now);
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
    ++counters_.autopilot_heartbeats;
    if (state_ == LinkState::WaitingForAutopilot) {
      enter(engage_requested_ ? LinkState::PreStreaming : LinkState::Standby, now);
    } else if (state_ == LinkState::LinkLost) {
      enter(LinkState::Standby, now);
    }
    return;
  }
  if (!from_target) return;
  mavlink::CommandAck ack;
  if (mavlink::decode_message(f, ack)) {
    // Truncated extensions read as 0 = "any"; otherwise the ack must be addressed to us.
    if (ack.target_system != 0 && ack.target_system != config_.sysid) return;
    if (ack.target_component != 0 && ack.target_component != config_.compid) return;
    const bool ours = (state_ == LinkState::RequestingMode && ack.command == mavlink::kCmdDoSetMode) ||
                      (state_ == LinkState::Arming && ack.command == mavlink::kCmdComponentArmDisarm);
    if (!ours || !awaiting_ack_) return;
    const auto result = static_cast<mavlink::MavResult>(ack.result);
    if (result == mavlink::MavResult::InProgress) {
      request_deadline_ = now + config_.ack_timeout_us;
      return;
    }
    awaiting_ack_ = false;
    if (result == mavlink::MavResult::Accepted) {
      ++counters_.acks_accepted;
      ack_accepted_ = true;
      request_deadline_ = now + config_.confirm_timeout_us;
    } else {
      ++counters_.acks_rejected;
      retry_at_ = now + config_.retry_delay_us;
    }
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
    pose_.valid = true;
    pose_.received_us = now;
    ++counters_.poses;
  }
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
  if (state_ == LinkState::RequestingMode) {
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
  switch (state_) {
    case LinkState::PreStreaming:
      if (streaming_ && now - stream_started_ >= config_.prestream_us) {
        if (mode_shown()) {
          enter(config_.arm ? LinkState::Arming : LinkState::Active, now);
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
          enter(LinkState::Active, now);
        }
        break;
      }
      if (state_ == LinkState::Arming && !mode_shown() && attempts_ > 0 && !awaiting_ack_ && !ack_accepted_) {
        // The mode fell back while arming: ask for it again.
        enter(LinkState::RequestingMode, now);
        break;
      }
      if (retry_at_ != 0 && now >= retry_at_) {
        send_request(now);
      } else if (awaiting_ack_ && now >= request_deadline_) {
        ++counters_.ack_timeouts;
        send_request(now);
      } else if (ack_accepted_ && now >= request_deadline_) {
        ++counters_.confirm_timeouts;
        send_request(now);
      }
      break;
    }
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

bool OffboardLink::stream_setpoint(port::Micros now) {
  SetpointEnu sp;
  if (have_setpoint_ && now - setpoint_time_ <= config_.setpoint_timeout_us) {
    sp = setpoint_;
  } else if (pose_.valid && now - pose_.received_us <= config_.link_timeout_us) {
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
  const mavlink::SetPositionTargetLocalNed m = position_target_message(
      sp, config_.profile, static_cast<std::uint32_t>(now / 1000u), target_sysid_, target_compid_);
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
