// A synthetic 320 x 240 depth frame for map tests and the map benchmark (host only: uses
// std::vector). A pinhole camera (fx = fy = 170 px, about 87 x 70 degrees) looks along +x from
// `origin` into a scene of a floor, a side wall, a box and a sphere; pixels that see nothing
// within 4.5 m (open space ahead) return their point on the far wall at x = origin.x + 7 m, so
// the frame mixes hits with beyond-range rays the way a real depth camera in a hall does.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "cella/geometry.hpp"

namespace cella::test {

inline std::vector<Vec3> synthetic_depth_frame(const Vec3& origin, int width = 320, int height = 240) {
  std::vector<Vec3> points;
  points.reserve(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  const double f = 170.0 * static_cast<double>(width) / 320.0;
  const double cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
  const double ox = static_cast<double>(origin.x()), oy = static_cast<double>(origin.y()),
               oz = static_cast<double>(origin.z());
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      // Camera x forward, y left, z up.
      const double dx = 1.0, dy = -(u - cx) / f, dz = -(v - cy) / f;
      double t = 1e9;
      auto plane = [&](double o, double d, double at) {
        if (d != 0.0) {
          const double s = (at - o) / d;
          if (s > 0.0) t = std::min(t, s);
        }
      };
      plane(oz, dz, oz - 1.03);  // floor 1.03 m below the camera
      plane(oy, dy, oy + 2.47);  // wall on the left
      plane(ox, dx, ox + 7.0);   // far wall, beyond the 4.5 m range
      // Box [1.9, 2.6] x [-0.83, 0.21] x [-1.03, 0.44] relative to the camera (slab test).
      {
        const double lo[3] = {ox + 1.9, oy - 0.83, oz - 1.03}, hi[3] = {ox + 2.6, oy + 0.21, oz + 0.44};
        const double o[3] = {ox, oy, oz}, d[3] = {dx, dy, dz};
        double t0 = 0.0, t1 = 1e9;
        for (int i = 0; i < 3; ++i) {
          double a = (lo[i] - o[i]) / d[i], b = (hi[i] - o[i]) / d[i];
          if (a > b) std::swap(a, b);
          t0 = std::max(t0, a);
          t1 = std::min(t1, b);
        }
        if (t0 <= t1 && t0 > 0.0) t = std::min(t, t0);
      }
      // Sphere of radius 0.52 m at (3.6, -1.4, 0.1) relative to the camera.
      {
        const double c[3] = {3.6, -1.4, 0.1}, d[3] = {dx, dy, dz};
        const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        const double b = -(c[0] * d[0] + c[1] * d[1] + c[2] * d[2]);
        const double cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2] - 0.52 * 0.52;
        const double disc = b * b - dd * cc;
        if (disc >= 0.0) {
          const double s = (-b - std::sqrt(disc)) / dd;
          if (s > 0.0) t = std::min(t, s);
        }
      }
      points.emplace_back(static_cast<float>(ox + t * dx), static_cast<float>(oy + t * dy),
                          static_cast<float>(oz + t * dz));
    }
  }
  return points;
}

}  // namespace cella::test
