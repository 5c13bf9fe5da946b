// Inputs the fuzzers found, replayed as unit tests (the corpus files replay them under the
// fuzz preset too).
#include <gtest/gtest.h>

#include "alloc_guard.hpp"
#include "cella/voxel_ring.hpp"

namespace {

// fuzz_voxel_ring, corpus/voxel_ring/regression-tiny-resolution-stats: at a (legal) denormal
// resolution a point beyond max_range was scaled back to max_range, whose key then overflowed:
// it was counted as beyond_range AND rejected, so rejected + beyond_range > points.
TEST(FuzzRegression, VoxelRingCountsAFarPointOnceAtATinyResolution) {
  static cella::VoxelRing<32, 32, 16> map;
  const float res = 5.62951e-39f;
  ASSERT_EQ(map.configure(res, cella::MapParams{}, cella::Vec3::Zero()), cella::MapError::None);
  const cella::Vec3 origin(res, 0.0f, 0.0f);
  const cella::Vec3 pts[2] = {cella::Vec3(100.0f, 0.0f, 0.0f), cella::Vec3(0.0f, 50.0f, 1.0f)};
  cella::test::AllocationGuard guard("VoxelRing::insert");
  const auto r = map.insert(origin, pts, 2);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r.value().points, 2u);
  EXPECT_EQ(r.value().rejected, 2u);
  EXPECT_EQ(r.value().beyond_range, 0u);
  EXPECT_LE(r.value().rejected + r.value().beyond_range, r.value().points);
}

}  // namespace
