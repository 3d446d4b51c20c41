/* Unit tests of firmware/cap (both builds): thresholds at and around the hysteresis edges,
 * debounce, and a baseline that tracks drift only while nothing is near. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "firmware/cap/fw_cap.h"

#define BASE 5000000u
static const fw_cap_settings S = {40000, 25000, 3, 10};

static void feed(fw_cap *c, const fw_cap_settings *s, uint32_t raw, int n)
{
    for (int i = 0; i < n; i++) {
        fw_cap_process(c, s, raw);
    }
}

static fw_cap primed(const fw_cap_settings *s)
{
    fw_cap c;
    fw_cap_init(&c);
    feed(&c, s, BASE, 1);
    return c;
}

static void test_on_edge(void **st)
{
    (void)st;
    fw_cap_settings s = S;
    s.debounce = 1;
    s.base_shift = 16; /* hold the baseline still for the edge checks */
    fw_cap c = primed(&s);
    feed(&c, &s, BASE + 39999u, 5); /* one count below on */
    assert_int_equal(fw_cap_flag(&c), 0);
    feed(&c, &s, BASE + 40000u, 1); /* exactly on */
    assert_int_equal(fw_cap_flag(&c), 1);
}

static void test_off_edge_hysteresis(void **st)
{
    (void)st;
    fw_cap_settings s = S;
    s.debounce = 1;
    s.base_shift = 16;
    fw_cap c = primed(&s);
    feed(&c, &s, BASE + 50000u, 1);
    assert_int_equal(fw_cap_flag(&c), 1);
    feed(&c, &s, BASE + 30000u, 5); /* between off and on: stays on (hysteresis) */
    assert_int_equal(fw_cap_flag(&c), 1);
    feed(&c, &s, BASE + 25000u, 5); /* exactly off: still on (off is "below off") */
    assert_int_equal(fw_cap_flag(&c), 1);
    feed(&c, &s, BASE + 24999u, 1);
    assert_int_equal(fw_cap_flag(&c), 0);
    feed(&c, &s, BASE + 30000u, 5); /* between again: stays off */
    assert_int_equal(fw_cap_flag(&c), 0);
}

static void test_debounce(void **st)
{
    (void)st;
    fw_cap_settings s = S;
    s.base_shift = 16;
    fw_cap c = primed(&s);
    feed(&c, &s, BASE + 60000u, 2);
    assert_int_equal(fw_cap_flag(&c), 0); /* 2 of 3 */
    feed(&c, &s, BASE, 1);                /* interrupted: count restarts */
    feed(&c, &s, BASE + 60000u, 2);
    assert_int_equal(fw_cap_flag(&c), 0);
    feed(&c, &s, BASE + 60000u, 1);
    assert_int_equal(fw_cap_flag(&c), 1);
    feed(&c, &s, BASE, 2);
    assert_int_equal(fw_cap_flag(&c), 1);
    feed(&c, &s, BASE, 1);
    assert_int_equal(fw_cap_flag(&c), 0);
}

static void test_baseline_tracks_slow_drift(void **st)
{
    (void)st;
    fw_cap c = primed(&S);
    /* +100000 counts over 20000 samples (100 s at 200 S/s): 5 counts per sample. The lag of
     * a first-order tracker is slope * 2^shift = 5120 counts, far below the off threshold. */
    uint32_t raw = BASE;
    for (int i = 0; i < 20000; i++) {
        raw += 5u;
        fw_cap_process(&c, &S, raw);
        assert_int_equal(fw_cap_flag(&c), 0);
    }
    int32_t lag = (int32_t)raw - fw_cap_baseline_counts(&c);
    assert_in_range(lag, 4900, 5300);
}

static void test_baseline_frozen_while_near(void **st)
{
    (void)st;
    fw_cap c = primed(&S);
    feed(&c, &S, BASE + 60000u, 2000); /* a hand held still for 10 s */
    assert_int_equal(fw_cap_flag(&c), 1);
    assert_int_equal(fw_cap_baseline_counts(&c), (int32_t)BASE);
    assert_int_equal(fw_cap_strength(&c), 60000 / 4096);
    feed(&c, &S, BASE, 3);
    assert_int_equal(fw_cap_flag(&c), 0);
}

static void test_baseline_tracks_downward(void **st)
{
    (void)st;
    fw_cap c = primed(&S);
    feed(&c, &S, BASE - 20000u, 30000);
    /* Converges to within the fixed build's dead band: a step rounds to zero once
     * |raw - baseline| < 2^(shift-1) / 2^FW_CAP_BASE_Q counts (8 at shift 10). */
    int32_t err = fw_cap_baseline_counts(&c) - (int32_t)(BASE - 20000u);
    int32_t band = (1 << (S.base_shift - 1)) / (1 << FW_CAP_BASE_Q) + 1;
    assert_true(err >= -band && err <= band);
    assert_true(fw_cap_baseline_counts(&c) < (int32_t)(BASE - 19000u)); /* it did move */
}

static void test_strength_saturates(void **st)
{
    (void)st;
    fw_cap c = primed(&S);
    feed(&c, &S, BASE + 4000000u, 3);
    assert_int_equal(fw_cap_strength(&c), 255);
    feed(&c, &S, BASE - 100000u, 3);
    assert_int_equal(fw_cap_strength(&c), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_on_edge),
        cmocka_unit_test(test_off_edge_hysteresis),
        cmocka_unit_test(test_debounce),
        cmocka_unit_test(test_baseline_tracks_slow_drift),
        cmocka_unit_test(test_baseline_frozen_while_near),
        cmocka_unit_test(test_baseline_tracks_downward),
        cmocka_unit_test(test_strength_saturates),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
