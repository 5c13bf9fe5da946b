#include "cella/sim/sensors.hpp"

#include <algorithm>
#include <cmath>

namespace cella::sim {

namespace {
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
std::uint64_t rotl(std::uint64_t x, int k) {
  return (x << k) | (x >> (64 - k));
}

Vec3d to_world(const Vec3d& v, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()};
}

// Casts one ray from the true pose; places its end relative to the believed pose. With
// `noise_grows` the noise is a depth camera's: on the z-depth (along the optical axis, the
// sensor frame's x), sigma = noise * z^2; otherwise on the range, sigma = noise.
void cast(const RayCaster& world, const SensorPose& truth, const SensorPose& believed,
          const Vec3d& dir_sensor, double range, double noise, bool noise_grows, double dropout, Rng& rng,
          PointBatch& out) {
  if (dropout > 0.0 && rng.uniform() < dropout) {
    ++out.dropped;
    return;
  }
  const Vec3d d_true = to_world(dir_sensor, truth.yaw);
  const auto t = world.raycast(truth.position, d_true, range);
  const Vec3d d_believed = to_world(dir_sensor, believed.yaw);
  if (t) {
    double r = *t;
    if (noise > 0.0) {
      if (noise_grows) {
        const double z = r * dir_sensor.x();
        r = (z + noise * z * z * rng.normal()) / dir_sensor.x();
      } else {
        r += noise * rng.normal();
      }
    }
    r = std::max(r, 0.0);
    out.end.push_back(believed.position + r * d_believed);
    out.hit.push_back(1);
  } else {
    out.end.push_back(believed.position + range * d_believed);
    out.hit.push_back(0);
  }
}
}  // namespace

Rng::Rng(std::uint64_t seed) {
  for (auto& s : s_) s = splitmix64(seed);
}

std::uint64_t Rng::next() {
  const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double Rng::uniform() {
  return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
}

double Rng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u = uniform();
  while (u <= 0.0) u = uniform();
  const double v = uniform();
  const double r = std::sqrt(-2.0 * std::log(u));
  spare_ = r * std::sin(2.0 * M_PI * v);
  has_spare_ = true;
  return r * std::cos(2.0 * M_PI * v);
}

double DepthCameraConfig::focal_px() const {
  return 0.5 * width / std::tan(0.5 * fov_h_deg * M_PI / 180.0);
}

double DepthCameraConfig::noise_at_1m() const {
  return noise_std >= 0.0 ? noise_std : subpixel / (focal_px() * baseline);
}

DepthCamera::DepthCamera(const DepthCameraConfig& config) : c_(config) {
  // Pinhole: pixel (u, v) at the centre of its cell on an image plane at focal length 1.
  const double tx = std::tan(0.5 * c_.fov_h_deg * M_PI / 180.0);
  const double ty = std::tan(0.5 * c_.fov_v_deg * M_PI / 180.0);
  for (int v = 0; v < c_.height; ++v) {
    for (int u = 0; u < c_.width; ++u) {
      const double px = (2.0 * (u + 0.5) / c_.width - 1.0) * tx;
      const double py = (2.0 * (v + 0.5) / c_.height - 1.0) * ty;
      // A depth camera measures z-depth; the range limit applies along the ray here.
      rays_.push_back(Vec3d(1.0, -px, -py).normalized());
      if (v == 0) col_tan_.push_back(-px);
    }
    row_tan_.push_back(-(2.0 * (v + 0.5) / c_.height - 1.0) * ty);
  }
}

void DepthCamera::capture(const World& world, const SensorPose& truth, const SensorPose& believed, Rng& rng,
                          PointBatch& out) const {
  out.origin = believed.position;
  out.end.clear();
  out.hit.clear();
  out.dropped = 0;
  // One frame cast through the world's index; then, pixel by pixel, dropouts and noise.
  world.caster().cast_frame(truth.position, truth.yaw, rays_, col_tan_, row_tan_, c_.range, depth_);
  const double noise = c_.noise_at_1m();
  const double cb = std::cos(believed.yaw), sb = std::sin(believed.yaw);
  out.end.resize(rays_.size());
  out.hit.resize(rays_.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < rays_.size(); ++i) {
    if (c_.dropout > 0.0 && rng.uniform() < c_.dropout) {
      ++out.dropped;
      continue;
    }
    const Vec3d& r = rays_[i];
    const Vec3d d_believed(cb * r.x() - sb * r.y(), sb * r.x() + cb * r.y(), r.z());
    double t = c_.range;
    const bool hit = depth_[i] >= 0.0;
    if (hit) {
      t = depth_[i];
      if (noise > 0.0) {
        const double z = t * r.x();  // z-depth along the optical axis
        t = std::max((z + noise * z * z * rng.normal()) / r.x(), 0.0);
      }
    }
    out.end[k] = believed.position + t * d_believed;
    out.hit[k] = hit ? 1 : 0;
    ++k;
  }
  out.end.resize(k);
  out.hit.resize(k);
}

RangeScanner::RangeScanner(const RangeScannerConfig& config) : c_(config) {}

void RangeScanner::capture(const World& world, const SensorPose& truth, const SensorPose& believed, Rng& rng,
                           PointBatch& out) const {
  SensorPose t = truth, b = believed;
  t.position.z() = c_.mount_height;
  b.position.z() = c_.mount_height;
  out.origin = b.position;
  out.end.clear();
  out.hit.clear();
  out.dropped = 0;
  const double fov = c_.fov_deg * M_PI / 180.0;
  const bool full_circle = c_.fov_deg >= 360.0;
  const int n = c_.beams;
  const RayCaster& local = world.caster();
  for (int i = 0; i < n; ++i) {
    const double a = full_circle ? 2.0 * M_PI * i / n - M_PI : -0.5 * fov + fov * i / (n - 1);
    cast(local, t, b, Vec3d(std::cos(a), std::sin(a), 0.0), c_.range, c_.noise_std, false, c_.dropout, rng,
         out);
  }
}

Vec3d PoseEstimate::update(const Vec3d& truth, double dt, Rng& rng, bool planar) {
  if (c_.drift_std > 0.0) {
    const double s = c_.drift_std * std::sqrt(dt);
    drift_ += Vec3d(s * rng.normal(), s * rng.normal(), planar ? 0.0 : s * rng.normal());
  }
  Vec3d est = truth + drift_;
  if (c_.noise_std > 0.0) {
    est += Vec3d(c_.noise_std * rng.normal(), c_.noise_std * rng.normal(),
                 planar ? 0.0 : c_.noise_std * rng.normal());
  }
  return est;
}

}  // namespace cella::sim
