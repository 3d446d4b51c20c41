/* Unit tests of firmware/node/fw_cfg: defaults, ranges at their edges, ordered pairs,
 * per-module parameters, refusals that change nothing. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "firmware/node/fw_cfg.h"

static void test_defaults(void **st)
{
    (void)st;
    fw_cfg c;
    fw_cfg_defaults(&c);
    int32_t v = 0;
    assert_int_equal(fw_cfg_read(&c, 12, FW_CFG_CAP_ON_COUNTS, 0, &v), FW_CFG_OK);
    assert_int_equal(v, 40000);
    assert_int_equal(fw_cfg_read(&c, 12, FW_CFG_CAP_OFF_COUNTS, 0, &v), FW_CFG_OK);
    assert_int_equal(v, 25000);
    assert_int_equal(fw_cfg_read(&c, 12, FW_CFG_TOF_MIN_MM, 0, &v), FW_CFG_OK);
    assert_int_equal(v, 40);
    assert_int_equal(fw_cfg_read(&c, 12, FW_CFG_TOF_MAX_MM, 0, &v), FW_CFG_OK);
    assert_int_equal(v, 1000);
    assert_int_equal(fw_cfg_read(&c, 12, FW_CFG_TOF_RATE_HZ, 0, &v), FW_CFG_OK);
    assert_int_equal(v, 50);
    assert_int_equal(fw_cfg_read(&c, 12, FW_CFG_CAP_RATE_SPS, 0, &v), FW_CFG_OK);
    assert_int_equal(v, 200);
    assert_int_equal(fw_cfg_read(&c, 12, FW_CFG_HB_PERIOD_MS, 0, &v), FW_CFG_OK);
    assert_int_equal(v, 100);
    for (uint8_t p = 1; p <= FW_CFG_PARAM_LAST; p++) {
        assert_int_equal(fw_cfg_read(&c, 12, p, 0, &v), FW_CFG_OK);
    }
}

static void test_range_edges(void **st)
{
    (void)st;
    fw_cfg c;
    fw_cfg_defaults(&c);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_TOF_RATE_HZ, 0, 10), FW_CFG_OK);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_TOF_RATE_HZ, 0, 9), FW_CFG_OUT_OF_RANGE);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_TOF_RATE_HZ, 0, 51), FW_CFG_OUT_OF_RANGE);
    assert_int_equal(c.tof_rate_hz, 10);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_CAP_RATE_SPS, 0, 400), FW_CFG_OK);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_CAP_RATE_SPS, 0, 401), FW_CFG_OUT_OF_RANGE);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_TOF_ALPHA_Q8, 0, 0), FW_CFG_OUT_OF_RANGE);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_TOF_ALPHA_Q8, 0, 256), FW_CFG_OK);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_TOF_MAX_MM, 0, 1001), FW_CFG_OUT_OF_RANGE);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_HB_PERIOD_MS, 0, -5), FW_CFG_OUT_OF_RANGE);
}

static void test_ordered_pairs(void **st)
{
    (void)st;
    fw_cfg c;
    fw_cfg_defaults(&c);
    /* off must stay below on, min below max, checked against the value in effect. */
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_CAP_OFF_COUNTS, 0, 40000), FW_CFG_OUT_OF_RANGE);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_CAP_OFF_COUNTS, 0, 39999), FW_CFG_OK);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_CAP_ON_COUNTS, 0, 39999), FW_CFG_OUT_OF_RANGE);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_CAP_ON_COUNTS, 0, 60000), FW_CFG_OK);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_TOF_MIN_MM, 0, 300), FW_CFG_OK);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_TOF_MAX_MM, 0, 300), FW_CFG_OUT_OF_RANGE);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_TOF_MAX_MM, 0, 301), FW_CFG_OK);
    assert_int_equal(c.cap_on_counts, 60000);
    assert_int_equal(c.cap_off_counts, 39999);
}

static void test_per_module_offset(void **st)
{
    (void)st;
    fw_cfg c;
    fw_cfg_defaults(&c);
    assert_int_equal(fw_cfg_write(&c, 8, FW_CFG_TOF_OFFSET_MM, 7, -15), FW_CFG_OK);
    assert_int_equal(fw_cfg_write(&c, 8, FW_CFG_TOF_OFFSET_MM, 8, 3), FW_CFG_BAD_INDEX);
    assert_int_equal(fw_cfg_write(&c, 8, FW_CFG_TOF_OFFSET_MM, 7, 201), FW_CFG_OUT_OF_RANGE);
    int32_t v = 0;
    assert_int_equal(fw_cfg_read(&c, 8, FW_CFG_TOF_OFFSET_MM, 7, &v), FW_CFG_OK);
    assert_int_equal(v, -15);
    assert_int_equal(fw_cfg_read(&c, 8, FW_CFG_TOF_OFFSET_MM, 6, &v), FW_CFG_OK);
    assert_int_equal(v, 0);
    assert_int_equal(fw_cfg_read(&c, 8, FW_CFG_TOF_OFFSET_MM, 200, &v), FW_CFG_BAD_INDEX);
}

static void test_bad_param_changes_nothing(void **st)
{
    (void)st;
    fw_cfg c, before;
    fw_cfg_defaults(&c);
    before = c;
    int32_t v = 77;
    assert_int_equal(fw_cfg_write(&c, 12, 0, 0, 1), FW_CFG_BAD_PARAM);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_PARAM_LAST + 1, 0, 1), FW_CFG_BAD_PARAM);
    assert_int_equal(fw_cfg_write(&c, 12, 255, 0, 1), FW_CFG_BAD_PARAM);
    assert_int_equal(fw_cfg_read(&c, 12, 200, 0, &v), FW_CFG_BAD_PARAM);
    assert_int_equal(fw_cfg_write(&c, 12, FW_CFG_TOF_MIN_MM, 0, 999), FW_CFG_OUT_OF_RANGE);
    assert_memory_equal(&c, &before, sizeof c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_range_edges),
        cmocka_unit_test(test_ordered_pairs),
        cmocka_unit_test(test_per_module_offset),
        cmocka_unit_test(test_bad_param_changes_nothing),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
