// A clock that only moves when told to: scheduler, driver and simulator runs on it are
// deterministic and run as fast as the host allows.
#pragma once

#include "cella/port/clock.hpp"

namespace cella::port::sim {

class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(Micros start_us = 0u) : now_(start_us) {}

  /// Current virtual time. O(1).
  Micros now_us() override { return now_; }
  /// Jumps to the deadline if it lies ahead; returns at once otherwise. O(1), never blocks.
  void sleep_until_us(Micros deadline_us) override {
    ++sleeps_;
    if (deadline_us > now_) now_ = deadline_us;
  }
  /// Moves time forward by dt (e.g. to model the cost of a task). O(1).
  void advance_us(Micros dt_us) { now_ += dt_us; }
  /// sleep_until_us() calls so far. O(1).
  [[nodiscard]] std::uint64_t sleeps() const { return sleeps_; }

 private:
  Micros now_;
  std::uint64_t sleeps_ = 0u;
};

}  // namespace cella::port::sim
