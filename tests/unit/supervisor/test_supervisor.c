/* The supervisor's decisions from the receive side's state: which cuffs are trusted, which links
 * count as touching, how fast the task may go, when a fault clears (node re-starts:
 * test_nmt_master.c). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "host/supervisor/supervisor.h"

static canrx_config rxc;
static canrx_state rx;
static supervisor sv;
static bool near[7];
static sup_event seen[256]; /* every event the steps returned, in order */
static uint32_t n_seen;

static int setup(void **state)
{
    (void)state;
    n_seen = 0;
    canrx_config_init(&rxc);
    canrx_reset(&rxc, &rx);
    sup_settings s;
    sup_settings_default(&s);
    sup_init(&sv, &s);
    for (uint32_t i = 0; i < CUFF_COUNT; i++) {
        rx.node[i].hb_seen = 1;
        rx.node[i].state = 2; /* OPERATIONAL */
        rx.node[i].hb_rx_us = 0;
    }
    return 0;
}

/* One cycle at plant time t_us with heartbeats fresh (now == last heartbeat + 50 ms); its
 * events are taken as the application takes them. */
static void step(uint64_t t_us)
{
    sup_events_clear(&sv);
    memset(near, 0, sizeof near);
    for (uint32_t i = 0; i < CUFF_COUNT; i++)
        if (rx.node[i].state == 2) rx.node[i].hb_rx_us = t_us > 50000 ? t_us - 50000 : 0;
    sup_step(&sv, &rxc, &rx, 0, t_us, t_us, near);
    for (uint32_t e = 0; e < sv.events.n && n_seen < 256; e++) seen[n_seen++] = sv.events.ev[e];
}

static void test_healthy_bus_is_trusted(void **state)
{
    (void)state;
    for (uint64_t t = 0; t < 1000000; t += 1000) step(t);
    assert_int_equal(sv.n_untrusted, 0);
    assert_true(sv.speed == 1.0);
    for (int l = 0; l < 7; l++) assert_false(near[l]);
    assert_int_equal(sv.faults_total, 0);
}

/* Cuff 1's modules at SYNC cycle k: module 0 capacitive near with its ToF seeing nothing
 * (NO_TARGET), module 1's ToF as given, the rest valid at 800 mm. */
static void modules_at(uint32_t k, uint8_t m1_status, uint16_t m1_range_mm)
{
    canrx_node *n = &rx.node[0];
    for (uint32_t m = 0; m < 8; m++) {
        n->module[m] = (canrx_module){
            .range_mm = 800, .tof_status = 0, .cycle = k, .rx_us = 10000ull * k, .seen = 1};
        n->module[m].range_mm = (uint16_t)(800 + (k % 7)); /* moving: not stuck */
    }
    n->module[0] = (canrx_module){
        .range_mm = 1023, .tof_status = 2, .cap = 1, .cycle = k, .rx_us = 10000ull * k, .seen = 1};
    n->module[1].tof_status = m1_status;
    n->module[1].range_mm = (uint16_t)(m1_range_mm + (k % 7));
}

static uint32_t implausible_after(uint8_t m1_status, uint16_t m1_range_mm)
{
    for (uint32_t k = 1; k <= 20; k++) {
        modules_at(k, m1_status, m1_range_mm);
        step(10000ull * k);
    }
    uint32_t n = 0;
    for (uint32_t e = 0; e < n_seen; e++) n += !strcmp(seen[e].kind, "implausible");
    return n;
}

/* A capacitive "near" with its own ToF seeing nothing is implausible (a stuck electrode, no
 * object around) ... */
static void test_capacitive_near_without_any_tof_is_implausible(void **state)
{
    (void)state;
    assert_true(implausible_after(0, 800) >= 1);
}

/* ... but not when another ToF of the cuff sees something within 300 mm or too close to range:
 * an electrode senses all round, a ToF only in its cone (a hand beside a module, the body a cuff
 * touches). */
static void test_capacitive_near_corroborated_by_a_neighbour_tof(void **state)
{
    (void)state;
    assert_int_equal(implausible_after(1 /* TOO_CLOSE */, 0), 0);
    assert_int_equal(n_seen, 0);
    setup(NULL);
    assert_int_equal(implausible_after(0, 120), 0); /* valid, 120 mm */
    setup(NULL);
    assert_true(implausible_after(0, 400) >= 1); /* 400 mm is too far to explain it */
}

static void test_bad_crc_makes_its_cuff_untrusted_then_recovers(void **state)
{
    (void)state;
    step(0);
    rx.node[0].cnt.bad_crc += 1; /* cuff 1, on link 3 */
    step(1000);
    assert_true(sv.node[0].active[SUP_CRC]);
    assert_true(sv.node[0].untrusted);
    assert_true(near[CUFF_DESC[0].link - 1]);
    assert_false(near[CUFF_DESC[1].link - 1]);
    assert_true(sv.speed == sv.set.degraded_speed);
    /* healthy for just under recover_us: still untrusted */
    step(1000 + sv.set.recover_us - 1000);
    assert_true(sv.node[0].untrusted);
    step(1000 + sv.set.recover_us);
    assert_false(sv.node[0].untrusted);
    assert_false(near[CUFF_DESC[0].link - 1]);
    assert_int_equal(sv.recoveries_total, 1);
    assert_true(sv.speed == 1.0);
}

static void test_two_cuffs_untrusted_is_a_soft_stop(void **state)
{
    (void)state;
    step(0);
    rx.node[0].cnt.repeated += 1;
    rx.node[2].cnt.bad_dlc += 2;
    step(1000);
    assert_true(sv.node[0].active[SUP_COUNTER]);
    assert_true(sv.node[2].active[SUP_DLC]);
    assert_true(sv.stop);
    assert_true(sv.speed == 0.0);
    assert_true(near[CUFF_DESC[0].link - 1] && near[CUFF_DESC[2].link - 1]);
}

static void test_heartbeat_timeout_bound(void **state)
{
    (void)state;
    step(0);
    const uint64_t last_hb = 100000;
    rx.node[1].hb_rx_us = last_hb; /* cuff 2's last heartbeat; the others stay fresh */
    const uint64_t t_late = last_hb + sv.set.hb_timeout_us + 1000;
    rx.node[0].hb_rx_us = rx.node[2].hb_rx_us = t_late - 50000;
    memset(near, 0, sizeof near);
    /* exactly at the bound: not yet */
    sup_step(&sv, &rxc, &rx, 0, last_hb + sv.set.hb_timeout_us, last_hb + sv.set.hb_timeout_us,
             near);
    assert_false(sv.node[1].active[SUP_HEARTBEAT_TIMEOUT]);
    sup_step(&sv, &rxc, &rx, 0, t_late, t_late, near);
    assert_true(sv.node[1].active[SUP_HEARTBEAT_TIMEOUT]);
    assert_true(near[CUFF_DESC[1].link - 1]);
    /* lockstep does not wait for a silent node */
    assert_false(sv.node[0].active[SUP_HEARTBEAT_TIMEOUT]);
    assert_false(sup_awaited(&sv, &rx, 1, t_late));
    assert_true(sup_awaited(&sv, &rx, 0, t_late));
}

static void test_missing_frames_and_bus_errors(void **state)
{
    (void)state;
    step(0);
    rx.node[2].cnt.missing += 3;
    step(1000);
    assert_true(sv.node[2].active[SUP_FRAME_TIMEOUT]);
    memset(near, 0, sizeof near);
    sup_step(&sv, &rxc, &rx, 5, 2000, 2000, near); /* the bus layer dropped 5 frames */
    for (uint32_t i = 0; i < CUFF_COUNT; i++) assert_true(sv.node[i].active[SUP_BUS_ERROR]);
    assert_true(sv.stop);
}

/* The supervisor returns its events, in order, with plant time, kind, cuff and detail. */
static void test_events_are_returned_in_order(void **state)
{
    (void)state;
    step(0);
    assert_int_equal(n_seen, 0);
    rx.node[0].cnt.bad_crc += 2; /* cuff 1 */
    rx.node[1].cnt.bad_dlc += 1; /* cuff 2: two untrusted, a soft stop */
    step(1000);
    assert_int_equal(n_seen, 3);
    assert_string_equal(seen[0].kind, "crc");
    assert_int_equal(seen[0].node, 1);
    assert_int_equal(seen[0].t_us, 1000);
    assert_string_equal(seen[0].detail, "2 frames with a bad E2E CRC");
    assert_string_equal(seen[1].kind, "dlc");
    assert_int_equal(seen[1].node, 2);
    assert_string_equal(seen[2].kind, "soft_stop");
    assert_int_equal(seen[2].node, 0);
    for (uint64_t t = 2000; t <= 1000 + sv.set.recover_us; t += 1000) step(t);
    assert_int_equal(n_seen, 6);
    assert_string_equal(seen[3].kind, "recovered");
    assert_int_equal(seen[3].node, 1);
    assert_int_equal(seen[3].t_us, 1000 + sv.set.recover_us);
    assert_string_equal(seen[4].kind, "recovered");
    assert_int_equal(seen[4].node, 2);
    assert_string_equal(seen[5].kind, "soft_stop_end");
    sup_events_clear(&sv);
    sup_bus_error(&sv, 777000, "SYNC write failed");
    assert_int_equal(sv.events.n, CUFF_COUNT);
    assert_string_equal(sv.events.ev[2].kind, "bus_error");
    assert_string_equal(sv.events.ev[2].detail, "SYNC write failed");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_healthy_bus_is_trusted, setup),
        cmocka_unit_test_setup(test_capacitive_near_without_any_tof_is_implausible, setup),
        cmocka_unit_test_setup(test_capacitive_near_corroborated_by_a_neighbour_tof, setup),
        cmocka_unit_test_setup(test_bad_crc_makes_its_cuff_untrusted_then_recovers, setup),
        cmocka_unit_test_setup(test_two_cuffs_untrusted_is_a_soft_stop, setup),
        cmocka_unit_test_setup(test_heartbeat_timeout_bound, setup),
        cmocka_unit_test_setup(test_missing_frames_and_bus_errors, setup),
        cmocka_unit_test_setup(test_events_are_returned_in_order, setup),
    };
    return cmocka_run_group_tests_name("supervisor", tests, NULL, NULL);
}
