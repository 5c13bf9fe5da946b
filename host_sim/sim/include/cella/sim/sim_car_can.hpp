// The car's simulated actuators on a CAN bus: a VESC (native CAN, controller id 1: SET_RPM,
// SET_DUTY, SET_CURRENT) driving the rear wheels and a DroneCAN steering servo
// (uavcan.equipment.actuator.ArrayCommand, actuator id 0, unitless [-1, 1]). Decoding of the VESC
// frames is written here on its own (big-endian int32, id = packet << 8 | controller); DroneCAN
// transfers are reassembled with cella_drivers' TransferReceiver. Like the VESC firmware, after
// car.esc_timeout_s without a drive command (VESC app config timeout_msec, default 1000 ms) it
// brakes at car.esc_timeout_brake (timeout_brake_current) or, when that is 0 (the VESC
// default), releases the motor and the car coasts. Host only.
#pragma once

#include <cstdint>

#include "cella/drivers/dronecan.hpp"
#include "cella/port/can_bus.hpp"
#include "cella/sim/vehicles.hpp"

namespace cella::sim {

struct SimCarCanCounters {
  std::uint32_t vesc_commands = 0, servo_commands = 0, other_frames = 0, timeouts = 0;
};

class SimCarCan {
 public:
  /// `erpm_at_max_speed`, `duty_at_max_speed`: the drive's scaling (throttle 1 = car.max_speed).
  SimCarCan(port::CanBus& bus, const CarConfig& car, double erpm_at_max_speed, double duty_at_max_speed);
  /// Drains the bus; O(frames waiting).
  void poll(port::Micros now);
  /// What the motor and the servo are doing now.
  [[nodiscard]] CarCommand command() const { return cmd_; }
  [[nodiscard]] const SimCarCanCounters& counters() const { return counters_; }
  /// FNV-1a over every frame received (id, format, length, data), in order, and their count:
  /// equal hashes mean bit-equal CAN streams.
  [[nodiscard]] std::uint32_t frame_hash() const { return hash_; }
  [[nodiscard]] std::uint32_t frames() const { return frames_; }

 private:
  port::CanBus& bus_;
  CarConfig car_;
  double erpm_at_max_, duty_at_max_;
  drivers::dronecan::DataTypeEntry types_[1];
  drivers::dronecan::TransferReceiver<64, 4> rx_;
  CarCommand cmd_;
  port::Micros last_drive_us_ = 0;
  bool driving_ = false;
  SimCarCanCounters counters_;
  std::uint32_t hash_ = 2166136261u;
  std::uint32_t frames_ = 0;
  void add_to_hash(const port::CanFrame& f);
};

}  // namespace cella::sim
