/* Cortex-M startup: vector table, RAM initialisation, FPU enable, then main().
 *
 * One file for every target of this folder (Cortex-M0+ product part, Cortex-M4F product part,
 * the MPS2 boards qemu runs the tests on): what differs is only the number of device interrupt
 * lines (MCU_IRQ_COUNT, set per target in mcu.mk) and whether there is an FPU to switch on
 * (__ARM_FP, set by the compiler for -mfloat-abi=hard).
 */
#include <stdint.h>
#include <string.h>

#include "firmware/mcu/startup.h"

#ifndef MCU_IRQ_COUNT
#error "MCU_IRQ_COUNT (device interrupt lines of the target) must be set by mcu.mk"
#endif

/* Symbols of the linker script (ld/sections.ld). */
extern uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[], _estack[];

int main(void);

void Reset_Handler(void);
void Default_Handler(void);

/* The handlers an image may provide; any it does not provide end in Default_Handler. */
#define MCU_WEAK_HANDLER(name) void name(void) __attribute__((weak, alias("Default_Handler")))
MCU_WEAK_HANDLER(NMI_Handler);
MCU_WEAK_HANDLER(HardFault_Handler);
MCU_WEAK_HANDLER(MemManage_Handler);
MCU_WEAK_HANDLER(BusFault_Handler);
MCU_WEAK_HANDLER(UsageFault_Handler);
MCU_WEAK_HANDLER(SVC_Handler);
MCU_WEAK_HANDLER(PendSV_Handler);
MCU_WEAK_HANDLER(SysTick_Handler);
MCU_WEAK_HANDLER(mcu_irq_handler);

typedef void (*mcu_vector)(void);

/* Entry 0 is the initial stack pointer, then the 15 system exceptions of ARMv6-M/ARMv7-M
 * (MemManage/BusFault/UsageFault are reserved on ARMv6-M and never taken there), then the
 * device interrupts. Device interrupts all go to one dispatcher that reads IPSR, so the table
 * size is the only per-device fact here. */
__attribute__((section(".isr_vector"), used)) const mcu_vector mcu_vectors[16u + MCU_IRQ_COUNT] = {
    [0] = (mcu_vector)(uintptr_t)_estack,
    [1] = Reset_Handler,
    [2] = NMI_Handler,
    [3] = HardFault_Handler,
    [4] = MemManage_Handler,
    [5] = BusFault_Handler,
    [6] = UsageFault_Handler,
    [11] = SVC_Handler,
    [14] = PendSV_Handler,
    [15] = SysTick_Handler,
    [16 ...(16u + MCU_IRQ_COUNT - 1u)] = mcu_irq_handler,
};

void Reset_Handler(void)
{
#if defined(__ARM_FP)
    /* CPACR: full access to CP10/CP11 before the first FP instruction (which may be in the
     * memcpy below once the compiler vectorises it). */
    volatile uint32_t *const cpacr = (volatile uint32_t *)0xE000ED88u;
    *cpacr |= (0xFu << 20);
    __asm__ volatile("dsb\n\tisb" ::: "memory");
#endif
    const size_t data_len = (size_t)((uintptr_t)_edata - (uintptr_t)_sdata);
    const size_t bss_len = (size_t)((uintptr_t)_ebss - (uintptr_t)_sbss);
    if ((uintptr_t)_sidata != (uintptr_t)_sdata) {
        memcpy(_sdata, _sidata, data_len);
    }
    memset(_sbss, 0, bss_len);
    const int rc = main();
    mcu_fault(MCU_FAULT_MAIN_RETURNED, (uint32_t)rc);
}

void Default_Handler(void)
{
    uint32_t ipsr;
    __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
    mcu_fault(MCU_FAULT_EXCEPTION, ipsr & 0x1FFu);
}
