/* The Cortex-M node's software stack end to end, without its silicon: fw_app on mcu_hal on
 * two FDCAN drivers whose registers and message RAM are RAM images. The test plays both
 * controllers (it puts received frames into RX FIFO 0 and raises the interrupt; it takes
 * what the driver put in the TX buffers) and the host and plant (frames packed with the
 * cantools code of proto/cuff.dbc and proto/stimulus.dbc, E2E-protected like the host).
 * Runs on the host under cmocka and on the Cortex-M targets under qemu (tools/mcu-test). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "cuff.h"
#include "firmware/mcu/fdcan.h"
#include "firmware/mcu/mcu_hal.h"
#include "firmware/node/fw_app.h"
#include "firmware/node/fw_node.h"
#include "proto/e2e/e2e_p11.h"
#include "stimulus.h"

#define WIRE_MAX 256

typedef struct {
    uint32_t regs[2][FDCAN_REG_SPAN / 4u];
    uint32_t mram[2][FDCAN_MRAM_WORDS];
    uint32_t tx_put; /* the cuff controller's TX put index */
    mcu_hal hal_dev;
    fw_hal hal;
    fw_app app;
    e2e_p11_protect_state host_tx[0x800];
    e2e_p11_check_state host_rx[0x800];
    fw_can_frame wire[WIRE_MAX]; /* what the node put on the cuff bus */
    int n_wire;
} rig;

static rig R;

#define REG(k, off) R.regs[k][(off) / 4u]

static int setup(void **state)
{
    (void)state;
    memset(&R, 0, sizeof R);
    volatile uint32_t *const regs[2] = {R.regs[0], R.regs[1]};
    volatile uint32_t *const mram[2] = {R.mram[0], R.mram[1]};
    if (mcu_hal_init(&R.hal_dev, 1, 12, regs, mram, 16000000u) != FW_HAL_OK) {
        return -1;
    }
    REG(0, FDCAN_TXFQS) = FDCAN_TXFQS_TFQF; /* the test empties the TX buffers itself */
    mcu_hal_bind(&R.hal_dev, &R.hal);
    fw_app_init(&R.app, &R.hal, 1);
    for (uint32_t id = 0; id < 0x800u; id++) {
        e2e_p11_check_init(&R.host_rx[id]);
    }
    return 0;
}

/* The controller received `f`: one element in RX FIFO 0, new-message interrupt. */
static void controller_rx(int k, uint32_t id, const uint8_t *data, uint8_t dlc)
{
    uint32_t *e = &R.mram[k][FDCAN_MRAM_RXF0];
    e[0] = id << 18;
    e[1] = (uint32_t)dlc << 16;
    e[2] = e[3] = 0;
    for (uint32_t b = 0; b < dlc; b++) {
        e[2u + b / 4u] |= (uint32_t)data[b] << (8u * (b % 4u));
    }
    REG(k, FDCAN_RXF0S) = 1u;
    REG(k, FDCAN_IR) = FDCAN_IR_RF0N;
    fdcan_isr(k == 0 ? &R.hal_dev.cuff : &R.hal_dev.stim);
    REG(k, FDCAN_RXF0S) = 0u; /* acknowledged */
}

/* The controller sends what the driver queued, checking every frame's E2E as the host. */
static void controller_tx(void)
{
    for (int guard = 0; guard < 64; guard++) {
        REG(0, FDCAN_TXBAR) = 0;
        REG(0, FDCAN_TXFQS) = 3u | (R.tx_put << 16);
        fdcan_tx_kick(&R.hal_dev.cuff);
        const uint32_t add = REG(0, FDCAN_TXBAR);
        REG(0, FDCAN_TXFQS) = FDCAN_TXFQS_TFQF;
        if (add == 0) {
            return;
        }
        for (uint32_t n = 0; n < 3u; n++) {
            const uint32_t idx = (R.tx_put + n) % 3u;
            if ((add & (1u << idx)) == 0) {
                break;
            }
            const uint32_t *e = &R.mram[0][FDCAN_MRAM_TXBUF + idx * FDCAN_ELEM_WORDS];
            fw_can_frame f = {.id = e[0] >> 18, .dlc = (uint8_t)((e[1] >> 16) & 0xFu)};
            for (uint32_t b = 0; b < 8u; b++) {
                f.data[b] = (uint8_t)(e[2u + b / 4u] >> (8u * (b % 4u)));
            }
            e2e_p11_config cfg = {(uint16_t)f.id, E2E_P11_DATAID_BOTH, 1};
            assert_int_equal(e2e_p11_check(&cfg, &R.host_rx[f.id], f.data, f.dlc, NULL),
                             E2E_P11_OK);
            assert_true(R.n_wire < WIRE_MAX);
            R.wire[R.n_wire++] = f;
        }
        R.tx_put = (R.tx_put + (uint32_t)__builtin_popcount(add)) % 3u;
    }
    fail_msg("TX never drained");
}

static void step(uint32_t dt_us)
{
    fw_app_step(&R.app, dt_us);
    controller_tx();
}

static void host_send(uint32_t id, uint8_t *b, uint8_t dlc)
{
    e2e_p11_config cfg = {(uint16_t)id, E2E_P11_DATAID_BOTH, 1};
    assert_int_equal(e2e_p11_protect(&cfg, &R.host_tx[id], b, dlc), 0);
    controller_rx(0, id, b, dlc);
}

static void send_cmd(uint8_t cmd)
{
    struct cuff_cmd_n1_t m;
    cuff_cmd_n1_init(&m);
    m.cmd = cmd;
    uint8_t b[8] = {0};
    assert_int_equal(cuff_cmd_n1_pack(b, &m, sizeof b), CUFF_CMD_N1_LENGTH);
    host_send(FW_ID_CMD(1), b, CUFF_CMD_N1_LENGTH);
}

static void send_sync(uint16_t cycle)
{
    struct cuff_sync_t m;
    cuff_sync_init(&m);
    m.cycle = cycle;
    uint8_t b[8] = {0};
    assert_int_equal(cuff_sync_pack(b, &m, sizeof b), CUFF_SYNC_LENGTH);
    host_send(FW_ID_SYNC, b, CUFF_SYNC_LENGTH);
}

static void plant_stim(uint8_t module, uint16_t tof_mm, uint32_t cap)
{
    struct stimulus_stim_n1_t m;
    stimulus_stim_n1_init(&m);
    m.module = module;
    m.tof_new = 1;
    m.cap_new = 1;
    m.tof_status = 0;
    m.tof_mm = tof_mm;
    m.cap_counts = cap;
    uint8_t b[8] = {0};
    assert_int_equal(stimulus_stim_n1_pack(b, &m, sizeof b), STIMULUS_STIM_N1_LENGTH);
    controller_rx(1, STIMULUS_STIM_N1_FRAME_ID, b, STIMULUS_STIM_N1_LENGTH);
}

static const fw_can_frame *last_on_wire(uint32_t id)
{
    for (int i = R.n_wire - 1; i >= 0; i--) {
        if (R.wire[i].id == id) {
            return &R.wire[i];
        }
    }
    return NULL;
}

static void test_filters_programmed(void **state)
{
    (void)state;
    /* Cuff bus: SYNC/CMD range and CFG_REQ range, classic id/mask into FIFO 0. */
    assert_int_equal(R.mram[0][0],
                     (2u << 30) | (1u << 27) | (FW_RX_RANGE_A << 16) | FW_RX_RANGE_MASK);
    assert_int_equal(R.mram[0][1],
                     (2u << 30) | (1u << 27) | (FW_RX_RANGE_B << 16) | FW_RX_RANGE_MASK);
    /* Stimulus bus: plant time and this node's readings, exact ids. */
    assert_int_equal(R.mram[1][0],
                     (2u << 30) | (1u << 27) | (STIMULUS_STIM_TIME_FRAME_ID << 16) | 0x7FFu);
    assert_int_equal(R.mram[1][1],
                     (2u << 30) | (1u << 27) | (STIMULUS_STIM_N1_FRAME_ID << 16) | 0x7FFu);
}

static void test_boot_start_sync_prox(void **state)
{
    (void)state;
    step(1000);
    const fw_can_frame *hb = last_on_wire(FW_ID_HB(1));
    assert_non_null(hb);
    struct cuff_hb_n1_t h;
    assert_int_equal(cuff_hb_n1_unpack(&h, hb->data, hb->dlc), 0);
    assert_int_equal(h.state, FW_NMT_BOOT);
    for (uint8_t m = 0; m < 12u; m++) {
        plant_stim(m, (uint16_t)(500u + m), 5000000u + m);
    }
    step(1000);
    send_cmd(FW_CMD_START);
    step(1000);
    hb = last_on_wire(FW_ID_HB(1));
    assert_int_equal(cuff_hb_n1_unpack(&h, hb->data, hb->dlc), 0);
    assert_int_equal(h.state, FW_NMT_OP);
    R.n_wire = 0;
    send_sync(0x1235);
    step(1000);
    for (uint8_t p = 0; p < 6u; p++) {
        const fw_can_frame *f = last_on_wire(FW_ID_PROX(1, p));
        assert_non_null(f);
        struct cuff_prox_n1_p0_t m;
        assert_int_equal(cuff_prox_n1_p0_unpack(&m, f->data, f->dlc), 0);
        assert_int_equal(m.cycle, 5);
        assert_int_equal(m.m0_status, FW_PROX_VALID);
        assert_int_equal(m.m0_range, 500 + 2 * p);
        assert_int_equal(m.m1_range, 500 + 2 * p + 1);
    }
    assert_int_equal(R.hal_dev.stim_rx.frames, 12);
    assert_int_equal(R.hal_dev.stim_rx.bad, 0);
}

static void test_malformed_stimulus_counted(void **state)
{
    (void)state;
    const uint8_t junk[8] = {0x0F, 0, 0, 0, 0, 0, 0, 0}; /* module 15 of a 12-module cuff */
    controller_rx(1, STIMULUS_STIM_N1_FRAME_ID, junk, 8);
    controller_rx(1, STIMULUS_STIM_N1_FRAME_ID, junk, 5); /* wrong DLC */
    controller_rx(1, STIMULUS_STIM_TIME_FRAME_ID, junk, 3);
    fw_sensor_sample s;
    assert_int_equal(R.hal.sensor_recv(R.hal.ctx, &s), FW_HAL_EMPTY);
    assert_int_equal(R.hal_dev.stim_rx.bad, 3);
    plant_stim(2, 300, 1234);
    assert_int_equal(R.hal.sensor_recv(R.hal.ctx, &s), FW_HAL_OK);
    assert_int_equal(s.kind, FW_SENSOR_TOF);
    assert_int_equal(s.module, 2);
    assert_int_equal(s.tof_mm, 300);
    assert_int_equal(R.hal.sensor_recv(R.hal.ctx, &s), FW_HAL_OK);
    assert_int_equal(s.kind, FW_SENSOR_CAP);
    assert_int_equal(s.cap_counts, 1234);
    assert_int_equal(R.hal.sensor_recv(R.hal.ctx, &s), FW_HAL_EMPTY);
}

static void test_rx_flood_overruns_reach_the_node(void **state)
{
    (void)state;
    step(1000);
    uint8_t b[8] = {0};
    /* 40 frames without a main-loop step: the 32-frame ring overflows by 8. */
    for (int i = 0; i < 40; i++) {
        controller_rx(0, FW_ID_SYNC, b, CUFF_SYNC_LENGTH);
    }
    assert_int_equal(R.hal_dev.cuff.stats.rx_overruns, 8);
    fw_can_frame f;
    uint32_t lost = 0;
    assert_int_equal(R.hal.can_recv(R.hal.ctx, &f, &lost), FW_HAL_OK);
    assert_int_equal(lost, 8);
    step(1000); /* the node takes the rest and keeps running */
    assert_int_equal(R.hal.can_recv(R.hal.ctx, &f, &lost), FW_HAL_EMPTY);
}

#if defined(__arm__)
/* Target only: how deep one main-loop step goes into the stack, by painting the unused stack
 * below this frame and looking for the lowest word the step overwrote. The product images
 * reserve 1.5 KiB (the linker scripts of firmware/mcu/ld) for this plus one exception frame
 * and fdcan_isr. */
#define STACK_PAINT       0xDEADBEEFu
#define STACK_PAINT_WORDS 2048u /* 8 KiB below this frame: free RAM on the MPS2 map */

__attribute__((noinline)) static uint32_t stack_bytes_of_step(uint32_t dt_us)
{
    uint32_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    volatile uint32_t *const hi = (volatile uint32_t *)(uintptr_t)((sp - 64u) & ~3u);
    volatile uint32_t *const lo = hi - STACK_PAINT_WORDS;
    for (volatile uint32_t *p = lo; p < hi; p++) {
        *p = STACK_PAINT;
    }
    fw_app_step(&R.app, dt_us);
    volatile uint32_t *p = lo;
    while (p < hi && *p == STACK_PAINT) {
        p++;
    }
    return (uint32_t)((uintptr_t)hi - (uintptr_t)p) + 64u;
}

static void test_stack_depth_of_a_busy_step(void **state)
{
    (void)state;
    step(1000);
    send_cmd(FW_CMD_START);
    step(1000);
    /* The busiest step: every module's readings, a SYNC (6 PROX frames), a heartbeat due. */
    for (uint8_t m = 0; m < 12u; m++) {
        plant_stim(m, (uint16_t)(400u + m), 5000000u);
    }
    send_sync(7);
    const uint32_t used = stack_bytes_of_step(100000u);
    controller_tx();
    print_message("mcu-test: stack of one busy fw_app_step: %lu bytes\n", (unsigned long)used);
    assert_non_null(last_on_wire(FW_ID_PROX(1, 5)));
    assert_in_range(used, 64u, 1024u);
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_filters_programmed, setup),
        cmocka_unit_test_setup(test_boot_start_sync_prox, setup),
        cmocka_unit_test_setup(test_malformed_stimulus_counted, setup),
        cmocka_unit_test_setup(test_rx_flood_overruns_reach_the_node, setup),
#if defined(__arm__)
        cmocka_unit_test_setup(test_stack_depth_of_a_busy_step, setup),
#endif
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
