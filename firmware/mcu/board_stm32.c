/* The board API (board.h) for the STM32 parts, from the part's description (board_stm32.h).
 * Not verified on hardware: compiled and sized, not run (qemu has no model of these parts);
 * the FDCAN driver itself is tested on qemu against a register image. */
#include "firmware/mcu/board_stm32.h"

#include "firmware/mcu/board_common.h"

#define REG(addr) (*(volatile uint32_t *)(addr))
/* RCC_CR: the same address and bits on G0 (RM0444) and G4 (RM0440) */
#define RCC_CR        REG(0x40021000u)
#define RCC_CR_HSEON  (1u << 16)
#define RCC_CR_HSERDY (1u << 17)
#define HSE_SPINS     200000u /* a crystal starts in ~2 ms; at 16 MHz this is > 10 ms */

static void pin_set_af(const stm32_pin_af *p)
{
    volatile uint32_t *moder = (volatile uint32_t *)p->gpio_base;
    volatile uint32_t *afr = (volatile uint32_t *)(p->gpio_base + (p->pin < 8u ? 0x20u : 0x24u));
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
    STM32_PART.can_clocks_enable();
    for (uint32_t i = 0; i < STM32_PART.n_can_pins; i++) {
        pin_set_af(&STM32_PART.can_pins[i]);
    }
    core_systick_start(STM32_PART.core_hz);
    return 0;
}

volatile uint32_t *board_can_regs(board_can k)
{
    return (volatile uint32_t *)(uintptr_t)STM32_PART.fdcan_base[k];
}

volatile uint32_t *board_can_mram(board_can k)
{
    return (volatile uint32_t *)(uintptr_t)(STM32_PART.sramcan_base +
                                            (uint32_t)k * STM32_PART.sramcan_instance_bytes);
}

uint32_t board_can_clock_hz(void)
{
    return STM32_PART.can_kernel_hz;
}

uint32_t board_can_irq(board_can k)
{
    return STM32_PART.fdcan_irq[k];
}

void board_can_irq_enable(board_can k)
{
    core_irq_enable(board_can_irq(k));
}

uint32_t board_time_us(void)
{
    return core_time_us(STM32_PART.core_hz);
}

void board_wait(void)
{
    core_wait();
}

_Noreturn void board_reset(void)
{
    core_reset();
}
