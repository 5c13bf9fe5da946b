// The one place where MAVLink's NED / FRD meets cella's ENU / FLU. Only the MAVLink driver
// calls these; everything above it is ENU. Pure arithmetic (no trigonometry), O(1).
#pragma once

#include "cella/geometry.hpp"

namespace cella::drivers {

/// A quaternion w, x, y, z (Hamilton, body to world).
struct Quat {
  float w = 1, x = 0, y = 0, z = 0;
};

/// NED <-> ENU for positions, velocities, accelerations: swap x and y, negate z (its own inverse).
inline Vec3 ned_to_enu(const Vec3& v) {
  return Vec3(v.y(), v.x(), -v.z());
}
inline Vec3 enu_to_ned(const Vec3& v) {
  return Vec3(v.y(), v.x(), -v.z());
}

/// Heading: ENU yaw is counter-clockwise from east, NED yaw clockwise from north:
/// yaw_ned = pi/2 - yaw_enu, wrapped to [-pi, pi). Its own inverse. Rates just change sign.
float yaw_enu_to_ned(float yaw_enu);
inline float yaw_ned_to_enu(float yaw_ned) {
  return yaw_enu_to_ned(yaw_ned);
}
inline float yaw_rate_enu_to_ned(float rate) {
  return -rate;
}

/// Attitude body FRD -> NED to body FLU -> ENU: q_enu = q(NED->ENU) * q * q(FLU->FRD).
Quat quat_ned_frd_to_enu_flu(const Quat& q);

/// Rotates v by q (body to world). O(1).
Vec3 rotate(const Quat& q, const Vec3& v);

}  // namespace cella::drivers
