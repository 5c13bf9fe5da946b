// A fixed-rate cooperative scheduler in the style of ArduPilot's AP_Scheduler: a static table
// of tasks {name, period, time budget, function + context}, run from one base tick, fastest
// task first. It counts overruns (a task ran longer than its budget), slips (periods a task
// missed because the loop ran late) and a load figure (busy time / tick time). No heap: the
// capacity is the template parameter; the table itself stays in the caller's storage.
//
// Core does not know any platform clock. Every function that needs time takes a clock as a
// template parameter that models this tiny concept (cella::port::Clock and all of its
// implementations do; so does any test double):
//   std::uint64_t now_us();                   // monotonic microseconds
//   void sleep_until_us(std::uint64_t t_us);  // returns once now_us() >= t_us
#pragma once

#include <cstddef>
#include <cstdint>

namespace cella {

struct SchedulerTask {
  const char* name = "";
  std::uint32_t period_us = 0u;  ///< a whole multiple of the base tick
  std::uint32_t budget_us = 0u;  ///< the longest the task may take; at most one tick
  void (*run)(void* context) = nullptr;
  void* context = nullptr;
};

struct SchedulerTaskStats {
  std::uint32_t runs = 0u;
  std::uint32_t overruns = 0u;   ///< runs that took longer than budget_us
  std::uint32_t slips = 0u;      ///< whole periods missed (the task ran >= 2 periods after its last run)
  std::uint32_t deferrals = 0u;  ///< ticks where the task was due but its budget exceeded the time left
  std::uint32_t max_us = 0u;     ///< longest run
  std::uint64_t total_us = 0u;   ///< time spent in the task
};

struct SchedulerStats {
  std::uint64_t ticks = 0u;          ///< base ticks run
  std::uint64_t missed_ticks = 0u;   ///< base-tick slots skipped because the loop was a tick or more late
  std::uint32_t load_permille = 0u;  ///< busy time / elapsed tick time over the last complete window
  std::uint32_t peak_tick_permille = 0u;  ///< the busiest single tick (may exceed 1000 on an overrun)
  std::uint64_t last_late_us = 0u;        ///< how late the last tick started after its deadline
  std::uint64_t max_late_us = 0u;         ///< the latest any tick started
};

enum class SchedulerError : std::uint8_t {
  None,
  NoTasks,          ///< empty table
  TooManyTasks,     ///< more tasks than the capacity
  BadTick,          ///< tick period 0
  NullTask,         ///< a task without a function
  PeriodNotOfTick,  ///< a period that is 0 or not a whole multiple of the tick
  BudgetOverTick,   ///< a budget of 0 or longer than one tick: the task could never run
};

template <std::size_t kMaxTasks>
class Scheduler {
  static_assert(kMaxTasks > 0, "a scheduler needs room for a task");

 public:
  /// Takes a task table (kept by pointer: it must outlive the scheduler) and the base tick.
  /// On error nothing changes. Resets all statistics. O(count^2) for the rate sort, count is
  /// at most kMaxTasks.
  SchedulerError configure(const SchedulerTask* table, std::size_t count, std::uint32_t tick_us) {
    if (table == nullptr || count == 0u) return SchedulerError::NoTasks;
    if (count > kMaxTasks) return SchedulerError::TooManyTasks;
    if (tick_us == 0u) return SchedulerError::BadTick;
    for (std::size_t i = 0; i < count; ++i) {
      const SchedulerTask& t = table[i];
      if (t.run == nullptr) return SchedulerError::NullTask;
      if (t.period_us == 0u || t.period_us % tick_us != 0u) return SchedulerError::PeriodNotOfTick;
      if (t.budget_us == 0u || t.budget_us > tick_us) return SchedulerError::BudgetOverTick;
    }
    table_ = table;
    count_ = count;
    tick_us_ = tick_us;
    // Rate order: shortest period first, ties in table order (stable insertion sort).
    for (std::size_t i = 0; i < count; ++i) {
      std::size_t j = i;
      while (j > 0u && table[order_[j - 1u]].period_us > table[i].period_us) {
        order_[j] = order_[j - 1u];
        --j;
      }
      order_[j] = i;
    }
    const std::uint32_t per_second = 1000000u / tick_us;
    window_ticks_ = per_second == 0u ? 1u : per_second;
    reset_stats();
    return SchedulerError::None;
  }

  /// Forgets every statistic and starts the schedule again at tick 0 (every task is due).
  /// O(kMaxTasks).
  void reset_stats() {
    for (std::size_t i = 0; i < kMaxTasks; ++i) {
      tasks_[i] = SchedulerTaskStats{};
      last_run_[i] = 0u;
    }
    stats_ = SchedulerStats{};
    tick_index_ = 0u;
    started_ = false;
    next_deadline_us_ = 0u;
    window_busy_us_ = 0u;
    window_count_ = 0u;
  }

  /// Runs the base ticks whose deadlines fall before end_us, each at its absolute deadline
  /// (deadline k = start + k * tick, so the loop does not drift). The first call starts the
  /// schedule at clock.now_us(). A tick that starts a whole tick or more late skips the slots
  /// it missed (counted in missed_ticks); tasks then see the slips. Blocks in
  /// clock.sleep_until_us(); O(ticks * tasks) plus the tasks' own time.
  template <class ClockT>
  void run_until_us(ClockT& clock, std::uint64_t end_us) {
    if (table_ == nullptr) return;
    if (!started_) {
      next_deadline_us_ = static_cast<std::uint64_t>(clock.now_us());
      started_ = true;
    }
    while (next_deadline_us_ < end_us) {
      clock.sleep_until_us(next_deadline_us_);
      const std::uint64_t now = static_cast<std::uint64_t>(clock.now_us());
      const std::uint64_t late = now > next_deadline_us_ ? now - next_deadline_us_ : 0u;
      if (late >= tick_us_) {
        const std::uint64_t missed = late / tick_us_;
        stats_.missed_ticks += missed;
        tick_index_ += missed;
        next_deadline_us_ += missed * tick_us_;
      }
      stats_.last_late_us = now > next_deadline_us_ ? now - next_deadline_us_ : 0u;
      if (stats_.last_late_us > stats_.max_late_us) stats_.max_late_us = stats_.last_late_us;
      tick(clock);
      next_deadline_us_ += tick_us_;
    }
  }

  /// Runs one base tick now, without waiting: every due task in rate order, skipping (for this
  /// tick) a task whose budget exceeds the time left in the tick. O(tasks) plus their time.
  template <class ClockT>
  void tick(ClockT& clock) {
    if (table_ == nullptr) return;
    const std::uint64_t start = static_cast<std::uint64_t>(clock.now_us());
    for (std::size_t k = 0; k < count_; ++k) {
      const std::size_t i = order_[k];
      const SchedulerTask& task = table_[i];
      SchedulerTaskStats& st = tasks_[i];
      const std::uint64_t interval = task.period_us / tick_us_;
      const std::uint64_t since = tick_index_ - last_run_[i];
      if (st.runs > 0u && since < interval) continue;
      const std::uint64_t before = static_cast<std::uint64_t>(clock.now_us());
      const std::uint64_t used = before - start;
      if (used + task.budget_us > tick_us_) {
        ++st.deferrals;
        continue;
      }
      if (st.runs > 0u && since >= 2u * interval)
        st.slips += static_cast<std::uint32_t>(since / interval - 1u);
      task.run(task.context);
      const std::uint64_t took = static_cast<std::uint64_t>(clock.now_us()) - before;
      ++st.runs;
      last_run_[i] = tick_index_;
      st.total_us += took;
      if (took > st.max_us) st.max_us = static_cast<std::uint32_t>(took > 0xFFFFFFFFu ? 0xFFFFFFFFu : took);
      if (took > task.budget_us) ++st.overruns;
    }
    const std::uint64_t busy = static_cast<std::uint64_t>(clock.now_us()) - start;
    const std::uint64_t tick_permille = busy * 1000u / tick_us_;
    if (tick_permille > stats_.peak_tick_permille)
      stats_.peak_tick_permille =
          static_cast<std::uint32_t>(tick_permille > 0xFFFFFFFFu ? 0xFFFFFFFFu : tick_permille);
    window_busy_us_ += busy;
    if (++window_count_ == window_ticks_) {
      stats_.load_permille =
          static_cast<std::uint32_t>(window_busy_us_ * 1000u / (std::uint64_t{window_ticks_} * tick_us_));
      window_busy_us_ = 0u;
      window_count_ = 0u;
    }
    ++stats_.ticks;
    ++tick_index_;
  }

  /// Statistics of the task at `table_index` (its position in the table given to configure).
  /// O(1); index must be < task_count().
  [[nodiscard]] const SchedulerTaskStats& task_stats(std::size_t table_index) const {
    return tasks_[table_index];
  }
  /// The task at position k of the rate order (0 = fastest). O(1).
  [[nodiscard]] std::size_t rate_order(std::size_t k) const { return order_[k]; }
  [[nodiscard]] const SchedulerStats& stats() const { return stats_; }
  [[nodiscard]] std::size_t task_count() const { return count_; }
  [[nodiscard]] std::uint32_t tick_us() const { return tick_us_; }
  /// The next tick's deadline (valid once run_until_us started the schedule). O(1).
  [[nodiscard]] std::uint64_t next_deadline_us() const { return next_deadline_us_; }

 private:
  const SchedulerTask* table_ = nullptr;
  std::size_t count_ = 0u;
  std::uint32_t tick_us_ = 0u;
  std::uint32_t window_ticks_ = 1u;
  std::size_t order_[kMaxTasks] = {};
  std::uint64_t last_run_[kMaxTasks] = {};
  SchedulerTaskStats tasks_[kMaxTasks] = {};
  SchedulerStats stats_{};
  std::uint64_t tick_index_ = 0u;
  std::uint64_t next_deadline_us_ = 0u;
  std::uint64_t window_busy_us_ = 0u;
  std::uint32_t window_count_ = 0u;
  bool started_ = false;
};

}  // namespace cella
