// Monotonic time source. Implementations: POSIX (port/linux), SysTick (port/cortex_m), a
// virtual clock (port/sim) that makes scheduler and simulator runs deterministic.
#pragma once

#include <cstdint>

namespace cella::port {

/// Microseconds since an arbitrary epoch; never goes backwards, wraps after 584 000 years.
using Micros = std::uint64_t;

class Clock {
 public:
  /// Current time. O(1), never blocks.
  virtual Micros now_us() = 0;
  /// Blocks (or, on a virtual clock, advances time) until now_us() >= deadline_us; returns
  /// at once when the deadline has passed. Absolute deadlines keep a periodic loop free of
  /// drift. O(1) plus the wait.
  virtual void sleep_until_us(Micros deadline_us) = 0;

 protected:
  ~Clock() = default;
};

}  // namespace cella::port
