// Sensors, pose estimate and vehicle models against closed-form expectations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "cella/sim/companion.hpp"
#include "cella/sim/sensors.hpp"
#include "cella/sim/vehicles.hpp"
#include "cella/voxel_ring.hpp"

using namespace cella::sim;

namespace {
World wall_at_x(double x) {
  World w;
  w.add_wall(x, -50, x, 50, 0.2, -50, 50);  // front face at x - 0.1
  return w;
}
}  // namespace

TEST(Rng, SameSeedSameStreamAndStandardMoments) {
  Rng a(5), b(5), c(6);
  EXPECT_EQ(a.next(), b.next());
  EXPECT_NE(a.next(), c.next());
  double sum = 0, sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = a.normal();
    sum += x;
    sq += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sq / n, 1.0, 0.01);
}

TEST(DepthCamera, PinholeRaysLandOnTheWallPlaneWithinTheFieldOfView) {
  DepthCameraConfig cfg;
  cfg.width = 16;
  cfg.height = 12;
  cfg.noise_std = 0;
  cfg.range = 20;
  DepthCamera cam(cfg);
  const World w = wall_at_x(4.1);  // face at x = 4
  Rng rng(1);
  PointBatch b;
  cam.capture(w, {Vec3d(0, 0, 2), 0.0}, {Vec3d(0, 0, 2), 0.0}, rng, b);
  ASSERT_EQ(b.end.size(), 16u * 12u);
  const double half_y = 4.0 * std::tan(0.5 * cfg.fov_h_deg * M_PI / 180);
  const double half_z = 4.0 * std::tan(0.5 * cfg.fov_v_deg * M_PI / 180);
  double max_y = 0, max_z = 0;
  for (std::size_t i = 0; i < b.end.size(); ++i) {
    ASSERT_TRUE(b.hit[i]);
    EXPECT_NEAR(b.end[i].x(), 4.0, 1e-9);
    max_y = std::max(max_y, std::abs(b.end[i].y()));
    max_z = std::max(max_z, std::abs(b.end[i].z() - 2));
  }
  // Pixel centres: the outermost lies half a pixel inside the image edge.
  EXPECT_NEAR(max_y, half_y * 15.0 / 16.0, 1e-9);
  EXPECT_NEAR(max_z, half_z * 11.0 / 12.0, 1e-9);

  // Turned to face away, the camera sees nothing within range: free rays at full range.
  cam.capture(w, {Vec3d(0, 0, 2), M_PI}, {Vec3d(0, 0, 2), M_PI}, rng, b);
  for (std::size_t i = 0; i < b.end.size(); ++i) {
    EXPECT_FALSE(b.hit[i]);
    EXPECT_NEAR((b.end[i] - Vec3d(0, 0, 2)).norm(), 20.0, 1e-9);
  }
}

TEST(DepthCamera, NoiseGrowsWithRangeSquaredAndDropoutsDropPixels) {
  DepthCameraConfig cfg;
  cfg.width = 1 + 1;
  cfg.height = 2;
  cfg.fov_h_deg = 1;
  cfg.fov_v_deg = 1;
  cfg.noise_std = 0.01;
  cfg.range = 20;
  DepthCamera cam(cfg);
  Rng rng(9);
  for (double dist : {2.0, 6.0}) {
    const World w = wall_at_x(dist + 0.1);
    double sq = 0;
    int n = 0;
    PointBatch b;
    for (int k = 0; k < 3000; ++k) {
      cam.capture(w, {Vec3d::Zero(), 0}, {Vec3d::Zero(), 0}, rng, b);
      for (const auto& p : b.end) {
        const double r = p.norm() - dist / std::cos(0.25 * M_PI / 180 * std::sqrt(2.0));
        sq += r * r;
        ++n;
      }
    }
    EXPECT_NEAR(std::sqrt(sq / n), 0.01 * dist * dist, 0.01 * dist * dist * 0.06) << dist;
  }
  cfg.dropout = 0.3;
  cfg.width = cfg.height = 50;
  DepthCamera lossy(cfg);
  PointBatch b;
  lossy.capture(wall_at_x(3), {Vec3d::Zero(), 0}, {Vec3d::Zero(), 0}, rng, b);
  EXPECT_EQ(b.end.size() + b.dropped, 2500u);
  EXPECT_NEAR(static_cast<double>(b.dropped) / 2500.0, 0.3, 0.04);
}

TEST(DepthCamera, DefaultIsADenseStereoCameraWithSeededNoiseAndDropouts) {
  const DepthCameraConfig cfg;
  EXPECT_EQ(cfg.width, 320);
  EXPECT_EQ(cfg.height, 240);
  EXPECT_DOUBLE_EQ(cfg.fov_h_deg, 87.0);
  EXPECT_DOUBLE_EQ(cfg.fov_v_deg, 58.0);
  // D435-class stereo: 0.08 px disparity error, 5 cm baseline, the focal length of 320 px over 87 deg.
  const double focal = 160.0 / std::tan(43.5 * M_PI / 180.0);
  EXPECT_NEAR(cfg.noise_at_1m(), 0.08 / (focal * 0.05), 1e-12);
  DepthCamera cam(cfg);
  const World w = wall_at_x(2.1);  // face at x = 2
  Rng a(4), b(4);
  PointBatch fa, fb;
  cam.capture(w, {Vec3d(0, 0, 2), 0.0}, {Vec3d(0, 0, 2), 0.0}, a, fa);
  cam.capture(w, {Vec3d(0, 0, 2), 0.0}, {Vec3d(0, 0, 2), 0.0}, b, fb);
  EXPECT_EQ(fa.end.size() + fa.dropped, 320u * 240u);
  EXPECT_NEAR(static_cast<double>(fa.dropped) / (320 * 240), cfg.dropout, 0.003);
  ASSERT_EQ(fa.end.size(), fb.end.size());
  for (std::size_t i = 0; i < fa.end.size(); ++i) ASSERT_EQ(fa.end[i], fb.end[i]) << "same seed, same frame";
  // The field: the outermost pixel centres, and the depth spread of the wall at 2 m.
  double max_y = 0, max_z = 0, sq = 0;
  for (const auto& p : fa.end) {
    max_y = std::max(max_y, std::abs(p.y()));
    max_z = std::max(max_z, std::abs(p.z() - 2));
    sq += (p.x() - 2.0) * (p.x() - 2.0);
  }
  EXPECT_NEAR(max_y, 2.0 * std::tan(43.5 * M_PI / 180) * 319.0 / 320.0, 0.2);
  EXPECT_NEAR(max_z, 2.0 * std::tan(29.0 * M_PI / 180) * 239.0 / 240.0, 0.2);
  EXPECT_NEAR(std::sqrt(sq / fa.end.size()), 4.0 * cfg.noise_at_1m(), 0.1 * 4.0 * cfg.noise_at_1m())
      << "sigma = z^2 * subpixel / (focal * baseline) at z = 2 m";
}

TEST(DepthCamera, PointsArePlacedWithTheBelievedPose) {
  DepthCameraConfig cfg;
  cfg.width = cfg.height = 4;
  cfg.noise_std = 0;
  DepthCamera cam(cfg);
  Rng rng(1);
  PointBatch b;
  const Vec3d offset(0.5, -0.25, 0.1);  // the estimate's error
  cam.capture(wall_at_x(3.1), {Vec3d(0, 0, 2), 0}, {Vec3d(0, 0, 2) + offset, 0}, rng, b);
  EXPECT_EQ(b.origin, Vec3d(0, 0, 2) + offset);
  for (const auto& p : b.end) EXPECT_NEAR(p.x(), 3.0 + offset.x(), 1e-9);
}

TEST(RangeScanner, BeamsSpanTheFieldOfViewInTheMountPlane) {
  RangeScannerConfig cfg;
  cfg.beams = 181;
  cfg.fov_deg = 180;
  cfg.noise_std = 0;
  cfg.range = 30;
  RangeScanner s(cfg);
  Rng rng(1);
  PointBatch b;
  s.capture(wall_at_x(5.1), {Vec3d::Zero(), 0}, {Vec3d::Zero(), 0}, rng, b);
  ASSERT_EQ(b.end.size(), 181u);
  EXPECT_NEAR(b.end[90].x(), 5.0, 1e-9);  // straight ahead
  EXPECT_NEAR(b.end[90].y(), 0.0, 1e-9);
  EXPECT_FALSE(b.hit[0]);  // -90 degrees: parallel to the wall
  for (const auto& p : b.end) EXPECT_DOUBLE_EQ(p.z(), cfg.mount_height);
  // 45 degrees left: distance 5 / cos(45).
  EXPECT_NEAR(b.end[135].head<2>().norm(), 5.0 / std::cos(M_PI / 4), 1e-9);
}

TEST(PoseEstimate, DriftIsARandomWalkOfTheConfiguredRate) {
  PoseEstimateConfig cfg;
  cfg.drift_std = 0.1;
  double sq = 0;
  const int runs = 400;
  for (int r = 0; r < runs; ++r) {
    Rng rng(100 + r);
    PoseEstimate e(cfg);
    for (int k = 0; k < 1000; ++k) e.update(Vec3d::Zero(), 0.01, rng, false);  // 10 s
    sq += e.drift().x() * e.drift().x();
  }
  EXPECT_NEAR(std::sqrt(sq / runs), 0.1 * std::sqrt(10.0), 0.05);
}

TEST(UavModel, ReachesASetpointWithinSpeedAndTiltLimits) {
  UavConfig cfg;
  UavModel uav(cfg, Vec3d(0, 0, 2), 0);
  UavSetpoint sp;
  sp.position = Vec3d(20, 5, 4);
  double max_xy = 0, max_up = 0;
  Vec3d prev_v = Vec3d::Zero();
  double max_acc = 0;
  for (int k = 0; k < 200 * 30; ++k) {
    uav.step(sp, uav.position(), 0.005);
    max_xy = std::max(max_xy, uav.velocity().head<2>().norm());
    max_up = std::max(max_up, uav.velocity().z());
    max_acc = std::max(max_acc, ((uav.velocity() - prev_v) / 0.005).head<2>().norm());
    prev_v = uav.velocity();
  }
  EXPECT_LT((uav.position() - sp.position).norm(), 0.05);
  EXPECT_LE(max_xy, cfg.max_speed_xy * 1.05);
  EXPECT_GT(max_xy, cfg.max_speed_xy * 0.9);  // it does cruise at the limit
  EXPECT_LE(max_up, cfg.max_speed_up * 1.1);  // the thrust lag overshoots a little, as on PX4
  EXPECT_LE(max_acc, kGravity * std::tan(cfg.max_tilt_deg * M_PI / 180) * 1.01);
}

TEST(UavModel, FlightControllerFollowsTheEstimateNotTheTruth) {
  UavConfig cfg;
  UavModel uav(cfg, Vec3d(0, 0, 2), 0);
  UavSetpoint sp;
  sp.position = Vec3d(0, 0, 2);
  const Vec3d bias(0.5, 0, 0);  // the estimate reads 0.5 m east of the truth
  for (int k = 0; k < 200 * 20; ++k) uav.step(sp, uav.position() + bias, 0.005);
  EXPECT_NEAR(uav.position().x(), -0.5, 0.02);
}

TEST(CarModel, FullLockCirclesAtTheBicycleRadiusAndRespectsRateLimits) {
  CarConfig cfg;
  CarModel car(cfg, Vec3d::Zero(), 0);
  CarCommand cmd{1.0, 1.0};  // more than full lock: clamped
  double prev_steer = 0, max_rate = 0, prev_v = 0, max_acc = 0;
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (int k = 0; k < 200 * 30; ++k) {
    car.step(cmd, 0.005);
    max_rate = std::max(max_rate, std::abs(car.steer() - prev_steer) / 0.005);
    max_acc = std::max(max_acc, std::abs(car.speed() - prev_v) / 0.005);
    prev_steer = car.steer();
    prev_v = car.speed();
    if (k > 200 * 5) {
      min_x = std::min(min_x, car.position().x());
      max_x = std::max(max_x, car.position().x());
      min_y = std::min(min_y, car.position().y());
      max_y = std::max(max_y, car.position().y());
    }
  }
  const double radius = cfg.wheelbase / std::tan(cfg.max_steer_deg * M_PI / 180);
  EXPECT_NEAR(0.5 * (max_x - min_x), radius, 0.01);
  EXPECT_NEAR(0.5 * (max_y - min_y), radius, 0.01);
  EXPECT_NEAR(car.steer(), cfg.max_steer_deg * M_PI / 180, 1e-12);
  EXPECT_LE(max_rate, cfg.max_steer_rate_deg * M_PI / 180 * 1.0001);
  EXPECT_LE(max_acc, cfg.max_accel * 1.0001);
}

TEST(CarModel, PursuitDrivesToATargetAndBacksUpToOneBehind) {
  CarConfig cfg;
  CarModel car(cfg, Vec3d::Zero(), 0);
  const Vec3d target(6, 3, 0);
  for (int k = 0; k < 200 * 20 && (car.position() - target).norm() > 0.2; ++k) {
    car.step(pursue(cfg, car.position(), car.yaw(), target, 1.5), 0.005);
  }
  EXPECT_LT((car.position() - target).norm(), 0.2);
  const auto back = pursue(cfg, Vec3d::Zero(), 0, Vec3d(-3, 0.1, 0), 1.0);
  EXPECT_LT(back.speed, 0.0);
}

namespace {
// Flies a camera level at 2 m from x = 0 to 2.5 (0.1 m per frame) past a pole `diameter` wide
// at (4, 0.5), inserting every frame into a 0.2 m map as the stack does (one insert per frame,
// or the linked path's batches of at most `batch` points). Returns the pole voxel's state at
// camera height and above it.
template <class Map>
std::pair<cella::Occupancy, cella::Occupancy> pass_pole(Map& map, const DepthCameraConfig& cfg,
                                                        double diameter, std::size_t batch) {
  World w;
  w.ground_z = 0.0;
  w.cylinders.push_back({4.0, 0.5, 0.5 * diameter, 0.0, 4.0});
  cella::MapParams params;
  params.max_range = 5.0f;
  EXPECT_EQ(map.configure(0.2f, params, cella::Vec3(2, 0, 2)), cella::MapError::None);
  DepthCamera cam(cfg);
  Rng rng(13);
  PointBatch b;
  std::vector<cella::Vec3> pts;
  for (int k = 0; k <= 25; ++k) {
    const SensorPose pose{Vec3d(0.1 * k, 0, 2), 0.0};
    cam.capture(w, pose, pose, rng, b);
    frame_points(b, pts);
    for (std::size_t i = 0; i < pts.size(); i += batch)
      EXPECT_TRUE(
          map.insert(b.origin.cast<float>(), pts.data() + i, std::min(batch, pts.size() - i)).has_value());
  }
  return {map.at(cella::Vec3(4.0f, 0.5f, 2.1f)), map.at(cella::Vec3(4.0f, 0.5f, 3.1f))};
}
}  // namespace

TEST(DepthCamera, APoleTwoCentimetresWideIsInTheMapAfterAPass) {
  static cella::VoxelRing<64, 64, 32> map;  // static: large
  const DepthCameraConfig dense;
  for (std::size_t batch :
       {std::size_t{1} << 20, std::size_t{4096}}) {  // one insert, the linked path's batches
    const auto [at_camera, above] = pass_pole(map, dense, 0.02, batch);
    EXPECT_EQ(at_camera, cella::Occupancy::Occupied) << "batch " << batch;
    EXPECT_EQ(above, cella::Occupancy::Occupied) << "batch " << batch;
  }
  // 24 x 18 rays are 0.2 m apart at 2.5 m: the few that touch the pole are outvoted by the
  // misses that cross its voxel, frame after frame, and the map holds it free (measured for
  // 2, 5 and 10 cm poles). Why the camera is dense by default.
  DepthCameraConfig coarse;
  coarse.width = 24;
  coarse.height = 18;
  EXPECT_NE(pass_pole(map, coarse, 0.02, std::size_t{1} << 20).first, cella::Occupancy::Occupied);
}
