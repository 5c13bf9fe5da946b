// OBSTACLE_DISTANCE -> map points: sector angles clockwise from north (GLOBAL / LOCAL_NED) or
// from the vehicle's front (BODY_FRD), centimetres, and the sentinel values that give no point.
#include <gtest/gtest.h>

#include "alloc_guard.hpp"
#include "obstacle_distance.hpp"

namespace {

using cella::Vec3;
using cella::drivers::mavlink::ObstacleDistance;
using namespace cella::node;

ObstacleDistance message(std::uint8_t frame) {
  ObstacleDistance m;
  for (auto& d : m.distances) d = 0xFFFFu;  // unknown
  m.min_distance = 20;
  m.max_distance = 1000;
  m.increment = 5;
  m.frame = frame;
  return m;
}

void expect_near(const Vec3& a, const Vec3& b) {
  EXPECT_NEAR(a.x(), b.x(), 1e-4f);
  EXPECT_NEAR(a.y(), b.y(), 1e-4f);
  EXPECT_NEAR(a.z(), b.z(), 1e-4f);
}

TEST(ObstacleDistance, NorthAlignedSectorsRunClockwise) {
  ObstacleDistance m = message(1);  // MAV_FRAME_LOCAL_NED: 0 = north
  m.distances[0] = 200;             // 2 m north
  m.distances[18] = 150;            // 90 deg clockwise: 1.5 m east
  m.distances[36] = 1001;           // max_distance + 1: nothing there, no point
  m.distances[54] = 10;             // below min_distance: invalid, no point
  Vec3 out[72];
  std::size_t n = 99;
  cella::test::AllocationGuard guard("obstacle_distance_points");
  ASSERT_EQ(obstacle_distance_points(m, Vec3(1, 2, 3), 0.0f, false, out, n), ObstacleDistanceError::None);
  ASSERT_EQ(n, 2u);
  expect_near(out[0], Vec3(1.0f, 4.0f, 3.0f));
  expect_near(out[1], Vec3(2.5f, 2.0f, 3.0f));
}

TEST(ObstacleDistance, BodyFrameFollowsTheYawAndOffset) {
  ObstacleDistance m = message(12);  // MAV_FRAME_BODY_FRD: 0 = the vehicle's front
  m.increment_f = 10.0f;             // overrides the integer increment
  m.angle_offset = -90.0f;           // sector 0 looks left
  m.distances[0] = 100;              // 1 m to the left
  m.distances[9] = 300;              // -90 + 90 = straight ahead, 3 m
  Vec3 out[72];
  std::size_t n = 0;
  // Facing north (ENU yaw +90 deg): left is west, ahead is north.
  ASSERT_EQ(obstacle_distance_points(m, Vec3::Zero(), 1.5707964f, true, out, n), ObstacleDistanceError::None);
  ASSERT_EQ(n, 2u);
  expect_near(out[0], Vec3(-1.0f, 0.0f, 0.0f));
  expect_near(out[1], Vec3(0.0f, 3.0f, 0.0f));
}

TEST(ObstacleDistance, UnusableMessagesAreRefusedWithNothingWritten) {
  Vec3 out[72];
  out[0] = Vec3::Constant(-7.0f);
  std::size_t n = 5;
  ObstacleDistance m = message(12);
  m.distances[0] = 100;
  EXPECT_EQ(obstacle_distance_points(m, Vec3::Zero(), 0.0f, false, out, n), ObstacleDistanceError::NoYaw);
  EXPECT_EQ(n, 0u);
  m = message(1);
  m.increment = 0;
  EXPECT_EQ(obstacle_distance_points(m, Vec3::Zero(), 0.0f, false, out, n),
            ObstacleDistanceError::BadIncrement);
  m = message(7);
  EXPECT_EQ(obstacle_distance_points(m, Vec3::Zero(), 0.0f, false, out, n), ObstacleDistanceError::BadFrame);
  m = message(0);
  m.angle_offset = NAN;
  EXPECT_EQ(obstacle_distance_points(m, Vec3::Zero(), 0.0f, false, out, n), ObstacleDistanceError::NotFinite);
  EXPECT_EQ(out[0], Vec3::Constant(-7.0f));
}

}  // namespace
