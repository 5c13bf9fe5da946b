// A simulated flight controller on the MAVLink serial link of a linked run: what the run loop
// asks of SimPx4 and SimArduPilot (ArduCopter, ArduRover) alike. Each reads the companion's
// frames, flies its modes as its firmware does, reports its estimate, and tells the loop what
// its motors do (a vehicle on the ground with its motors idle is at rest there). Host only.
#pragma once

#include <cstdint>

#include "cella/drivers/mavlink_messages.hpp"
#include "cella/drivers/setpoint_hash.hpp"
#include "cella/port/clock.hpp"
#include "cella/sim/sim_mission.hpp"
#include "cella/sim/vehicles.hpp"

namespace cella::sim {

/// LOCAL_POSITION_NED of an ENU estimate, as both autopilots report it. O(1).
inline drivers::mavlink::LocalPositionNed local_position_ned(const Vec3d& p, const Vec3d& v,
                                                             std::uint32_t time_boot_ms) {
  drivers::mavlink::LocalPositionNed lp;
  lp.time_boot_ms = time_boot_ms;
  lp.x = static_cast<float>(p.y());
  lp.y = static_cast<float>(p.x());
  lp.z = static_cast<float>(-p.z());
  lp.vx = static_cast<float>(v.y());
  lp.vy = static_cast<float>(v.x());
  lp.vz = static_cast<float>(-v.z());
  return lp;
}

class SimAutopilot {
 public:
  virtual ~SimAutopilot() = default;
  /// Reads what the companion sent, acts on it, sends what is due. `est_*`: the flight
  /// controller's own estimate (ENU; yaw rad from east, counter-clockwise). O(bytes waiting).
  virtual void poll(port::Micros now, const Vec3d& est_position, const Vec3d& est_velocity,
                    double est_yaw) = 0;
  /// What a multicopter's position controller tracks now.
  [[nodiscard]] virtual UavSetpoint setpoint() const = 0;
  /// What a rover drives (speed, steering) now; a stop for a multicopter.
  [[nodiscard]] virtual CarCommand car_command() const { return CarCommand{}; }
  [[nodiscard]] virtual bool armed() const = 0;
  /// The motors turn the vehicle (armed and flying or taking off); false: at rest where it is
  /// (disarmed, or armed on the ground before a take-off).
  [[nodiscard]] virtual bool motors_driving() const = 0;
  /// The ground is where the vehicle is meant to be (landed, taking off, landing): touching it
  /// is no collision.
  [[nodiscard]] virtual bool ground_expected() const = 0;
  /// Shifts the time stamps it sends (time_boot_ms) by `offset_us` from `now` (a clock fault).
  virtual void set_clock_offset_us(std::int64_t offset_us) = 0;
  /// Every SET_POSITION_TARGET_LOCAL_NED it took (SimPx4: LOCAL_NED frames; SimArduPilot:
  /// every frame), in order, and how many it received.
  [[nodiscard]] virtual const drivers::SetpointHash& setpoint_hash() const = 0;
  [[nodiscard]] virtual std::uint32_t setpoints_received() const = 0;

  /// The mission service (sim_mission.hpp): the uploaded mission, origin and home, and what the
  /// companion reported; each autopilot hands it the companion's frames first.
  SimMission mission;
};

}  // namespace cella::sim
