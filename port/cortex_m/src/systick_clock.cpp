#include "cella/port/cortex_m/systick_clock.hpp"

namespace cella::port::cortex_m {
namespace {

constexpr std::uintptr_t kSystCsr = 0xE000E010u;
constexpr std::uintptr_t kSystRvr = 0xE000E014u;
constexpr std::uintptr_t kSystCvr = 0xE000E018u;
constexpr std::uintptr_t kIcsr = 0xE000ED04u;
constexpr std::uint32_t kIcsrPendStSet = 1u << 26;
constexpr std::uint32_t kCsrEnable = 1u << 0;
constexpr std::uint32_t kCsrTickInt = 1u << 1;
constexpr std::uint32_t kCsrCoreClock = 1u << 2;
constexpr std::uint32_t kFullPeriod = 0x01000000u;  // counts: the 24-bit reload + 1
constexpr std::uint32_t kMinShortPeriod = 64u;      // shorter waits are spun out instead

volatile std::uint32_t& reg(std::uintptr_t addr) {
  return *reinterpret_cast<volatile std::uint32_t*>(addr);
}

std::uint32_t mask_interrupts() {
  std::uint32_t primask = 0u;
  __asm volatile("mrs %0, primask\n cpsid i" : "=r"(primask)::"memory");
  return primask;
}
void restore_interrupts(std::uint32_t primask) {
  __asm volatile("msr primask, %0" ::"r"(primask) : "memory");
}

// Shared with the interrupt handler; changed only with interrupts masked or in the handler.
volatile std::uint64_t g_base = 0u;             // counts elapsed before the running period
volatile std::uint32_t g_period = kFullPeriod;  // length of the running period, counts
volatile std::uint32_t g_next = kFullPeriod;    // what the reload register holds (+1)
volatile std::uint32_t g_interrupts = 0u;
std::uint32_t g_counts_per_us = 25u;

bool g_wfi = true;

// Counts since start(); interrupts must be masked. A period boundary is the moment the
// counter reaches 0 (when the interrupt is raised); the counter then reloads and counts down
// again, so `cvr` counts (cvr == 0: none) remain until the next boundary. Writing the counter
// (start, a shortened period) also puts it at 0 without an interrupt: a boundary that
// start/sleep_until_us account for themselves. If a boundary passed but its interrupt is still
// pending, the counter already runs in the next period.
std::uint64_t counts_masked(bool* wrapped, std::uint32_t* left) {
  const std::uint32_t cvr = reg(kSystCvr);
  const bool pending = (reg(kIcsr) & kIcsrPendStSet) != 0u;
  if (!pending) {
    *wrapped = false;
    *left = cvr == 0u ? g_period : cvr;
    return g_base + (cvr == 0u || cvr > g_period ? 0u : g_period - cvr);
  }
  const std::uint32_t after = reg(kSystCvr);  // read after the boundary was seen
  *wrapped = true;
  *left = 0u;
  return g_base + g_period + (after == 0u || after > g_next ? 0u : g_next - after);
}

}  // namespace

bool SysTickClock::start(std::uint32_t core_hz, SysTickWait wait) {
  if (core_hz == 0u || core_hz % 1000000u != 0u) return false;
  reg(kSystCsr) = 0u;
  g_wfi = wait == SysTickWait::Wfi;
  g_counts_per_us = core_hz / 1000000u;
  g_base = 0u;
  g_period = kFullPeriod;
  g_next = kFullPeriod;
  g_interrupts = 0u;
  reg(kSystRvr) = kFullPeriod - 1u;
  reg(kSystCvr) = 0u;  // any write clears the counter; it loads the reload on the next count
  reg(kSystCsr) = kCsrEnable | kCsrTickInt | kCsrCoreClock;
  return true;
}

std::uint64_t SysTickClock::now_counts() {
  const std::uint32_t primask = mask_interrupts();
  bool wrapped = false;
  std::uint32_t left = 0u;
  const std::uint64_t counts = counts_masked(&wrapped, &left);
  restore_interrupts(primask);
  return counts;
}

Micros SysTickClock::now_us() {
  return now_counts() / g_counts_per_us;
}

void SysTickClock::sleep_until_us(Micros deadline_us) {
  const std::uint64_t deadline = deadline_us * g_counts_per_us;
  for (;;) {
    const std::uint32_t primask = mask_interrupts();
    bool wrapped = false;
    std::uint32_t left = 0u;
    const std::uint64_t now = counts_masked(&wrapped, &left);
    if (now >= deadline) {
      restore_interrupts(primask);
      return;
    }
    const std::uint64_t remaining = deadline - now;
    if (!wrapped && remaining < left) {
      if (remaining < kMinShortPeriod) {  // under ~3 us: not worth an interrupt
        restore_interrupts(primask);
        continue;
      }
      // End the running period now and start one that ends at the deadline.
      const std::uint32_t period = static_cast<std::uint32_t>(remaining);
      g_base = now;
      g_period = period;
      g_next = period;
      reg(kSystRvr) = period - 1u;
      reg(kSystCvr) = 0u;
    }
    if (g_wfi) {
      // WFI with interrupts masked still wakes on a pending interrupt; the handler then runs
      // once they are restored, so a wake-up cannot be missed between the check and the WFI.
      __asm volatile("dsb\n wfi" ::: "memory");
      restore_interrupts(primask);
    } else {
      // Spin on the interrupt count in RAM (no register reads) until the next boundary.
      const std::uint32_t seen = g_interrupts;
      restore_interrupts(primask);
      while (g_interrupts == seen) {
      }
    }
  }
}

std::uint32_t SysTickClock::interrupts() {
  return g_interrupts;
}

}  // namespace cella::port::cortex_m

extern "C" void SysTick_Handler(void) {
  using namespace cella::port::cortex_m;
  // The reload register was loaded into the counter at the wrap: that is the new period.
  g_base = g_base + g_period;
  g_period = g_next;
  g_interrupts = g_interrupts + 1u;
  if (g_next != kFullPeriod) {
    reg(kSystRvr) = kFullPeriod - 1u;  // takes effect at the next wrap
    g_next = kFullPeriod;
  }
}
