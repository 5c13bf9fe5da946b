// PosixClock: monotonic microseconds, and absolute-deadline sleeps that never return early.
#include <gtest/gtest.h>

#include <ctime>

#include "cella/port/linux/posix_clock.hpp"

namespace {

using cella::port::linux_port::PosixClock;

TEST(PosixClock, AgreesWithClockMonotonic) {
  PosixClock clock;
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  const auto before = static_cast<cella::port::Micros>(ts.tv_sec) * 1000000u +
                      static_cast<cella::port::Micros>(ts.tv_nsec) / 1000u;
  const auto now = clock.now_us();
  EXPECT_GE(now, before);
  EXPECT_LT(now - before, 1000000u);
}

TEST(PosixClock, SleepUntilNeverReturnsBeforeTheDeadline) {
  PosixClock clock;
  cella::port::Micros deadline = clock.now_us();
  for (int i = 0; i < 20; ++i) {
    deadline += 2500u;
    clock.sleep_until_us(deadline);
    EXPECT_GE(clock.now_us(), deadline);
  }
  // A deadline in the past returns at once (well within a second even on a loaded machine).
  const auto t0 = clock.now_us();
  clock.sleep_until_us(t0 - 1000000u);
  EXPECT_LT(clock.now_us() - t0, 1000000u);
}

}  // namespace
