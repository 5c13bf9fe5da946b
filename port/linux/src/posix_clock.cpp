#include "cella/port/linux/posix_clock.hpp"

#include <cerrno>
#include <ctime>

namespace cella::port::linux_port {

Micros PosixClock::now_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<Micros>(ts.tv_sec) * 1000000u + static_cast<Micros>(ts.tv_nsec) / 1000u;
}

void PosixClock::sleep_until_us(Micros deadline_us) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_us / 1000000u);
  ts.tv_nsec = static_cast<long>((deadline_us % 1000000u) * 1000u);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace cella::port::linux_port
