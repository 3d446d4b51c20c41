/* What one STM32 part tells the shared board code (board_stm32.c): its clocks, where its
 * FDCAN instances, their message RAM and interrupt lines are, the CAN pins, and how its RCC
 * turns the FDCAN and GPIO clocks on. The G0 and G4 families agree on everything else the
 * node touches (RCC_CR's HSE bits, the GPIO MODER/AFR layout, the FDCAN block itself). */
#ifndef FIRMWARE_MCU_BOARD_STM32_H
#define FIRMWARE_MCU_BOARD_STM32_H
#include <stdint.h>

#include "firmware/mcu/board.h"

typedef struct {
    uint32_t gpio_base; /* GPIO port */
    uint8_t pin;
    uint8_t af; /* alternate-function number */
} stm32_pin_af;

typedef struct {
    uint32_t core_hz;                     /* core clock after reset (HSI16) */
    uint32_t can_kernel_hz;               /* FDCAN kernel clock (the HSE crystal) */
    uint32_t fdcan_base[BOARD_CAN_COUNT]; /* FDCAN1, FDCAN2 register blocks */
    uint32_t sramcan_base;                /* message RAM of FDCAN1; FDCAN2's follows */
    uint32_t sramcan_instance_bytes;
    uint32_t fdcan_irq[BOARD_CAN_COUNT]; /* line-0 interrupt numbers */
    const stm32_pin_af *can_pins;        /* RX/TX of both instances */
    uint32_t n_can_pins;
    void (*can_clocks_enable)(void); /* FDCAN kernel clock on HSE, FDCAN and GPIO clocks */
} stm32_part;

/* Defined by the part's board file (board_stm32g0b1.c, board_stm32g474.c), which names its
 * constants CORE_HZ, CAN_KERNEL_HZ, FDCAN1_BASE, FDCAN2_BASE, SRAMCAN_BASE,
 * SRAMCAN_INSTANCE_BYTES, FDCAN_IRQ_0, FDCAN_IRQ_1 and then says
 * STM32_PART_DEFINE(its pin table, its clock-enable function). */
extern const stm32_part STM32_PART;
#define STM32_PART_DEFINE(pins, clocks_enable)            \
    const stm32_part STM32_PART = {                       \
        .core_hz = CORE_HZ,                               \
        .can_kernel_hz = CAN_KERNEL_HZ,                   \
        .fdcan_base = {FDCAN1_BASE, FDCAN2_BASE},         \
        .sramcan_base = SRAMCAN_BASE,                     \
        .sramcan_instance_bytes = SRAMCAN_INSTANCE_BYTES, \
        .fdcan_irq = {FDCAN_IRQ_0, FDCAN_IRQ_1},          \
        .can_pins = (pins),                               \
        .n_can_pins = sizeof(pins) / sizeof((pins)[0]),   \
        .can_clocks_enable = (clocks_enable),             \
    }

#endif
