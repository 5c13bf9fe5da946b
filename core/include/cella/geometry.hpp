// Geometry types shared by every layer. The world frame is ENU (x east, y north, z up), SI
// units. Scalars are float: the Cortex-M4 FPU is single precision, and IEEE float with
// -ffp-contract=off gives the same bits on x86-64, aarch64 and Cortex-M.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace cella {

using Vec3 = Eigen::Matrix<float, 3, 1>;
using Vec2 = Eigen::Matrix<float, 2, 1>;

/// True when every component is finite (no NaN, no Inf). O(N).
template <class Derived>
[[nodiscard]] bool all_finite(const Eigen::MatrixBase<Derived>& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v(i))) return false;
  }
  return true;
}

/// Distance from p to the segment from a to b (the start-goal line of Cell A*'s L term): the
/// perpendicular where p projects onto it, else the distance to the nearer end (|p - a| when
/// a == b). O(1).
[[nodiscard]] float distance_to_segment(const Vec3& p, const Vec3& a, const Vec3& b);

}  // namespace cella
