// bench_scheduler --json OUT [--seconds S]
// Runs the fixed-rate scheduler at a 400 Hz base tick on the POSIX monotonic clock (absolute
// deadlines, clock_nanosleep) for S seconds (default 10) and measures wake-up jitter: how late
// the 400 Hz task starts after its tick's deadline, in microseconds (nanosecond readings); a
// tick so late that the scheduler skipped slots counts against the first deadline it missed.
// Writes {"scheduler": {"jitter_us_p50", "jitter_us_p99", ...}} to OUT.
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <vector>

#include "cella/port/linux/posix_clock.hpp"
#include "cella/scheduler.hpp"

namespace {

constexpr std::uint32_t kTickUs = 2500u;  // 400 Hz

struct Probe {
  cella::Scheduler<2>* sched = nullptr;
  std::vector<double> late_us;
  std::uint64_t missed_seen = 0;
  static void run(void* ctx) {
    auto* p = static_cast<Probe*>(ctx);
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    const double now_us = static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) / 1e3;
    // During the tick, next_deadline_us() is this tick's deadline; if the loop was so late that
    // it skipped slots, the deadline it really missed lies that many ticks earlier.
    const std::uint64_t missed = p->sched->stats().missed_ticks - p->missed_seen;
    p->missed_seen = p->sched->stats().missed_ticks;
    p->late_us.push_back(now_us - static_cast<double>(p->sched->next_deadline_us()) +
                         static_cast<double>(missed * kTickUs));
  }
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

}  // namespace

int main(int argc, char** argv) {
  const char* out = nullptr;
  double seconds = 10.0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc)
      out = argv[++i];
    else if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc)
      seconds = std::atof(argv[++i]);
    else {
      std::fprintf(stderr, "usage: bench_scheduler --json OUT [--seconds S]\n");
      return 2;
    }
  }
  if (out == nullptr || seconds <= 0.0) {
    std::fprintf(stderr, "usage: bench_scheduler --json OUT [--seconds S]\n");
    return 2;
  }
  // A flight computer runs its control loop at real-time priority; try the same (needs root or
  // CAP_SYS_NICE), else measure at normal priority and say so.
  sched_param sp{};
  sp.sched_priority = 50;
  const bool realtime = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
  if (realtime) mlockall(MCL_CURRENT | MCL_FUTURE);
  static cella::Scheduler<2> sched;
  Probe probe;
  probe.sched = &sched;
  probe.late_us.reserve(static_cast<std::size_t>(seconds * 400.0) + 16);
  const cella::SchedulerTask table[] = {{"jitter_probe_400hz", kTickUs, 500u, Probe::run, &probe}};
  if (sched.configure(table, 1, kTickUs) != cella::SchedulerError::None) return 1;
  cella::port::linux_port::PosixClock clock;
  const auto start = clock.now_us();
  sched.run_until_us(clock, start + static_cast<std::uint64_t>(seconds * 1e6));

  const double p50 = percentile(probe.late_us, 0.50);
  const double p99 = percentile(probe.late_us, 0.99);
  const double max =
      probe.late_us.empty() ? 0.0 : *std::max_element(probe.late_us.begin(), probe.late_us.end());
  std::FILE* f = std::fopen(out, "w");
  if (f == nullptr) {
    std::perror(out);
    return 1;
  }
  std::fprintf(f,
               "{\"scheduler\": {\"jitter_us_p50\": %.1f, \"jitter_us_p99\": %.1f, \"jitter_us_max\": %.1f, "
               "\"base_tick_hz\": 400, \"policy\": \"%s\", \"samples\": %zu, \"missed_ticks\": %llu, "
               "\"clock\": \"CLOCK_MONOTONIC, "
               "clock_nanosleep TIMER_ABSTIME\"}}\n",
               p50, p99, max, realtime ? "SCHED_FIFO 50" : "SCHED_OTHER", probe.late_us.size(),
               static_cast<unsigned long long>(sched.stats().missed_ticks));
  std::fclose(f);
  std::printf(
      "scheduler 400 Hz on the POSIX clock (%s), %zu ticks: jitter p50 %.1f us, p99 %.1f us, max %.1f us, "
      "missed ticks %llu\n",
      realtime ? "SCHED_FIFO 50" : "SCHED_OTHER", probe.late_us.size(), p50, p99, max,
      static_cast<unsigned long long>(sched.stats().missed_ticks));
  return 0;
}
