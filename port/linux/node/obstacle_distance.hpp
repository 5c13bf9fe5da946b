// OBSTACLE_DISTANCE (MAVLink 330) from the autopilot as points for the map: each sector that
// reports an obstacle becomes one point in the horizontal plane of the vehicle, so the ray
// from the vehicle to it is cleared and its end marked. Sectors reporting "no obstacle"
// (max_distance + 1), "unknown" (UINT16_MAX) or below min_distance give no point.
// Angles follow the message definition: clockwise, 0 = north (MAV_FRAME_GLOBAL / LOCAL_NED)
// or the vehicle's front (MAV_FRAME_BODY_FRD, which needs the vehicle's yaw).
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/drivers/mavlink_messages.hpp"
#include "cella/geometry.hpp"

namespace cella::node {

enum class ObstacleDistanceError : std::uint8_t {
  None,
  BadIncrement,  ///< increment and increment_f both 0 (or not finite)
  BadFrame,      ///< a frame other than GLOBAL (0), LOCAL_NED (1), BODY_FRD (12)
  NoYaw,         ///< BODY_FRD but the vehicle's yaw is not known
  NotFinite,     ///< origin, yaw or angle_offset not finite
};

/// Converts `m` seen from `origin` (ENU; the vehicle's position) into at most 72 points in
/// `out`; `yaw` (rad ENU, counter-clockwise from east) is used for BODY_FRD only, when
/// `have_yaw`. Returns the error and sets `count` = 0 on failure. O(72), no heap.
ObstacleDistanceError obstacle_distance_points(const drivers::mavlink::ObstacleDistance& m,
                                               const Vec3& origin, float yaw, bool have_yaw, Vec3* out,
                                               std::size_t& count);

}  // namespace cella::node
