// A simulated ArduPilot flight controller on a serial byte stream, speaking MAVLink 2: ArduCopter
// for a multicopter, ArduRover for a car. Its behaviour is ArduPilot's own, written apart from
// the firmware's OffboardLink so the two check each other:
//   - HEARTBEAT at 1 Hz: MAV_AUTOPILOT_ARDUPILOTMEGA, MAV_TYPE_QUADROTOR / GROUND_ROVER, the
//     mode number in custom_mode (Copter STABILIZE 0, GUIDED 4, RTL 6, LAND 9; Rover MANUAL 0,
//     HOLD 4, RTL 11, GUIDED 15), MAV_MODE_FLAG_SAFETY_ARMED when armed;
//   - streams nothing until MAV_CMD_SET_MESSAGE_INTERVAL asks (LOCAL_POSITION_NED, ATTITUDE;
//     any other message is answered FAILED, as GCS_MAVLINK::set_message_interval does for one
//     it cannot stream); interval -1 stops a stream;
//   - TIMESYNC requests answered on its boot clock;
//   - MAV_CMD_DO_SET_MODE (custom mode in param2); MAV_CMD_COMPONENT_ARM_DISARM: arming in a
//     mode that allows it (not RTL or LAND), a Copter disarms only when landed;
//   - Copter: on the ground it is landed (land_complete): GUIDED position targets move nothing;
//     MAV_CMD_NAV_TAKEOFF is accepted only in GUIDED, armed, landed and above where it is
//     (Mode::do_user_takeoff), and climbs to param7 (m above home) at WPNAV_SPEED_UP (the
//     vehicle's uav.max_speed_up; WPNAV_SPEED_DN its max_speed_down); a
//     position target during the climb ends it (ModeGuided::set_destination leaves the TakeOff
//     sub-mode for WP); armed and landed for DISARM_DELAY (10 s) it disarms itself;
//     MAV_CMD_NAV_LAND (LAND mode: LAND_SPEED 0.5 m/s below LAND_ALT_LOW 10 m) and
//     MAV_CMD_NAV_RETURN_TO_LAUNCH (RTL: climbs to RTL_ALT 15 m, returns, lands); the land
//     detector (land_detector.cpp: descending asked for, yet no vertical speed) reports
//     land_complete after LAND_DETECTOR_TRIGGER_SEC (1 s), and LAND disarms then;
//   - Rover: GUIDED SET_POSITION_TARGET_LOCAL_NED read as handle_set_position_target_local_ned
//     does (heading and speed, turn rate and speed; MAV_FRAME_BODY_NED relative to the
//     vehicle's heading); the heading is steered with ATC_STR_ANG_P (2 /s) into a turn rate,
//     the turn rate into the front wheel angle of the bicycle; no target for 3 s stops it
//     (ModeGuided::update); disarmed the motor output is neutral and the car rolls to a stop.
// Sources followed: ArduPilot ArduCopter/GCS_Mavlink.cpp (MAV_CMD_NAV_TAKEOFF,
// handle_message_set_position_target_local_ned), ArduCopter/mode_guided.cpp,
// ArduCopter/takeoff.cpp (Mode::do_user_takeoff), ArduCopter/mode_land.cpp,
// ArduCopter/motors.cpp (auto_disarm_check), Rover/GCS_Mavlink.cpp, Rover/mode_guided.cpp,
// libraries/GCS_MAVLink/GCS_Common.cpp (set_message_interval, handle_timesync). Host only.
#pragma once

#include <cstdint>

#include "cella/drivers/mavlink.hpp"
#include "cella/drivers/setpoint_hash.hpp"
#include "cella/port/clock.hpp"
#include "cella/port/serial_stream.hpp"
#include "cella/sim/sim_autopilot.hpp"
#include "cella/sim/vehicles.hpp"

namespace cella::sim {

struct SimArduPilotCounters {
  std::uint32_t setpoints = 0, setpoints_ignored_landed = 0, commands = 0, acks_accepted = 0,
                acks_refused = 0;
  std::uint32_t takeoffs = 0, takeoff_aborts = 0, auto_disarms = 0, heartbeats_sent = 0, positions_sent = 0;
};

class SimArduPilot final : public SimAutopilot {
 public:
  enum class Frame : std::uint8_t { Copter, Rover };
  // Mode numbers (ArduCopter/mode.h Mode::Number, Rover/mode.h Mode::Number).
  static constexpr std::uint32_t kCopterStabilize = 0, kCopterGuided = 4, kCopterRtl = 6, kCopterLand = 9;
  static constexpr std::uint32_t kRoverManual = 0, kRoverHold = 4, kRoverRtl = 11, kRoverGuided = 15;

  /// `uav`: a copter's climb and descent speeds; `car`: a rover's wheelbase.
  SimArduPilot(port::SerialStream& serial, Frame frame, const UavConfig& uav = UavConfig{},
               const CarConfig& car = CarConfig{}, std::uint8_t sysid = 1)
      : serial_(serial), frame_(frame), uav_(uav), car_(car), sysid_(sysid) {}

  /// A copter standing on the ground, disarmed (land_complete).
  void start_landed() { landed_ = true; }
  void poll(port::Micros now, const Vec3d& est_position, const Vec3d& est_velocity, double est_yaw) override;
  [[nodiscard]] UavSetpoint setpoint() const override { return sp_; }
  [[nodiscard]] CarCommand car_command() const override { return car_cmd_; }
  [[nodiscard]] bool armed() const override { return armed_; }
  [[nodiscard]] bool motors_driving() const override { return frame_ == Frame::Rover || !landed_; }
  [[nodiscard]] bool ground_expected() const override {
    return landed_ || climbing_ || mode_ == kCopterLand || (mode_ == kCopterRtl && rtl_landing_);
  }
  void set_clock_offset_us(std::int64_t offset_us) override { clock_offset_us_ = offset_us; }
  [[nodiscard]] const drivers::SetpointHash& setpoint_hash() const override { return hash_; }
  [[nodiscard]] std::uint32_t setpoints_received() const override { return counters_.setpoints; }
  [[nodiscard]] std::uint32_t mode() const { return mode_; }
  [[nodiscard]] bool landed() const { return landed_; }
  [[nodiscard]] const SimArduPilotCounters& counters() const { return counters_; }

 private:
  template <class M>
  void send(const M& m);
  void ack(std::uint16_t command, std::uint8_t result, const drivers::mavlink::Frame& to);
  void handle(const drivers::mavlink::Frame& f, port::Micros now);
  std::uint8_t command(const drivers::mavlink::CommandLong& c, port::Micros now);
  bool set_mode(std::uint32_t mode);
  void position_target(const drivers::mavlink::SetPositionTargetLocalNed& sp, port::Micros now);
  void fly_copter(port::Micros now, double dt);
  void drive_rover(port::Micros now);
  void hold_here();

  port::SerialStream& serial_;
  Frame frame_;
  UavConfig uav_;
  CarConfig car_;
  std::uint8_t sysid_;
  std::uint8_t seq_ = 0;
  drivers::mavlink::Parser parser_;
  std::uint32_t mode_ = 0;
  bool armed_ = false, landed_ = false, climbing_ = false, rtl_landing_ = false;
  port::Micros armed_landed_since_ = 0, touchdown_at_ = 0, last_poll_ = 0;
  double takeoff_alt_ = 0.0, rtl_alt_ = 0.0;
  Vec3d home_ = Vec3d::Zero(), est_p_ = Vec3d::Zero(), est_v_ = Vec3d::Zero();
  double est_yaw_ = 0.0;
  bool have_home_ = false;
  UavSetpoint sp_;
  // Rover GUIDED: the desired heading (rad, ENU) and speed, or turn rate and speed.
  bool rover_target_ = false, rover_heading_mode_ = true;
  double rover_heading_ = 0.0, rover_turn_rate_ = 0.0, rover_speed_ = 0.0;
  port::Micros rover_target_at_ = 0;
  CarCommand car_cmd_;
  port::Micros lp_interval_ = 0, att_interval_ = 0;  ///< 0: not streamed
  port::Micros next_hb_ = 0, next_lp_ = 0, next_att_ = 0;
  std::int64_t clock_offset_us_ = 0;
  drivers::SetpointHash hash_;
  SimArduPilotCounters counters_;
};

}  // namespace cella::sim
