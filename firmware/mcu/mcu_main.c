/* The Cortex-M cuff node: board bring-up, the HAL on FDCAN, then the firmware's main loop
 * (fw_app_step with the elapsed microseconds), sleeping between interrupts.
 * The cuff number is fixed at build time (MCU_CUFF, default 1: a 12-module cuff, the
 * largest, so the size figures are the worst case). */
#include <stdint.h>

#include "cuff_desc.h"
#include "firmware/mcu/board.h"
#include "firmware/mcu/fdcan.h"
#include "firmware/mcu/mcu_hal.h"
#include "firmware/mcu/startup.h"
#include "firmware/node/fw_app.h"

#ifndef MCU_CUFF
#define MCU_CUFF 1
#endif
_Static_assert(MCU_CUFF >= 1 && MCU_CUFF <= CUFF_COUNT,
               "MCU_CUFF must name a cuff of proto/cuffs.json");

static mcu_hal node_hal;
static fw_hal hal;
static fw_app app;

void mcu_irq_handler(void);
void mcu_irq_handler(void)
{
    uint32_t ipsr;
    __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
    const uint32_t irq = (ipsr & 0x1FFu) - 16u;
    int served = 0;
    /* On the STM32G0 both instances share one line: serve every instance on it. */
    if (irq == board_can_irq(BOARD_CAN_CUFF)) {
        fdcan_isr(&node_hal.cuff);
        served = 1;
    }
    if (irq == board_can_irq(BOARD_CAN_STIM)) {
        fdcan_isr(&node_hal.stim);
        served = 1;
    }
    if (!served) {
        mcu_fault(MCU_FAULT_EXCEPTION, ipsr & 0x1FFu); /* nothing else is ever enabled */
    }
}

_Noreturn void mcu_fault(mcu_fault_kind kind, uint32_t detail)
{
    /* No one to tell on the part: reset, and the host sees the node boot again (its
     * heartbeat restarts in BOOT, uptime from 0). */
    (void)kind;
    (void)detail;
    board_reset();
}

/* newlib's assert() ends here: an invariant of our own broke, so restart the node. */
_Noreturn void __assert_func(const char *file, int line, const char *func, const char *expr);
_Noreturn void __assert_func(const char *file, int line, const char *func, const char *expr)
{
    (void)file;
    (void)func;
    (void)expr;
    mcu_fault(MCU_FAULT_ASSERT, (uint32_t)line);
}

int main(void)
{
    if (board_init() != 0) {
        mcu_fault(MCU_FAULT_EXCEPTION, 0u); /* crystal did not start: retry from reset */
    }
    const cuff_desc *d = &CUFF_DESC[MCU_CUFF - 1];
    volatile uint32_t *const regs[2] = {board_can_regs(BOARD_CAN_CUFF),
                                        board_can_regs(BOARD_CAN_STIM)};
    volatile uint32_t *const mram[2] = {board_can_mram(BOARD_CAN_CUFF),
                                        board_can_mram(BOARD_CAN_STIM)};
    if (mcu_hal_init(&node_hal, d->node_id, d->module_count, regs, mram, board_can_clock_hz()) !=
        FW_HAL_OK) {
        mcu_fault(MCU_FAULT_EXCEPTION, 0u);
    }
    mcu_hal_bind(&node_hal, &hal);
    fw_app_init(&app, &hal, (uint8_t)MCU_CUFF);
    board_can_irq_enable(BOARD_CAN_CUFF);
    board_can_irq_enable(BOARD_CAN_STIM);
    uint32_t last_us = board_time_us();
    for (;;) {
        const uint32_t now_us = board_time_us();
        fw_app_step(&app, now_us - last_us); /* unsigned difference: correct across the wrap */
        last_us = now_us;
        fdcan_tx_kick(&node_hal.cuff);
        board_wait(); /* SysTick (1 kHz) or a CAN interrupt wakes the loop */
    }
}
