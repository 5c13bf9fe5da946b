// The Cortex-M SysTick timer as a cella::port::Clock. SysTick free-runs over its full 24-bit
// range (0.67 s at 25 MHz) and its interrupt accumulates whole periods into a 64-bit count, so
// time never wraps in practice; the down-counter gives core-clock resolution. To sleep,
// sleep_until_us() shortens the running period so the interrupt fires at the deadline and
// waits for it (WFI, or a spin on a RAM counter): one interrupt per deadline, no periodic tick
// to quantise wake-ups, no polling of the counter (register reads are slow under QEMU -icount). One per core
// (SysTick is a core peripheral), so the state is static. No heap. Under QEMU -icount SysTick, and with it
// this clock, is deterministic.
#pragma once

#include <cstdint>

#include "cella/port/clock.hpp"

namespace cella::port::cortex_m {

/// How sleep_until_us() waits for the SysTick interrupt.
enum class SysTickWait : std::uint8_t {
  Wfi,   ///< halt the core (low power). Under QEMU's default -icount sleep=on the emulated idle
         ///< time follows host time, so wake-ups come late by the host's latency.
  Spin,  ///< busy-wait on a counter in RAM: deterministic under QEMU -icount (no register
         ///< reads, which are slow there), costs CPU on real hardware.
};

class SysTickClock final : public Clock {
 public:
  /// The QEMU MPS2 boards' core clock (an386, an500): 25 MHz.
  static constexpr std::uint32_t kMps2CoreHz = 25000000u;

  /// Starts SysTick on the core clock; time restarts at 0. False (nothing started) unless
  /// core_hz is a whole, non-zero number of MHz. Takes over SysTick_Handler. O(1).
  bool start(std::uint32_t core_hz = kMps2CoreHz, SysTickWait wait = SysTickWait::Wfi);
  /// Microseconds since start(). O(1): a few register reads with interrupts masked.
  Micros now_us() override;
  /// Core-clock counts since start() (now_us() is this / core MHz): the resolution for
  /// measuring code. Under QEMU -icount shift=0 (1 instruction per ns) one count of the
  /// MPS2's 25 MHz clock is 40 instructions. O(1), as now_us().
  [[nodiscard]] static std::uint64_t now_counts();
  /// Waits (see SysTickWait) until now_us() >= deadline_us; returns at once if it has passed.
  /// Call it with interrupts enabled. With Spin it wakes within a few microseconds.
  void sleep_until_us(Micros deadline_us) override;
  /// SysTick interrupts since start() (period ends and shortened periods). O(1).
  [[nodiscard]] static std::uint32_t interrupts();
};

}  // namespace cella::port::cortex_m
