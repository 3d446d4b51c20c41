/* Board file: STM32G474 (170 MHz max, FPU, 3 x FDCAN) (Cortex-M4F). Register addresses and fields from RM0440 rev 8.
 *
 * Clocks: the core runs from HSI16 (16 MHz, the reset clock; the node's work is a few
 * thousand cycles per 10 ms cycle). The FDCAN kernel clock is a 16 MHz crystal on HSE:
 * CAN at 1 Mbit/s needs better than the HSI's +-1 % over temperature, and 16 MHz gives
 * 16 time quanta per bit with prescaler 1.
 * Pins: FDCAN1 RX/TX on PA11/PA12 (AF9), FDCAN2 RX/TX on PB12/PB13 (AF9).
 * Not verified on hardware: this file is compiled and sized, not run (qemu has no model of
 * this part); the FDCAN driver itself is tested on qemu against a register image.
 */
#include "firmware/mcu/board.h"
#include "firmware/mcu/board_common.h"

#define CORE_HZ 16000000u
#define CAN_KERNEL_HZ 16000000u

#define REG(addr) (*(volatile uint32_t *)(addr))
#define RCC_BASE 0x40021000u
#define RCC_CR REG(RCC_BASE + 0x00u)
#define RCC_CR_HSEON (1u << 16)
#define RCC_CR_HSERDY (1u << 17)
#define RCC_AHB2ENR REG(RCC_BASE + 0x4Cu)  /* GPIOAEN bit 0, GPIOBEN bit 1 */
#define RCC_APB1ENR1 REG(RCC_BASE + 0x58u) /* FDCANEN bit 25 */
#define RCC_CCIPR REG(RCC_BASE + 0x88u)    /* FDCANSEL bits 25:24, 00 = HSE */
#define GPIOA_BASE 0x48000000u
#define GPIOB_BASE 0x48000400u
#define FDCAN1_BASE 0x40006400u
#define FDCAN2_BASE 0x40006800u
#define SRAMCAN_BASE 0x4000A400u
#define SRAMCAN_INSTANCE_BYTES 0x350u
#define FDCAN_IRQ_0 21u /* FDCAN1_IT0 */
#define FDCAN_IRQ_1 86u /* FDCAN2_IT0 */
#define HSE_SPINS 200000u /* a crystal starts in ~2 ms; at 16 MHz this is > 10 ms */

typedef struct {
    uint32_t base; /* GPIO port */
    uint8_t pin;
    uint8_t af;
} pin_af;

static const pin_af CAN_PINS[] = {
    {GPIOA_BASE, 11u, 9u}, /* FDCAN1_RX */
    {GPIOA_BASE, 12u, 9u}, /* FDCAN1_TX */
    {GPIOB_BASE, 12u, 9u}, /* FDCAN2_RX */
    {GPIOB_BASE, 13u, 9u}, /* FDCAN2_TX */
};

static void pin_set_af(const pin_af *p)
{
    volatile uint32_t *moder = (volatile uint32_t *)p->base;
    volatile uint32_t *afr = (volatile uint32_t *)(p->base + (p->pin < 8u ? 0x20u : 0x24u));
    const uint32_t shift4 = 4u * (p->pin % 8u);
    *afr = (*afr & ~(0xFu << shift4)) | ((uint32_t)p->af << shift4);
    *moder = (*moder & ~(3u << (2u * p->pin))) | (2u << (2u * p->pin)); /* alternate function */
}

int board_init(void)
{
    RCC_CR |= RCC_CR_HSEON;
    if (!core_wait_bits(&RCC_CR, RCC_CR_HSERDY, HSE_SPINS)) {
        return -1;
    }
    RCC_CCIPR &= ~(3u << 24);
    RCC_APB1ENR1 |= 1u << 25;
    RCC_AHB2ENR |= (1u << 0) | (1u << 1);
    for (uint32_t i = 0; i < sizeof CAN_PINS / sizeof CAN_PINS[0]; i++) {
        pin_set_af(&CAN_PINS[i]);
    }
    core_systick_start(CORE_HZ);
    return 0;
}

volatile uint32_t *board_can_regs(board_can k)
{
    return (volatile uint32_t *)(uintptr_t)(k == BOARD_CAN_CUFF ? FDCAN1_BASE : FDCAN2_BASE);
}

volatile uint32_t *board_can_mram(board_can k)
{
    return (volatile uint32_t *)(uintptr_t)(SRAMCAN_BASE + (uint32_t)k * SRAMCAN_INSTANCE_BYTES);
}

uint32_t board_can_clock_hz(void)
{
    return CAN_KERNEL_HZ;
}

uint32_t board_can_irq(board_can k)
{
    return k == BOARD_CAN_CUFF ? FDCAN_IRQ_0 : FDCAN_IRQ_1;
}

void board_can_irq_enable(board_can k)
{
    core_irq_enable(board_can_irq(k));
}

uint32_t board_time_us(void)
{
    return core_time_us(CORE_HZ);
}

void board_wait(void)
{
    core_wait();
}

_Noreturn void board_reset(void)
{
    core_reset();
}
