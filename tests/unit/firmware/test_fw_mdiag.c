/* Unit tests of firmware/diag: stuck, erroring, silent and railed sensors. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "firmware/diag/fw_mdiag.h"

static const fw_mdiag_settings S = {100, 200000};

static void test_stuck_after_n_identical(void **st)
{
    (void)st;
    fw_mdiag d;
    fw_mdiag_init(&d);
    for (int i = 0; i < 99; i++) {
        fw_mdiag_tof(&d, 0, 345);
        fw_mdiag_cap(&d, 5000000u);
    }
    assert_false(fw_mdiag_tof_stuck(&d, &S));
    assert_false(fw_mdiag_cap_stuck(&d, &S));
    fw_mdiag_tof(&d, 0, 345);
    fw_mdiag_cap(&d, 5000000u);
    assert_true(fw_mdiag_tof_stuck(&d, &S));
    assert_true(fw_mdiag_cap_stuck(&d, &S));
    fw_mdiag_tof(&d, 0, 346); /* one different reading: alive again */
    fw_mdiag_cap(&d, 5000001u);
    assert_false(fw_mdiag_tof_stuck(&d, &S));
    assert_false(fw_mdiag_cap_stuck(&d, &S));
    fw_mdiag_settings off = {0, 200000};
    for (int i = 0; i < 500; i++) {
        fw_mdiag_tof(&d, 0, 346);
    }
    assert_false(fw_mdiag_tof_stuck(&d, &off)); /* 0 disables the check */
    assert_true(fw_mdiag_tof_stuck(&d, &S));
}

static void test_no_target_is_not_stuck(void **st)
{
    (void)st;
    fw_mdiag d;
    fw_mdiag_init(&d);
    for (int i = 0; i < 500; i++) {
        fw_mdiag_tof(&d, 2, 0); /* nothing in view, same code every time */
    }
    assert_false(fw_mdiag_tof_stuck(&d, &S));
    assert_int_equal(d.tof_errors, 0);
}

static void test_errors_make_invalid(void **st)
{
    (void)st;
    fw_mdiag d;
    fw_mdiag_init(&d);
    fw_mdiag_cap(&d, 5000000u);
    fw_mdiag_tof(&d, 5, 0);
    fw_mdiag_tof(&d, 5, 0);
    assert_false(fw_mdiag_invalid(&d, &S));
    fw_mdiag_tof(&d, 5, 0);
    assert_true(fw_mdiag_invalid(&d, &S));
    fw_mdiag_tof(&d, 0, 400);
    assert_false(fw_mdiag_invalid(&d, &S));
}

static void test_silent_after_timeout(void **st)
{
    (void)st;
    fw_mdiag d;
    fw_mdiag_init(&d);
    fw_mdiag_tof(&d, 0, 400);
    fw_mdiag_cap(&d, 5000000u);
    fw_mdiag_process(&d, 200000);
    assert_false(fw_mdiag_tof_silent(&d, &S)); /* exactly the timeout: not yet */
    fw_mdiag_process(&d, 1);
    assert_true(fw_mdiag_tof_silent(&d, &S));
    assert_true(fw_mdiag_cap_silent(&d, &S));
    assert_true(fw_mdiag_invalid(&d, &S));
    fw_mdiag_tof(&d, 0, 401);
    assert_false(fw_mdiag_tof_silent(&d, &S));
    assert_true(fw_mdiag_invalid(&d, &S)); /* capacitive still silent */
    fw_mdiag_cap(&d, 5000003u);
    assert_false(fw_mdiag_invalid(&d, &S));
    for (int i = 0; i < 10000; i++) {
        fw_mdiag_process(&d, UINT32_MAX / 2u); /* ageing saturates, never wraps to fresh */
    }
    assert_true(fw_mdiag_tof_silent(&d, &S));
}

static void test_railed_cap_invalid(void **st)
{
    (void)st;
    fw_mdiag d;
    fw_mdiag_init(&d);
    fw_mdiag_tof(&d, 0, 400);
    fw_mdiag_cap(&d, 0xFFFFFFu);
    assert_true(fw_mdiag_invalid(&d, &S));
    fw_mdiag_cap(&d, 0u);
    assert_true(fw_mdiag_invalid(&d, &S));
    fw_mdiag_cap(&d, 1u);
    assert_false(fw_mdiag_invalid(&d, &S));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stuck_after_n_identical),
        cmocka_unit_test(test_no_target_is_not_stuck),
        cmocka_unit_test(test_errors_make_invalid),
        cmocka_unit_test(test_silent_after_timeout),
        cmocka_unit_test(test_railed_cap_invalid),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
