// The navigator's setpoints as the links take them: the one place that decides what a UAV's
// autopilot and a car's actuators are sent, for every entry point (cella_node, the simulator,
// the firmware). Header-only, O(1) each, no heap; the outputs are finite whatever comes in.
#pragma once

#include <cmath>

#include "cella/drivers/offboard_link.hpp"
#include "cella/float_math.hpp"
#include "cella/navigator.hpp"

namespace cella::drivers {

/// A UAV setpoint for the offboard link: position + yaw with velocity and acceleration
/// feed-forward (PX4 adds the acceleration to its velocity loop's output, so the vehicle
/// follows braking and turns without its velocity loop's lag).
[[nodiscard]] inline SetpointEnu uav_link_setpoint(const UavSetpoint& sp) {
  SetpointEnu out;
  out.kind = SetpointEnu::Kind::PositionYaw;
  out.value = sp.position;
  out.yaw = sp.yaw;
  out.has_velocity_ff = true;
  out.velocity_ff = sp.velocity;
  out.has_accel_ff = true;
  out.accel_ff = sp.acceleration;
  return out;
}

/// A car setpoint as CarActuation::command()'s unit commands.
struct UnitCommand {
  float throttle = 0.0f;  ///< speed / max_speed, in [-1, 1]
  float steering = 0.0f;  ///< steer / max_steer, in [-1, 1]
};

/// `sp` scaled by the car's limits (m/s, rad; both positive) and clamped to [-1, 1]; a
/// non-finite value or limit gives 0.
[[nodiscard]] inline UnitCommand car_unit_command(const CarSetpoint& sp, float max_speed, float max_steer) {
  const auto unit = [](float v, float limit) {
    const float u = v / limit;
    if (!std::isfinite(u) || !(limit > 0.0f)) return 0.0f;
    return u > 1.0f ? 1.0f : (u < -1.0f ? -1.0f : u);
  };
  return UnitCommand{unit(sp.speed, max_speed), unit(sp.steer, max_steer)};
}

/// A car setpoint for a rover autopilot in GUIDED (ArduRover): a velocity along the heading the
/// steering turns to from `yaw` (rad, ENU), the autopilot keeping its own heading control.
[[nodiscard]] inline SetpointEnu rover_link_setpoint(const CarSetpoint& sp, float yaw) {
  SetpointEnu out;
  out.kind = SetpointEnu::Kind::VelocityYawRate;
  float s = 0.0f, c = 1.0f;
  fmath::sin_cos(fmath::wrap_angle(yaw + sp.steer), s, c);
  out.value = Vec3(sp.speed * c, sp.speed * s, 0.0f);
  if (!all_finite(out.value)) out.value = Vec3::Zero();
  out.use_yaw = false;
  return out;
}

}  // namespace cella::drivers
