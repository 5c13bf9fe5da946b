#include "cella/geometry.hpp"

namespace cella {

float distance_to_line(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const float len2 = ab.squaredNorm();
  if (!(len2 > 0.0f)) return 0.0f;
  const Vec3 ap = p - a;
  const float t = ap.dot(ab) / len2;
  return (ap - t * ab).norm();
}

}  // namespace cella
