#include "cella/drivers/ned_enu.hpp"

#include <cmath>

namespace cella::drivers {

namespace {
constexpr float kPi = 3.14159265358979323846f;
constexpr float kHalfSqrt2 = 0.70710678118654752440f;
}  // namespace

float yaw_enu_to_ned(float yaw_enu) {
  const float y = 0.5f * kPi - yaw_enu;
  // floor is exact, so this wrap gives the same bits on every target.
  return y - 2.0f * kPi * std::floor((y + kPi) / (2.0f * kPi));
}

Quat quat_ned_frd_to_enu_flu(const Quat& q) {
  // Expanded product with the two fixed half-turn rotations (about (1,1,0)/sqrt2 and about x).
  const float s = kHalfSqrt2;
  return Quat{s * (q.w + q.z), s * (q.x + q.y), s * (q.x - q.y), s * (q.w - q.z)};
}

namespace {
Vec3 cross(const Vec3& a, const Vec3& b) {
  return Vec3(a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(), a.x() * b.y() - a.y() * b.x());
}
}  // namespace

Vec3 rotate(const Quat& q, const Vec3& v) {
  const Vec3 u(q.x, q.y, q.z);
  const Vec3 t = 2.0f * cross(u, v);
  return v + q.w * t + cross(u, t);
}

}  // namespace cella::drivers
