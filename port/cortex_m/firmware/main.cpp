// cella_firmware: the planner as a Cortex-M application. The scheduler runs on SysTick with a
// 20 Hz control task (the built-in wall scenario: scan the compiled-in world into the
// McuVoxelRing, plan with the UavNavigator, move the simulated vehicle, send the setpoint) and
// a 1 Hz telemetry task.
//
// UART0 carries binary MAVLink 2 only: one SET_POSITION_TARGET_LOCAL_NED per control period
// and a HEARTBEAT per second, nothing else, so a ground tool (tests/firmware/firmware_check)
// parses it without splitting. Human text goes to UART1: a status line per second, then the
// SUMMARY line (key=value pairs: the setpoint hash, per-step SysTick counts, the stack
// high-water mark, scheduler counters) and "RESULT PASS" or "RESULT FAIL". The image exits
// through semihosting with status 0 when the vehicle arrived within the stack budget.
#include <cstddef>
#include <cstdint>
#include <iterator>

#include "board.hpp"
#include "cella/firmware/setpoint_stream.hpp"
#include "cella/firmware/wall_flight.hpp"
#include "cella/port/cortex_m/cmsdk_uart.hpp"
#include "cella/port/cortex_m/stack_watermark.hpp"
#include "cella/port/cortex_m/systick_clock.hpp"
#include "cella/scheduler.hpp"

#ifndef CELLA_FIRMWARE_TARGET
#define CELLA_FIRMWARE_TARGET "cortex-m"
#endif

namespace {

using cella::firmware::FlightStep;
using cella::firmware::WallFlight;
using cella::port::cortex_m::CmsdkUart;
using cella::port::cortex_m::SysTickClock;

constexpr std::uint32_t kMavlinkBaud = 921600u;
constexpr std::uint32_t kTickUs = 50000u;  // the control period is the base tick

// SysTick counts of each step, saturated to 16 bits (65535 counts = 2.6 M instructions under
// QEMU -icount shift=0); sorted at the end for the median. Keeps which step was the worst.
struct StepCounts {
  std::uint16_t values[WallFlight::kMaxSteps] = {};
  std::uint32_t n = 0;
  std::uint32_t max = 0;
  std::uint32_t max_index = 0;  // the step (period number) of the worst count
  FlightStep max_step{};        // what the planner did in it
  void add(std::uint64_t counts, std::uint32_t index, const FlightStep& step) {
    const std::uint32_t c = counts > 0xFFFFu ? 0xFFFFu : static_cast<std::uint32_t>(counts);
    if (c > max) {
      max = c;
      max_index = index;
      max_step = step;
    }
    if (n < WallFlight::kMaxSteps) values[n++] = static_cast<std::uint16_t>(c);
  }
  // Insertion sort: n <= 1200, run once after the flight.
  std::uint32_t median() {
    for (std::uint32_t i = 1; i < n; ++i) {
      const std::uint16_t v = values[i];
      std::uint32_t j = i;
      for (; j > 0 && values[j - 1] > v; --j) values[j] = values[j - 1];
      values[j] = v;
    }
    return n == 0 ? 0u : values[n / 2];
  }
};

WallFlight g_flight;
cella::firmware::SetpointStream g_stream;
CmsdkUart g_mavlink(CmsdkUart::kUart0);
SysTickClock g_clock;
cella::Scheduler<2> g_scheduler;
StepCounts g_plan_counts;
StepCounts g_sense_counts;

void send(const std::uint8_t* data, std::size_t n) {
  std::size_t done = 0;
  while (done < n) done += g_mavlink.write(data + done, n - done).bytes;  // the UART holds one byte
}

void print(const char* key, std::uint32_t value) {
  cella::board::uart_write(" ");
  cella::board::uart_write(key);
  cella::board::uart_write("=");
  cella::board::uart_write_u32(value);
}

void print_signed(const char* key, std::int32_t value) {
  cella::board::uart_write(" ");
  cella::board::uart_write(key);
  cella::board::uart_write(value < 0 ? "=-" : "=");
  cella::board::uart_write_u32(value < 0 ? 0u - static_cast<std::uint32_t>(value)
                                         : static_cast<std::uint32_t>(value));
}

void control_task(void*) {
  if (g_flight.finished()) return;
  const bool sensing = g_flight.steps() % WallFlight::kSenseEvery == 0;
  const std::uint64_t t0 = SysTickClock::now_counts();
  g_flight.sense();
  const std::uint64_t t1 = SysTickClock::now_counts();
  const FlightStep s = g_flight.plan();
  const std::uint64_t t2 = SysTickClock::now_counts();
  const std::uint32_t index = g_flight.steps();
  g_flight.move(s);
  if (sensing) g_sense_counts.add(t1 - t0, index, s);
  g_plan_counts.add(t2 - t1, index, s);
#ifdef CELLA_FIRMWARE_TRACE
  // One line per period (a trace build only, -DCELLA_FIRMWARE_TRACE=ON): finds the costly steps.
  cella::board::uart_write("trace");
  print("step", index);
  print("mode", static_cast<std::uint32_t>(s.mode));
  print("nodes", s.nodes_evaluated);
  print("queries", s.map_queries);
  print("plan_counts", static_cast<std::uint32_t>(t2 - t1));
  cella::board::uart_write("\r\n");
#endif
  std::uint8_t frame[cella::firmware::SetpointStream::kMaxFrame];
  send(frame, g_stream.encode_setpoint(s.setpoint, s.time_ms, frame, sizeof frame));
}

void telemetry_task(void*) {
  std::uint8_t frame[cella::firmware::SetpointStream::kMaxFrame];
  send(frame, g_stream.encode_heartbeat(frame, sizeof frame));
  const cella::Vec3& p = g_flight.position();
  cella::board::uart_write("status");
  print("step", g_flight.steps());
  print_signed("x_cm", static_cast<std::int32_t>(p.x() * 100.0f));
  print_signed("y_cm", static_cast<std::int32_t>(p.y() * 100.0f));
  print("load_permille", g_scheduler.stats().load_permille);
  cella::board::uart_write("\r\n");
}

const cella::SchedulerTask kTasks[] = {
    {"control_20hz", kTickUs, 40000u, control_task, nullptr},
    {"telemetry_1hz", 1000000u, 5000u, telemetry_task, nullptr},
};

}  // namespace

int main() {
  cella::port::cortex_m::paint_stack();
  cella::board::console_init(CmsdkUart::kUart1);
  cella::board::uart_write("cella_firmware " CELLA_FIRMWARE_TARGET ": wall scenario, MAVLink 2 on UART0\r\n");
  bool ok = g_mavlink.start(SysTickClock::kMps2CoreHz, kMavlinkBaud);
  ok = ok && g_clock.start(SysTickClock::kMps2CoreHz, cella::port::cortex_m::SysTickWait::Wfi);
  ok = ok && g_scheduler.configure(kTasks, std::size(kTasks), kTickUs) == cella::SchedulerError::None;
  ok = ok && g_flight.begin();
  if (!ok) {
    cella::board::uart_write("start-up refused\r\nRESULT FAIL\r\n");
    return 1;
  }
  while (!g_flight.finished()) g_scheduler.run_until_us(g_clock, g_clock.now_us() + 1000000u);
  // One last heartbeat and status line after the final setpoint.
  telemetry_task(nullptr);

  const std::uint32_t stack = cella::port::cortex_m::stack_used_bytes();
  const bool within_stack = stack < cella::port::cortex_m::stack_budget_bytes();
  const auto& st = g_scheduler.stats();
  cella::board::uart_write("SUMMARY target=" CELLA_FIRMWARE_TARGET);
  print("steps", g_flight.steps());
  print("arrived", g_flight.arrived() ? 1u : 0u);
  print("setpoints", g_stream.hash().count());
  cella::board::uart_write(" hash=");
  cella::board::uart_write_hex(g_stream.hash().value());
  print("clearance_mm", static_cast<std::uint32_t>(g_flight.min_clearance() * 1000.0f));
  print("plan_counts_p50", g_plan_counts.median());
  print("plan_counts_max", g_plan_counts.max);
  print("plan_worst_step", g_plan_counts.max_index);
  print("plan_worst_mode", static_cast<std::uint32_t>(g_plan_counts.max_step.mode));
  print("plan_worst_nodes", g_plan_counts.max_step.nodes_evaluated);
  print("plan_worst_queries", g_plan_counts.max_step.map_queries);
  print("plan_nodes_bound", static_cast<std::uint32_t>(WallFlight::Search::kMaxNodesPerStep));
  print("sense_counts_p50", g_sense_counts.median());
  print("sense_counts_max", g_sense_counts.max);
  print("counts_per_us", SysTickClock::kMps2CoreHz / 1000000u);
  print("stack_bytes_max", stack);
  print("stack_bytes_budget", cella::port::cortex_m::stack_budget_bytes());
  print("sched_ticks", static_cast<std::uint32_t>(st.ticks));
  print("sched_missed_ticks", static_cast<std::uint32_t>(st.missed_ticks));
  print("control_overruns", g_scheduler.task_stats(0).overruns);
  print("control_max_us", g_scheduler.task_stats(0).max_us);
  cella::board::uart_write("\r\n");
  const bool pass = g_flight.arrived() && within_stack;
  cella::board::uart_write(pass ? "RESULT PASS\r\n" : "RESULT FAIL\r\n");
  return pass ? 0 : 1;
}
