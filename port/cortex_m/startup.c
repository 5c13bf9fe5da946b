/* Cortex-M reset and vector table for the QEMU MPS2 boards (an386 = M4, an500 = M7).
 * Written in C so that nothing here becomes a C++ dynamic initialiser. */
#include <stdint.h>

extern uint32_t _estack, _sidata, _sdata, _edata, _sbss, _ebss;
extern void (*__preinit_array_start[])(void);
extern void (*__preinit_array_end[])(void);
extern void (*__init_array_start[])(void);
extern void (*__init_array_end[])(void);

int main(void);
void cella_board_exit(int status);
void cella_board_fault(uint32_t* stacked, uint32_t exc_return, int kind);
void Reset_Handler(void);
void Default_Handler(void);
void HardFault_Handler(void);
void MemManage_Handler(void);
void BusFault_Handler(void);
void UsageFault_Handler(void);
void SysTick_Handler(void) __attribute__((weak, alias("Default_Handler")));
void NMI_Handler(void) __attribute__((weak, alias("Default_Handler")));
void SVC_Handler(void) __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler(void) __attribute__((weak, alias("Default_Handler")));

__attribute__((section(".isr_vector"), used)) const uintptr_t cella_vector_table[16] = {
    (uintptr_t)&_estack,
    (uintptr_t)Reset_Handler,
    (uintptr_t)NMI_Handler,
    (uintptr_t)HardFault_Handler,
    (uintptr_t)MemManage_Handler,
    (uintptr_t)BusFault_Handler,
    (uintptr_t)UsageFault_Handler,
    0,
    0,
    0,
    0,
    (uintptr_t)SVC_Handler,
    0,
    0,
    (uintptr_t)PendSV_Handler,
    (uintptr_t)SysTick_Handler,
};

#define REG32(addr) (*(volatile uint32_t*)(addr))

void Reset_Handler(void) {
  /* FPU on (CP10/CP11 full access) before any floating-point instruction. */
  REG32(0xE000ED88u) |= 0xFu << 20;
  __asm volatile("dsb\n isb" ::: "memory");
  /* Precise MemManage, BusFault and UsageFault reports instead of escalation to HardFault. */
  REG32(0xE000ED24u) |= 7u << 16;

  const uint32_t* src = &_sidata;
  for (uint32_t* dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0u;

  /* Not __libc_init_array: with -nostartfiles it needs an _init that does not exist. */
  for (void (**f)(void) = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (void (**f)(void) = __init_array_start; f < __init_array_end; ++f) (*f)();

  cella_board_exit(main());
}

/* The fault handlers pass the stacked exception frame (MSP or PSP) to C. */
#define FAULT_ENTRY(name, kind)                                              \
  __attribute__((naked)) void name(void) {                                   \
    __asm volatile(                                                          \
        "tst lr, #4\n ite eq\n mrseq r0, msp\n mrsne r0, psp\n mov r1, lr\n" \
        "movs r2, #" #kind "\n b cella_board_fault\n");                      \
  }
FAULT_ENTRY(HardFault_Handler, 0)
FAULT_ENTRY(MemManage_Handler, 1)
FAULT_ENTRY(BusFault_Handler, 2)
FAULT_ENTRY(UsageFault_Handler, 3)

void Default_Handler(void) {
  cella_board_fault(0, 0, 4);
}
