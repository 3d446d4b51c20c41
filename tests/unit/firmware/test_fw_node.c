/* Unit tests of firmware/node/fw_node and fw_app (both builds): the cuff-bus protocol as
 * the host sees it. Host frames are packed, and node frames unpacked, with the host-side
 * code cantools generates from proto/cuff.dbc (build/gen/cuff.h), and every node frame's
 * E2E protection is checked. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "cuff.h"
#include "firmware/node/fw_app.h"
#include "firmware/node/fw_node.h"

#define MAXF 64

typedef struct {
    fw_node n;
    e2e_p11_protect_state host_tx[0x800]; /* host counters per id */
    e2e_p11_check_state host_rx[0x800];   /* host checks of node frames per id */
    fw_can_frame out[MAXF];
    int n_out;
} rig;

static rig R;

static void rig_init(uint8_t cuff)
{
    memset(&R, 0, sizeof R);
    fw_node_init(&R.n, cuff);
}

/* Pop every queued node frame into R.out and check its E2E protection. */
static void drain(void)
{
    R.n_out = 0;
    fw_can_frame f;
    while (fw_node_tx_peek(&R.n, &f)) {
        fw_node_tx_drop(&R.n);
        assert_true(R.n_out < MAXF);
        e2e_p11_config cfg = {(uint16_t)f.id, E2E_P11_DATAID_BOTH, 1};
        assert_int_equal(e2e_p11_check(&cfg, &R.host_rx[f.id], f.data, f.dlc, NULL), E2E_P11_OK);
        R.out[R.n_out++] = f;
    }
}

static int count_id(uint32_t id)
{
    int k = 0;
    for (int i = 0; i < R.n_out; i++) {
        k += R.out[i].id == id;
    }
    return k;
}

static const fw_can_frame *find(uint32_t id)
{
    for (int i = 0; i < R.n_out; i++) {
        if (R.out[i].id == id) {
            return &R.out[i];
        }
    }
    return NULL;
}

static void host_send(uint32_t id, uint8_t *data, uint8_t dlc)
{
    e2e_p11_config cfg = {(uint16_t)id, E2E_P11_DATAID_BOTH, 1};
    assert_int_equal(e2e_p11_protect(&cfg, &R.host_tx[id], data, dlc), 0);
    fw_can_frame f = {id, dlc, {0}};
    memcpy(f.data, data, dlc);
    fw_node_rx_frame(&R.n, &f);
}

static void send_sync(uint16_t cycle)
{
    struct cuff_sync_t m;
    cuff_sync_init(&m);
    m.cycle = cycle;
    uint8_t b[8];
    assert_int_equal(cuff_sync_pack(b, &m, sizeof b), CUFF_SYNC_LENGTH);
    host_send(FW_ID_SYNC, b, CUFF_SYNC_LENGTH);
}

static void send_cmd(uint8_t cmd)
{
    struct cuff_cmd_n1_t m;
    cuff_cmd_n1_init(&m);
    m.cmd = cmd;
    uint8_t b[8];
    assert_int_equal(cuff_cmd_n1_pack(b, &m, sizeof b), CUFF_CMD_N1_LENGTH);
    host_send(FW_ID_CMD(R.n.node_id), b, CUFF_CMD_N1_LENGTH);
}

static struct cuff_cfg_rsp_n1_t cfg_req(uint8_t op, uint8_t param, uint8_t index, int32_t value)
{
    struct cuff_cfg_req_n1_t m;
    cuff_cfg_req_n1_init(&m);
    m.op = op;
    m.param = param;
    m.index = index;
    m.value = value;
    uint8_t b[8];
    assert_int_equal(cuff_cfg_req_n1_pack(b, &m, sizeof b), 8);
    host_send(FW_ID_CFG_REQ(R.n.node_id), b, 8);
    drain();
    const fw_can_frame *f = find(FW_ID_CFG_RSP(R.n.node_id));
    assert_non_null(f);
    struct cuff_cfg_rsp_n1_t r;
    assert_int_equal(cuff_cfg_rsp_n1_unpack(&r, f->data, f->dlc), 0);
    assert_int_equal(r.param, param);
    assert_int_equal(r.index, index);
    return r;
}

static struct cuff_hb_n1_t last_hb(void)
{
    const fw_can_frame *f = NULL;
    for (int i = 0; i < R.n_out; i++) {
        if (R.out[i].id == FW_ID_HB(R.n.node_id)) {
            f = &R.out[i];
        }
    }
    assert_non_null(f);
    struct cuff_hb_n1_t h;
    assert_int_equal(cuff_hb_n1_unpack(&h, f->data, f->dlc), 0);
    return h;
}

static void feed_all(uint16_t mm, uint32_t cap)
{
    for (uint8_t m = 0; m < R.n.module_count; m++) {
        fw_sensor_sample t = {m, FW_SENSOR_TOF, 0, 0, (uint16_t)(mm + m), 0};
        fw_sensor_sample c = {m, FW_SENSOR_CAP, 0, 0, 0, cap + m};
        fw_node_rx_sample(&R.n, &t);
        fw_node_rx_sample(&R.n, &c);
    }
}

static void booted_op(uint8_t cuff)
{
    rig_init(cuff);
    fw_node_process(&R.n, 0);
    drain();
    feed_all(500, 5000000u);
    send_cmd(FW_CMD_START);
    drain();
    assert_int_equal(R.n.nmt.state, FW_NMT_OP);
}

static void test_boot_and_heartbeat_period(void **st)
{
    (void)st;
    rig_init(1);
    fw_node_process(&R.n, 1000);
    drain();
    assert_int_equal(R.n_out, 1);
    assert_int_equal(last_hb().state, FW_NMT_BOOT);
    assert_int_equal(R.n.nmt.state, FW_NMT_PRE_OP);
    int hbs = 0;
    for (int ms = 0; ms < 1000; ms++) {
        fw_node_process(&R.n, 1000);
        drain();
        hbs += count_id(FW_ID_HB(1));
    }
    assert_int_equal(hbs, 10); /* 100 ms period */
    drain();
    fw_node_process(&R.n, 100000);
    drain();
    struct cuff_hb_n1_t h = last_hb();
    assert_int_equal(h.state, FW_NMT_PRE_OP);
    assert_int_equal(h.uptime, 1101);
}

static void test_sync_answered_only_in_op(void **st)
{
    (void)st;
    rig_init(1);
    fw_node_process(&R.n, 0);
    drain();
    feed_all(500, 5000000u);
    send_sync(1);
    drain();
    assert_int_equal(R.n_out, 0); /* PRE_OPERATIONAL: no proximity frames */
    send_cmd(FW_CMD_START);
    drain();
    assert_int_equal(last_hb().state, FW_NMT_OP); /* state change reported at once */
    send_sync(0x1235);
    drain();
    assert_int_equal(R.n_out, 6); /* 12 modules, 2 per frame */
    for (uint8_t p = 0; p < 6; p++) {
        const fw_can_frame *f = find(FW_ID_PROX(1, p));
        assert_non_null(f);
        struct cuff_prox_n1_p0_t m;
        assert_int_equal(cuff_prox_n1_p0_unpack(&m, f->data, f->dlc), 0);
        assert_int_equal(m.cycle, 5);
        assert_int_equal(m.m0_status, FW_PROX_VALID);
        assert_int_equal(m.m0_range, 500 + 2 * p);
        assert_int_equal(m.m1_range, 500 + 2 * p + 1);
        assert_int_equal(m.m0_cap, 0);
    }
}

static void test_cuff3_and_cap_flag(void **st)
{
    (void)st;
    booted_op(3);
    assert_int_equal(R.n.node_id, 3);
    for (int i = 0; i < 3; i++) { /* debounce: 3 samples */
        fw_sensor_sample c = {5, FW_SENSOR_CAP, 0, 0, 0, 5000000u + 5u + 100000u};
        fw_node_rx_sample(&R.n, &c);
    }
    send_sync(7);
    drain();
    assert_int_equal(R.n_out, 4);
    struct cuff_prox_n1_p0_t m;
    const fw_can_frame *f = find(FW_ID_PROX(3, 2));
    assert_non_null(f);
    assert_int_equal(cuff_prox_n1_p0_unpack(&m, f->data, f->dlc), 0);
    assert_int_equal(m.m0_cap, 0);
    assert_int_equal(m.m1_cap, 1);
    assert_int_equal(m.m1_cap_strength, 100000 / 4096);
    assert_null(find(FW_ID_PROX(3, 4)));
}

static void test_receive_errors_counted(void **st)
{
    (void)st;
    booted_op(1);
    fw_can_frame f = {FW_ID_SYNC, 3, {0}};
    fw_node_rx_frame(&R.n, &f); /* SYNC with DLC 3 */
    f.dlc = 8;
    fw_node_rx_frame(&R.n, &f);
    assert_int_equal(R.n.cnt.wrong_dlc, 2);
    f.dlc = 4; /* right DLC, all-zero bytes: CRC wrong */
    fw_node_rx_frame(&R.n, &f);
    assert_int_equal(R.n.cnt.bad_crc, 1);
    f.id = 0x0FF; /* in the receive range, no such message */
    fw_node_rx_frame(&R.n, &f);
    f.id = 0x37F;
    fw_node_rx_frame(&R.n, &f);
    assert_int_equal(R.n.cnt.unknown_id, 2);
    f.id = FW_ID_CMD(2); /* another node's command: not ours, not an error */
    fw_node_rx_frame(&R.n, &f);
    f.id = FW_ID_CFG_REQ(3);
    fw_node_rx_frame(&R.n, &f);
    assert_int_equal(R.n.cnt.unknown_id, 2);
    f.id = FW_ID_CMD(CUFF_COUNT + 1u); /* reserved for a node id no cuff has: unknown */
    fw_node_rx_frame(&R.n, &f);
    assert_int_equal(R.n.cnt.unknown_id, 3);
    R.n.cnt.unknown_id = 2;
    f.id = FW_ID_PROX(2, 0); /* outside the receive range: ignored */
    fw_node_rx_frame(&R.n, &f);
    assert_int_equal(R.n.cnt.unknown_id, 2);
    drain();
    /* E2E sequence: repeat the last SYNC, then jump the counter. */
    send_sync(1);
    drain();
    assert_int_equal(R.n_out, 6);
    R.host_tx[FW_ID_SYNC].counter = (uint8_t)((R.host_tx[FW_ID_SYNC].counter + 14u) % 15u);
    send_sync(2); /* same counter as before */
    drain();
    assert_int_equal(R.n.cnt.repeated, 1);
    assert_int_equal(R.n_out, 0);
    R.host_tx[FW_ID_SYNC].counter = (uint8_t)((R.host_tx[FW_ID_SYNC].counter + 6u) % 15u);
    send_sync(3);
    drain();
    assert_int_equal(R.n.cnt.wrong_seq, 1);
    assert_int_equal(R.n_out, 0);
    R.host_tx[FW_ID_SYNC].counter = (uint8_t)((R.host_tx[FW_ID_SYNC].counter + 2u) % 15u);
    send_sync(4); /* 2 lost: accepted */
    drain();
    assert_int_equal(R.n.cnt.lost, 2);
    assert_int_equal(R.n_out, 6);
    assert_int_equal(R.n.nmt.state, FW_NMT_OP);
    /* The DIAG frames report the counters. */
    fw_node_process(&R.n, 500000);
    drain();
    const fw_can_frame *d = find(FW_ID_DIAG_RX(1));
    assert_non_null(d);
    struct cuff_diag_rx_n1_t rx;
    assert_int_equal(cuff_diag_rx_n1_unpack(&rx, d->data, d->dlc), 0);
    assert_int_equal(rx.wrong_dlc, 2);
    assert_int_equal(rx.bad_crc, 1);
    assert_int_equal(rx.unknown_id, 2);
    d = find(FW_ID_DIAG_SEQ(1));
    assert_non_null(d);
    struct cuff_diag_seq_n1_t sq;
    assert_int_equal(cuff_diag_seq_n1_unpack(&sq, d->data, d->dlc), 0);
    assert_int_equal(sq.repeated, 1);
    assert_int_equal(sq.wrong_seq, 1);
    assert_int_equal(sq.lost, 2);
}

static void test_config_round_trip(void **st)
{
    (void)st;
    rig_init(2);
    fw_node_process(&R.n, 0);
    drain();
    struct cuff_cfg_rsp_n1_t r = cfg_req(1, FW_CFG_CAP_ON_COUNTS, 0, 52000);
    assert_int_equal(r.result, FW_CFG_OK);
    assert_int_equal(r.value, 52000);
    r = cfg_req(0, FW_CFG_CAP_ON_COUNTS, 0, 0);
    assert_int_equal(r.result, FW_CFG_OK);
    assert_int_equal(r.value, 52000);
    assert_int_equal(R.n.cap_set.on_counts, 52000); /* in effect, not just stored */
    r = cfg_req(1, FW_CFG_TOF_OFFSET_MM, 11, -7);
    assert_int_equal(r.result, FW_CFG_OK);
    assert_int_equal(r.value, -7);
    r = cfg_req(1, FW_CFG_TOF_OFFSET_MM, 12, -7);
    assert_int_equal(r.result, FW_CFG_BAD_INDEX);
    r = cfg_req(1, FW_CFG_HB_PERIOD_MS, 0, 5);
    assert_int_equal(r.result, FW_CFG_OUT_OF_RANGE);
    assert_int_equal(r.value, 100); /* the value still in effect */
    r = cfg_req(1, 99, 0, 5);
    assert_int_equal(r.result, FW_CFG_BAD_PARAM);
    r = cfg_req(3, FW_CFG_HB_PERIOD_MS, 0, 50);
    assert_int_equal(r.result, FW_CFG_BAD_OP);
    R.n.rates_changed = 0;
    r = cfg_req(1, FW_CFG_TOF_RATE_HZ, 0, 30);
    assert_int_equal(r.result, FW_CFG_OK);
    assert_int_equal(R.n.rates_changed, 1);
    fw_node_process(&R.n, 100000);
    drain();
    assert_int_equal(last_hb().cfg_gen, 3);
    /* No writes while OPERATIONAL; reads still work. */
    feed_all(500, 5000000u);
    send_cmd(FW_CMD_START);
    drain();
    r = cfg_req(1, FW_CFG_CAP_ON_COUNTS, 0, 60000);
    assert_int_equal(r.result, FW_CFG_WRONG_STATE);
    assert_int_equal(r.value, 52000);
    r = cfg_req(0, FW_CFG_TOF_RATE_HZ, 0, 0);
    assert_int_equal(r.value, 30);
}

static void test_sync_timeout_fault_and_clear(void **st)
{
    (void)st;
    booted_op(1);
    send_sync(0); /* arms the watch (fw_nmt.h) */
    for (int i = 0; i < 9; i++) {
        fw_node_process(&R.n, 100000);
        feed_all(500, 5000000u);
    }
    drain();
    assert_int_equal(R.n.nmt.state, FW_NMT_OP);
    fw_node_process(&R.n, 100001); /* 900.001 + 100.001 ms > 1000 ms without SYNC */
    drain();
    assert_int_equal(R.n.nmt.state, FW_NMT_FAULT);
    struct cuff_hb_n1_t h = last_hb();
    assert_int_equal(h.state, FW_NMT_FAULT);
    assert_int_equal(h.fault, FW_FAULT_SYNC_TIMEOUT);
    send_sync(1);
    drain();
    assert_null(find(FW_ID_PROX(1, 0))); /* no proximity data from a faulted node */
    send_cmd(FW_CMD_START);
    assert_int_equal(R.n.nmt.state, FW_NMT_FAULT);
    send_cmd(FW_CMD_CLEAR_FAULT);
    assert_int_equal(R.n.nmt.state, FW_NMT_PRE_OP);
}

/* START alone arms nothing: a master may bring other nodes up for a long while before its
 * first SYNC, with no sensor data flowing either (the stimulus of an emulated plant). */
static void test_watch_arms_at_first_sync(void **st)
{
    (void)st;
    booted_op(1);
    for (int i = 0; i < 100; i++) {
        fw_node_process(&R.n, 100000); /* 10 s: no SYNC, no sample */
    }
    drain();
    assert_int_equal(R.n.nmt.state, FW_NMT_OP);
    assert_int_equal(last_hb().fault, FW_FAULT_NONE);
    send_sync(0);
    drain();
    /* silence counts from the first SYNC: no module is NO_DATA yet */
    assert_non_null(find(FW_ID_PROX(1, 0)));
    assert_int_equal(fw_node_invalid_mask(&R.n), 0);
    fw_node_process(&R.n, 200000);
    drain();
    assert_int_equal(R.n.nmt.state, FW_NMT_OP); /* 200 ms: exactly the data timeout */
    fw_node_process(&R.n, 1);
    drain();
    assert_int_equal(R.n.nmt.state, FW_NMT_FAULT);
    assert_int_equal(last_hb().fault, FW_FAULT_ALL_SENSORS_FAILED);
    /* CLEAR_FAULT + START disarm again: no fault until the next SYNC */
    send_cmd(FW_CMD_CLEAR_FAULT);
    send_cmd(FW_CMD_START);
    for (int i = 0; i < 30; i++) {
        fw_node_process(&R.n, 100000);
    }
    drain();
    assert_int_equal(R.n.nmt.state, FW_NMT_OP);
    send_sync(1);
    fw_node_process(&R.n, 1000000);
    fw_node_process(&R.n, 1);
    drain();
    assert_int_equal(R.n.nmt.state, FW_NMT_FAULT);
}

/* HB's time_base says what the node's timeouts run on; the port's, so RESET keeps it. */
static void test_time_base_in_heartbeat(void **st)
{
    (void)st;
    rig_init(1);
    fw_node_process(&R.n, 0);
    drain();
    assert_int_equal(last_hb().time_base, FW_TIME_OWN);
    fw_node_set_time_base(&R.n, FW_TIME_PLANT);
    send_cmd(FW_CMD_RESET);
    e2e_p11_check_init(&R.host_rx[FW_ID_HB(1)]); /* the node's counters restart at boot */
    fw_node_process(&R.n, 0);
    drain();
    struct cuff_hb_n1_t h = last_hb();
    assert_int_equal(h.state, FW_NMT_BOOT);
    assert_int_equal(h.time_base, FW_TIME_PLANT);
}

static void test_all_sensors_silent_faults(void **st)
{
    (void)st;
    booted_op(1);
    for (int i = 0; i < 20; i++) {
        send_sync((uint16_t)i);
        fw_node_process(&R.n, 10000);
    }
    drain();
    assert_int_equal(R.n.nmt.state, FW_NMT_OP); /* 200 ms: exactly the timeout */
    send_sync(20);
    fw_node_process(&R.n, 10000);
    drain();
    assert_int_equal(R.n.nmt.state, FW_NMT_FAULT);
    assert_int_equal(last_hb().fault, FW_FAULT_ALL_SENSORS_FAILED);
    assert_int_equal(fw_node_invalid_mask(&R.n), 0x0FFF);
    assert_int_equal(fw_node_module_status(&R.n, 0), FW_PROX_NO_DATA);
}

static void test_stuck_module_reported(void **st)
{
    (void)st;
    booted_op(1);
    for (int i = 0; i < 120; i++) {
        for (uint8_t m = 0; m < 12; m++) {
            uint16_t mm = m == 4 ? 333 : (uint16_t)(500 + (i & 3)); /* module 4 never changes */
            fw_sensor_sample t = {m, FW_SENSOR_TOF, 0, 0, mm, 0};
            fw_sensor_sample c = {m, FW_SENSOR_CAP, 0, 0, 0, 5000000u + (uint32_t)(i & 7)};
            fw_node_rx_sample(&R.n, &t);
            fw_node_rx_sample(&R.n, &c);
        }
    }
    send_sync(9);
    drain();
    struct cuff_prox_n1_p0_t m;
    const fw_can_frame *f = find(FW_ID_PROX(1, 2));
    assert_non_null(f);
    assert_int_equal(cuff_prox_n1_p0_unpack(&m, f->data, f->dlc), 0);
    assert_int_equal(m.m0_status, FW_PROX_STUCK);
    assert_int_equal(m.m0_range, FW_TOF_RANGE_NONE);
    assert_int_equal(m.m1_status, FW_PROX_VALID);
    assert_int_equal(fw_node_stuck_mask(&R.n), 1u << 4);
    /* Samples naming a module the cuff lacks are counted, never stored. */
    fw_sensor_sample bad = {12, FW_SENSOR_TOF, 0, 0, 100, 0};
    fw_node_rx_sample(&R.n, &bad);
    fw_sensor_sample bad2 = {0, 9, 0, 0, 100, 0};
    fw_node_rx_sample(&R.n, &bad2);
    assert_int_equal(R.n.cnt.bad_sample, 2);
}

static void test_reset_restores_defaults(void **st)
{
    (void)st;
    rig_init(1);
    fw_node_process(&R.n, 0);
    drain();
    assert_int_equal(cfg_req(1, FW_CFG_CAP_DEBOUNCE, 0, 7).result, FW_CFG_OK);
    fw_can_frame f = {FW_ID_SYNC, 2, {0}};
    fw_node_rx_frame(&R.n, &f);
    assert_int_equal(R.n.cnt.wrong_dlc, 1);
    send_cmd(FW_CMD_RESET);
    assert_int_equal(R.n.nmt.state, FW_NMT_BOOT);
    assert_int_equal(R.n.cfg.cap_debounce, 3);
    assert_int_equal(R.n.cnt.wrong_dlc, 0);
    /* The node's transmit counters restarted, as after power-up: a host resynchronises on
     * the boot-up heartbeat (here: a fresh receiver state), which says BOOT. */
    e2e_p11_check_init(&R.host_rx[FW_ID_HB(1)]);
    fw_node_process(&R.n, 1000);
    drain();
    assert_int_equal(last_hb().state, FW_NMT_BOOT);
    assert_int_equal(R.n.nmt.state, FW_NMT_PRE_OP);
}

static void test_flood_window(void **st)
{
    (void)st;
    booted_op(1);
    fw_node_process(&R.n, FW_NODE_RX_WINDOW_US); /* fresh window */
    drain();
    fw_can_frame f = {0x0FE, 1, {0}};
    for (int i = 0; i < 100; i++) {
        fw_node_rx_frame(&R.n, &f);
    }
    assert_int_equal(R.n.cnt.unknown_id, FW_NODE_RX_PER_WINDOW);
    assert_int_equal(R.n.cnt.flood, 100 - FW_NODE_RX_PER_WINDOW);
    fw_node_rx_overruns(&R.n, 5);
    assert_int_equal(R.n.cnt.flood, 105 - FW_NODE_RX_PER_WINDOW);
    fw_node_process(&R.n, FW_NODE_RX_WINDOW_US);
    drain();
    send_sync(1); /* the next window takes frames again */
    drain();
    assert_int_equal(count_id(FW_ID_PROX(1, 0)), 1);
}

/* ---- fw_app on a fake HAL ----------------------------------------------------------------- */

typedef struct {
    fw_sensor_sample samples[8];
    int n_samples, i_sample;
    fw_can_frame rx[4];
    int n_rx, i_rx;
    fw_can_frame tx[64];
    int n_tx;
    int busy_after; /* refuse sends after this many */
    uint16_t tof_hz, cap_sps;
} fake;

static fw_hal_status fk_send(void *ctx, const fw_can_frame *f)
{
    fake *k = ctx;
    if (k->n_tx >= k->busy_after) {
        return FW_HAL_BUSY;
    }
    k->tx[k->n_tx++] = *f;
    return FW_HAL_OK;
}

static fw_hal_status fk_recv(void *ctx, fw_can_frame *f, uint32_t *ovr)
{
    fake *k = ctx;
    *ovr = 0;
    if (k->i_rx >= k->n_rx) {
        return FW_HAL_EMPTY;
    }
    *f = k->rx[k->i_rx++];
    return FW_HAL_OK;
}

static fw_hal_status fk_sensor(void *ctx, fw_sensor_sample *s)
{
    fake *k = ctx;
    if (k->i_sample >= k->n_samples) {
        return FW_HAL_EMPTY;
    }
    *s = k->samples[k->i_sample++];
    return FW_HAL_OK;
}

static void fk_rates(void *ctx, uint16_t tof_hz, uint16_t cap_sps)
{
    fake *k = ctx;
    k->tof_hz = tof_hz;
    k->cap_sps = cap_sps;
}

static void test_app_step_on_fake_hal(void **st)
{
    (void)st;
    static fake k;
    static fw_app app;
    memset(&k, 0, sizeof k);
    k.busy_after = 1;
    fw_hal hal = {&k, fk_send, fk_recv, fk_sensor, fk_rates};
    fw_app_init(&app, &hal, 1);
    k.samples[0] = (fw_sensor_sample){3, FW_SENSOR_TOF, 0, 0, 250, 0};
    k.n_samples = 1;
    fw_app_step(&app, 1000);
    assert_int_equal(k.n_tx, 1); /* boot heartbeat */
    assert_int_equal(k.tx[0].id, FW_ID_HB(1));
    assert_int_equal(k.tof_hz, 50); /* default rates handed to the drivers */
    assert_int_equal(k.cap_sps, 200);
    assert_int_equal(app.node.tof[3].hist_mm[0], 250);
    k.busy_after = 0; /* driver busy: frames wait in the queue, nothing is lost */
    fw_app_step(&app, 100000);
    assert_int_equal(app.node.txq_len, 1);
    k.busy_after = 64;
    fw_app_step(&app, 1000);
    assert_int_equal(k.n_tx, 2);
    assert_int_equal(app.node.txq_len, 0);
    assert_int_equal(app.node.cnt.tx_fail, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_boot_and_heartbeat_period),
        cmocka_unit_test(test_sync_answered_only_in_op),
        cmocka_unit_test(test_cuff3_and_cap_flag),
        cmocka_unit_test(test_receive_errors_counted),
        cmocka_unit_test(test_config_round_trip),
        cmocka_unit_test(test_sync_timeout_fault_and_clear),
        cmocka_unit_test(test_watch_arms_at_first_sync),
        cmocka_unit_test(test_time_base_in_heartbeat),
        cmocka_unit_test(test_all_sensors_silent_faults),
        cmocka_unit_test(test_stuck_module_reported),
        cmocka_unit_test(test_reset_restores_defaults),
        cmocka_unit_test(test_flood_window),
        cmocka_unit_test(test_app_step_on_fake_hal),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
