// Fuzzes the start-goal line distance (Cell A*'s L term) with arbitrary floats: for finite
// inputs of a size a map can hold, L is finite, non-negative and never above |p - a|.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "cella/geometry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  float f[9] = {};
  std::memcpy(f, data, size < sizeof f ? size : sizeof f);
  for (float v : f) {
    if (!std::isfinite(v) || std::fabs(v) > 1e6f) return 0;
  }
  const cella::Vec3 p(f[0], f[1], f[2]), a(f[3], f[4], f[5]), b(f[6], f[7], f[8]);
  const float l = cella::distance_to_segment(p, a, b);
  if (!std::isfinite(l) || l < 0.0f) std::abort();
  // Rounding may put L a hair above |p - a|; allow a relative 1e-3.
  if (l > (p - a).norm() * 1.001f + 1e-3f) std::abort();
  return 0;
}
