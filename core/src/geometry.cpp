#include "cella/geometry.hpp"

namespace cella {

float distance_to_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const Vec3 ap = p - a;
  const float len2 = ab.squaredNorm();
  const float along = ap.dot(ab);
  if (!(len2 > 0.0f) || !(along > 0.0f)) return ap.norm();
  if (along >= len2) return (p - b).norm();
  return (ap - (along / len2) * ab).norm();
}

}  // namespace cella
