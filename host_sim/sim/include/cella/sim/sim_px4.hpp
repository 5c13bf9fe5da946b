// A simulated PX4 flight controller on a serial byte stream, speaking MAVLink 2 (framing from
// cella_drivers' encoder and parser; the behaviour below is PX4's own, written independently of
// the firmware's OffboardLink so the two check each other):
//   - HEARTBEAT at 1 Hz: MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_PX4, custom main mode POSCTL (3) or
//     OFFBOARD (6) in custom_mode bits 16..23, MAV_MODE_FLAG_SAFETY_ARMED when armed;
//   - LOCAL_POSITION_NED and ATTITUDE (its yaw) at 30 Hz from the vehicle's estimate (NED);
//   - COMMAND_LONG DO_SET_MODE / SET_MODE: OFFBOARD is refused (TEMPORARILY_REJECTED) unless
//     setpoints are streaming (one within the last 0.5 s); COMPONENT_ARM_DISARM arms/disarms;
//   - SET_POSITION_TARGET_LOCAL_NED (LOCAL_NED): position, velocity, acceleration (as feed-forward
//     to the velocity controller's output; not as force) and yaw as the type_mask says;
//   - offboard loss (COM_OF_LOSS_T = 1 s without a setpoint): leaves OFFBOARD and holds position;
//   - NAV_LAND / NAV_RETURN_TO_LAUNCH: AUTO.LAND where it is / AUTO.RTL (home is where it was
//     first polled; it climbs to RTL_RETURN_ALT, 60 m, first, returns there, then lands),
//     descending at MPC_Z_V_AUTO_DN (1 m/s) and MPC_LAND_SPEED (0.7 m/s) for the last 2 m to
//     the ground (z = 0), disarming COM_DISARM_LAND (2 s) after touch-down;
//   - the mission service (sim_mission.hpp): the uploaded mission, GPS_GLOBAL_ORIGIN, HOME_POSITION;
//   - leaving OFFBOARD (mode change or loss) the vehicle brakes to a stop and holds there, as
//     PX4's Position mode does ("actively brake and hold"): the hold setpoint decelerates at
//     MPC_ACC_HOR (3 m/s^2, its default) from the velocity at the switch, then stays put;
//   - on the ground (start_landed(), or after a landing) it is landed, as its land detector
//     says: armed in OFFBOARD it stays down until a setpoint asks for a climb, as
//     FlightTask::_checkTakeoff (flight_mode_manager) and TakeoffHandling do: a position
//     setpoint more than 0.2 m above it or an upward velocity setpoint beyond 0.3 m/s, and
//     MPC_SPOOLUP_TIME (1 s) after arming; armed and still landed COM_DISARM_PRFLT (10 s) after
//     arming, it disarms itself.
// Sources followed: PX4-Autopilot src/modules/mavlink/mavlink_receiver.cpp
// (handle_message_set_position_target_local_ned, handle_message_command_long),
// src/modules/flight_mode_manager/tasks/FlightTask/FlightTask.cpp (_checkTakeoff),
// src/modules/mc_pos_control/Takeoff/Takeoff.cpp, src/modules/commander/Commander.cpp
// (COM_DISARM_LAND, COM_DISARM_PRFLT). Host only.
#pragma once

#include <cstdint>

#include "cella/drivers/mavlink.hpp"
#include "cella/drivers/setpoint_hash.hpp"
#include "cella/port/clock.hpp"
#include "cella/port/serial_stream.hpp"
#include "cella/sim/sim_autopilot.hpp"
#include "cella/sim/vehicles.hpp"

namespace cella::sim {

struct SimPx4Counters {
  std::uint32_t setpoints = 0, commands = 0, acks_accepted = 0, acks_rejected = 0, offboard_losses = 0;
  std::uint32_t heartbeats_sent = 0, positions_sent = 0;
};

class SimPx4 final : public SimAutopilot {
 public:
  static constexpr std::uint8_t kMainModePosctl = 3;
  static constexpr std::uint8_t kMainModeOffboard = 6;

  explicit SimPx4(port::SerialStream& serial, std::uint8_t sysid = 1) : serial_(serial), sysid_(sysid) {}

  /// Reads what the companion sent, acts on it, sends what is due. `est_*`: the flight
  /// controller's own estimate (ENU; yaw rad from east, counter-clockwise). O(bytes waiting).
  void poll(port::Micros now, const Vec3d& est_position, const Vec3d& est_velocity, double est_yaw) override;
  /// What the position controller tracks now: the offboard setpoint while in OFFBOARD, armed and
  /// flying, else a hold where the vehicle was when it left (or before it entered) OFFBOARD.
  [[nodiscard]] UavSetpoint setpoint() const override;
  [[nodiscard]] bool offboard() const { return offboard_; }
  [[nodiscard]] bool armed() const override { return armed_; }
  /// The vehicle stands on the ground, disarmed: landed until a take-off.
  void start_landed() { landed_ = true; }
  [[nodiscard]] bool landed() const { return landed_; }
  [[nodiscard]] bool motors_driving() const override { return !landed_ && (armed_ || !landing()); }
  [[nodiscard]] bool ground_expected() const override { return landed_ || climbing_ || landing(); }
  [[nodiscard]] std::uint32_t setpoints_received() const override { return counters_.setpoints; }
  /// In AUTO.LAND or AUTO.RTL (the ground is where it goes, not an obstacle).
  [[nodiscard]] bool landing() const { return auto_mode_ != AutoMode::None; }
  [[nodiscard]] const SimPx4Counters& counters() const { return counters_; }
  /// Shifts the time stamps it sends (time_boot_ms) by `offset_us` from `now` (a clock fault).
  void set_clock_offset_us(std::int64_t offset_us) override { clock_offset_us_ = offset_us; }
  /// Every SET_POSITION_TARGET_LOCAL_NED received (LOCAL_NED frame), in order.
  [[nodiscard]] const drivers::SetpointHash& setpoint_hash() const override { return hash_; }

 private:
  void handle(const drivers::mavlink::Frame& f, port::Micros now, const Vec3d& est_position);
  void begin_hold(const Vec3d& est_position);
  void fly_auto(port::Micros now, const Vec3d& est_position);
  enum class AutoMode : std::uint8_t { None, Land, Return };
  AutoMode auto_mode_ = AutoMode::None;
  Vec3d home_ = Vec3d::Zero();
  double rtl_alt_ = 0.0;
  port::Micros landed_since_us_ = 0;
  void brake(port::Micros now);
  void run_ground(port::Micros now, const Vec3d& est_position);
  bool landed_ = false, climbing_ = false;
  port::Micros armed_at_us_ = 0;
  void set_mode(std::uint8_t main_mode, std::uint16_t command, port::Micros now, const Vec3d& est_position,
                bool ack);
  void ack(std::uint16_t command, std::uint8_t result);
  template <class M>
  void send(const M& m);

  port::SerialStream& serial_;
  std::uint8_t sysid_;
  std::uint8_t seq_ = 0;
  drivers::mavlink::Parser parser_;
  bool offboard_ = false, armed_ = false, have_hold_ = false;
  bool have_setpoint_ = false;
  port::Micros last_setpoint_us_ = 0, next_heartbeat_us_ = 0, next_position_us_ = 0, last_poll_us_ = 0;
  Vec3d est_velocity_ = Vec3d::Zero();
  bool braking_ = false;
  UavSetpoint offboard_sp_, hold_sp_;
  SimPx4Counters counters_;
  drivers::SetpointHash hash_;
  std::int64_t clock_offset_us_ = 0;
};

}  // namespace cella::sim
