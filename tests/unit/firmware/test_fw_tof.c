/* Unit tests of firmware/tof (built and run in both the fixed and the float build). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "firmware/tof/fw_tof.h"

static const fw_tof_settings S = {0, 40, 1000, 128};

static void feed(fw_tof *t, const fw_tof_settings *s, uint16_t mm, int n)
{
    for (int i = 0; i < n; i++) {
        fw_tof_process(t, s, FW_TOF_DEV_OK, mm);
    }
}

static void test_starts_not_valid(void **st)
{
    (void)st;
    fw_tof t;
    fw_tof_init(&t);
    assert_int_equal(fw_tof_status(&t), FW_PROX_STARTING);
    assert_int_equal(fw_tof_range_mm(&t), FW_TOF_RANGE_NONE);
    fw_tof_process(&t, &S, FW_TOF_DEV_OK, 500);
    assert_int_equal(fw_tof_status(&t), FW_PROX_VALID);
    assert_int_equal(fw_tof_range_mm(&t), 500); /* first reading initialises the filter */
}

static void test_calibration_offset(void **st)
{
    (void)st;
    fw_tof_settings s = S;
    s.offset_mm = -12;
    fw_tof t;
    fw_tof_init(&t);
    feed(&t, &s, 512, 3);
    assert_int_equal(fw_tof_range_mm(&t), 500);
    s.offset_mm = 30; /* offset applies before the validity limits: 980 + 30 > 1000 */
    fw_tof_init(&t);
    feed(&t, &s, 980, 3);
    assert_int_equal(fw_tof_status(&t), FW_PROX_NO_TARGET);
}

static void test_blind_zone_and_limit_edges(void **st)
{
    (void)st;
    fw_tof t;
    fw_tof_init(&t);
    feed(&t, &S, 40, 3); /* exactly min: valid */
    assert_int_equal(fw_tof_status(&t), FW_PROX_VALID);
    assert_int_equal(fw_tof_range_mm(&t), 40);
    fw_tof_init(&t);
    feed(&t, &S, 39, 3);
    assert_int_equal(fw_tof_status(&t), FW_PROX_TOO_CLOSE);
    assert_int_equal(fw_tof_range_mm(&t), FW_TOF_RANGE_NONE);
    fw_tof_init(&t);
    feed(&t, &S, 1000, 3);
    assert_int_equal(fw_tof_status(&t), FW_PROX_VALID);
    assert_int_equal(fw_tof_range_mm(&t), 1000);
    fw_tof_init(&t);
    feed(&t, &S, 1001, 3);
    assert_int_equal(fw_tof_status(&t), FW_PROX_NO_TARGET);
    fw_tof_init(&t);
    for (int i = 0; i < 3; i++) {
        fw_tof_process(&t, &S, FW_TOF_DEV_SIGNAL_FAIL, 0); /* nothing in view */
    }
    assert_int_equal(fw_tof_status(&t), FW_PROX_NO_TARGET);
}

static void test_single_spike_and_dropout_rejected(void **st)
{
    (void)st;
    fw_tof_settings s = S;
    s.alpha_q8 = 256; /* no smoothing: the output is the median itself */
    fw_tof t;
    fw_tof_init(&t);
    feed(&t, &s, 600, 3);
    fw_tof_process(&t, &s, FW_TOF_DEV_OK, 80); /* a one-sample spike towards the sensor */
    assert_int_equal(fw_tof_range_mm(&t), 600);
    feed(&t, &s, 600, 1);
    fw_tof_process(&t, &s, FW_TOF_DEV_SIGNAL_FAIL, 0); /* one dropout */
    assert_int_equal(fw_tof_status(&t), FW_PROX_VALID);
    assert_int_equal(fw_tof_range_mm(&t), 600);
    /* Two in a row are a real change, not a spike. */
    fw_tof_process(&t, &s, FW_TOF_DEV_OK, 300);
    fw_tof_process(&t, &s, FW_TOF_DEV_OK, 300);
    assert_int_equal(fw_tof_range_mm(&t), 300);
}

static void test_two_readings_take_the_nearer(void **st)
{
    (void)st;
    fw_tof_settings s = S;
    s.alpha_q8 = 256;
    fw_tof t;
    fw_tof_init(&t);
    fw_tof_process(&t, &s, FW_TOF_DEV_OK, 700);
    fw_tof_process(&t, &s, FW_TOF_DEV_OK, 650);
    assert_int_equal(fw_tof_range_mm(&t), 650);
}

static void test_lowpass_step_response(void **st)
{
    (void)st;
    fw_tof t;
    fw_tof_init(&t);
    feed(&t, &S, 800, 3);
    /* alpha = 0.5: after the median passes the step (2nd new sample), the filter halves
     * the error each reading: 800 -> 600 -> 500 -> 450 -> 425 ... towards 400. */
    fw_tof_process(&t, &S, FW_TOF_DEV_OK, 400);
    assert_int_equal(fw_tof_range_mm(&t), 800); /* median still 800 */
    fw_tof_process(&t, &S, FW_TOF_DEV_OK, 400);
    assert_int_equal(fw_tof_range_mm(&t), 600);
    fw_tof_process(&t, &S, FW_TOF_DEV_OK, 400);
    assert_int_equal(fw_tof_range_mm(&t), 500);
    feed(&t, &S, 400, 20);
    assert_int_equal(fw_tof_range_mm(&t), 400);
}

static void test_error_status_keeps_filter(void **st)
{
    (void)st;
    fw_tof t;
    fw_tof_init(&t);
    feed(&t, &S, 300, 3);
    fw_tof_process(&t, &S, 7 /* wrap-around fail */, 55);
    assert_int_equal(fw_tof_status(&t), FW_PROX_SENSOR_ERROR);
    assert_int_equal(fw_tof_range_mm(&t), FW_TOF_RANGE_NONE);
    fw_tof_process(&t, &S, FW_TOF_DEV_OK, 300);
    assert_int_equal(fw_tof_status(&t), FW_PROX_VALID);
    assert_int_equal(fw_tof_range_mm(&t), 300); /* the flagged 55 never entered the median */
}

static void test_reacquire_after_no_target(void **st)
{
    (void)st;
    fw_tof t;
    fw_tof_init(&t);
    feed(&t, &S, 900, 3);
    feed(&t, &S, 2000, 3);
    assert_int_equal(fw_tof_status(&t), FW_PROX_NO_TARGET);
    feed(&t, &S, 200, 2); /* median of (far, 200, 200) = 200, filter restarts there */
    assert_int_equal(fw_tof_range_mm(&t), 200);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_starts_not_valid),
        cmocka_unit_test(test_calibration_offset),
        cmocka_unit_test(test_blind_zone_and_limit_edges),
        cmocka_unit_test(test_single_spike_and_dropout_rejected),
        cmocka_unit_test(test_two_readings_take_the_nearer),
        cmocka_unit_test(test_lowpass_step_response),
        cmocka_unit_test(test_error_status_keeps_filter),
        cmocka_unit_test(test_reacquire_after_no_target),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
