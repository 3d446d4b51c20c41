/* FDCAN driver (firmware/mcu/fdcan.c) against a RAM image of the register block and message
 * RAM: the test plays the controller's part (fill levels, put/get indices, flags) and checks
 * what the driver writes. Runs on the host under cmocka and, unchanged, on the Cortex-M
 * targets under qemu (tools/mcu-test). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "firmware/mcu/fdcan.h"

static uint32_t regs[FDCAN_REG_SPAN / 4u];
static uint32_t mram[FDCAN_MRAM_WORDS];
static fdcan_dev dev;

#define REG(off) regs[(off) / 4u]

static fdcan_settings settings_1mbit(void)
{
    fdcan_settings s = {
        .kernel_clock_hz = 16000000u, .bitrate_bps = 1000000u, .sample_point_pm = 875u};
    return s;
}

static int setup(void **state)
{
    (void)state;
    memset(regs, 0, sizeof regs);
    memset(mram, 0xA5, sizeof mram); /* garbage, as after power-up */
    const fdcan_settings s = settings_1mbit();
    return fdcan_init(&dev, regs, mram, &s) == FW_HAL_OK ? 0 : -1;
}

static void test_timing_16mhz_1mbit(void **state)
{
    (void)state;
    fdcan_timing t;
    assert_true(fdcan_timing_calc(16000000u, 1000000u, 875u, &t));
    assert_int_equal(t.prescaler, 1);
    assert_int_equal(t.tseg1_tq, 13); /* sample point (1 + 13) / 16 = 87.5 % */
    assert_int_equal(t.tseg2_tq, 2);
    assert_int_equal(t.sjw_tq, 2);
}

static void test_timing_other_clocks(void **state)
{
    (void)state;
    static const uint32_t clocks[] = {16000000u, 48000000u, 64000000u, 80000000u, 170000000u};
    static const uint32_t rates[] = {1000000u, 500000u, 250000u, 125000u};
    for (size_t c = 0; c < sizeof clocks / sizeof clocks[0]; c++) {
        for (size_t r = 0; r < sizeof rates / sizeof rates[0]; r++) {
            fdcan_timing t;
            assert_true(fdcan_timing_calc(clocks[c], rates[r], 800u, &t));
            const uint32_t tq = 1u + t.tseg1_tq + t.tseg2_tq;
            assert_in_range(tq, 8, 25);
            assert_int_equal((uint64_t)tq * t.prescaler * rates[r], clocks[c]);
            /* Within half a quantum of the requested sample point. */
            const uint32_t sp_pm = (1000u * (1u + t.tseg1_tq)) / tq;
            assert_in_range(sp_pm, 800u - 500u / tq - 1u, 800u + 500u / tq + 1u);
            assert_in_range(t.tseg2_tq, 2, 128);
        }
    }
}

static void test_timing_impossible(void **state)
{
    (void)state;
    fdcan_timing t;
    assert_false(fdcan_timing_calc(7000000u, 1000000u, 875u, &t)); /* < 8 tq per bit */
    assert_false(fdcan_timing_calc(16000000u, 0u, 875u, &t));
    assert_false(fdcan_timing_calc(16000000u, 1000000u, 990u, &t)); /* absurd sample point */
    assert_false(fdcan_timing_calc(16000000u, 1000000u, 875u, NULL));
}

static void test_init_registers(void **state)
{
    (void)state;
    /* NBTP: NSJW-1 at 25, NBRP-1 at 16, NTSEG1-1 at 8, NTSEG2-1 at 0. */
    assert_int_equal(REG(FDCAN_NBTP), (1u << 25) | (0u << 16) | (12u << 8) | 1u);
    assert_int_equal(REG(FDCAN_CCCR) &
                         (FDCAN_CCCR_INIT | FDCAN_CCCR_FDOE | FDCAN_CCCR_BRSE | FDCAN_CCCR_DAR),
                     0);
    assert_int_equal(REG(FDCAN_ILE), FDCAN_ILE_EINT0);
    assert_int_equal(REG(FDCAN_IE) & (FDCAN_IR_RF0N | FDCAN_IR_RF0L | FDCAN_IR_TC | FDCAN_IR_BO),
                     FDCAN_IR_RF0N | FDCAN_IR_RF0L | FDCAN_IR_TC | FDCAN_IR_BO);
    /* No filters: accept all standard, reject extended and remote. */
    assert_int_equal(REG(FDCAN_RXGFC), (2u << 2) | 3u);
    for (size_t w = 0; w < FDCAN_MRAM_WORDS; w++) {
        assert_int_equal(mram[w], 0);
    }
}

static void test_init_filters(void **state)
{
    (void)state;
    fdcan_settings s = settings_1mbit();
    s.n_filters = 2;
    s.filters[0].code = 0x080;
    s.filters[0].mask = 0x7FF;
    s.filters[1].code = 0x0A1;
    s.filters[1].mask = 0x7FF;
    assert_int_equal(fdcan_init(&dev, regs, mram, &s), FW_HAL_OK);
    assert_int_equal(mram[0], (2u << 30) | (1u << 27) | (0x080u << 16) | 0x7FFu);
    assert_int_equal(mram[1], (2u << 30) | (1u << 27) | (0x0A1u << 16) | 0x7FFu);
    assert_int_equal(REG(FDCAN_RXGFC), (2u << 16) | (2u << 4) | (2u << 2) | 3u);
    s.n_filters = FDCAN_STD_FILTERS + 1u;
    assert_int_equal(fdcan_init(&dev, regs, mram, &s), FW_HAL_ERROR);
    s = settings_1mbit();
    s.kernel_clock_hz = 7000000u;
    assert_int_equal(fdcan_init(&dev, regs, mram, &s), FW_HAL_ERROR);
}

static fw_can_frame frame_n(uint32_t n)
{
    fw_can_frame f = {.id = 0x210u + n, .dlc = 8};
    for (uint32_t b = 0; b < 8u; b++) {
        f.data[b] = (uint8_t)(n * 16u + b);
    }
    return f;
}

static void check_tx_element(uint32_t idx, const fw_can_frame *f)
{
    const uint32_t *e = &mram[FDCAN_MRAM_TXBUF + idx * FDCAN_ELEM_WORDS];
    assert_int_equal(e[0], f->id << 18);
    assert_int_equal(e[1], (uint32_t)f->dlc << 16);
    assert_int_equal(e[2],
                     f->data[0] | f->data[1] << 8 | f->data[2] << 16 | (uint32_t)f->data[3] << 24);
    assert_int_equal(e[3],
                     f->data[4] | f->data[5] << 8 | f->data[6] << 16 | (uint32_t)f->data[7] << 24);
}

static void test_tx_fills_fifo_in_order(void **state)
{
    (void)state;
    REG(FDCAN_TXFQS) = FDCAN_TXFQS_TFQF; /* hardware full: frames stay in the ring */
    fw_can_frame f[5];
    for (uint32_t n = 0; n < 5u; n++) {
        f[n] = frame_n(n);
        assert_int_equal(fdcan_send(&dev, &f[n]), FW_HAL_OK);
    }
    assert_int_equal(REG(FDCAN_TXBAR), 0);
    /* Three free, put index 1: buffers 1, 2, 0 in that order. */
    REG(FDCAN_TXFQS) = 3u | (1u << 16);
    fdcan_tx_kick(&dev);
    assert_int_equal(REG(FDCAN_TXBAR), 0x7);
    check_tx_element(1, &f[0]);
    check_tx_element(2, &f[1]);
    check_tx_element(0, &f[2]);
    /* One free at put index 2: the fourth frame only. */
    REG(FDCAN_TXFQS) = 1u | (2u << 16);
    fdcan_tx_kick(&dev);
    assert_int_equal(REG(FDCAN_TXBAR), 1u << 2);
    check_tx_element(2, &f[3]);
    REG(FDCAN_TXFQS) = 3u | (0u << 16);
    fdcan_tx_kick(&dev);
    assert_int_equal(REG(FDCAN_TXBAR), 1u << 0);
    check_tx_element(0, &f[4]);
    assert_int_equal(dev.stats.tx_frames, 5);
    /* Ring empty: a kick writes nothing. */
    REG(FDCAN_TXBAR) = 0;
    fdcan_tx_kick(&dev);
    assert_int_equal(REG(FDCAN_TXBAR), 0);
}

static void test_tx_short_dlc_and_bad_frames(void **state)
{
    (void)state;
    REG(FDCAN_TXFQS) = 3u;
    fw_can_frame f = {.id = 0x080, .dlc = 4, .data = {1, 2, 3, 4, 0xEE, 0xEE, 0xEE, 0xEE}};
    assert_int_equal(fdcan_send(&dev, &f), FW_HAL_OK);
    const uint32_t *e = &mram[FDCAN_MRAM_TXBUF];
    assert_int_equal(e[1], 4u << 16);
    assert_int_equal(e[2], 0x04030201u);
    assert_int_equal(e[3], 0); /* bytes past the DLC are not leaked from the caller */
    fw_can_frame bad = {.id = 0x800, .dlc = 1};
    assert_int_equal(fdcan_send(&dev, &bad), FW_HAL_ERROR);
    bad.id = 0x7FF;
    bad.dlc = 9;
    assert_int_equal(fdcan_send(&dev, &bad), FW_HAL_ERROR);
    assert_int_equal(dev.stats.tx_frames, 1);
}

static void test_tx_busy_when_ring_full(void **state)
{
    (void)state;
    REG(FDCAN_TXFQS) = FDCAN_TXFQS_TFQF;
    const fw_can_frame f = frame_n(1);
    for (uint32_t n = 0; n < FDCAN_TX_RING; n++) {
        assert_int_equal(fdcan_send(&dev, &f), FW_HAL_OK);
    }
    assert_int_equal(fdcan_send(&dev, &f), FW_HAL_BUSY);
    assert_int_equal(dev.stats.tx_busy, 1);
    /* The hardware sends three; the ring has room for exactly three more. */
    REG(FDCAN_TXFQS) = 3u;
    fdcan_tx_kick(&dev);
    assert_int_equal(dev.stats.tx_frames, 3);
    REG(FDCAN_TXFQS) = FDCAN_TXFQS_TFQF;
    for (uint32_t n = 0; n < 3u; n++) {
        assert_int_equal(fdcan_send(&dev, &f), FW_HAL_OK);
    }
    assert_int_equal(fdcan_send(&dev, &f), FW_HAL_BUSY);
    assert_int_equal(dev.stats.tx_busy, 2);
}

static void put_rx(uint32_t idx, uint32_t r0, uint32_t r1, uint32_t w2, uint32_t w3)
{
    uint32_t *e = &mram[FDCAN_MRAM_RXF0 + idx * FDCAN_ELEM_WORDS];
    e[0] = r0;
    e[1] = r1;
    e[2] = w2;
    e[3] = w3;
}

static void test_rx_wraps_fifo_and_acks_last(void **state)
{
    (void)state;
    put_rx(2, 0x080u << 18, 4u << 16, 0x44332211u, 0xFFFFFFFFu);
    put_rx(0, 0x7A1u << 18, 8u << 16, 0x03020100u, 0x07060504u);
    REG(FDCAN_RXF0S) = 2u | (2u << 8);
    REG(FDCAN_RXF0A) = 0xFFu;
    REG(FDCAN_IR) = FDCAN_IR_RF0N;
    fdcan_isr(&dev);
    assert_int_equal(REG(FDCAN_RXF0A), 0); /* last element read: index 0 */
    fw_can_frame f;
    uint32_t lost = 99;
    assert_int_equal(fdcan_recv(&dev, &f, &lost), FW_HAL_OK);
    assert_int_equal(lost, 0);
    assert_int_equal(f.id, 0x080);
    assert_int_equal(f.dlc, 4);
    assert_int_equal(f.data[0], 0x11);
    assert_int_equal(f.data[3], 0x44);
    assert_int_equal(fdcan_recv(&dev, &f, NULL), FW_HAL_OK);
    assert_int_equal(f.id, 0x7A1);
    for (uint32_t b = 0; b < 8u; b++) {
        assert_int_equal(f.data[b], b);
    }
    assert_int_equal(fdcan_recv(&dev, &f, NULL), FW_HAL_EMPTY);
    assert_int_equal(dev.stats.rx_frames, 2);
}

static void test_rx_rejects_foreign_elements(void **state)
{
    (void)state;
    put_rx(0, (1u << 30) | 0x123u, 8u << 16, 0, 0);         /* extended id */
    put_rx(1, (1u << 29) | (0x100u << 18), 0, 0, 0);        /* remote frame */
    put_rx(2, 0x100u << 18, (1u << 21) | (8u << 16), 0, 0); /* FD frame */
    REG(FDCAN_RXF0S) = 3u;
    REG(FDCAN_IR) = FDCAN_IR_RF0N;
    fdcan_isr(&dev);
    assert_int_equal(dev.stats.rx_bad, 3);
    assert_int_equal(REG(FDCAN_RXF0A), 2); /* still released */
    fw_can_frame f;
    assert_int_equal(fdcan_recv(&dev, &f, NULL), FW_HAL_EMPTY);
    /* Classical DLC 9..15 is not a cuff-bus frame either. */
    put_rx(0, 0x100u << 18, 9u << 16, 0, 0);
    REG(FDCAN_RXF0S) = 1u;
    fdcan_isr(&dev);
    assert_int_equal(dev.stats.rx_bad, 4);
}

static void test_rx_overrun_counted_once(void **state)
{
    (void)state;
    put_rx(0, 0x200u << 18, 1u << 16, 0, 0);
    put_rx(1, 0x201u << 18, 1u << 16, 0, 0);
    put_rx(2, 0x202u << 18, 1u << 16, 0, 0);
    REG(FDCAN_IR) = FDCAN_IR_RF0N;
    /* Nobody reads: 11 bursts of 3 = 33 frames into a 32-frame ring. */
    for (uint32_t burst = 0; burst < 11u; burst++) {
        REG(FDCAN_RXF0S) = 3u;
        fdcan_isr(&dev);
    }
    assert_int_equal(dev.stats.rx_frames, FDCAN_RX_RING);
    /* And the hardware lost one more while its FIFO was full. */
    REG(FDCAN_RXF0S) = FDCAN_RXF0S_RF0L;
    REG(FDCAN_IR) = FDCAN_IR_RF0L;
    fdcan_isr(&dev);
    fw_can_frame f;
    uint32_t lost = 0;
    assert_int_equal(fdcan_recv(&dev, &f, &lost), FW_HAL_OK);
    assert_int_equal(lost, 2);
    assert_int_equal(f.id, 0x200);
    assert_int_equal(fdcan_recv(&dev, &f, &lost), FW_HAL_OK);
    assert_int_equal(lost, 0); /* reported once */
    assert_int_equal(f.id, 0x201);
}

static void test_rx_impossible_status_ignored(void **state)
{
    (void)state;
    put_rx(0, 0x200u << 18, 1u << 16, 0, 0);
    REG(FDCAN_RXF0S) = 5u; /* fill level beyond the 3-element FIFO */
    REG(FDCAN_RXF0A) = 0xFFu;
    REG(FDCAN_IR) = FDCAN_IR_RF0N;
    fdcan_isr(&dev);
    fw_can_frame f;
    assert_int_equal(fdcan_recv(&dev, &f, NULL), FW_HAL_EMPTY);
    assert_int_equal(REG(FDCAN_RXF0A), 0xFF);
}

static void test_bus_off_restarts(void **state)
{
    (void)state;
    REG(FDCAN_IR) = FDCAN_IR_BO;
    REG(FDCAN_PSR) = FDCAN_PSR_BO;
    REG(FDCAN_CCCR) |= FDCAN_CCCR_INIT; /* what the controller does at bus-off */
    fdcan_isr(&dev);
    assert_int_equal(dev.stats.bus_off, 1);
    assert_int_equal(REG(FDCAN_CCCR) & FDCAN_CCCR_INIT, 0);
    /* Flags are written back to clear them (write-1-to-clear). */
    assert_int_equal(REG(FDCAN_IR) & FDCAN_IR_BO, FDCAN_IR_BO);
    /* Bus-off status change without bus-off (recovered): nothing to do. */
    REG(FDCAN_PSR) = 0;
    fdcan_isr(&dev);
    assert_int_equal(dev.stats.bus_off, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_timing_16mhz_1mbit),
        cmocka_unit_test(test_timing_other_clocks),
        cmocka_unit_test(test_timing_impossible),
        cmocka_unit_test_setup(test_init_registers, setup),
        cmocka_unit_test_setup(test_init_filters, setup),
        cmocka_unit_test_setup(test_tx_fills_fifo_in_order, setup),
        cmocka_unit_test_setup(test_tx_short_dlc_and_bad_frames, setup),
        cmocka_unit_test_setup(test_tx_busy_when_ring_full, setup),
        cmocka_unit_test_setup(test_rx_wraps_fifo_and_acks_last, setup),
        cmocka_unit_test_setup(test_rx_rejects_foreign_elements, setup),
        cmocka_unit_test_setup(test_rx_overrun_counted_once, setup),
        cmocka_unit_test_setup(test_rx_impossible_status_ignored, setup),
        cmocka_unit_test_setup(test_bus_off_restarts, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
