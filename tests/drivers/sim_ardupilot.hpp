// An ArduPilot-like autopilot for the link tests, written from ArduPilot's GCS_MAVLink
// behaviour: it streams nothing until SET_MESSAGE_INTERVAL asks (and answers ACCEPTED, or
// FAILED for a message it cannot stream, as GCS_MAVLINK::set_message_interval does), refuses
// the first arm with a STATUSTEXT and a FAILED ack, answers and sends TIMESYNC on its own
// boot clock, and for a rover reads SET_POSITION_TARGET_LOCAL_NED the way Rover's
// handle_set_position_target_local_ned does (type_mask bits 0|1 position, 3|4 velocity,
// 6|7 acceleration, 10 yaw, 11 yaw rate; speed direction from the sign of vx).
#pragma once

#include <cmath>
#include <cstring>
#include <vector>

#include "cella/drivers/mavlink_messages.hpp"
#include "cella/port/clock.hpp"
#include "cella/port/serial_stream.hpp"

namespace cella::test {

namespace mav = cella::drivers::mavlink;
using cella::port::Micros;

class SimArduPilot {
 public:
  /// What Rover's GUIDED mode was last told (Mode::Guided's set_desired_* calls).
  struct RoverTarget {
    enum class Kind { None, Location, HeadingAndSpeed, TurnRateAndSpeed } kind = Kind::None;
    float heading_cd = 0;  ///< centidegrees, NED (clockwise from north)
    float turn_rate_cds = 0;
    float speed = 0;  ///< m/s, negative reversing
  };

  SimArduPilot(cella::port::SerialStream& s, bool rover) : serial_(s), rover_(rover) {}

  /// The autopilot's boot clock: it started `boot_lead_us` before the link's clock.
  std::int64_t ap_us(Micros now) const { return static_cast<std::int64_t>(now) + boot_lead_us; }

  void step(Micros now) {
    std::uint8_t in[4096];
    const auto io = serial_.read(in, sizeof in);
    parser_.push(in, io.bytes, [&](const mav::Frame& f, mav::ParseResult r) {
      if (r == mav::ParseResult::Frame) handle(f, now);
    });
    if (now >= next_hb_) {
      mav::Heartbeat hb;
      hb.type = rover_ ? 10 : 2;  // MAV_TYPE_GROUND_ROVER / QUADROTOR
      hb.autopilot = 3;           // MAV_AUTOPILOT_ARDUPILOTMEGA
      hb.base_mode = static_cast<std::uint8_t>(mav::kModeFlagCustomModeEnabled |
                                               (armed ? mav::kModeFlagSafetyArmed : 0));
      hb.custom_mode = custom_mode;
      hb.system_status = 4;
      send(hb);
      next_hb_ = now + 1000000;
    }
    if (lp_interval_us != 0 && now >= next_lp_) {
      mav::LocalPositionNed lp;
      // The sample is pose_lag_us older than the frame (the EKF's delay, a slow link).
      lp.time_boot_ms = static_cast<std::uint32_t>((ap_us(now) - pose_lag_us) / 1000);
      lp.x = 2.0f, lp.y = 1.0f, lp.z = -0.5f;
      lp.vx = vx;
      send(lp);
      ++positions_sent;
      next_lp_ = now + lp_interval_us;
    }
    if (att_interval_us != 0 && now >= next_att_) {
      mav::Attitude a;
      a.time_boot_ms = static_cast<std::uint32_t>(ap_us(now) / 1000);
      a.roll = roll, a.pitch = pitch, a.yaw = yaw_ned;
      send(a);
      ++attitudes_sent;
      next_att_ = now + att_interval_us;
    }
    if (timesync_period_us != 0 && now >= next_ts_) {
      mav::Timesync t;  // a request: tc1 = 0, ts1 = our time (ns)
      t.ts1 = ap_us(now) * 1000;
      sent_ts1.push_back(t.ts1);
      send(t);
      next_ts_ = now + timesync_period_us;
    }
  }

  template <class M>
  void send(const M& m) {
    mav::FrameHeader h;
    h.sysid = 1, h.compid = 1, h.seq = seq_++;
    std::uint8_t buf[mav::kMaxFrameLen];
    const std::size_t n = mav::encode_message(h, m, buf, sizeof buf);
    serial_.write(buf, n);
  }

  void statustext(std::uint8_t severity, const char* text) {
    mav::Statustext st;
    st.severity = severity;
    std::strncpy(st.text, text, sizeof st.text);  // 50 characters fill it with no NUL
    send(st);
  }

  void handle(const mav::Frame& f, Micros now) {
    mav::Timesync ts;
    if (mav::decode_message(f, ts)) {
      if (ts.tc1 == 0) {  // GCS_MAVLINK::handle_timesync: answer with our time, echo ts1
        mav::Timesync answer;
        answer.tc1 = ap_us(now) * 1000;
        answer.ts1 = ts.ts1;
        answer.target_system = f.sysid;
        answer.target_component = f.compid;
        send(answer);
        ++timesync_requests_answered;
      } else {
        answers.push_back(ts);
      }
      return;
    }
    mav::SetPositionTargetLocalNed sp;
    if (mav::decode_message(f, sp)) {
      ++setpoints;
      last_sp = sp;
      if (rover_ && custom_mode == 15) rover_target = rover_handle(sp);
      return;
    }
    mav::CommandLong cmd;
    if (!mav::decode_message(f, cmd)) return;
    commands.push_back(cmd);
    mav::CommandAck ack;
    ack.command = cmd.command;
    ack.target_system = f.sysid;
    ack.target_component = f.compid;
    ack.result = static_cast<std::uint8_t>(mav::MavResult::Unsupported);
    if (cmd.command == mav::kCmdSetMessageInterval) {
      const auto id = static_cast<std::uint32_t>(cmd.param[0]);
      const auto interval = static_cast<Micros>(cmd.param[1]);
      if (ignore_interval_requests) return;
      if (id == refuse_message) {
        ack.result = static_cast<std::uint8_t>(mav::MavResult::Failed);
      } else if (id == mav::LocalPositionNed::kId) {
        lp_interval_us = interval;
        ack.result = 0;
      } else if (id == mav::Attitude::kId) {
        att_interval_us = interval;
        ack.result = 0;
      }
    } else if (cmd.command == mav::kCmdDoSetMode) {
      custom_mode = static_cast<std::uint32_t>(cmd.param[1]);
      ack.result = 0;
    } else if (cmd.command == mav::kCmdComponentArmDisarm) {
      if (arm_requests++ == 0) {
        statustext(2, "PreArm: Need Position Estimate");  // MAV_SEVERITY_CRITICAL
        ack.result = static_cast<std::uint8_t>(mav::MavResult::Failed);
      } else {
        armed = cmd.param[0] == 1.0f;
        ack.result = 0;
      }
    }
    send(ack);
  }

  /// Rover/GCS_Mavlink.cpp, GCS_MAVLINK_Rover::handle_set_position_target_local_ned, for the
  /// frames and branches the link can send; the vehicle's heading is yaw_ned.
  RoverTarget rover_handle(const mav::SetPositionTargetLocalNed& p) const {
    const bool pos_ignore = (p.type_mask & 0x0003) != 0;
    const bool vel_ignore = (p.type_mask & 0x0018) != 0;
    const bool acc_ignore = (p.type_mask & 0x00C0) != 0;
    const bool yaw_ignore = (p.type_mask & 0x0400) != 0;
    const bool yaw_rate_ignore = (p.type_mask & 0x0800) != 0;
    const bool body = p.coordinate_frame == 8 || p.coordinate_frame == 9;
    const float ahrs_yaw_cd = yaw_ned * 5729.578f;
    const auto wrap_180_cd = [](float cd) {
      while (cd > 18000.0f) cd -= 36000.0f;
      while (cd <= -18000.0f) cd += 36000.0f;
      return cd;
    };
    float target_speed = 0, target_yaw_cd = 0;
    if (!vel_ignore) {
      target_speed = std::sqrt(p.vx * p.vx + p.vy * p.vy);
      target_yaw_cd = std::atan2(p.vy, p.vx) * 5729.578f;
      if (body) target_yaw_cd = wrap_180_cd(target_yaw_cd + ahrs_yaw_cd);
    }
    if (!yaw_ignore) {
      target_yaw_cd = p.yaw * 5729.578f;
      if (body) target_yaw_cd = wrap_180_cd(target_yaw_cd + ahrs_yaw_cd);
    }
    const float turn_rate_cds = yaw_rate_ignore ? 0.0f : p.yaw_rate * 5729.578f;
    float speed_dir = 1.0f;
    if (!vel_ignore && (!yaw_ignore || !yaw_rate_ignore) && p.vx < 0.0f) speed_dir = -1.0f;
    RoverTarget t;
    if (!pos_ignore) {
      t.kind = RoverTarget::Kind::Location;
    } else if (!vel_ignore && acc_ignore && yaw_ignore && yaw_rate_ignore) {
      t.kind = RoverTarget::Kind::HeadingAndSpeed, t.heading_cd = target_yaw_cd,
      t.speed = speed_dir * target_speed;
    } else if (!vel_ignore && acc_ignore && yaw_ignore && !yaw_rate_ignore) {
      t.kind = RoverTarget::Kind::TurnRateAndSpeed, t.turn_rate_cds = turn_rate_cds;
      t.speed = speed_dir * target_speed;
    } else if (!vel_ignore && acc_ignore && !yaw_ignore && yaw_rate_ignore) {
      t.kind = RoverTarget::Kind::HeadingAndSpeed, t.heading_cd = target_yaw_cd,
      t.speed = speed_dir * target_speed;
    } else if (vel_ignore && acc_ignore && !yaw_ignore && yaw_rate_ignore) {
      t.kind = RoverTarget::Kind::HeadingAndSpeed, t.heading_cd = target_yaw_cd, t.speed = 0;
    } else if (vel_ignore && acc_ignore && yaw_ignore && !yaw_rate_ignore) {
      t.kind = RoverTarget::Kind::TurnRateAndSpeed, t.turn_rate_cds = turn_rate_cds, t.speed = 0;
    }
    return t;
  }

  std::int64_t boot_lead_us = 7000000;
  Micros pose_lag_us = 0;
  Micros timesync_period_us = 500000;
  std::uint32_t refuse_message = 0xFFFFFFFFu;  ///< answered FAILED
  bool ignore_interval_requests = false;
  float roll = 0, pitch = 0, yaw_ned = 0;
  float vx = 0.5f;                ///< m/s north in LOCAL_POSITION_NED
  std::uint32_t custom_mode = 0;  // MANUAL / STABILIZE
  bool armed = false;
  int arm_requests = 0, setpoints = 0, positions_sent = 0, attitudes_sent = 0;
  int timesync_requests_answered = 0;
  Micros lp_interval_us = 0, att_interval_us = 0;  ///< 0: not streamed
  std::vector<mav::CommandLong> commands;
  std::vector<mav::Timesync> answers;
  std::vector<std::int64_t> sent_ts1;
  mav::SetPositionTargetLocalNed last_sp;
  RoverTarget rover_target;

 private:
  cella::port::SerialStream& serial_;
  bool rover_;
  mav::Parser parser_;
  std::uint8_t seq_ = 0;
  Micros next_hb_ = 0, next_lp_ = 0, next_att_ = 0, next_ts_ = 0;
};

}  // namespace cella::test
