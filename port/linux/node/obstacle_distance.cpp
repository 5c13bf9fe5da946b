#include "obstacle_distance.hpp"

#include <cmath>

namespace cella::node {
namespace {
constexpr std::uint8_t kFrameGlobal = 0;
constexpr std::uint8_t kFrameLocalNed = 1;
constexpr std::uint8_t kFrameBodyFrd = 12;
constexpr float kDegToRad = 0.017453292519943295f;
}  // namespace

ObstacleDistanceError obstacle_distance_points(const drivers::mavlink::ObstacleDistance& m,
                                               const Vec3& origin, float yaw, bool have_yaw, Vec3* out,
                                               std::size_t& count) {
  count = 0;
  const float increment = m.increment_f > 0.0f ? m.increment_f : static_cast<float>(m.increment);
  if (!(increment > 0.0f) || !std::isfinite(increment)) return ObstacleDistanceError::BadIncrement;
  if (m.frame != kFrameGlobal && m.frame != kFrameLocalNed && m.frame != kFrameBodyFrd)
    return ObstacleDistanceError::BadFrame;
  const bool body = m.frame == kFrameBodyFrd;
  if (body && !have_yaw) return ObstacleDistanceError::NoYaw;
  if (!all_finite(origin) || !std::isfinite(m.angle_offset) || (body && !std::isfinite(yaw)))
    return ObstacleDistanceError::NotFinite;
  // ENU heading (counter-clockwise from east) of the sector's zero: north is +90 degrees, the
  // vehicle's front is its yaw. Sector angles run clockwise, so they are subtracted.
  const float zero = body ? yaw : 90.0f * kDegToRad;
  for (std::size_t i = 0; i < drivers::mavlink::ObstacleDistance::kSectors; ++i) {
    const std::uint16_t d = m.distances[i];
    if (d == 0xFFFFu || d > m.max_distance || d < m.min_distance) continue;
    const float heading = zero - (m.angle_offset + increment * static_cast<float>(i)) * kDegToRad;
    const float r = static_cast<float>(d) * 0.01f;
    out[count++] = origin + Vec3(r * std::cos(heading), r * std::sin(heading), 0.0f);
  }
  return ObstacleDistanceError::None;
}

}  // namespace cella::node
