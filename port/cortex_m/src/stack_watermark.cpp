#include "cella/port/cortex_m/stack_watermark.hpp"

#include <cstddef>

extern "C" {
extern std::uint32_t _estack;  // linker script: the top of RAM, where the stack starts
extern char _stack_size[];     // linker script: an absolute symbol, its address is the size
}

namespace cella::port::cortex_m {
namespace {

constexpr std::uint32_t kPattern = 0xC5AC5AC5u;

std::uint32_t* stack_bottom() {
  return reinterpret_cast<std::uint32_t*>(reinterpret_cast<std::uintptr_t>(&_estack) -
                                          reinterpret_cast<std::uintptr_t>(_stack_size));
}

}  // namespace

void paint_stack() {
  std::uint32_t* sp = nullptr;
  __asm volatile("mov %0, sp" : "=r"(sp));
  // Leave a few words below the pointer alone: the compiler may keep spills there.
  for (volatile std::uint32_t* p = stack_bottom(); p < sp - 8; ++p) *p = kPattern;
}

std::uint32_t stack_used_bytes() {
  const std::uint32_t* p = stack_bottom();
  const std::uint32_t* top = &_estack;
  while (p < top && *p == kPattern) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(top) -
                                    reinterpret_cast<std::uintptr_t>(p));
}

std::uint32_t stack_budget_bytes() {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(_stack_size));
}

}  // namespace cella::port::cortex_m
