/* Unit tests of the node state machine: every command in every state. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "firmware/node/fw_nmt.h"

static fw_nmt in_state(uint8_t s)
{
    fw_nmt m;
    fw_nmt_init(&m);
    if (s == FW_NMT_BOOT) {
        return m;
    }
    fw_nmt_booted(&m);
    if (s == FW_NMT_OP || s == FW_NMT_FAULT) {
        assert_int_equal(fw_nmt_command(&m, FW_CMD_START), FW_NMT_DONE);
    }
    if (s == FW_NMT_FAULT) {
        fw_nmt_raise(&m, FW_FAULT_SYNC_TIMEOUT);
    }
    assert_int_equal(m.state, s);
    return m;
}

static void test_boot_to_preop(void **st)
{
    (void)st;
    fw_nmt m = in_state(FW_NMT_BOOT);
    assert_int_equal(m.state, FW_NMT_BOOT);
    fw_nmt_booted(&m);
    assert_int_equal(m.state, FW_NMT_PRE_OP);
    fw_nmt_booted(&m); /* only from BOOT */
    assert_int_equal(m.state, FW_NMT_PRE_OP);
}

static void test_transition_table(void **st)
{
    (void)st;
    /* {state, command, result, next state} */
    static const uint8_t T[][4] = {
        {FW_NMT_PRE_OP, FW_CMD_START, FW_NMT_DONE, FW_NMT_OP},
        {FW_NMT_PRE_OP, FW_CMD_STOP, FW_NMT_DONE, FW_NMT_PRE_OP},
        {FW_NMT_PRE_OP, FW_CMD_CLEAR_FAULT, FW_NMT_REFUSED, FW_NMT_PRE_OP},
        {FW_NMT_PRE_OP, FW_CMD_RESET, FW_NMT_DO_RESET, FW_NMT_BOOT},
        {FW_NMT_OP, FW_CMD_START, FW_NMT_DONE, FW_NMT_OP},
        {FW_NMT_OP, FW_CMD_STOP, FW_NMT_DONE, FW_NMT_PRE_OP},
        {FW_NMT_OP, FW_CMD_CLEAR_FAULT, FW_NMT_REFUSED, FW_NMT_OP},
        {FW_NMT_OP, FW_CMD_RESET, FW_NMT_DO_RESET, FW_NMT_BOOT},
        {FW_NMT_FAULT, FW_CMD_START, FW_NMT_REFUSED, FW_NMT_FAULT},
        {FW_NMT_FAULT, FW_CMD_STOP, FW_NMT_REFUSED, FW_NMT_FAULT},
        {FW_NMT_FAULT, FW_CMD_CLEAR_FAULT, FW_NMT_DONE, FW_NMT_PRE_OP},
        {FW_NMT_FAULT, FW_CMD_RESET, FW_NMT_DO_RESET, FW_NMT_BOOT},
        {FW_NMT_OP, 0, FW_NMT_UNKNOWN, FW_NMT_OP},
        {FW_NMT_OP, 5, FW_NMT_UNKNOWN, FW_NMT_OP},
        {FW_NMT_PRE_OP, 255, FW_NMT_UNKNOWN, FW_NMT_PRE_OP},
    };
    for (size_t i = 0; i < sizeof T / sizeof T[0]; i++) {
        fw_nmt m = in_state(T[i][0]);
        assert_int_equal(fw_nmt_command(&m, T[i][1]), T[i][2]);
        assert_int_equal(m.state, T[i][3]);
    }
}

static void test_fault_only_from_op(void **st)
{
    (void)st;
    fw_nmt m = in_state(FW_NMT_PRE_OP);
    fw_nmt_raise(&m, FW_FAULT_ALL_SENSORS_FAILED);
    assert_int_equal(m.state, FW_NMT_PRE_OP);
    assert_int_equal(m.fault, FW_FAULT_NONE);
    m = in_state(FW_NMT_OP);
    fw_nmt_raise(&m, FW_FAULT_ALL_SENSORS_FAILED);
    assert_int_equal(m.state, FW_NMT_FAULT);
    assert_int_equal(m.fault, FW_FAULT_ALL_SENSORS_FAILED);
    fw_nmt_raise(&m, FW_FAULT_SYNC_TIMEOUT); /* the first reason is kept */
    assert_int_equal(m.fault, FW_FAULT_ALL_SENSORS_FAILED);
    assert_int_equal(fw_nmt_command(&m, FW_CMD_CLEAR_FAULT), FW_NMT_DONE);
    assert_int_equal(m.fault, FW_FAULT_NONE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_boot_to_preop),
        cmocka_unit_test(test_transition_table),
        cmocka_unit_test(test_fault_only_from_op),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
