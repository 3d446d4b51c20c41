/* Board file: STM32G0B1 (64 MHz max, 2 x FDCAN) (Cortex-M0+). Register addresses and fields from RM0444 rev 5.
 *
 * Clocks: the core runs from HSI16 (16 MHz, the reset clock; the node's work is a few
 * thousand cycles per 10 ms cycle). The FDCAN kernel clock is a 16 MHz crystal on HSE:
 * CAN at 1 Mbit/s needs better than the HSI's +-1 % over temperature, and 16 MHz gives
 * 16 time quanta per bit with prescaler 1.
 * Pins: FDCAN1 RX/TX on PA11/PA12 (AF9), FDCAN2 RX/TX on PB0/PB1 (AF3).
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
#define RCC_IOPENR REG(RCC_BASE + 0x34u)  /* GPIOAEN bit 0, GPIOBEN bit 1 */
#define RCC_APBENR1 REG(RCC_BASE + 0x3Cu) /* FDCANEN bit 12 */
#define RCC_CCIPR2 REG(RCC_BASE + 0x58u)  /* FDCANSEL bits 9:8, 10 = HSE */
#define GPIOA_BASE 0x50000000u
#define GPIOB_BASE 0x50000400u
#define FDCAN1_BASE 0x40006400u
#define FDCAN2_BASE 0x40006800u
#define SRAMCAN_BASE 0x4000B400u
#define SRAMCAN_INSTANCE_BYTES 0x350u
#define FDCAN_IRQ_0 21u /* TIM16_FDCAN_IT0: FDCAN1 and FDCAN2 line 0 */
#define FDCAN_IRQ_1 21u /* the same line: the ISR serves both instances */
#define HSE_SPINS 200000u /* a crystal starts in ~2 ms; at 16 MHz this is > 10 ms */

typedef struct {
    uint32_t base; /* GPIO port */
    uint8_t pin;
    uint8_t af;
} pin_af;

static const pin_af CAN_PINS[] = {
    {GPIOA_BASE, 11u, 9u}, /* FDCAN1_RX */
    {GPIOA_BASE, 12u, 9u}, /* FDCAN1_TX */
    {GPIOB_BASE, 0u, 3u},  /* FDCAN2_RX */
    {GPIOB_BASE, 1u, 3u},  /* FDCAN2_TX */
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
    RCC_CCIPR2 = (RCC_CCIPR2 & ~(3u << 8)) | (2u << 8);
    RCC_APBENR1 |= 1u << 12;
    RCC_IOPENR |= (1u << 0) | (1u << 1);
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
