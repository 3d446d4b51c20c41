/* The NMT master's policy (host/app/nmt_master): which command each node gets from its last
 * heartbeat, how often it is repeated, and what a failed bring-up says about each node. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "host/app/nmt_master.h"
#include "host/canrx/cantx.h"

static canrx_config rxc;
static canrx_state rx;
static nmt_master nm;
static nmt_cmd cmds[CUFF_COUNT];

static int setup(void **state)
{
    (void)state;
    canrx_config_init(&rxc);
    canrx_reset(&rxc, &rx);
    nmt_master_init(&nm);
    return 0;
}

static void hb(uint32_t i, uint8_t st, uint8_t fault)
{
    rx.node[i].hb_seen = 1;
    rx.node[i].state = st;
    rx.node[i].fault = fault;
}

/* Every starting state ends in OPERATIONAL: BOOT and PRE_OPERATIONAL get START, FAULT gets
 * CLEAR_FAULT, OPERATIONAL nothing; all at most once per retry period each. */
static void test_command_per_state_and_retry_rate(void **state)
{
    (void)state;
    hb(0, 0, 0); /* BOOT */
    hb(1, 3, 1); /* FAULT, SYNC_TIMEOUT: left over from an earlier run */
    hb(2, 2, 0); /* OPERATIONAL from an earlier run */
    assert_int_equal(nmt_master_step(&nm, &rxc, &rx, 5000000, cmds), 2);
    assert_int_equal(cmds[0].node_id, CUFF_DESC[0].node_id);
    assert_int_equal(cmds[0].cmd, CANTX_CMD_START);
    assert_int_equal(cmds[1].node_id, CUFF_DESC[1].node_id);
    assert_int_equal(cmds[1].cmd, CANTX_CMD_CLEAR_FAULT);
    /* lost on the bus, or refused: repeated, but not before the period is over */
    assert_int_equal(nmt_master_step(&nm, &rxc, &rx, 5000000 + NMT_RETRY_PERIOD_US - 1, cmds), 0);
    assert_int_equal(nmt_master_step(&nm, &rxc, &rx, 5000000 + NMT_RETRY_PERIOD_US, cmds), 2);
    /* the cleared node is PRE_OPERATIONAL now: START next */
    hb(1, 1, 0);
    assert_int_equal(nmt_master_step(&nm, &rxc, &rx, 5000000 + 2 * NMT_RETRY_PERIOD_US, cmds), 2);
    assert_int_equal(cmds[1].cmd, CANTX_CMD_START);
    assert_false(nmt_all_operational(&rxc, &rx));
    hb(0, 2, 0);
    hb(1, 2, 0);
    assert_true(nmt_all_operational(&rxc, &rx));
    assert_int_equal(nmt_master_step(&nm, &rxc, &rx, 9000000, cmds), 0);
    /* a node that reboots in the middle (boot-up heartbeat) is started again */
    hb(2, 0, 0);
    assert_int_equal(nmt_master_step(&nm, &rxc, &rx, 9000001, cmds), 1);
    assert_int_equal(cmds[0].node_id, CUFF_DESC[2].node_id);
    assert_int_equal(cmds[0].cmd, CANTX_CMD_START);
}

/* A node never heard from (it booted before we listened, or is not there yet) is reset after
 * one heartbeat period, then every poke period, so it boots and says so. */
static void test_silent_node_is_reset_at_the_poke_rate(void **state)
{
    (void)state;
    hb(0, 2, 0);
    hb(1, 2, 0);
    assert_int_equal(nmt_master_step(&nm, &rxc, &rx, 1000, cmds), 0);
    assert_int_equal(nmt_master_step(&nm, &rxc, &rx, 1000 + NMT_POKE_AFTER_US - 1, cmds), 0);
    assert_int_equal(nmt_master_step(&nm, &rxc, &rx, 1000 + NMT_POKE_AFTER_US, cmds), 1);
    assert_int_equal(cmds[0].node_id, CUFF_DESC[2].node_id);
    assert_int_equal(cmds[0].cmd, CANTX_CMD_RESET);
    assert_int_equal(
        nmt_master_step(&nm, &rxc, &rx, 1000 + NMT_POKE_AFTER_US + NMT_POKE_PERIOD_US - 1, cmds),
        0);
    assert_int_equal(
        nmt_master_step(&nm, &rxc, &rx, 1000 + NMT_POKE_AFTER_US + NMT_POKE_PERIOD_US, cmds), 1);
}

static void test_time_base_mismatch_names_the_node(void **state)
{
    (void)state;
    assert_int_equal(nmt_time_base_mismatch(&rxc, &rx, 1), -1); /* nobody heard yet */
    hb(0, 1, 0);
    rx.node[0].time_base = 1;
    hb(1, 1, 0);
    rx.node[1].time_base = 0;
    assert_int_equal(nmt_time_base_mismatch(&rxc, &rx, 1), 1);
    assert_int_equal(nmt_time_base_mismatch(&rxc, &rx, 0), 0);
}

static void test_describe_names_state_and_fault(void **state)
{
    (void)state;
    hb(0, 3, 2);
    hb(1, 2, 0);
    nmt_master_step(&nm, &rxc, &rx, 0, cmds);
    char out[512];
    nmt_describe(&nm, &rxc, &rx, out, sizeof out);
    assert_non_null(strstr(out, "cuff 1 (node 1): FAULT, fault ALL_SENSORS_FAILED, own clock, 1 "
                                "command sent (last CLEAR_FAULT)"));
    assert_non_null(strstr(out, "cuff 2 (node 2): OPERATIONAL, fault NONE"));
    assert_non_null(strstr(out, "cuff 3 (node 3): no heartbeat"));
    /* a short buffer is cut, never overrun */
    char tiny[16];
    nmt_describe(&nm, &rxc, &rx, tiny, sizeof tiny);
    assert_int_equal(strlen(tiny), sizeof tiny - 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_command_per_state_and_retry_rate, setup),
        cmocka_unit_test_setup(test_silent_node_is_reset_at_the_poke_rate, setup),
        cmocka_unit_test_setup(test_time_base_mismatch_names_the_node, setup),
        cmocka_unit_test_setup(test_describe_names_state_and_fault, setup),
    };
    return cmocka_run_group_tests_name("nmt_master", tests, NULL, NULL);
}
