/* startup.c - reset and vector table for the Cortex-M4F harness (ARMv7-M ARM B1.5.3:
 * word 0 the initial stack pointer, word 1 the reset handler, then the exceptions).
 * Reset enables the FPU (CP10/CP11 full access in CPACR, B3.2.20) before any floating
 * point instruction, copies .data from its load address, zeroes .bss, runs main. */
#include <stdint.h>

extern uint32_t __stack_top[], __data_load[], __data_start[], __data_end[], __bss_start[],
    __bss_end[];
int main(void);
void fwt_exit(int ok);
void Reset_Handler(void);
void Fault_Handler(void);

void Fault_Handler(void)
{
    fwt_exit(0); /* any fault ends the run with a failure (QEMU exit status 1) */
}

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))(uintptr_t)__stack_top, Reset_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, 0, 0, 0, 0, Fault_Handler, Fault_Handler, 0,
    Fault_Handler, Fault_Handler};

void Reset_Handler(void)
{
    volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
    *cpacr |= 0xFu << 20;
    __asm__ volatile("dsb\n isb" ::: "memory");
    for (uint32_t *s = __data_load, *d = __data_start; d < __data_end;)
        *d++ = *s++;
    for (uint32_t *d = __bss_start; d < __bss_end;)
        *d++ = 0;
    fwt_exit(main() == 0);
}
