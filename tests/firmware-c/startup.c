/* Start-up of the C firmware image: the vector table, the reset handler (FPU on, .data
 * copied, .bss zeroed, main called) and a hard-fault handler that reports over
 * semihosting and exits. */
#include <stdint.h>

#include "semihosting.h"

extern uint32_t _data_load, _data_start, _data_end, _bss_start, _bss_end, _stack_top;
int main(void);

void Reset_Handler(void);
void HardFault_Handler(void);
void Default_Handler(void);

/* One entry of the vector table: the initial stack pointer or a handler. */
typedef union {
    uint32_t *stack;
    void (*handler)(void);
} vector;

/* The initial stack pointer, then the 15 system exceptions (reset first). */
__attribute__((section(".vectors"), used)) static const vector vectors[16] = {
    {.stack = &_stack_top},
    {.handler = Reset_Handler},
    {.handler = Default_Handler}, /* NMI */
    {.handler = HardFault_Handler},
    {.handler = Default_Handler}, /* MemManage */
    {.handler = Default_Handler}, /* BusFault */
    {.handler = Default_Handler}, /* UsageFault */
    {0},
    {0},
    {0},
    {0},
    {.handler = Default_Handler}, /* SVCall */
    {.handler = Default_Handler}, /* DebugMonitor */
    {0},
    {.handler = Default_Handler}, /* PendSV */
    {.handler = Default_Handler}, /* SysTick */
};

void Reset_Handler(void)
{
    volatile uint32_t *const cpacr = (volatile uint32_t *)0xe000ed88u;
    uint32_t *src = &_data_load, *dst = &_data_start;
    /* full access to CP10 and CP11 (the FPU) before any floating-point instruction */
    *cpacr |= 0xfu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    while (dst < &_data_end) {
        *dst++ = *src++;
    }
    for (dst = &_bss_start; dst < &_bss_end;) {
        *dst++ = 0;
    }
    semihosting_exit(main() == 0);
}

void HardFault_Handler(void)
{
    semihosting_write0("hard fault\n");
    semihosting_exit(0);
}

void Default_Handler(void)
{
    semihosting_write0("unexpected exception\n");
    semihosting_exit(0);
}
