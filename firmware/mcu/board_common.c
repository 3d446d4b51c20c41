/* Cortex-M core pieces both boards share: SysTick time base, NVIC, reset. ARMv6-M and ARMv7-M
 * agree on these registers (ARM DDI 0419 / DDI 0403, "System Control Space"). */
#include "firmware/mcu/board_common.h"

#define SYST_CSR  (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR  (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR  (*(volatile uint32_t *)0xE000E018u)
#define NVIC_ISER ((volatile uint32_t *)0xE000E100u)
#define SCB_AIRCR (*(volatile uint32_t *)0xE000ED0Cu)

static volatile uint32_t systick_ms;
static uint32_t systick_reload;

void SysTick_Handler(void);
void SysTick_Handler(void)
{
    systick_ms++;
}

void core_systick_start(uint32_t core_clock_hz)
{
    systick_reload = core_clock_hz / 1000u - 1u; /* 1 kHz: <= 2^24 for any clock < 16.7 GHz */
    SYST_RVR = systick_reload;
    SYST_CVR = 0u;
    SYST_CSR = 0x7u; /* processor clock, interrupt, enable */
}

uint32_t core_time_us(uint32_t core_clock_hz)
{
    /* Read ms, the down-counter, then ms again: if the ms tick moved in between, the counter
     * wrapped and the second reading pairs with a fresh count. Bounded to two passes. */
    uint32_t ms, val;
    for (uint32_t pass = 0;; pass++) {
        ms = systick_ms;
        val = SYST_CVR;
        if (systick_ms == ms || pass == 1u) {
            break;
        }
    }
    const uint32_t ticks_per_us = core_clock_hz / 1000000u;
    return ms * 1000u + (systick_reload - val) / ticks_per_us;
}

void core_irq_enable(uint32_t irq)
{
    NVIC_ISER[irq / 32u] = 1u << (irq % 32u);
}

void core_wait(void)
{
    __asm__ volatile("dsb\n\twfi" ::: "memory");
}

_Noreturn void core_reset(void)
{
    __asm__ volatile("dsb" ::: "memory");
    SCB_AIRCR = (0x05FAu << 16) | (1u << 2); /* VECTKEY, SYSRESETREQ */
    __asm__ volatile("dsb" ::: "memory");
    for (;;) {
        __asm__ volatile("nop");
    }
}
