#include "cella/sim/sim_px4.hpp"

#include <algorithm>
#include <cmath>

#include "cella/drivers/mavlink_messages.hpp"

namespace cella::sim {
namespace mav = drivers::mavlink;

namespace {
constexpr port::Micros kOffboardLossUs = 1000000;      // COM_OF_LOSS_T
constexpr port::Micros kStreamFreshUs = 500000;        // a setpoint this recent lets OFFBOARD in
constexpr double kBrakeAccel = 3.0;                    // MPC_ACC_HOR, m/s^2
constexpr double kLandSpeed = 0.7;                     // MPC_LAND_SPEED, m/s
constexpr double kRtlSpeed = 2.0;                      // the return's horizontal speed, m/s
constexpr double kRtlReturnAlt = 60.0;                 // RTL_RETURN_ALT (PX4's default), m
constexpr double kAutoClimbSpeed = 1.0;                // MPC_Z_V_AUTO_UP, m/s
constexpr double kAutoDescentSpeed = 1.0;              // MPC_Z_V_AUTO_DN, m/s, down to 2 m
constexpr double kLandedHeight = 0.05;                 // m above the ground: touched down
constexpr port::Micros kDisarmAfterLandUs = 2000000;   // COM_DISARM_LAND, 2 s
constexpr port::Micros kSpoolupUs = 1000000;           // MPC_SPOOLUP_TIME, 1 s
constexpr port::Micros kDisarmPreflightUs = 10000000;  // COM_DISARM_PRFLT, 10 s
constexpr double kTakeoffMinAltitude = 0.2;            // _checkTakeoff: the setpoint this far above
constexpr double kTakeoffMinClimbSpeed = 0.3;          // _checkTakeoff: or this fast upwards, m/s
constexpr double kTakeoffClearHeight = 1.0;            // m up: the take-off has left the ground
constexpr std::uint8_t kMainModeAuto = 4;
constexpr std::uint8_t kSubModeRtl = 5, kSubModeLand = 6;  // PX4_CUSTOM_SUB_MODE_AUTO_*
// PX4's NED <-> cella's ENU, written here on its own (the driver has its own copy).
Vec3d ned_to_enu(double n, double e, double d) {
  return {e, n, -d};
}
}  // namespace

template <class M>
void SimPx4::send(const M& m) {
  write_mavlink(serial_, sysid_, 1, seq_, m);  // MAV_COMP_ID_AUTOPILOT1
}

void SimPx4::ack(std::uint16_t command, std::uint8_t result) {
  mav::CommandAck a;
  a.command = command;
  a.result = result;
  send(a);
  if (result == static_cast<std::uint8_t>(mav::MavResult::Accepted)) {
    ++counters_.acks_accepted;
  } else {
    ++counters_.acks_rejected;
  }
}

void SimPx4::set_mode(std::uint8_t main_mode, std::uint16_t command, port::Micros now,
                      const Vec3d& est_position, bool with_ack) {
  if (main_mode == kMainModeOffboard) {
    const bool streaming = have_setpoint_ && now - last_setpoint_us_ <= kStreamFreshUs;
    if (!streaming) {
      if (with_ack) ack(command, static_cast<std::uint8_t>(mav::MavResult::TemporarilyRejected));
      return;
    }
    offboard_ = true;
  } else {
    if (offboard_) begin_hold(est_position);
    offboard_ = false;
  }
  if (with_ack) ack(command, static_cast<std::uint8_t>(mav::MavResult::Accepted));
}

void SimPx4::handle(const mav::Frame& f, port::Micros now, const Vec3d& est_position) {
  if (mission.handle(f, [this](const auto& m) { send(m); })) return;
  mav::CommandLong cmd;
  mav::SetMode sm;
  mav::SetPositionTargetLocalNed sp;
  if (mav::decode_message(f, cmd)) {
    if (cmd.target_system != sysid_ && cmd.target_system != 0) return;
    ++counters_.commands;
    if (cmd.command == mav::kCmdDoSetMode) {
      set_mode(static_cast<std::uint8_t>(std::lround(cmd.param[1])), cmd.command, now, est_position, true);
    } else if (cmd.command == mav::kCmdComponentArmDisarm) {
      const bool arm = cmd.param[0] > 0.5f;
      if (arm && !armed_) armed_at_us_ = now;
      armed_ = arm;
      ack(cmd.command, static_cast<std::uint8_t>(mav::MavResult::Accepted));
    } else if (cmd.command == mav::kCmdNavLand || cmd.command == mav::kCmdNavReturnToLaunch) {
      // AUTO.LAND where it is / AUTO.RTL: leave OFFBOARD, brake, then fly the auto mode.
      if (offboard_ || !have_hold_) begin_hold(est_position);
      offboard_ = false;
      auto_mode_ = cmd.command == mav::kCmdNavLand ? AutoMode::Land : AutoMode::Return;
      rtl_alt_ = std::max(kRtlReturnAlt, est_position.z());
      ack(cmd.command, static_cast<std::uint8_t>(mav::MavResult::Accepted));
    } else {
      ack(cmd.command, static_cast<std::uint8_t>(mav::MavResult::Unsupported));
    }
  } else if (mav::decode_message(f, sm)) {
    if (sm.target_system != sysid_) return;
    set_mode(static_cast<std::uint8_t>((sm.custom_mode >> 16) & 0xFFu), 0, now, est_position, false);
  } else if (mav::decode_message(f, sp)) {
    if (sp.coordinate_frame != mav::kFrameLocalNed) return;
    ++counters_.setpoints;
    hash_.add(sp);
    const bool use_pos = (sp.type_mask & 0x7u) == 0;
    const bool use_vel = (sp.type_mask & 0x38u) == 0;
    const bool use_acc = (sp.type_mask & 0x1C0u) == 0 && (sp.type_mask & 0x200u) == 0;  // not as force
    const bool use_yaw = (sp.type_mask & 0x400u) == 0;
    if (use_pos) offboard_sp_.position = ned_to_enu(sp.x, sp.y, sp.z);
    offboard_sp_.velocity = use_vel ? ned_to_enu(sp.vx, sp.vy, sp.vz) : Vec3d::Zero();
    offboard_sp_.acceleration = use_acc ? ned_to_enu(sp.afx, sp.afy, sp.afz) : Vec3d::Zero();
    if (use_yaw) offboard_sp_.yaw = M_PI / 2 - static_cast<double>(sp.yaw);
    have_setpoint_ = use_pos;
    last_setpoint_us_ = now;
  }
}

// The hold starts as a brake from where the vehicle is, at the velocity it has.
void SimPx4::begin_hold(const Vec3d& est_position) {
  hold_sp_ = UavSetpoint{};
  hold_sp_.position = est_position;
  hold_sp_.velocity = est_velocity_;
  have_hold_ = true;
  braking_ = true;
}

// Moves the braking hold setpoint on to `now`: constant deceleration to a stop, then still.
void SimPx4::brake(port::Micros now) {
  const double dt = static_cast<double>(now - last_poll_us_) * 1e-6;
  const double v = hold_sp_.velocity.norm();
  if (v <= kBrakeAccel * dt) {
    hold_sp_.position += hold_sp_.velocity * (0.5 * dt);
    hold_sp_.velocity = Vec3d::Zero();
    hold_sp_.acceleration = Vec3d::Zero();
    braking_ = false;
    return;
  }
  hold_sp_.acceleration = hold_sp_.velocity * (-kBrakeAccel / v);
  hold_sp_.position += hold_sp_.velocity * dt + hold_sp_.acceleration * (0.5 * dt * dt);
  hold_sp_.velocity += hold_sp_.acceleration * dt;
}

// AUTO.RTL then AUTO.LAND: once braked, climb to RTL_RETURN_ALT (or stay higher), fly home
// there, then descend (MPC_Z_V_AUTO_DN, MPC_LAND_SPEED for the last 2 m); disarm
// COM_DISARM_LAND after touch-down on the ground (the world's z = 0).
void SimPx4::fly_auto(port::Micros now, const Vec3d& est_position) {
  if (braking_ || now <= last_poll_us_) return;
  const double dt = static_cast<double>(now - last_poll_us_) * 1e-6;
  hold_sp_.acceleration = Vec3d::Zero();
  if (auto_mode_ == AutoMode::Return && hold_sp_.position.z() < rtl_alt_) {
    hold_sp_.position.z() = std::min(rtl_alt_, hold_sp_.position.z() + kAutoClimbSpeed * dt);
    hold_sp_.velocity = Vec3d(0.0, 0.0, kAutoClimbSpeed);
    return;
  }
  if (auto_mode_ == AutoMode::Return) {
    Vec3d to_home = home_ - hold_sp_.position;
    to_home.z() = 0.0;
    const double d = to_home.norm();
    if (d <= kRtlSpeed * dt) {
      hold_sp_.position.head<2>() = home_.head<2>();
      hold_sp_.velocity = Vec3d::Zero();
      auto_mode_ = AutoMode::Land;
    } else {
      hold_sp_.velocity = to_home * (kRtlSpeed / d);
      hold_sp_.position += hold_sp_.velocity * dt;
    }
    return;
  }
  if (hold_sp_.position.z() > 0.0) {
    const double v = hold_sp_.position.z() > 2.0 ? kAutoDescentSpeed : kLandSpeed;
    hold_sp_.position.z() = std::max(0.0, hold_sp_.position.z() - v * dt);
    hold_sp_.velocity = Vec3d(0.0, 0.0, -v);
  } else {
    hold_sp_.velocity = Vec3d::Zero();
  }
  if (armed_ && est_position.z() <= kLandedHeight) {
    if (landed_since_us_ == 0) landed_since_us_ = now;
    if (now - landed_since_us_ >= kDisarmAfterLandUs) {
      armed_ = false;
      landed_ = true;
    }
  } else {
    landed_since_us_ = 0;
  }
}

// Landed: the land detector holds the vehicle down until an armed OFFBOARD setpoint asks for a
// climb (and the motors have spun up); it disarms itself when nothing asks in time.
void SimPx4::run_ground(port::Micros now, const Vec3d& est_position) {
  if (climbing_ && est_position.z() >= kTakeoffClearHeight) climbing_ = false;
  if (!landed_) return;
  hold_sp_ = UavSetpoint{};
  hold_sp_.position = est_position;
  braking_ = false;
  if (!armed_) return;
  const bool wants_climb = offboard_ && have_setpoint_ &&
                           (offboard_sp_.position.z() > est_position.z() + kTakeoffMinAltitude ||
                            offboard_sp_.velocity.z() > kTakeoffMinClimbSpeed);
  if (wants_climb && now - armed_at_us_ >= kSpoolupUs) {
    landed_ = false;
    climbing_ = true;
    landed_since_us_ = 0;
  } else if (now - armed_at_us_ >= kDisarmPreflightUs) {
    armed_ = false;
  }
}

void SimPx4::poll(port::Micros now, const Vec3d& est_position, const Vec3d& est_velocity, double est_yaw) {
  est_velocity_ = est_velocity;
  if (!have_hold_) {
    hold_sp_.position = est_position;
    home_ = est_position;
    have_hold_ = true;
  }
  if (braking_ && now > last_poll_us_) brake(now);
  if (auto_mode_ != AutoMode::None) fly_auto(now, est_position);
  last_poll_us_ = now;
  std::uint8_t buf[512];
  for (;;) {
    const auto io = serial_.read(buf, sizeof buf);
    if (io.bytes == 0) break;
    parser_.push(buf, io.bytes, [&](const mav::Frame& f, mav::ParseResult r) {
      if (r == mav::ParseResult::Frame) handle(f, now, est_position);
    });
  }
  if (offboard_ && now - last_setpoint_us_ > kOffboardLossUs) {  // failsafe: hold where it is
    offboard_ = false;
    ++counters_.offboard_losses;
    begin_hold(est_position);
  }
  run_ground(now, est_position);
  if (now >= next_heartbeat_us_) {
    mav::Heartbeat hb;
    hb.type = 2;        // MAV_TYPE_QUADROTOR
    hb.autopilot = 12;  // MAV_AUTOPILOT_PX4
    hb.base_mode =
        static_cast<std::uint8_t>(mav::kModeFlagCustomModeEnabled | (armed_ ? mav::kModeFlagSafetyArmed : 0));
    hb.custom_mode =
        auto_mode_ != AutoMode::None
            ? (static_cast<std::uint32_t>(kMainModeAuto) << 16) |
                  (static_cast<std::uint32_t>(auto_mode_ == AutoMode::Land ? kSubModeLand : kSubModeRtl)
                   << 24)
            : static_cast<std::uint32_t>(offboard_ ? kMainModeOffboard : kMainModePosctl) << 16;
    hb.system_status = armed_ ? 4 : 3;  // ACTIVE : STANDBY
    send(hb);
    ++counters_.heartbeats_sent;
    next_heartbeat_us_ = now + 1000000;
  }
  if (now >= next_position_us_) {
    const std::int64_t stamp_us = static_cast<std::int64_t>(now) + clock_offset_us_;
    const mav::LocalPositionNed lp = local_position_ned(
        est_position, est_velocity, static_cast<std::uint32_t>((stamp_us > 0 ? stamp_us : 0) / 1000));
    send(lp);
    mav::Attitude att;  // PX4 streams it with the position (yaw only: the model is level enough)
    att.time_boot_ms = lp.time_boot_ms;
    att.yaw = static_cast<float>(M_PI / 2 - est_yaw);
    send(att);
    ++counters_.positions_sent;
    next_position_us_ = now + 33333;
  }
}

UavSetpoint SimPx4::setpoint() const {
  return offboard_ && armed_ && !landed_ ? offboard_sp_ : hold_sp_;
}

}  // namespace cella::sim
