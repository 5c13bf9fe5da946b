// The stack's high-water mark, measured on target: paint_stack() fills the unused part of the
// stack region (the linker script's _stack_size bytes below _estack) with a pattern, and
// stack_used_bytes() later finds the lowest word that no longer holds it. Call paint_stack()
// first thing in main, before interrupts are enabled. No heap.
#pragma once

#include <cstdint>

namespace cella::port::cortex_m {

/// Fills the stack region below the caller's stack pointer with the pattern. O(stack bytes
/// below the pointer); touches only that memory.
void paint_stack();
/// Bytes of the stack region that have been written since paint_stack() (the deepest the
/// stack has grown, counted from _estack). O(unused stack bytes / 4): scans up from the bottom.
[[nodiscard]] std::uint32_t stack_used_bytes();
/// The linker script's stack budget (_stack_size). O(1).
[[nodiscard]] std::uint32_t stack_budget_bytes();

}  // namespace cella::port::cortex_m
