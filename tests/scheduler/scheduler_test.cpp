// The fixed-rate scheduler on the virtual clock: exact task counts over a simulated hour, rate
// order, overruns, deferrals and slips when a task misbehaves, the load figure, and config
// errors that leave the scheduler as it was.
#include <gtest/gtest.h>

#include <cstdint>

#include "alloc_guard.hpp"
#include "cella/port/sim/virtual_clock.hpp"
#include "cella/scheduler.hpp"

namespace {

using cella::Scheduler;
using cella::SchedulerError;
using cella::SchedulerTask;
using cella::port::sim::VirtualClock;

constexpr std::uint32_t kTickUs = 2500u;  // 400 Hz, as ArduCopter's main loop
constexpr std::uint64_t kHourUs = 3600ull * 1000000ull;

// A task that costs `cost_us` of virtual time per run (or `slow_us` on selected runs).
struct FakeWork {
  VirtualClock* clock = nullptr;
  std::uint32_t cost_us = 0u;
  std::uint32_t slow_us = 0u;   // cost on the run numbered slow_run (1-based); 0 = never
  std::uint32_t slow_run = 0u;  // 0 with slow_us set = every run is slow
  std::uint32_t calls = 0u;
  static void run(void* ctx) {
    auto* w = static_cast<FakeWork*>(ctx);
    ++w->calls;
    const bool slow = w->slow_us != 0u && (w->slow_run == 0u || w->calls == w->slow_run);
    w->clock->advance_us(slow ? w->slow_us : w->cost_us);
  }
};

// The hour tests' tasks at 400, 100, 50 and 1 Hz with their costs and budgets, and a 10 Hz
// task each test sets up (well-behaved, or slower than its budget).
struct FiveRates {
  FiveRates(std::uint32_t cost_10hz_us, std::uint32_t slow_10hz_us, std::uint32_t budget_10hz_us)
      : w10{&clock, cost_10hz_us, slow_10hz_us},
        t10{"task_10hz", 100000u, budget_10hz_us, FakeWork::run, &w10} {}
  VirtualClock clock;
  FakeWork w400{&clock, 300u}, w100{&clock, 200u}, w50{&clock, 400u}, w1hz{&clock, 800u};
  FakeWork w10;
  SchedulerTask t400{"fast_400hz", 2500u, 400u, FakeWork::run, &w400};
  SchedulerTask t100{"mid_100hz", 10000u, 300u, FakeWork::run, &w100};
  SchedulerTask t50{"mid_50hz", 20000u, 500u, FakeWork::run, &w50};
  SchedulerTask t1hz{"slow_1hz", 1000000u, 900u, FakeWork::run, &w1hz};
  SchedulerTask t10;

  // Runs `table` (made of the tasks above) at 400 Hz for one simulated hour, under the
  // allocation guard, then expects what every hour here keeps: no base tick lost, and the
  // 400, 100, 50 and 1 Hz tasks exactly as often as their rates say.
  void run_hour(Scheduler<8>& sched, const SchedulerTask (&table)[5], const char* what) {
    ASSERT_EQ(sched.configure(table, 5, kTickUs), SchedulerError::None);
    {
      cella::test::AllocationGuard guard(what);
      sched.run_until_us(clock, kHourUs);
    }
    EXPECT_EQ(sched.stats().missed_ticks, 0u);
    EXPECT_EQ(w400.calls, 1440000u);
    EXPECT_EQ(w100.calls, 360000u);
    EXPECT_EQ(w50.calls, 180000u);
    EXPECT_EQ(w1hz.calls, 3600u);
  }
};

TEST(Scheduler, ExactTaskCountsOverASimulatedHourInRateOrder) {
  FiveRates f(500u, 0u, 600u);
  FakeWork* all[] = {&f.w1hz, &f.w400, &f.w50, &f.w100, &f.w10};
  const SchedulerTask table[] = {f.t1hz, f.t400, f.t50, f.t100, f.t10};  // deliberately not in rate order
  static Scheduler<8> sched;
  f.run_hour(sched, table, "scheduler hour");
  EXPECT_EQ(sched.stats().ticks, 1440000u);
  EXPECT_EQ(f.w10.calls, 36000u);
  for (std::size_t i = 0; i < 5; ++i) {
    const auto& st = sched.task_stats(i);
    EXPECT_EQ(st.runs, all[i]->calls) << table[i].name;
    EXPECT_EQ(st.overruns, 0u) << table[i].name;
    EXPECT_EQ(st.slips, 0u) << table[i].name;
    EXPECT_EQ(st.deferrals, 0u) << table[i].name;
    EXPECT_EQ(st.max_us, all[i]->cost_us) << table[i].name;
  }
  // Busy time per second: 400*300 + 100*200 + 50*400 + 10*500 + 1*800 = 165 800 us.
  EXPECT_EQ(sched.stats().load_permille, 165u);
  // Busiest tick runs everything: 2200 us of 2500.
  EXPECT_EQ(sched.stats().peak_tick_permille, 880u);
  EXPECT_EQ(sched.stats().max_late_us, 0u);
  // Rate order: 400, 100, 50, 10, 1 Hz.
  EXPECT_EQ(sched.rate_order(0), 1u);
  EXPECT_EQ(sched.rate_order(1), 3u);
  EXPECT_EQ(sched.rate_order(2), 2u);
  EXPECT_EQ(sched.rate_order(3), 4u);
  EXPECT_EQ(sched.rate_order(4), 0u);
}

TEST(Scheduler, RunsDueTasksFastestFirst) {
  VirtualClock clock;
  int log[8] = {};
  int n = 0;
  struct Logger {
    int* log;
    int* n;
    int id;
    static void run(void* ctx) {
      auto* l = static_cast<Logger*>(ctx);
      l->log[(*l->n)++] = l->id;
    }
  };
  Logger a{log, &n, 1}, b{log, &n, 2}, c{log, &n, 3};
  const SchedulerTask table[] = {
      {"c_10hz", 100000u, 10u, Logger::run, &a},
      {"b_400hz", 2500u, 10u, Logger::run, &b},
      {"a_100hz", 10000u, 10u, Logger::run, &c},
  };
  Scheduler<4> sched;
  ASSERT_EQ(sched.configure(table, 3, kTickUs), SchedulerError::None);
  sched.tick(clock);
  ASSERT_EQ(n, 3);
  EXPECT_EQ(log[0], 2);
  EXPECT_EQ(log[1], 3);
  EXPECT_EQ(log[2], 1);
  sched.tick(clock);  // only the 400 Hz task is due again
  ASSERT_EQ(n, 4);
  EXPECT_EQ(log[3], 2);
}

TEST(Scheduler, SlowTaskOverrunsAreCountedWhileTheOthersKeepTheirRates) {
  FiveRates f(500u, 3000u, 500u);  // budget 500 us, takes 3000 us on every run
  const SchedulerTask table[] = {f.t400, f.t100, f.t50, f.t10, f.t1hz};
  static Scheduler<8> sched;
  // The slow tick ends 1400 us past the next deadline: that tick starts late but no slot is
  // lost, so the fast tasks keep exact counts (the 1 Hz one too: see its deferral below).
  f.run_hour(sched, table, "scheduler hour, slow task");
  EXPECT_EQ(f.w10.calls, 36000u);
  EXPECT_EQ(sched.task_stats(3).overruns, 36000u);
  EXPECT_EQ(sched.task_stats(3).max_us, 3000u);
  for (std::size_t i : {0u, 1u, 2u, 4u}) {
    EXPECT_EQ(sched.task_stats(i).overruns, 0u) << table[i].name;
    EXPECT_EQ(sched.task_stats(i).slips, 0u) << table[i].name;
  }
  EXPECT_EQ(sched.stats().max_late_us, 1400u);
  // The 1 Hz task is due in tick 0 together with the slow task, which leaves it no time: it is
  // deferred once, runs at tick 1, and from then on every 400 ticks (never again with the slow
  // task, which runs on multiples of 40): 3600 runs in the hour all the same.
  EXPECT_EQ(sched.task_stats(4).deferrals, 1u);
}

TEST(Scheduler, AStallSkipsBaseTicksAndCountsSlips) {
  VirtualClock clock;
  FakeWork fast{&clock, 100u};
  FakeWork stall{&clock, 100u, 10100u, 3u};  // the third run takes 10.1 ms
  const SchedulerTask table[] = {
      {"fast_400hz", 2500u, 200u, FakeWork::run, &fast},
      {"stall_1hz", 1000000u, 500u, FakeWork::run, &stall},
  };
  Scheduler<2> sched;
  ASSERT_EQ(sched.configure(table, 2, kTickUs), SchedulerError::None);
  sched.run_until_us(clock, 10u * 1000000u);
  // The stalled tick ends 10 200 us after its deadline: three whole slots are skipped.
  EXPECT_EQ(sched.stats().missed_ticks, 3u);
  EXPECT_EQ(sched.stats().max_late_us, 10200u - 2500u);  // the next deadline, 2500 us after the stalled one
  EXPECT_EQ(sched.stats().ticks, 4000u - 3u);
  EXPECT_EQ(fast.calls, 4000u - 3u);
  EXPECT_EQ(sched.task_stats(0).slips, 3u);
  EXPECT_EQ(sched.task_stats(1).overruns, 1u);
  EXPECT_EQ(sched.task_stats(1).runs, 10u);
  EXPECT_GE(sched.stats().peak_tick_permille, 4000u);
}

void nop(void*) {}

TEST(Scheduler, BadTablesAreRefusedAndLeaveTheScheduleIntact) {
  VirtualClock clock;
  const SchedulerTask good[] = {{"ok", 5000u, 100u, nop, nullptr}};
  Scheduler<2> sched;
  ASSERT_EQ(sched.configure(good, 1, kTickUs), SchedulerError::None);
  const SchedulerTask odd_period[] = {{"odd", 3000u, 100u, nop, nullptr}};
  const SchedulerTask big_budget[] = {{"big", 5000u, 2600u, nop, nullptr}};
  const SchedulerTask no_fn[] = {{"none", 5000u, 100u, nullptr, nullptr}};
  const SchedulerTask three[] = {good[0], good[0], good[0]};
  EXPECT_EQ(sched.configure(odd_period, 1, kTickUs), SchedulerError::PeriodNotOfTick);
  EXPECT_EQ(sched.configure(big_budget, 1, kTickUs), SchedulerError::BudgetOverTick);
  EXPECT_EQ(sched.configure(no_fn, 1, kTickUs), SchedulerError::NullTask);
  EXPECT_EQ(sched.configure(three, 3, kTickUs), SchedulerError::TooManyTasks);
  EXPECT_EQ(sched.configure(good, 0, kTickUs), SchedulerError::NoTasks);
  EXPECT_EQ(sched.configure(good, 1, 0u), SchedulerError::BadTick);
  EXPECT_EQ(sched.task_count(), 1u);
  EXPECT_EQ(sched.tick_us(), kTickUs);
  sched.run_until_us(clock, 1000000u);
  EXPECT_EQ(sched.task_stats(0).runs, 200u);
}

}  // namespace
