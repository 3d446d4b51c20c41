/* Cortex-M core helpers shared by the board files (board_common.c). */
#ifndef FIRMWARE_MCU_BOARD_COMMON_H
#define FIRMWARE_MCU_BOARD_COMMON_H
#include <stdint.h>

void core_systick_start(uint32_t core_clock_hz);
uint32_t core_time_us(uint32_t core_clock_hz);
void core_irq_enable(uint32_t irq);
void core_wait(void);
_Noreturn void core_reset(void);

/* Bounded wait for a ready flag; false on timeout. */
static inline int core_wait_bits(volatile const uint32_t *reg, uint32_t mask, uint32_t spins)
{
    for (uint32_t i = 0; i < spins; i++) {
        if ((*reg & mask) == mask) {
            return 1;
        }
    }
    return 0;
}

#endif
