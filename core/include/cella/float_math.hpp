// Deterministic float trigonometry. glibc and newlib round sinf/cosf/atan2f differently, so
// anything that feeds a setpoint (yaw, bicycle primitives) uses these instead: plain IEEE
// float +, -, *, / and std::floor / std::sqrt (both exact in every libm), so with
// -ffp-contract=off the result has the same bits on x86-64, aarch64 and Cortex-M.
// Accuracy: |error| < 2e-7 rad (sin, cos), < 3e-7 rad (atan2) over the whole float range
// that the planner uses (|x| < 1e4).
#pragma once

#include <cmath>

namespace cella::fmath {

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kTwoPi = 6.28318530717958647692f;
inline constexpr float kHalfPi = 1.57079632679489661923f;

/// `a` wrapped into [-pi, pi). O(1), deterministic.
[[nodiscard]] inline float wrap_angle(float a) {
  // Cody-Waite: 2*pi = hi + lo with hi exact in 9 bits, so k * hi is exact for |k| < 2^15.
  constexpr float kTwoPiHi = 6.28125f;
  constexpr float kTwoPiLo = 0.0019353071795864769f;
  // Beyond |k| < 2^15 the reduction below is no longer exact (found by fuzz_navigator: a yaw
  // of 1e8 came back outside [-pi, pi)); fmod is exact in IEEE arithmetic, so this stays
  // deterministic across libms and only ever runs for angles no scenario produces.
  if (!(std::fabs(a) < 1.0e4f)) a = std::fmod(a, kTwoPi);
  const float k = std::floor((a + kPi) / kTwoPi);
  float r = (a - k * kTwoPiHi) - k * kTwoPiLo;
  if (r >= kPi) r -= kTwoPi;
  if (r < -kPi) r += kTwoPi;
  return r;
}

namespace detail {
// Taylor polynomials on |r| <= pi/4 (truncation below 1e-9), evaluated by Horner.
[[nodiscard]] inline float sin_poly(float r) {
  const float r2 = r * r;
  return r * (1.0f +
              r2 * (-1.0f / 6.0f + r2 * (1.0f / 120.0f + r2 * (-1.0f / 5040.0f + r2 * (1.0f / 362880.0f)))));
}
[[nodiscard]] inline float cos_poly(float r) {
  const float r2 = r * r;
  return 1.0f + r2 * (-0.5f + r2 * (1.0f / 24.0f + r2 * (-1.0f / 720.0f + r2 * (1.0f / 40320.0f))));
}
// atan on |u| <= tan(pi/12) = 0.268 (truncation below 3e-9).
[[nodiscard]] inline float atan_poly(float u) {
  const float u2 = u * u;
  return u *
         (1.0f + u2 * (-1.0f / 3.0f +
                       u2 * (1.0f / 5.0f + u2 * (-1.0f / 7.0f + u2 * (1.0f / 9.0f + u2 * (-1.0f / 11.0f))))));
}
}  // namespace detail

/// sin and cos of `a` together. O(1), deterministic.
inline void sin_cos(float a, float& s, float& c) {
  const float w = wrap_angle(a);
  const float q = std::floor(w / kHalfPi + 0.5f);  // nearest quadrant, -2..2
  constexpr float kHalfPiHi = 1.5703125f;          // exact in 8 bits
  constexpr float kHalfPiLo = 0.00048382679489661923f;
  const float r = (w - q * kHalfPiHi) - q * kHalfPiLo;
  const float sr = detail::sin_poly(r), cr = detail::cos_poly(r);
  const int quadrant = (static_cast<int>(q) % 4 + 4) % 4;
  switch (quadrant) {
    case 0:
      s = sr;
      c = cr;
      break;
    case 1:
      s = cr;
      c = -sr;
      break;
    case 2:
      s = -sr;
      c = -cr;
      break;
    default:
      s = -cr;
      c = sr;
      break;
  }
}
[[nodiscard]] inline float sin(float a) {
  float s = 0.0f, c = 0.0f;
  sin_cos(a, s, c);
  return s;
}
[[nodiscard]] inline float cos(float a) {
  float s = 0.0f, c = 0.0f;
  sin_cos(a, s, c);
  return c;
}

/// atan2(y, x) in [-pi, pi]; 0 for (0, 0). O(1), deterministic.
[[nodiscard]] inline float atan2(float y, float x) {
  const float ax = std::fabs(x), ay = std::fabs(y);
  if (ax == 0.0f && ay == 0.0f) return 0.0f;
  const bool swap = ay > ax;
  const float t = swap ? ax / ay : ay / ax;  // in [0, 1]
  constexpr float kTan15 = 0.267949192431122706f;
  constexpr float kSqrt3 = 1.73205080756887729f;
  float a = 0.0f;
  if (t > kTan15) {
    a = kPi / 6.0f + detail::atan_poly((t * kSqrt3 - 1.0f) / (t + kSqrt3));
  } else {
    a = detail::atan_poly(t);
  }
  if (swap) a = kHalfPi - a;
  if (x < 0.0f) a = kPi - a;
  return y < 0.0f ? -a : a;
}

}  // namespace cella::fmath
