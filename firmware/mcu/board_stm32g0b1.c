/* Board file: STM32G0B1 (64 MHz max, 2 x FDCAN) (Cortex-M0+). Register addresses and fields
 * from RM0444 rev 5.
 *
 * Clocks: the core runs from HSI16 (16 MHz, the reset clock; the node's work is a few
 * thousand cycles per 10 ms cycle). The FDCAN kernel clock is a 16 MHz crystal on HSE:
 * CAN at 1 Mbit/s needs better than the HSI's +-1 % over temperature, and 16 MHz gives
 * 16 time quanta per bit with prescaler 1.
 * Pins: FDCAN1 RX/TX on PA11/PA12 (AF9), FDCAN2 RX/TX on PB0/PB1 (AF3).
 * The board API itself is board_stm32.c (shared with the other part); this file describes the part.
 */
#include "firmware/mcu/board_stm32.h"

#define REG(addr)              (*(volatile uint32_t *)(addr))
#define RCC_BASE               0x40021000u
#define RCC_IOPENR             REG(RCC_BASE + 0x34u) /* GPIOAEN bit 0, GPIOBEN bit 1 */
#define RCC_APBENR1            REG(RCC_BASE + 0x3Cu) /* FDCANEN bit 12 */
#define RCC_CCIPR2             REG(RCC_BASE + 0x58u) /* FDCANSEL bits 9:8, 10 = HSE */
#define CORE_HZ                16000000u
#define CAN_KERNEL_HZ          16000000u
#define GPIOA_BASE             0x50000000u
#define GPIOB_BASE             0x50000400u
#define FDCAN1_BASE            0x40006400u
#define FDCAN2_BASE            0x40006800u
#define SRAMCAN_BASE           0x4000B400u
#define SRAMCAN_INSTANCE_BYTES 0x350u
#define FDCAN_IRQ_0            21u /* TIM16_FDCAN_IT0: FDCAN1 and FDCAN2 line 0 */
#define FDCAN_IRQ_1            21u /* the same line: the ISR serves both instances */

static const stm32_pin_af CAN_PINS[] = {
    {GPIOA_BASE, 11u, 9u}, /* FDCAN1_RX */
    {GPIOA_BASE, 12u, 9u}, /* FDCAN1_TX */
    {GPIOB_BASE, 0u, 3u},  /* FDCAN2_RX */
    {GPIOB_BASE, 1u, 3u},  /* FDCAN2_TX */
};

static void can_clocks_enable(void)
{
    RCC_CCIPR2 = (RCC_CCIPR2 & ~(3u << 8)) | (2u << 8);
    RCC_APBENR1 |= 1u << 12;
    RCC_IOPENR |= (1u << 0) | (1u << 1);
}

STM32_PART_DEFINE(CAN_PINS, can_clocks_enable);
