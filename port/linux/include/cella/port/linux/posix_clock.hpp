// The POSIX CLOCK_MONOTONIC clock, with absolute-deadline sleeping (clock_nanosleep
// TIMER_ABSTIME), so a periodic loop does not accumulate drift.
#pragma once

#include "cella/port/clock.hpp"

namespace cella::port::linux_port {

class PosixClock final : public Clock {
 public:
  /// clock_gettime(CLOCK_MONOTONIC) in microseconds. O(1), vDSO: no system call.
  Micros now_us() override;
  /// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) until the deadline, resumed after
  /// signals; returns at once if it has passed. Blocks for the wait.
  void sleep_until_us(Micros deadline_us) override;
};

}  // namespace cella::port::linux_port
