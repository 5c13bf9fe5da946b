// Simulated sensors and pose estimate, ray-cast against the ground-truth World. Every random
// draw comes from one seeded Rng, so a run is reproducible for a seed.
#pragma once

#include <cstdint>
#include <vector>

#include "cella/sim/scenario.hpp"
#include "cella/sim/world.hpp"

namespace cella::sim {

/// xoshiro256** seeded by splitmix64, with Box-Muller normals: the same stream for a seed on
/// every standard library (std::normal_distribution is implementation-defined).
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  std::uint64_t next();
  double uniform();  ///< [0, 1)
  double normal();   ///< standard normal

 private:
  std::uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

/// One sensor frame for the map: the sensor origin and, per ray that returned, its end point
/// (world frame as the vehicle believes it, i.e. placed with the pose *estimate*). `hit` false
/// means nothing within range: the ray is free space up to `end` (at maximum range).
struct PointBatch {
  Vec3d origin = Vec3d::Zero();
  std::vector<Vec3d> end;
  std::vector<unsigned char> hit;
  double time_s = 0.0;
  std::size_t dropped = 0;  ///< rays without a return (dropouts)
};

/// Pose of a sensor: position and heading (yaw about +z, ENU). Cameras and scanners are level.
struct SensorPose {
  Vec3d position = Vec3d::Zero();
  double yaw = 0.0;
};

/// A pinhole depth camera looking along the heading: one ray per pixel. Depth noise is on the
/// z-depth and grows with z^2 (stereo, DepthCameraConfig::noise_at_1m); a dropout pixel
/// returns nothing.
class DepthCamera {
 public:
  explicit DepthCamera(const DepthCameraConfig& config);
  /// Casts width*height rays from `truth` through world.caster(), reports them placed at
  /// `believed`. O(rays x RayCaster::raycast).
  void capture(const World& world, const SensorPose& truth, const SensorPose& believed, Rng& rng,
               PointBatch& out) const;

 private:
  DepthCameraConfig c_;
  std::vector<Vec3d> rays_;                ///< unit directions in the camera frame (x forward, y left, z up)
  std::vector<double> col_tan_, row_tan_;  ///< y/x per pixel column, z/x per pixel row
  mutable std::vector<double> depth_;      ///< the frame's hit distances (scratch)
};

/// A planar range scanner (the car's), level at mount height, beams across the field of view.
class RangeScanner {
 public:
  explicit RangeScanner(const RangeScannerConfig& config);
  void capture(const World& world, const SensorPose& truth, const SensorPose& believed, Rng& rng,
               PointBatch& out) const;

 private:
  RangeScannerConfig c_;
};

/// Position estimate = truth + drift (a random walk, the SLAM error the paper re-plans
/// against) + white noise.
class PoseEstimate {
 public:
  explicit PoseEstimate(const PoseEstimateConfig& config) : c_(config) {}
  /// Advances the drift by dt and returns the estimate of `truth`. O(1).
  Vec3d update(const Vec3d& truth, double dt, Rng& rng, bool planar);
  [[nodiscard]] const Vec3d& drift() const { return drift_; }

 private:
  PoseEstimateConfig c_;
  Vec3d drift_ = Vec3d::Zero();
};

}  // namespace cella::sim
