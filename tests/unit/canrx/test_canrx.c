/* Unit tests of host/canrx: exact counters for crafted frame sequences.
 *
 * Node frames are made the way the node makes them: packed with the firmware's
 * cantools-generated code (build/gen/cuff_fw.h, node 1's layout, shared by every node) and
 * protected with proto/e2e, one alive counter per CAN id. Golden frames from an independent
 * encoder (cantools + autosar-e2e in Python, canrx_golden.h) check decoding end to end. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "cuff_fw.h"
#include "host/canrx/canrx.h"
#include "host/canrx/cantx.h"
#include "canrx_golden.h" /* build/gen/, made by gen_canrx_golden.py */

static canrx_config cfg;
static canrx_state st;
static uint8_t tx_ctr[0x800]; /* node-side E2E counter per 11-bit id */

#define T0 1000000u /* µs: an arbitrary start time */

static int setup(void **s)
{
    (void)s;
    canrx_config_init(&cfg);
    canrx_reset(&cfg, &st);
    memset(tx_ctr, 0, sizeof tx_ctr);
    return 0;
}

static void protect(canrx_frame *f)
{
    e2e_p11_config e = {(uint16_t)f->id, E2E_P11_DATAID_BOTH, 1u};
    e2e_p11_protect_state ps = {tx_ctr[f->id & 0x7FFu]};
    assert_int_equal(e2e_p11_protect(&e, &ps, f->data, f->len), 0);
    tx_ctr[f->id & 0x7FFu] = ps.counter;
}

/* Module m of a node in cycle c carries range 100 + 10 m + c % 16, status 0, cap m & 1,
 * strength m (raw, x 4096 aF). */
static canrx_frame prox(uint32_t node_id, uint32_t pair, uint32_t cycle)
{
    struct cuff_fw_prox_n1_p0_t p;
    cuff_fw_prox_n1_p0_init(&p);
    uint32_t m0 = 2u * pair, m1 = m0 + 1u;
    p.cycle = (uint8_t)(cycle & 0x0Fu);
    p.m0_range = (uint16_t)(100u + 10u * m0 + (cycle & 0x0Fu));
    p.m1_range = (uint16_t)(100u + 10u * m1 + (cycle & 0x0Fu));
    p.m0_cap = (uint8_t)(m0 & 1u);
    p.m1_cap = (uint8_t)(m1 & 1u);
    p.m0_cap_strength = (uint8_t)m0;
    p.m1_cap_strength = (uint8_t)m1;
    canrx_frame f = {0x200u + 16u * node_id + pair, 0, 8u, {0}};
    assert_int_equal(cuff_fw_prox_n1_p0_pack(f.data, &p, sizeof f.data), 8);
    protect(&f);
    return f;
}

static canrx_frame hb(uint32_t node_id, uint8_t state)
{
    struct cuff_fw_hb_n1_t h;
    cuff_fw_hb_n1_init(&h);
    h.state = state;
    h.fault = 0;
    h.uptime = 123456u;
    h.cfg_gen = 9;
    canrx_frame f = {0x700u + node_id, 0, 8u, {0}};
    assert_int_equal(cuff_fw_hb_n1_pack(f.data, &h, sizeof f.data), 8);
    protect(&f);
    return f;
}

static canrx_result rx(const canrx_frame *f, uint64_t t_us)
{
    return canrx_process_frame(&cfg, &st, f, t_us);
}

static void all_operational(uint64_t t_us)
{
    for (uint32_t i = 0; i < cfg.node_count; i++) {
        canrx_frame f = hb(cfg.node[i].node_id, 2u);
        assert_int_equal(rx(&f, t_us), CANRX_OK);
    }
}

/* Every node answers SYNC `cycle` (sent at t_us) with all its PROX frames, 100 µs apart. */
static void full_cycle(uint32_t cycle, uint64_t t_us)
{
    canrx_sync(&cfg, &st, cycle, t_us);
    uint64_t t = t_us;
    for (uint32_t i = 0; i < cfg.node_count; i++) {
        for (uint32_t p = 0; p < cfg.node[i].pairs; p++) {
            t += 100u;
            canrx_frame f = prox(cfg.node[i].node_id, p, cycle);
            assert_int_equal(rx(&f, t), CANRX_OK);
        }
    }
}

static void assert_zero_errors(const canrx_counters *c)
{
    assert_int_equal(c->lost, 0);
    assert_int_equal(c->repeated, 0);
    assert_int_equal(c->wrong_seq, 0);
    assert_int_equal(c->bad_crc, 0);
    assert_int_equal(c->bad_dlc, 0);
    assert_int_equal(c->bad_value, 0);
    assert_int_equal(c->unknown_id, 0);
    assert_int_equal(c->flood, 0);
    assert_int_equal(c->late, 0);
    assert_int_equal(c->missing, 0);
    assert_int_equal(c->cycles_incomplete, 0);
}

static void test_config_from_cuff_desc(void **s)
{
    (void)s;
    assert_int_equal(cfg.node_count, CUFF_COUNT);
    for (uint32_t i = 0; i < CUFF_COUNT; i++) {
        assert_int_equal(cfg.node[i].node_id, CUFF_DESC[i].node_id);
        assert_int_equal(cfg.node[i].module_count, CUFF_DESC[i].module_count);
        assert_int_equal(cfg.node[i].pairs, (CUFF_DESC[i].module_count + 1u) / 2u);
    }
    /* cuffs.json: 12, 12, 8 modules */
    assert_int_equal(canrx_expected_mask(&cfg, 0), 0x3F);
    assert_int_equal(canrx_expected_mask(&cfg, 2), 0x0F);
    assert_int_equal(canrx_node_index(&cfg, 3), 2);
    assert_int_equal(canrx_node_index(&cfg, 4), -1);
    assert_int_equal(cfg.node_frames_max, 18);
}

static void test_clean_cycles_store_data(void **s)
{
    (void)s;
    all_operational(T0);
    for (uint32_t c = 0; c < 20; c++) {
        full_cycle(100u + c, T0 + 10000u * (c + 1u));
        for (uint32_t i = 0; i < cfg.node_count; i++) {
            assert_true(canrx_cycle_complete(&cfg, &st, i));
            assert_int_equal(st.node[i].last_complete_cycle, 100u + c);
        }
    }
    for (uint32_t i = 0; i < cfg.node_count; i++) {
        const canrx_node *n = &st.node[i];
        assert_int_equal(n->cnt.frames_ok, 1u + 20u * cfg.node[i].pairs);
        assert_zero_errors(&n->cnt);
        assert_int_equal(n->state, 2);
        assert_int_equal(n->uptime_ms, 123456u);
        assert_int_equal(n->cfg_gen, 9);
        assert_int_equal(n->hb_rx_us, T0);
        for (uint32_t m = 0; m < cfg.node[i].module_count; m++) {
            const canrx_module *mod = &n->module[m];
            assert_true(mod->seen);
            assert_int_equal(mod->cycle, 119u);
            assert_int_equal(mod->range_mm, 100u + 10u * m + (119u & 0xFu));
            assert_int_equal(mod->tof_status, 0);
            assert_int_equal(mod->cap, m & 1u);
            assert_int_equal(mod->cap_strength_af, 4096u * m);
        }
    }
    assert_int_equal(st.unknown_id + st.host_id + st.flood, 0);
}

static void test_counter_gap_repeat_and_jump(void **s)
{
    (void)s;
    all_operational(T0);
    canrx_sync(&cfg, &st, 0u, T0);
    canrx_frame a = prox(1, 0, 0); /* counter 0 */
    assert_int_equal(rx(&a, T0 + 100u), CANRX_OK);
    assert_int_equal(rx(&a, T0 + 200u), CANRX_REPEATED); /* replay of the same frame */
    (void)prox(1, 0, 0);                                 /* counter 1: never arrives */
    canrx_frame b = prox(1, 0, 0);                       /* counter 2: one lost */
    assert_int_equal(rx(&b, T0 + 300u), CANRX_OK);
    for (int k = 0; k < 5; k++) {
        (void)prox(1, 0, 0); /* counters 3..7 lost */
    }
    canrx_frame c = prox(1, 0, 0); /* counter 8: jump of 6 > 3 */
    assert_int_equal(rx(&c, T0 + 400u), CANRX_WRONG_SEQ);
    canrx_frame d = prox(1, 0, 0); /* counter 9: resynchronised */
    assert_int_equal(rx(&d, T0 + 500u), CANRX_OK);
    assert_int_equal(rx(&b, T0 + 600u), CANRX_WRONG_SEQ); /* old frame replayed: goes back */
    const canrx_counters *k = &st.node[0].cnt;
    assert_int_equal(k->frames_ok, 1u + 3u); /* HB + a, b, d */
    assert_int_equal(k->lost, 1);
    assert_int_equal(k->repeated, 1);
    assert_int_equal(k->wrong_seq, 2);
    assert_int_equal(k->bad_crc, 0);
    /* Counters are per message: pair 1 starts fresh, unaffected by pair 0's history. */
    canrx_frame e = prox(1, 1, 0);
    assert_int_equal(rx(&e, T0 + 700u), CANRX_OK);
    assert_int_equal(st.node[0].cnt.wrong_seq, 2);
}

static void test_bad_crc_leaves_data(void **s)
{
    (void)s;
    all_operational(T0);
    full_cycle(5u, T0 + 10000u);
    canrx_sync(&cfg, &st, 6u, T0 + 20000u);
    canrx_frame f = prox(2, 3, 6u);
    f.data[2] ^= 0x04u; /* one bit of module 6's range */
    assert_int_equal(rx(&f, T0 + 20100u), CANRX_BAD_CRC);
    f.data[2] ^= 0x04u;
    f.data[0] ^= 0x80u; /* the CRC byte itself */
    assert_int_equal(rx(&f, T0 + 20200u), CANRX_BAD_CRC);
    canrx_frame g = hb(3, 2u);
    g.id = 0x702u; /* node 3's heartbeat at node 2's id */
    assert_int_equal(rx(&g, T0 + 20300u), CANRX_BAD_CRC);
    assert_int_equal(st.node[1].cnt.bad_crc, 3);
    assert_int_equal(st.node[1].module[6].cycle, 5u); /* still cycle 5's reading */
    assert_int_equal(st.node[1].module[6].range_mm, 100u + 60u + 5u);
    assert_int_equal(st.node[1].cycle_mask, 0);
    assert_int_equal(st.node[0].cnt.bad_crc + st.node[2].cnt.bad_crc, 0);
}

static void test_bad_dlc_and_rtr(void **s)
{
    (void)s;
    canrx_sync(&cfg, &st, 0u, T0);
    canrx_frame f = prox(1, 0, 0);
    f.len = 7;
    assert_int_equal(rx(&f, T0), CANRX_BAD_DLC);
    f.len = 9; /* malformed: above classical CAN */
    assert_int_equal(rx(&f, T0), CANRX_BAD_DLC);
    f.len = 255;
    assert_int_equal(rx(&f, T0), CANRX_BAD_DLC);
    f.len = 8;
    f.flags = CANRX_FLAG_RTR;
    assert_int_equal(rx(&f, T0), CANRX_BAD_DLC);
    f.flags = 0;
    f.len = 0;
    assert_int_equal(rx(&f, T0), CANRX_BAD_DLC);
    f.len = 8;
    assert_int_equal(rx(&f, T0), CANRX_OK); /* the frame itself was good */
    assert_int_equal(st.node[0].cnt.bad_dlc, 5);
    assert_int_equal(st.node[0].cnt.frames_ok, 1);
}

static void test_unknown_and_host_ids(void **s)
{
    (void)s;
    canrx_frame f = {0, 0, 8u, {0}};
    const uint32_t bus_unknown[] = {0x000u, 0x123u, 0x200u, 0x240u, 0x704u, 0x7FFu, 0x384u, 0x4A4u};
    for (size_t i = 0; i < sizeof bus_unknown / sizeof bus_unknown[0]; i++) {
        f.id = bus_unknown[i];
        assert_int_equal(rx(&f, T0), CANRX_UNKNOWN_ID);
    }
    f.id = 0x210u;
    f.flags = CANRX_FLAG_EXT; /* node 1's PROX id, but 29-bit */
    assert_int_equal(rx(&f, T0), CANRX_UNKNOWN_ID);
    f.flags = 0;
    const uint32_t node_unknown[] = {0x234u, 0x235u, 0x23Fu, 0x216u, 0x21Fu};
    for (size_t i = 0; i < sizeof node_unknown / sizeof node_unknown[0]; i++) {
        f.id = node_unknown[i];
        assert_int_equal(rx(&f, T0), CANRX_UNKNOWN_ID);
    }
    const uint32_t host[] = {0x080u, 0x0A1u, 0x0A3u, 0x302u};
    for (size_t i = 0; i < sizeof host / sizeof host[0]; i++) {
        f.id = host[i];
        assert_int_equal(rx(&f, T0), CANRX_HOST_ID);
    }
    assert_int_equal(st.unknown_id, 9);
    assert_int_equal(st.node[2].cnt.unknown_id, 3); /* 0x234, 0x235, 0x23F */
    assert_int_equal(st.node[0].cnt.unknown_id, 2); /* 0x216, 0x21F */
    assert_int_equal(st.node[1].cnt.unknown_id, 0);
    assert_int_equal(st.host_id, 4);
    assert_int_equal(st.frames_total, 18);
}

static void test_bus_flood(void **s)
{
    (void)s;
    canrx_frame f = {0x000u, 0, 8u, {0}};
    for (uint32_t i = 0; i < 100u; i++) {
        assert_int_equal(rx(&f, T0 + 10u * i), i < 60u ? CANRX_UNKNOWN_ID : CANRX_FLOOD);
    }
    assert_int_equal(st.flood, 40);
    assert_int_equal(st.unknown_id, 60);
    /* A good frame in the same window is dropped too; one window later it is taken. */
    canrx_frame h = hb(1, 1u);
    assert_int_equal(rx(&h, T0 + 5000u), CANRX_FLOOD);
    assert_int_equal(rx(&h, T0 + 10000u), CANRX_OK);
    assert_int_equal(st.flood, 41);
    /* A flood that never ends still saturates, never wraps the window count. */
    for (uint32_t i = 0; i < 70000u; i++) {
        (void)rx(&f, T0 + 10001u);
    }
    assert_int_equal(st.flood, 41u + 70000u - 59u);
}

static void test_node_flood(void **s)
{
    (void)s;
    all_operational(T0);
    /* A spoofer repeats node 2's heartbeat at a high rate: 30 frames in 3 ms. */
    canrx_frame g = hb(2, 3u);
    g.data[3] ^= 0xFFu; /* not even a good CRC */
    for (uint32_t i = 0; i < 30u; i++) {
        (void)rx(&g, T0 + 20000u + 100u * i);
    }
    assert_int_equal(st.node[1].cnt.bad_crc, 18);
    assert_int_equal(st.node[1].cnt.flood, 12);
    assert_int_equal(st.node[1].state, 2); /* still what the real heartbeat said */
    assert_int_equal(st.node[0].cnt.flood + st.node[2].cnt.flood + st.flood, 0);
}

static void test_late_stale_and_missing(void **s)
{
    (void)s;
    all_operational(T0);
    full_cycle(40u, T0 + 10000u);
    canrx_sync(&cfg, &st, 41u, T0 + 20000u);
    uint64_t t = T0 + 20000u;
    /* Node 1: all on time. Node 2: pair 5 arrives after the 5 ms deadline. Node 3: pair 3
     * answers cycle 40 (arrives only now), pair 2 never comes. */
    for (uint32_t p = 0; p < 6u; p++) {
        canrx_frame f = prox(1, p, 41u);
        assert_int_equal(rx(&f, t + 100u), CANRX_OK);
    }
    for (uint32_t p = 0; p < 5u; p++) {
        canrx_frame f = prox(2, p, 41u);
        assert_int_equal(rx(&f, t + 200u), CANRX_OK);
    }
    canrx_frame late = prox(2, 5, 41u);
    assert_int_equal(rx(&late, t + 5001u), CANRX_OK_LATE);
    for (uint32_t p = 0; p < 2u; p++) {
        canrx_frame f = prox(3, p, 41u);
        assert_int_equal(rx(&f, t + 300u), CANRX_OK);
    }
    canrx_frame stale = prox(3, 3, 40u);
    assert_int_equal(rx(&stale, t + 400u), CANRX_STALE);
    assert_true(canrx_cycle_complete(&cfg, &st, 0));
    assert_false(canrx_cycle_complete(&cfg, &st, 1));
    assert_false(canrx_cycle_complete(&cfg, &st, 2));
    assert_int_equal(st.node[1].last_complete_cycle, 40u);
    /* A late reading is still the newest one; a stale one is not stored. */
    assert_int_equal(st.node[1].module[11].cycle, 41u);
    assert_int_equal(st.node[1].module[11].range_mm, 100u + 110u + 9u);
    assert_int_equal(st.node[2].module[7].cycle, 40u);
    assert_int_equal(st.node[1].cnt.late, 1);
    assert_int_equal(st.node[2].cnt.late, 1);
    canrx_sync(&cfg, &st, 42u, T0 + 30000u); /* closes cycle 41 */
    assert_int_equal(st.node[0].cnt.missing, 0);
    assert_int_equal(st.node[1].cnt.missing, 1);
    assert_int_equal(st.node[2].cnt.missing, 2);
    assert_int_equal(st.node[1].cnt.cycles_incomplete, 1);
    assert_int_equal(st.node[2].cnt.cycles_incomplete, 1);
    assert_int_equal(st.node[0].cnt.cycles_incomplete, 0);
}

static void test_frames_only_expected_from_operational(void **s)
{
    (void)s;
    /* No heartbeat yet, then PRE_OPERATIONAL: SYNCs without answers are not "missing". */
    canrx_sync(&cfg, &st, 1u, T0);
    canrx_sync(&cfg, &st, 2u, T0 + 10000u);
    canrx_frame h = hb(1, 1u);
    assert_int_equal(rx(&h, T0 + 15000u), CANRX_OK);
    canrx_sync(&cfg, &st, 3u, T0 + 20000u);
    canrx_sync(&cfg, &st, 4u, T0 + 30000u);
    assert_int_equal(st.node[0].cnt.missing, 0);
    canrx_frame o = hb(1, 2u);
    assert_int_equal(rx(&o, T0 + 35000u), CANRX_OK);
    canrx_sync(&cfg, &st, 5u, T0 + 40000u); /* now expected */
    canrx_sync(&cfg, &st, 6u, T0 + 50000u);
    assert_int_equal(st.node[0].cnt.missing, 6);
    assert_int_equal(st.node[0].cnt.cycles_incomplete, 1);
    assert_int_equal(st.node[1].cnt.missing, 0);
    /* A PROX before any SYNC answers nothing we asked for. */
    canrx_reset(&cfg, &st);
    canrx_frame p = prox(1, 0, 0);
    assert_int_equal(rx(&p, T0), CANRX_STALE);
}

static void test_bad_values_are_dropped(void **s)
{
    (void)s;
    canrx_frame good = hb(2, 2u);
    assert_int_equal(rx(&good, T0), CANRX_OK);
    canrx_frame f = hb(2, 5u); /* state 5 fits the 4 bits, not the DBC 0..3 */
    assert_int_equal(rx(&f, T0 + 100000u), CANRX_BAD_VALUE);
    struct cuff_fw_cfg_rsp_n1_t r;
    cuff_fw_cfg_rsp_n1_init(&r);
    r.result = 9; /* DBC: 0..5 */
    canrx_frame c = {0x382u, 0, 8u, {0}};
    assert_int_equal(cuff_fw_cfg_rsp_n1_pack(c.data, &r, 8), 8);
    protect(&c);
    assert_int_equal(rx(&c, T0 + 100001u), CANRX_BAD_VALUE);
    assert_int_equal(st.node[1].cnt.bad_value, 2);
    assert_int_equal(st.node[1].state, 2);
    assert_int_equal(st.node[1].hb_rx_us, T0);
    assert_int_equal(st.node[1].cfg_rsp_count, 0);
}

static void test_cfg_rsp_and_diag(void **s)
{
    (void)s;
    struct cuff_fw_cfg_rsp_n1_t r;
    cuff_fw_cfg_rsp_n1_init(&r);
    r.result = 0;
    r.param = 8;
    r.index = 11;
    r.value = -17;
    canrx_frame c = {0x383u, 0, 8u, {0}};
    assert_int_equal(cuff_fw_cfg_rsp_n1_pack(c.data, &r, 8), 8);
    protect(&c);
    assert_int_equal(rx(&c, T0), CANRX_OK);
    const canrx_node *n = &st.node[2];
    assert_int_equal(n->cfg_rsp_count, 1);
    assert_int_equal(n->cfg_rsp_param, 8);
    assert_int_equal(n->cfg_rsp_index, 11);
    assert_int_equal(n->cfg_rsp_value, -17);

    struct cuff_fw_diag_rx_n1_t d1 = {0, 0, 3, 4, 5};
    struct cuff_fw_diag_seq_n1_t d2 = {0, 0, 6, 7, 8};
    struct cuff_fw_diag_hw_n1_t d3 = {0, 0, 0x0101u, 0x8000u, 65535u};
    canrx_frame f1 = {0x483u, 0, 8u, {0}}, f2 = {0x493u, 0, 8u, {0}}, f3 = {0x4A3u, 0, 8u, {0}};
    assert_int_equal(cuff_fw_diag_rx_n1_pack(f1.data, &d1, 8), 8);
    assert_int_equal(cuff_fw_diag_seq_n1_pack(f2.data, &d2, 8), 8);
    assert_int_equal(cuff_fw_diag_hw_n1_pack(f3.data, &d3, 8), 8);
    protect(&f1);
    protect(&f2);
    protect(&f3);
    assert_int_equal(rx(&f1, T0 + 1u), CANRX_OK);
    assert_int_equal(rx(&f2, T0 + 2u), CANRX_OK);
    assert_int_equal(rx(&f3, T0 + 3u), CANRX_OK);
    assert_int_equal(n->diag_wrong_dlc, 3);
    assert_int_equal(n->diag_bad_crc, 4);
    assert_int_equal(n->diag_unknown_id, 5);
    assert_int_equal(n->diag_repeated, 6);
    assert_int_equal(n->diag_wrong_seq, 7);
    assert_int_equal(n->diag_lost, 8);
    assert_int_equal(n->diag_stuck_mask, 0x0101u);
    assert_int_equal(n->diag_invalid_mask, 0x8000u);
    assert_int_equal(n->diag_flood, 65535u);
    assert_int_equal(n->diag_rx_us, T0 + 3u);
    assert_int_equal(n->cnt.frames_ok, 4);
}

static void test_golden_frames_from_python(void **s)
{
    (void)s;
    uint64_t t = T0;
    int32_t cycle = -2;
    uint32_t prox_frames = 0;
    for (uint32_t i = 0; i < GOLDEN_COUNT; i++) {
        const golden_frame *g = &GOLDEN[i];
        if (g->cycle >= 0 && g->cycle != cycle) {
            cycle = g->cycle;
            t += 10000u;
            canrx_sync(&cfg, &st, (uint32_t)cycle, t);
        }
        canrx_frame f = {g->id, 0, g->len, {0}};
        memcpy(f.data, g->data, sizeof f.data);
        assert_int_equal(rx(&f, t + 50u), CANRX_OK);
        int idx = canrx_node_index(&cfg, g->id & 0xFu);
        if (g->id >= 0x700u) {
            idx = canrx_node_index(&cfg, g->id - 0x700u);
            assert_true(idx >= 0);
            assert_int_equal(st.node[idx].state, g->hb.state);
            assert_int_equal(st.node[idx].uptime_ms, g->hb.uptime_ms);
            assert_int_equal(st.node[idx].cfg_gen, g->hb.cfg_gen);
            continue;
        }
        idx = canrx_node_index(&cfg, (g->id - 0x200u) / 16u);
        assert_true(idx >= 0);
        uint32_t pair = g->id & 0xFu;
        prox_frames++;
        for (uint32_t j = 0; j < 2u; j++) {
            if (2u * pair + j >= cfg.node[idx].module_count) {
                continue;
            }
            const canrx_module *m = &st.node[idx].module[2u * pair + j];
            assert_int_equal(m->range_mm, g->m[j].range_mm);
            assert_int_equal(m->tof_status, g->m[j].status);
            assert_int_equal(m->cap, g->m[j].cap);
            assert_int_equal(m->cap_strength_af, g->m[j].strength_af);
            assert_int_equal(m->cycle, (uint32_t)g->cycle);
        }
    }
    assert_int_equal(prox_frames, GOLDEN_CYCLES * 16u);
    for (uint32_t i = 0; i < cfg.node_count; i++) {
        assert_zero_errors(&st.node[i].cnt);
        assert_true(canrx_cycle_complete(&cfg, &st, i));
    }
}

static void test_host_encoder(void **s)
{
    (void)s;
    cantx_state tx;
    cantx_reset(&tx);
    canrx_frame f;
    e2e_p11_check_state chk;
    e2e_p11_check_init(&chk);
    for (uint32_t c = 65534u; c < 65534u + 20u; c++) {
        assert_int_equal(cantx_sync(&cfg, &tx, c, &f), CANTX_OK);
        assert_int_equal(f.id, 0x080u);
        assert_int_equal(f.len, 4);
        struct cuff_fw_sync_t m;
        assert_int_equal(cuff_fw_sync_unpack(&m, f.data, f.len), 0);
        assert_int_equal(m.cycle, c & 0xFFFFu);
        e2e_p11_config e = {0x080u, E2E_P11_DATAID_BOTH, 1u};
        assert_int_equal(e2e_p11_check(&e, &chk, f.data, f.len, NULL), E2E_P11_OK);
    }
    assert_int_equal(cantx_cmd(&cfg, &tx, 2u, CANTX_CMD_START, &f), CANTX_OK);
    assert_int_equal(f.id, 0x0A2u);
    assert_int_equal(f.len, 3);
    struct cuff_fw_cmd_n1_t cm;
    assert_int_equal(cuff_fw_cmd_n1_unpack(&cm, f.data, f.len), 0);
    assert_int_equal(cm.cmd, 1);
    e2e_p11_config ec = {0x0A2u, E2E_P11_DATAID_BOTH, 1u};
    e2e_p11_check_init(&chk);
    assert_int_equal(e2e_p11_check(&ec, &chk, f.data, f.len, NULL), E2E_P11_OK);
    assert_int_equal(cantx_cfg_req(&cfg, &tx, 3u, CANTX_CFG_WRITE, 8u, 7u, -5, &f), CANTX_OK);
    assert_int_equal(f.id, 0x303u);
    struct cuff_fw_cfg_req_n1_t rq;
    assert_int_equal(cuff_fw_cfg_req_n1_unpack(&rq, f.data, f.len), 0);
    assert_int_equal(rq.op, 1);
    assert_int_equal(rq.param, 8);
    assert_int_equal(rq.index, 7);
    assert_int_equal(rq.value, -5);
    /* Range checks before packing: nothing is truncated into a valid-looking frame. */
    canrx_frame keep = f;
    assert_int_equal(cantx_cmd(&cfg, &tx, 2u, 0u, &f), CANTX_BAD_VALUE);
    assert_int_equal(cantx_cmd(&cfg, &tx, 2u, 5u, &f), CANTX_BAD_VALUE);
    assert_int_equal(cantx_cmd(&cfg, &tx, 2u, 0x101u, &f), CANTX_BAD_VALUE); /* 1 after a cast */
    assert_int_equal(cantx_cmd(&cfg, &tx, 4u, 1u, &f), CANTX_BAD_NODE);
    assert_int_equal(cantx_cfg_req(&cfg, &tx, 1u, 2u, 1u, 0u, 0, &f), CANTX_BAD_VALUE);
    assert_int_equal(cantx_cfg_req(&cfg, &tx, 1u, 0u, 256u, 0u, 0, &f), CANTX_BAD_VALUE);
    assert_int_equal(cantx_cfg_req(&cfg, &tx, 1u, 0u, 1u, 300u, 0, &f), CANTX_BAD_VALUE);
    assert_int_equal(cantx_cfg_req(&cfg, &tx, 0u, 0u, 1u, 0u, 0, &f), CANTX_BAD_NODE);
    assert_memory_equal(&f, &keep, sizeof f);
    /* Per-message counters: node 2's CMD counter advanced once, node 1's not at all. */
    assert_int_equal(tx.cmd[1].counter, 1);
    assert_int_equal(tx.cmd[0].counter, 0);
    assert_int_equal(tx.sync.counter, 20u % 15u);
}

/* Every frame is counted exactly once: the results handed back match the counters, for
 * 200k random frames (ids biased to the contract's, random DLCs, flags, payloads). */
static void test_random_frames_counted_once(void **s)
{
    (void)s;
    uint32_t x = 12345u;
    uint32_t hist[CANRX_STALE + 1] = {0};
    all_operational(T0);
    for (uint32_t i = 0; i < 200000u; i++) {
        if (i % 40u == 0u) {
            canrx_sync(&cfg, &st, i / 40u, T0 + 250u * i);
        }
        canrx_frame f;
        x = x * 1664525u + 1013904223u;
        const uint32_t ids[] = {0x210u, 0x215u, 0x223u, 0x233u, 0x234u,
                                0x701u, 0x493u, 0x383u, 0x080u, 0x000u};
        f.id = (x >> 28) < 10u ? ids[x >> 28] : (x >> 8) & 0x7FFu;
        x = x * 1664525u + 1013904223u;
        f.len = (uint8_t)((x >> 29) < 6u ? 8u : (x >> 24) & 0x0Fu);
        f.flags = (uint8_t)((x >> 20) & 0x1u ? 0u : (x >> 16) & 0x3u);
        for (uint32_t b = 0; b < 8u; b++) {
            x = x * 1664525u + 1013904223u;
            f.data[b] = (uint8_t)(x >> 24);
        }
        canrx_result r = rx(&f, T0 + 250u * i);
        assert_true(r <= CANRX_STALE);
        hist[r]++;
    }
    uint32_t sum[CANRX_STALE + 1] = {0};
    for (uint32_t i = 0; i < cfg.node_count; i++) {
        const canrx_counters *c = &st.node[i].cnt;
        sum[CANRX_BAD_CRC] += c->bad_crc;
        sum[CANRX_BAD_DLC] += c->bad_dlc;
        sum[CANRX_REPEATED] += c->repeated;
        sum[CANRX_WRONG_SEQ] += c->wrong_seq;
        sum[CANRX_BAD_VALUE] += c->bad_value;
        sum[CANRX_FLOOD] += c->flood;
        sum[CANRX_UNKNOWN_ID] += c->unknown_id;
        sum[CANRX_OK] += c->frames_ok;
    }
    sum[CANRX_FLOOD] += st.flood;
    sum[CANRX_UNKNOWN_ID] += st.unknown_id;
    assert_int_equal(st.host_id, hist[CANRX_HOST_ID]);
    assert_int_equal(sum[CANRX_BAD_CRC], hist[CANRX_BAD_CRC]);
    assert_int_equal(sum[CANRX_BAD_DLC], hist[CANRX_BAD_DLC]);
    assert_int_equal(sum[CANRX_REPEATED], hist[CANRX_REPEATED]);
    assert_int_equal(sum[CANRX_WRONG_SEQ], hist[CANRX_WRONG_SEQ]);
    assert_int_equal(sum[CANRX_BAD_VALUE], hist[CANRX_BAD_VALUE]);
    assert_int_equal(sum[CANRX_FLOOD], hist[CANRX_FLOOD]);
    assert_int_equal(sum[CANRX_UNKNOWN_ID], hist[CANRX_UNKNOWN_ID]);
    assert_int_equal(sum[CANRX_OK], hist[CANRX_OK] + hist[CANRX_OK_LATE] + 3u);
    assert_int_equal(st.frames_total, 200000u + 3u);
    /* Random payloads at good ids do occasionally pass the 8-bit CRC (1 in 256). */
    assert_true(hist[CANRX_BAD_CRC] > 1000u);
    for (uint32_t i = 0; i < cfg.node_count; i++) {
        for (uint32_t m = 0; m < CUFF_MODULES_MAX; m++) {
            assert_true(st.node[i].module[m].range_mm <= 1023u);
            assert_true(st.node[i].module[m].tof_status <= 7u);
        }
        assert_true(st.node[i].state <= 3u);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_config_from_cuff_desc, setup),
        cmocka_unit_test_setup(test_clean_cycles_store_data, setup),
        cmocka_unit_test_setup(test_counter_gap_repeat_and_jump, setup),
        cmocka_unit_test_setup(test_bad_crc_leaves_data, setup),
        cmocka_unit_test_setup(test_bad_dlc_and_rtr, setup),
        cmocka_unit_test_setup(test_unknown_and_host_ids, setup),
        cmocka_unit_test_setup(test_bus_flood, setup),
        cmocka_unit_test_setup(test_node_flood, setup),
        cmocka_unit_test_setup(test_late_stale_and_missing, setup),
        cmocka_unit_test_setup(test_frames_only_expected_from_operational, setup),
        cmocka_unit_test_setup(test_bad_values_are_dropped, setup),
        cmocka_unit_test_setup(test_cfg_rsp_and_diag, setup),
        cmocka_unit_test_setup(test_golden_frames_from_python, setup),
        cmocka_unit_test_setup(test_host_encoder, setup),
        cmocka_unit_test_setup(test_random_frames_counted_once, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
