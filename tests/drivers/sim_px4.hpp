// A PX4-like autopilot for the link tests and the capture samples, speaking our own MAVLink
// encoder and parser (vector-tested separately). It accepts OFFBOARD only after it has seen
// more than a second of setpoints at > 2 Hz, denies the first arm, and can go silent.
#pragma once

#include <vector>

#include "cella/drivers/mavlink_messages.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "cella/port/serial_stream.hpp"

namespace cella::test {

namespace mav = cella::drivers::mavlink;
using cella::drivers::AutopilotProfile;
using cella::port::Micros;

class SimPx4 {
 public:
  SimPx4(cella::port::SerialStream& s, AutopilotProfile profile) : serial_(s), profile_(profile) {}

  void step(Micros now) {
    std::uint8_t in[4096];
    const auto io = serial_.read(in, sizeof in);
    parser_.push(in, io.bytes, [&](const mav::Frame& f, mav::ParseResult r) {
      if (r == mav::ParseResult::Frame) handle(f, now);
    });
    if (silent_after != 0 && now >= silent_after) return;  // the link drops
    if (now >= next_hb_) {
      mav::Heartbeat hb;
      hb.type = vehicle_type;
      hb.autopilot = profile_ == AutopilotProfile::Px4 ? 12 : 3;
      hb.base_mode = static_cast<std::uint8_t>(mav::kModeFlagCustomModeEnabled |
                                               (armed ? mav::kModeFlagSafetyArmed : 0));
      hb.custom_mode = custom_mode;
      hb.system_status = 4;
      send(hb);
      ++heartbeats_sent;
      next_hb_ = now + 1000000;
    }
    if (now >= next_pos_ && send_odometry) {
      mav::Odometry od;  // facing east (yaw +90 deg in NED), 1 m/s forward in the body frame
      od.time_usec = now, od.frame_id = 1, od.child_frame_id = 12;
      od.x = 2.0f, od.y = 1.0f, od.z = -3.0f;
      od.q[0] = 0.70710678f, od.q[1] = 0.0f, od.q[2] = 0.0f, od.q[3] = 0.70710678f;
      od.vx = 1.0f;
      send(od);
      next_pos_ = now + 100000;
    }
    if (now >= next_pos_) {
      mav::LocalPositionNed lp;
      lp.time_boot_ms = static_cast<std::uint32_t>(now / 1000);
      lp.x = 2.0f, lp.y = 1.0f, lp.z = -3.0f;  // NED: 2 m north, 1 m east, 3 m up
      lp.vx = 0.5f, lp.vy = 0.0f, lp.vz = -0.25f;
      send(lp);
      next_pos_ = now + 100000;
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

  void handle(const mav::Frame& f, Micros now) {
    mav::Heartbeat hb;
    if (mav::decode_message(f, hb)) {
      ++gcs_heartbeats;
      heartbeat_times.push_back(now);
      return;
    }
    mav::SetPositionTargetLocalNed sp;
    if (mav::decode_message(f, sp)) {
      if (sp.target_system != 1 || sp.target_component != 1) return;  // PX4 drops misaddressed targets
      if (now - last_setpoint_ > 500000) stream_since_ = now;  // below 2 Hz: the proof of life restarts
      last_setpoint_ = now;
      if (expect_target && (sp.x != want.x || sp.y != want.y || sp.z != want.z)) ++bad_setpoints;
      last_sp = sp;
      setpoint_times.push_back(now);
      return;
    }
    mav::Timesync ts;
    if (mav::decode_message(f, ts)) {
      ++timesyncs;
      return;
    }
    mav::CommandLong cmd;
    if (!mav::decode_message(f, cmd)) {
      other.push_back(f.msgid);
      return;
    }
    if (cmd.command == mav::kCmdSetMessageInterval) {
      stream_requests.push_back(cmd);  // accepted; the sim streams its pose anyway
      mav::CommandAck ack;
      ack.command = cmd.command;
      ack.target_system = f.sysid;
      ack.target_component = f.compid;
      if (!ignore_commands && (silent_after == 0 || now < silent_after)) send(ack);
      return;
    }
    {
      commands.push_back(cmd);
      if (ignore_commands) return;
      mav::CommandAck ack;
      ack.command = cmd.command;
      ack.target_system = f.sysid;
      ack.target_component = f.compid;
      const bool streamed =
          last_setpoint_ != 0 && now - last_setpoint_ < 500000 && now - stream_since_ > 1000000;
      if (cmd.command == mav::kCmdDoSetMode) {
        const auto main_mode = static_cast<std::uint32_t>(cmd.param[1]);
        if (streamed && cmd.param[0] == 1.0f) {
          ack.result = 0;
          custom_mode = profile_ == AutopilotProfile::Px4 ? main_mode << 16 : main_mode;
        } else {
          ack.result = static_cast<std::uint8_t>(mav::MavResult::Denied);
          ++mode_denials;
        }
      } else if (cmd.command == mav::kCmdComponentArmDisarm) {
        if (arm_requests++ == 0) {
          ack.result = static_cast<std::uint8_t>(mav::MavResult::Denied);  // the first arm is denied
        } else {
          ack.result = 0;
          armed = cmd.param[0] == 1.0f;
        }
      }
      if (silent_after == 0 || now < silent_after) send(ack);
    }
  }

  std::uint8_t vehicle_type = 2;  // MAV_TYPE_QUADROTOR; 10 ground rover
  Micros silent_after = 0;
  std::vector<std::uint32_t> other;        // ids of every other message received
  bool send_odometry = false;              // ODOMETRY instead of LOCAL_POSITION_NED
  bool ignore_commands = false;            // heartbeats go on, commands are never answered
  std::uint32_t custom_mode = 0x00030000;  // POSCTL
  bool armed = false;
  bool expect_target = false;  // count setpoints that differ from `want` in bad_setpoints
  mav::SetPositionTargetLocalNed want;
  int bad_setpoints = 0;
  int arm_requests = 0, mode_denials = 0, gcs_heartbeats = 0, heartbeats_sent = 0;
  std::vector<Micros> setpoint_times, heartbeat_times;
  std::vector<mav::CommandLong> commands;         // mode and arm requests
  std::vector<mav::CommandLong> stream_requests;  // SET_MESSAGE_INTERVAL
  int timesyncs = 0;
  mav::SetPositionTargetLocalNed last_sp;

 private:
  cella::port::SerialStream& serial_;
  AutopilotProfile profile_;
  mav::Parser parser_;
  std::uint8_t seq_ = 0;
  Micros next_hb_ = 0, next_pos_ = 0, last_setpoint_ = 0, stream_since_ = 0;
};

}  // namespace cella::test
