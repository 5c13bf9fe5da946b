// First content of every Linux suite (host, host-asan, tx2 under qemu-aarch64): Eigen
// fixed-size math as core uses it, and the allocation guard itself.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cstdlib>
#include <memory>
#include <vector>

#include "alloc_guard.hpp"
#include "cella/geometry.hpp"
#include "cella/static_vector.hpp"

namespace {

using cella::Vec3;

// Lets a pointer escape, so the compiler cannot elide the allocation under test.
void escape(const void* p) {
  asm volatile("" : : "g"(p) : "memory");
}

TEST(EigenFixedSize, CrossProductOfAxesIsTheThirdAxis) {
  const Vec3 x(1.0f, 0.0f, 0.0f), y(0.0f, 1.0f, 0.0f);
  const Vec3 z = x.cross(y);
  EXPECT_EQ(z, Vec3(0.0f, 0.0f, 1.0f));
  EXPECT_EQ(y.cross(x), Vec3(0.0f, 0.0f, -1.0f));
}

TEST(EigenFixedSize, InverseTimesMatrixIsIdentity) {
  Eigen::Matrix3f m;
  m << 4.0f, 1.0f, 0.5f, 1.0f, 3.0f, 0.25f, 0.5f, 0.25f, 2.0f;
  const Eigen::Matrix3f i = m.inverse() * m;
  EXPECT_TRUE(i.isApprox(Eigen::Matrix3f::Identity(), 1e-5f)) << i;
}

TEST(EigenFixedSize, FixedSizeMathDoesNotAllocate) {
  cella::test::AllocationGuard guard("fixed-size Eigen math");
  Eigen::Matrix3f m = Eigen::Matrix3f::Identity() * 2.0f;
  const Vec3 v = m.inverse() * Vec3(2.0f, 4.0f, 6.0f);
  EXPECT_EQ(v, Vec3(1.0f, 2.0f, 3.0f));
}

TEST(Geometry, DistanceToSegmentIsThePerpendicularBetweenItsEnds) {
  const Vec3 a(0.0f, 0.0f, 0.0f), b(10.0f, 0.0f, 0.0f);
  EXPECT_FLOAT_EQ(cella::distance_to_segment(Vec3(5.0f, 3.0f, 4.0f), a, b), 5.0f);
  // Beyond either end: the distance to that end, not 0 on the line's continuation.
  EXPECT_FLOAT_EQ(cella::distance_to_segment(Vec3(-2.0f, 0.0f, 0.0f), a, b), 2.0f);
  EXPECT_FLOAT_EQ(cella::distance_to_segment(Vec3(13.0f, 4.0f, 0.0f), a, b), 5.0f);
  // Degenerate segment (start == goal): the distance to that point, never NaN.
  EXPECT_FLOAT_EQ(cella::distance_to_segment(Vec3(0.0f, 3.0f, 4.0f), a, a), 5.0f);
}

TEST(StaticVector, RefusesToGrowPastItsCapacity) {
  cella::StaticVector<int, 2> v;
  EXPECT_TRUE(v.push_back(1));
  EXPECT_TRUE(v.push_back(2));
  EXPECT_FALSE(v.push_back(3));
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[1], 2);
}

// The guard is only worth something if it catches what it must catch.
TEST(AllocationGuard, CountsOperatorNew) {
  cella::test::AllocationCounter counter;
  auto p = std::make_unique<int>(7);
  escape(p.get());
  EXPECT_EQ(*p, 7);
  EXPECT_GE(counter.allocations(), 1u);
}

TEST(AllocationGuard, CountsMalloc) {
  cella::test::AllocationCounter counter;
  void* p = std::malloc(64);
  escape(p);
  EXPECT_NE(p, nullptr);
  std::free(p);
  EXPECT_EQ(counter.allocations(), 1u);
}

TEST(AllocationGuard, CountsEigenDynamicMatrices) {
  cella::test::AllocationCounter counter;
  Eigen::MatrixXf m = Eigen::MatrixXf::Zero(16, 16);
  escape(m.data());
  EXPECT_EQ(m.size(), 256);
  EXPECT_GE(counter.allocations(), 1u);
}

TEST(AllocationGuard, FailsTheTestWhenTheGuardedScopeAllocates) {
  EXPECT_NONFATAL_FAILURE(
      {
        cella::test::AllocationGuard guard("vector growth");
        std::vector<int> v;
        v.push_back(1);
        escape(v.data());
      },
      "vector growth allocated");
}

TEST(AllocationGuard, StaysQuietWhenNothingAllocates) {
  cella::test::AllocationGuard guard;
  cella::StaticVector<Vec3, 8> points;
  for (int i = 0; i < 8; ++i) EXPECT_TRUE(points.push_back(Vec3::Constant(static_cast<float>(i))));
  EXPECT_EQ(guard.allocations(), 0u);
}

#ifdef CELLA_FAIL_ON_PURPOSE
TEST(FailOnPurpose, ThisAssertionIsMeantToFail) {
  EXPECT_EQ(1 + 1, 3) << "CELLA_FAIL_ON_PURPOSE is set";
}
#endif

}  // namespace
