// The scheduler on a Cortex-M board, on the SysTick clock, under QEMU -icount: tasks that
// spin for a set time keep exact run counts at 400 Hz; a slow task is counted as overrunning
// while the others keep their rates; the SysTick clock is monotonic and sleeps never return
// early.
#include "cella/port/cortex_m/systick_clock.hpp"
#include "cella/scheduler.hpp"
#include "mcu_check.hpp"

namespace {

using cella::Scheduler;
using cella::SchedulerError;
using cella::SchedulerTask;
using cella::port::Micros;
using cella::port::cortex_m::SysTickClock;

SysTickClock g_clock;

// Burns CPU in a plain loop (no clock reads: SysTick register reads are slow under QEMU).
void burn(std::uint32_t iterations) {
  for (volatile std::uint32_t i = 0; i < iterations; i = i + 1u) {
  }
}
std::uint32_t g_iterations_per_ms = 0;  // calibrated against SysTick at start-up

// A task that takes about cost_us per run.
struct Spin {
  std::uint32_t cost_us;
  std::uint32_t calls;
  static void run(void* ctx) {
    auto* s = static_cast<Spin*>(ctx);
    ++s->calls;
    burn(s->cost_us * g_iterations_per_ms / 1000u);
  }
};

void print_stat(const char* name, std::uint32_t value) {
  cella::board::uart_write(name);
  cella::board::uart_write("=");
  cella::board::uart_write_u32(value);
  cella::board::uart_write(" ");
}

Scheduler<8> g_sched;

// Four spinning tasks at 400, 100, 10 and 1 Hz; the 10 Hz one's cost and budget are the
// schedule's own (within budget, or far over it).
struct FourRates {
  FourRates(std::uint32_t cost_10hz_us, std::uint32_t budget_10hz_us)
      : w10{cost_10hz_us, 0u}, t10{"slow_10hz", 100000u, budget_10hz_us, Spin::run, &w10} {}
  Spin w400{200u, 0u}, w100{300u, 0u}, w1hz{500u, 0u};
  Spin w10;
  SchedulerTask t400{"fast_400hz", 2500u, 300u, Spin::run, &w400};
  SchedulerTask t100{"mid_100hz", 10000u, 450u, Spin::run, &w100};
  SchedulerTask t1hz{"slow_1hz", 1000000u, 700u, Spin::run, &w1hz};
  SchedulerTask t10;

  // Runs `table` (made of the tasks above) for one second of SysTick time at a 400 Hz base
  // tick, prints the base ticks and the 400 Hz runs, and checks what every schedule here
  // keeps: no base tick lost, the 400, 100, 10 and 1 Hz tasks exact.
  const cella::SchedulerStats& run_second(const SchedulerTask (&table)[4]) {
    MCU_CHECK(g_sched.configure(table, 4, 2500u) == SchedulerError::None);
    g_sched.run_until_us(g_clock, g_clock.now_us() + 1000000u);
    const auto& st = g_sched.stats();
    print_stat("ticks", static_cast<std::uint32_t>(st.ticks));
    print_stat("fast", w400.calls);
    MCU_CHECK(st.missed_ticks == 0u);
    MCU_CHECK(w400.calls == 400u);
    MCU_CHECK(w100.calls == 100u);
    MCU_CHECK(w10.calls == 10u);
    MCU_CHECK(w1hz.calls == 1u);
    return st;
  }
};

}  // namespace

int main() {
  cella::board::uart_init();
  cella::board::uart_write("scheduler on SysTick, " CELLA_MCU_NAME "\r\n");
  MCU_CHECK(!g_clock.start(12345678u));  // not a whole number of MHz
  MCU_CHECK(g_clock.start(cella::port::cortex_m::SysTickClock::kMps2CoreHz,
                          cella::port::cortex_m::SysTickWait::Spin));
  {
    const Micros t0 = g_clock.now_us();
    burn(100000u);
    const Micros dt = g_clock.now_us() - t0;
    g_iterations_per_ms = static_cast<std::uint32_t>(100000u * 1000u / (dt == 0u ? 1u : dt));
    print_stat("burn_iterations_per_ms", g_iterations_per_ms);
    cella::board::uart_write("\r\n");
  }

  // The clock: monotonic, and sleep_until_us never returns early.
  Micros last = g_clock.now_us();
  bool monotonic = true;
  for (int i = 0; i < 2000; ++i) {
    const Micros t = g_clock.now_us();
    monotonic = monotonic && t >= last;
    last = t;
  }
  MCU_CHECK(monotonic);
  const Micros deadline = g_clock.now_us() + 1234u;
  g_clock.sleep_until_us(deadline);
  const Micros woke = g_clock.now_us();
  MCU_CHECK(woke >= deadline);
  MCU_CHECK(woke - deadline < 5u);

  // 1. One second at 400 Hz: exact counts, no overruns, no missed ticks.
  {
    FourRates f(400u, 600u);
    const SchedulerTask table[] = {f.t1hz, f.t100, f.t400, f.t10};  // not in rate order
    const auto& st = f.run_second(table);
    print_stat("mid", f.w100.calls);
    print_stat("10hz", f.w10.calls);
    print_stat("1hz", f.w1hz.calls);
    print_stat("load_permille", st.load_permille);
    print_stat("max_late_us", static_cast<std::uint32_t>(st.max_late_us));
    cella::board::uart_write("\r\n");
    MCU_CHECK(st.ticks == 400u);
    for (std::size_t i = 0; i < 4; ++i) {
      MCU_CHECK(g_sched.task_stats(i).overruns == 0u);
      MCU_CHECK(g_sched.task_stats(i).slips == 0u);
      MCU_CHECK(g_sched.task_stats(i).deferrals == 0u);
    }
    // Busy 400*200 + 100*300 + 10*400 + 1*500 = 114 500 us per second, plus spin overshoot.
    MCU_CHECK(st.load_permille >= 108u && st.load_permille <= 125u);
    MCU_CHECK(st.max_late_us < 10u);
  }

  // 2. A 10 Hz task that takes 3 ms against a 400 us budget: every run is an overrun, the
  // 400 Hz and 100 Hz tasks keep their counts, no base tick is lost.
  {
    FourRates f(3000u, 400u);
    const SchedulerTask table[] = {f.t400, f.t100, f.t10, f.t1hz};
    f.run_second(table);
    print_stat("slow_overruns", g_sched.task_stats(2).overruns);
    print_stat("1hz_deferrals", g_sched.task_stats(3).deferrals);
    cella::board::uart_write("\r\n");
    MCU_CHECK(g_sched.task_stats(2).overruns == 10u);
    MCU_CHECK(g_sched.task_stats(2).max_us >= 2900u);
    MCU_CHECK(g_sched.task_stats(0).overruns == 0u);
    MCU_CHECK(g_sched.task_stats(1).overruns == 0u);
    // Due with the slow task in tick 0, the 1 Hz task is deferred once and runs at tick 1.
    MCU_CHECK(g_sched.task_stats(3).deferrals == 1u);
  }
  // 3. The WFI wait (the default on real boards) also never wakes early. Under QEMU's
  // default -icount sleep=on its wake-up follows host time, so only the lower bound is checked.
  MCU_CHECK(g_clock.start());
  for (int i = 0; i < 5; ++i) {
    const Micros wfi_deadline = g_clock.now_us() + 700u + static_cast<Micros>(i) * 1000u;
    g_clock.sleep_until_us(wfi_deadline);
    MCU_CHECK(g_clock.now_us() >= wfi_deadline);
  }
  MCU_CHECK(SysTickClock::interrupts() >= 5u);
  return cella::mcu_test::finish("scheduler");
}
