#include "cella/sim/sim_ardupilot.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "cella/drivers/mavlink_messages.hpp"

namespace cella::sim {
namespace mav = drivers::mavlink;

namespace {
constexpr double kWpnavSpeed = 5.0;                      // WPNAV_SPEED, m/s (RTL's return)
constexpr double kLandSpeed = 0.5;                       // LAND_SPEED, m/s
constexpr double kLandAltLow = 10.0;                     // LAND_ALT_LOW, m
constexpr double kRtlAlt = 15.0;                         // RTL_ALT, m
constexpr double kLandedSpeed = 0.1;                     // m/s: descending, yet still
constexpr double kNearGround = 0.5;                      // m: the estimate this close to the ground
constexpr double kTakeoffClearHeight = 1.0;              // m up: the take-off has left the ground
constexpr port::Micros kLandDetectUs = 1000000;          // LAND_DETECTOR_TRIGGER_SEC
constexpr port::Micros kDisarmDelayUs = 10000000;        // DISARM_DELAY, 10 s
constexpr port::Micros kRoverTargetTimeoutUs = 3000000;  // Rover GUIDED: stop after 3 s
constexpr double kSteerAngleP = 2.0;                     // ATC_STR_ANG_P, 1/s
constexpr double kTurnRateMax = 2.0;                     // ATC_STR_RAT_MAX (120 deg/s), rad/s
constexpr std::uint8_t kAccepted = 0, kFailed = 4, kUnsupported = 3;
constexpr std::uint8_t kMavTypeQuadrotor = 2;

double wrap_pi(double a) {
  while (a > M_PI) a -= 2.0 * M_PI;
  while (a < -M_PI) a += 2.0 * M_PI;
  return a;
}
}  // namespace

template <class M>
void SimArduPilot::send(const M& m) {
  write_mavlink(serial_, sysid_, 1, seq_, m);  // MAV_COMP_ID_AUTOPILOT1
}

void SimArduPilot::ack(std::uint16_t command, std::uint8_t result, const mav::Frame& to) {
  mav::CommandAck a;
  a.command = command;
  a.result = result;
  a.target_system = to.sysid;
  a.target_component = to.compid;
  send(a);
  if (result == kAccepted) {
    ++counters_.acks_accepted;
  } else {
    ++counters_.acks_refused;
  }
}

void SimArduPilot::hold_here() {
  sp_ = UavSetpoint{};
  sp_.position = est_p_;
  sp_.yaw = est_yaw_;
}

bool SimArduPilot::set_mode(std::uint32_t mode) {
  const bool known =
      frame_ == Frame::Copter
          ? (mode == kCopterStabilize || mode == kCopterGuided || mode == kCopterRtl || mode == kCopterLand)
          : (mode == kRoverManual || mode == kRoverHold || mode == kRoverRtl || mode == kRoverGuided);
  if (!known) return false;
  if (mode == mode_) return true;
  mode_ = mode;
  climbing_ = false;
  rtl_landing_ = false;
  rover_target_ = false;
  if (frame_ == Frame::Copter) {
    hold_here();  // each mode starts from where the vehicle is
    if (mode == kCopterRtl) rtl_alt_ = std::max(kRtlAlt, est_p_.z());
  }
  return true;
}

std::uint8_t SimArduPilot::command(const mav::CommandLong& c, port::Micros now) {
  switch (c.command) {
    case mav::kCmdSetMessageInterval: {
      const auto id = static_cast<std::uint32_t>(c.param[0]);
      const double interval = static_cast<double>(c.param[1]);
      const port::Micros us =
          interval < 0.0 ? 0 : (interval == 0.0 ? 250000 : static_cast<port::Micros>(interval));
      if (id == mav::LocalPositionNed::kId) {
        lp_interval_ = us;
      } else if (id == mav::Attitude::kId) {
        att_interval_ = us;
      } else {
        return kFailed;
      }
      return kAccepted;
    }
    case mav::kCmdDoSetMode:
      if ((static_cast<std::uint32_t>(c.param[0]) & mav::kModeFlagCustomModeEnabled) == 0) return kFailed;
      return set_mode(static_cast<std::uint32_t>(c.param[1])) ? kAccepted : kFailed;
    case mav::kCmdComponentArmDisarm:
      if (c.param[0] > 0.5f) {
        const bool allows =
            frame_ == Frame::Copter ? mode_ != kCopterRtl && mode_ != kCopterLand : mode_ != kRoverRtl;
        if (!allows) return kFailed;
        if (!armed_) armed_landed_since_ = now;
        armed_ = true;
        return kAccepted;
      }
      if (frame_ == Frame::Copter && !landed_) return kFailed;  // not in flight
      armed_ = false;
      return kAccepted;
    case mav::kCmdNavTakeoff: {
      if (frame_ != Frame::Copter) return kUnsupported;
      const double alt = static_cast<double>(c.param[6]);
      if (mode_ != kCopterGuided || !armed_ || !landed_ || !(alt > est_p_.z())) return kFailed;
      takeoff_alt_ = alt;
      landed_ = false;
      climbing_ = true;
      hold_here();
      ++counters_.takeoffs;
      return kAccepted;
    }
    case mav::kCmdNavLand:
      if (frame_ != Frame::Copter) return kUnsupported;
      return set_mode(kCopterLand) ? kAccepted : kFailed;
    case mav::kCmdNavReturnToLaunch:
      return set_mode(frame_ == Frame::Copter ? kCopterRtl : kRoverRtl) ? kAccepted : kFailed;
    default:
      return kUnsupported;
  }
}

void SimArduPilot::position_target(const mav::SetPositionTargetLocalNed& p, port::Micros now) {
  const bool pos_ignore = (p.type_mask & 0x0007u) != 0;
  const bool vel_ignore = (p.type_mask & 0x0038u) != 0;
  const bool acc_ignore = (p.type_mask & 0x01C0u) != 0;
  const bool yaw_ignore = (p.type_mask & 0x0400u) != 0;
  const bool yaw_rate_ignore = (p.type_mask & 0x0800u) != 0;
  if (frame_ == Frame::Copter) {
    if (mode_ != kCopterGuided) return;
    if (landed_ || !armed_) {
      ++counters_.setpoints_ignored_landed;  // wp_control_run: disarmed or landed, nothing moves
      return;
    }
    if (p.coordinate_frame != mav::kFrameLocalNed || pos_ignore) return;
    if (climbing_) {
      ++counters_.takeoff_aborts;  // set_destination: the TakeOff sub-mode gives way to WP
      climbing_ = false;
    }
    sp_.position = Vec3d(p.y, p.x, -p.z);
    sp_.velocity = vel_ignore ? Vec3d::Zero() : Vec3d(p.vy, p.vx, -p.vz);
    sp_.acceleration = acc_ignore ? Vec3d::Zero() : Vec3d(p.afy, p.afx, -p.afz);
    if (!yaw_ignore) sp_.yaw = M_PI / 2 - static_cast<double>(p.yaw);
    return;
  }
  // Rover GUIDED (GCS_MAVLINK_Rover::handle_set_position_target_local_ned): 2-D, so only the
  // x and y bits of position, velocity and acceleration count.
  if (mode_ != kRoverGuided) return;
  const bool pos_ignore_xy = (p.type_mask & 0x0003u) != 0;
  const bool vel_ignore_xy = (p.type_mask & 0x0018u) != 0;
  const bool acc_ignore_xy = (p.type_mask & 0x00C0u) != 0;
  const bool body = p.coordinate_frame == mav::kFrameBodyNed || p.coordinate_frame == 9;
  const double yaw_ned = M_PI / 2 - est_yaw_;
  double speed = 0.0, heading_ned = yaw_ned;
  if (!vel_ignore_xy) {
    speed = std::sqrt(static_cast<double>(p.vx * p.vx + p.vy * p.vy));
    heading_ned = std::atan2(static_cast<double>(p.vy), static_cast<double>(p.vx));
    if (body) heading_ned = wrap_pi(heading_ned + yaw_ned);
  }
  if (!yaw_ignore) {
    heading_ned = static_cast<double>(p.yaw);
    if (body) heading_ned = wrap_pi(heading_ned + yaw_ned);
  }
  const double dir = !vel_ignore_xy && (!yaw_ignore || !yaw_rate_ignore) && p.vx < 0.0f ? -1.0 : 1.0;
  if (!pos_ignore_xy || !acc_ignore_xy) return;  // locations and accelerations: not sent by the link
  if (!vel_ignore_xy && yaw_rate_ignore) {
    rover_heading_mode_ = true;
    rover_heading_ = M_PI / 2 - heading_ned;
    rover_speed_ = dir * speed;
  } else if (!yaw_rate_ignore && yaw_ignore) {
    rover_heading_mode_ = false;
    rover_turn_rate_ = -static_cast<double>(p.yaw_rate);
    rover_speed_ = vel_ignore_xy ? 0.0 : dir * speed;
  } else if (vel_ignore_xy && !yaw_ignore) {
    rover_heading_mode_ = true;
    rover_heading_ = M_PI / 2 - heading_ned;
    rover_speed_ = 0.0;
  } else {
    return;
  }
  rover_target_ = true;
  rover_target_at_ = now;
}

void SimArduPilot::handle(const mav::Frame& f, port::Micros now) {
  if (mission.handle(f, [this](const auto& m) { send(m); })) return;
  mav::Timesync ts;
  if (mav::decode_message(f, ts)) {
    if (ts.tc1 != 0) return;
    mav::Timesync answer;
    answer.tc1 = (static_cast<std::int64_t>(now) + clock_offset_us_) * 1000;
    answer.ts1 = ts.ts1;
    answer.target_system = f.sysid;
    answer.target_component = f.compid;
    send(answer);
    return;
  }
  mav::SetPositionTargetLocalNed sp;
  if (mav::decode_message(f, sp)) {
    if (sp.target_system != sysid_ && sp.target_system != 0) return;
    ++counters_.setpoints;
    hash_.add(sp);  // every frame: Rover's targets are body-frame
    position_target(sp, now);
    return;
  }
  mav::CommandLong cmd;
  if (mav::decode_message(f, cmd)) {
    if (cmd.target_system != sysid_ && cmd.target_system != 0) return;
    ++counters_.commands;
    ack(cmd.command, command(cmd, now), f);
  }
}

// Take-off, LAND and RTL move the position target; the land detector and the auto-disarm.
void SimArduPilot::fly_copter(port::Micros now, double dt) {
  if (climbing_) {
    sp_.position.z() = std::min(takeoff_alt_, sp_.position.z() + uav_.max_speed_up * dt);
    sp_.velocity = Vec3d(0.0, 0.0, sp_.position.z() < takeoff_alt_ ? uav_.max_speed_up : 0.0);
    if (est_p_.z() >= kTakeoffClearHeight && sp_.position.z() >= takeoff_alt_) climbing_ = false;
  }
  if (mode_ == kCopterRtl && !rtl_landing_) {
    if (sp_.position.z() < rtl_alt_) {
      sp_.position.z() = std::min(rtl_alt_, sp_.position.z() + uav_.max_speed_up * dt);
      sp_.velocity = Vec3d(0.0, 0.0, uav_.max_speed_up);
    } else {
      Vec3d to_home = home_ - sp_.position;
      to_home.z() = 0.0;
      const double d = to_home.norm();
      if (d <= kWpnavSpeed * dt) {
        sp_.position.head<2>() = home_.head<2>();
        sp_.velocity = Vec3d::Zero();
        rtl_landing_ = true;
      } else {
        sp_.velocity = to_home * (kWpnavSpeed / d);
        sp_.position += sp_.velocity * dt;
      }
    }
  }
  const bool descending = mode_ == kCopterLand || (mode_ == kCopterRtl && rtl_landing_);
  if (descending && !landed_) {
    const double v = est_p_.z() > kLandAltLow ? uav_.max_speed_down : kLandSpeed;
    sp_.position.z() = std::max(-0.2, est_p_.z() - v);  // a descent rate, into the ground
    sp_.velocity = Vec3d(0.0, 0.0, -v);
  }
  // Land detector: a descent asked for, no vertical speed, for LAND_DETECTOR_TRIGGER_SEC.
  if (!landed_ && descending && armed_ && est_p_.z() < kNearGround && std::abs(est_v_.z()) < kLandedSpeed) {
    if (touchdown_at_ == 0) touchdown_at_ = now;
    if (now - touchdown_at_ >= kLandDetectUs) {
      landed_ = true;
      armed_landed_since_ = now;
      hold_here();
      armed_ = false;  // LAND and RTL disarm on land_complete
    }
  } else {
    touchdown_at_ = 0;
  }
  // auto_disarm_check: armed and landed for DISARM_DELAY.
  if (armed_ && landed_ && now - armed_landed_since_ >= kDisarmDelayUs) {
    armed_ = false;
    ++counters_.auto_disarms;
  }
}

void SimArduPilot::drive_rover(port::Micros now) {
  if (rover_target_ && now - rover_target_at_ > kRoverTargetTimeoutUs) rover_target_ = false;
  car_cmd_ = CarCommand{};
  if (!armed_) {
    car_cmd_.max_decel = 0.5;  // neutral output: the car rolls to a stop
    return;
  }
  if (mode_ != kRoverGuided || !rover_target_) return;  // HOLD, MANUAL without sticks: stop
  const double turn_rate = rover_heading_mode_ ? std::clamp(kSteerAngleP * wrap_pi(rover_heading_ - est_yaw_),
                                                            -kTurnRateMax, kTurnRateMax)
                                               : rover_turn_rate_;
  car_cmd_.speed = rover_speed_;
  const double v = std::max(est_v_.head<2>().norm(), 0.3);  // the bicycle: steer = atan(r L / v)
  const double steer = std::atan(turn_rate * car_.wheelbase / v);
  car_cmd_.steer = rover_speed_ < 0.0 ? -steer : steer;
}

void SimArduPilot::poll(port::Micros now, const Vec3d& est_position, const Vec3d& est_velocity,
                        double est_yaw) {
  est_p_ = est_position;
  est_v_ = est_velocity;
  est_yaw_ = est_yaw;
  if (!have_home_) {
    home_ = est_position;
    have_home_ = true;
    hold_here();
  }
  std::uint8_t buf[512];
  for (;;) {
    const auto io = serial_.read(buf, sizeof buf);
    if (io.bytes == 0) break;
    parser_.push(buf, io.bytes, [&](const mav::Frame& f, mav::ParseResult r) {
      if (r == mav::ParseResult::Frame) handle(f, now);
    });
  }
  const double dt = now > last_poll_ ? static_cast<double>(now - last_poll_) * 1e-6 : 0.0;
  last_poll_ = now;
  if (frame_ == Frame::Copter) {
    fly_copter(now, dt);
  } else {
    drive_rover(now);
  }
  if (now >= next_hb_) {
    mav::Heartbeat hb;
    hb.type = frame_ == Frame::Copter ? kMavTypeQuadrotor : mav::kMavTypeGroundRover;
    hb.autopilot = mav::kMavAutopilotArdupilotmega;
    hb.base_mode =
        static_cast<std::uint8_t>(mav::kModeFlagCustomModeEnabled | (armed_ ? mav::kModeFlagSafetyArmed : 0));
    hb.custom_mode = mode_;
    hb.system_status = armed_ ? 4 : 3;  // ACTIVE : STANDBY
    send(hb);
    ++counters_.heartbeats_sent;
    next_hb_ = now + 1000000;
  }
  const std::int64_t stamp_us = static_cast<std::int64_t>(now) + clock_offset_us_;
  const auto boot_ms = static_cast<std::uint32_t>((stamp_us > 0 ? stamp_us : 0) / 1000);
  if (lp_interval_ != 0 && now >= next_lp_) {
    send(local_position_ned(est_position, est_velocity, boot_ms));
    ++counters_.positions_sent;
    next_lp_ = now + lp_interval_;
  }
  if (att_interval_ != 0 && now >= next_att_) {
    mav::Attitude att;
    att.time_boot_ms = boot_ms;
    att.yaw = static_cast<float>(wrap_pi(M_PI / 2 - est_yaw));
    send(att);
    next_att_ = now + att_interval_;
  }
}

}  // namespace cella::sim
