/* Board file: STM32G474 (170 MHz max, FPU, 3 x FDCAN) (Cortex-M4F). Register addresses and
 * fields from RM0440 rev 8.
 *
 * Clocks: the core runs from HSI16 (16 MHz, the reset clock; the node's work is a few
 * thousand cycles per 10 ms cycle). The FDCAN kernel clock is a 16 MHz crystal on HSE:
 * CAN at 1 Mbit/s needs better than the HSI's +-1 % over temperature, and 16 MHz gives
 * 16 time quanta per bit with prescaler 1.
 * Pins: FDCAN1 RX/TX on PA11/PA12 (AF9), FDCAN2 RX/TX on PB12/PB13 (AF9).
 * The board API itself is board_stm32.c (shared with the other part); this file describes the part.
 */
#include "firmware/mcu/board_stm32.h"

#define REG(addr)              (*(volatile uint32_t *)(addr))
#define RCC_BASE               0x40021000u
#define RCC_AHB2ENR            REG(RCC_BASE + 0x4Cu) /* GPIOAEN bit 0, GPIOBEN bit 1 */
#define RCC_APB1ENR1           REG(RCC_BASE + 0x58u) /* FDCANEN bit 25 */
#define RCC_CCIPR              REG(RCC_BASE + 0x88u) /* FDCANSEL bits 25:24, 00 = HSE */
#define CORE_HZ                16000000u
#define CAN_KERNEL_HZ          16000000u
#define GPIOA_BASE             0x48000000u
#define GPIOB_BASE             0x48000400u
#define FDCAN1_BASE            0x40006400u
#define FDCAN2_BASE            0x40006800u
#define SRAMCAN_BASE           0x4000A400u
#define SRAMCAN_INSTANCE_BYTES 0x350u
#define FDCAN_IRQ_0            21u /* FDCAN1_IT0 */
#define FDCAN_IRQ_1            86u /* FDCAN2_IT0 */

static const stm32_pin_af CAN_PINS[] = {
    {GPIOA_BASE, 11u, 9u}, /* FDCAN1_RX */
    {GPIOA_BASE, 12u, 9u}, /* FDCAN1_TX */
    {GPIOB_BASE, 12u, 9u}, /* FDCAN2_RX */
    {GPIOB_BASE, 13u, 9u}, /* FDCAN2_TX */
};

static void can_clocks_enable(void)
{
    RCC_CCIPR &= ~(3u << 24);
    RCC_APB1ENR1 |= 1u << 25;
    RCC_AHB2ENR |= (1u << 0) | (1u << 1);
}

STM32_PART_DEFINE(CAN_PINS, can_clocks_enable);
