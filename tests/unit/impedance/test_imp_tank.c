/* Energy tank: bounds, refusals, refunds, and its ledger under random operation sequences. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>

#include "host/impedance/imp_tank.h"
#include "imp_testsim.h"

static const imp_tank_settings SET = {
    .t_max_j = 1.0, .t_min_j = 0.1, .t_init_j = 0.5, .refund = true};

static void test_fill_clips_at_max(void **st)
{
    (void)st;
    imp_tank t;
    imp_tank_init(&t, &SET);
    assert_float_equal(imp_tank_fill(&t, &SET, 0.3), 0.0, 0.0);
    assert_float_equal(t.t_j, 0.8, 1e-15);
    assert_float_equal(imp_tank_fill(&t, &SET, 0.5), 0.3, 1e-15); /* 0.2 fits, 0.3 is heat */
    assert_float_equal(t.t_j, 1.0, 0.0);
    assert_float_equal(imp_tank_fill(&t, &SET, 0.25), 0.25, 0.0); /* full: sigma = 0 */
    assert_float_equal(t.t_j, 1.0, 0.0);
    assert_float_equal(t.heat_j, 0.55, 1e-15);
    assert_float_equal(imp_tank_x(&t), sqrt(2.0), 1e-15); /* T = x^2 / 2 */
}

static void test_pay_refused_below_epsilon(void **st)
{
    (void)st;
    imp_tank t;
    imp_tank_init(&t, &SET);
    assert_true(imp_tank_pay(&t, &SET, 0.3));
    assert_float_equal(t.t_j, 0.2, 1e-15);
    assert_false(imp_tank_pay(&t, &SET, 0.11)); /* would leave 0.09 < epsilon */
    assert_float_equal(t.t_j, 0.2, 1e-15);
    assert_int_equal(t.n_refused, 1);
    assert_true(imp_tank_pay(&t, &SET, 0.1 - 1e-12)); /* leaves just above epsilon */
    assert_false(imp_tank_pay(&t, &SET, 1e-9));
    assert_int_equal(t.n_refused, 2);
    assert_true(imp_tank_pay(&t, &SET, 0.0)); /* free changes always pass */
}

static void test_release_refund_or_heat(void **st)
{
    (void)st;
    imp_tank t;
    imp_tank_init(&t, &SET);
    assert_float_equal(imp_tank_release(&t, &SET, 0.4), 0.0, 0.0);
    assert_float_equal(t.t_j, 0.9, 1e-15);
    assert_float_equal(imp_tank_release(&t, &SET, 0.4), 0.3, 1e-15);
    assert_float_equal(t.t_j, 1.0, 0.0);

    imp_tank_settings nr = SET;
    nr.refund = false;
    imp_tank_init(&t, &nr);
    assert_float_equal(imp_tank_release(&t, &nr, 0.4), 0.4, 0.0);
    assert_float_equal(t.t_j, 0.5, 0.0);
    assert_float_equal(t.heat_j, 0.4, 0.0);
}

static void test_random_ledger_and_bounds(void **st)
{
    (void)st;
    xrng r;
    xrng_seed(&r, 7, 0);
    for (int trial = 0; trial < 2000; ++trial) {
        imp_tank_settings s = {.t_min_j = xrng_range(&r, 1e-4, 0.01)};
        s.t_max_j = s.t_min_j + xrng_range(&r, 1e-3, 2.0);
        s.t_init_j = xrng_range(&r, s.t_min_j, s.t_max_j);
        s.refund = xrng_below(&r, 2);
        imp_tank t;
        imp_tank_init(&t, &s);
        double in_total = 0.0; /* everything offered to the tank */
        for (int k = 0; k < 500; ++k) {
            double e = xrng_range(&r, 0.0, 0.3 * (s.t_max_j - s.t_min_j));
            switch (xrng_below(&r, 3)) {
            case 0:
                imp_tank_fill(&t, &s, e);
                in_total += e;
                break;
            case 1:
                imp_tank_release(&t, &s, e);
                in_total += e;
                break;
            default: {
                double before = t.t_j;
                bool ok = imp_tank_pay(&t, &s, e);
                assert_true(ok == (before - e >= s.t_min_j));
            }
            }
            assert_true(t.t_j >= s.t_min_j && t.t_j <= s.t_max_j);
            double ledger = s.t_init_j + t.filled_j + t.refunded_j - t.paid_j;
            assert_float_equal(t.t_j, ledger, 1e-12 * (1 + in_total));
            /* offered = stored + heat */
            assert_float_equal(in_total, t.filled_j + t.refunded_j + t.heat_j,
                               1e-12 * (1 + in_total));
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fill_clips_at_max),
        cmocka_unit_test(test_pay_refused_below_epsilon),
        cmocka_unit_test(test_release_refund_or_heat),
        cmocka_unit_test(test_random_ledger_and_bounds),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
