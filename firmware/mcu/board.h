/* board: what differs between the two product parts (clocks, pins, peripheral addresses,
 * interrupt lines). board_stm32g0b1.c (Cortex-M0+) and board_stm32g474.c (Cortex-M4F)
 * implement it; mcu_main.c and mcu_hal.c are the same for both. */
#ifndef FIRMWARE_MCU_BOARD_H
#define FIRMWARE_MCU_BOARD_H
#include <stdint.h>

/* The two FDCAN instances the node uses. */
typedef enum {
    BOARD_CAN_CUFF = 0, /* the cuff bus (FDCAN1) */
    BOARD_CAN_STIM = 1, /* the stimulus bus of a HIL rig (FDCAN2) */
    BOARD_CAN_COUNT = 2
} board_can;

/* Clocks, FDCAN clocks and pins, SysTick at 1 kHz; returns 0, or -1 if the crystal does
 * not start (the node then stays in reset-and-retry via mcu_fault). */
int board_init(void);
volatile uint32_t *board_can_regs(board_can k);
volatile uint32_t *board_can_mram(board_can k);
uint32_t board_can_clock_hz(void);
/* The instance's line-0 interrupt number (IPSR - 16); instances may share one. */
uint32_t board_can_irq(board_can k);
/* Let the instance's line-0 interrupt through the NVIC. */
void board_can_irq_enable(board_can k);
/* Microseconds since board_init, wrapping at 2^32 (a 71.6-minute wrap: callers use only
 * differences). */
uint32_t board_time_us(void);
/* Sleep until the next interrupt. */
void board_wait(void);
/* Reset the part (SCB AIRCR.SYSRESETREQ). */
_Noreturn void board_reset(void);

#endif
