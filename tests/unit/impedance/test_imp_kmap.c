/* Stiffness map K(|s|) (Fig. 4) and which distance drives which joint. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>

#include "host/impedance/imp_kmap.h"

static const imp_kmap MAP = {
    .k_high_nm_rad = 1000.0, .k_low_nm_rad = 25.0, .d_far_m = 0.30, .d_near_m = 0.15};

static void test_endpoints_and_saturation(void **st)
{
    (void)st;
    assert_float_equal(imp_kmap_eval(&MAP, 0.30), 1000.0, 1e-9);
    assert_float_equal(imp_kmap_eval(&MAP, 0.15), 25.0, 1e-9);
    assert_float_equal(imp_kmap_eval(&MAP, 0.31), 1000.0, 1e-9);
    assert_float_equal(imp_kmap_eval(&MAP, 5.0), 1000.0, 1e-9);
    assert_float_equal(imp_kmap_eval(&MAP, INFINITY), 1000.0, 1e-9);
    assert_float_equal(imp_kmap_eval(&MAP, 0.10), 25.0, 1e-9);
    assert_float_equal(imp_kmap_eval(&MAP, 0.0), 25.0, 1e-9);
    assert_float_equal(imp_kmap_eval(&MAP, -0.05), 25.0, 1e-9); /* penetration */
    assert_float_equal(imp_kmap_eval(&MAP, -INFINITY), 25.0, 1e-9);
}

static void test_smoothstep_values(void **st)
{
    (void)st;
    /* u = 0.5 -> S = 0.5; u = 0.25 -> S = 0.0625 * 2.5 = 0.15625; u = 0.75 -> 0.84375 */
    assert_float_equal(imp_kmap_eval(&MAP, 0.225), 25.0 + 975.0 * 0.5, 1e-9);
    assert_float_equal(imp_kmap_eval(&MAP, 0.1875), 25.0 + 975.0 * 0.15625, 1e-9);
    assert_float_equal(imp_kmap_eval(&MAP, 0.2625), 25.0 + 975.0 * 0.84375, 1e-9);
}

static void test_monotone_and_c1(void **st)
{
    (void)st;
    /* Non-decreasing everywhere; slope continuous: ~0 at both ends of the blend, at most
     * 1.5 * 975 / 0.15 = 9750 Nm/rad/m in the middle. */
    const double h = 1e-6;
    double prev = imp_kmap_eval(&MAP, 0.0);
    double max_slope = 0.0;
    for (int i = 1; i <= 4000; ++i) {
        double d = 0.0001 * i;
        double k = imp_kmap_eval(&MAP, d);
        assert_true(k >= prev - 1e-12);
        prev = k;
        double slope = (imp_kmap_eval(&MAP, d + h) - imp_kmap_eval(&MAP, d - h)) / (2 * h);
        if (slope > max_slope) max_slope = slope;
    }
    assert_float_equal(max_slope, 9750.0, 1.0);
    double s_near = (imp_kmap_eval(&MAP, 0.15 + h) - imp_kmap_eval(&MAP, 0.15)) / h;
    double s_far = (imp_kmap_eval(&MAP, 0.30) - imp_kmap_eval(&MAP, 0.30 - h)) / h;
    assert_true(fabs(s_near) < 1.0); /* a kinked (linear) map would give 6500 here */
    assert_true(fabs(s_far) < 1.0);
}

static void test_joint_follows_min_of_outer_links(void **st)
{
    (void)st;
    const double link[IMP_NJ] = {0.5, 0.4, 0.2, 0.6, 0.35, 0.1, 0.9};
    double joint[IMP_NJ];
    uint64_t nbad = 0;
    imp_kmap_joint_dist(link, joint, &nbad);
    for (int i = 0; i < IMP_NJ; ++i) { /* brute force: min over links j >= i */
        double m = INFINITY;
        for (int j = i; j < IMP_NJ; ++j) m = fmin(m, link[j]);
        assert_float_equal(joint[i], m, 0.0);
    }
    assert_float_equal(joint[6], 0.9, 0.0);
    assert_float_equal(joint[5], 0.1, 0.0);
    assert_float_equal(joint[0], 0.1, 0.0);
    assert_int_equal(nbad, 0);

    /* an obstacle near link 3 softens joints 1..3 only */
    const double l3[IMP_NJ] = {INFINITY, INFINITY, 0.12, INFINITY, INFINITY, INFINITY, INFINITY};
    imp_kmap_joint_dist(l3, joint, &nbad);
    for (int i = 0; i < IMP_NJ; ++i) assert_true(i <= 2 ? joint[i] == 0.12 : isinf(joint[i]));
}

static void test_nan_distance_counted_and_soft(void **st)
{
    (void)st;
    const double link[IMP_NJ] = {1, 1, 1, NAN, 1, 1, 1};
    double joint[IMP_NJ];
    uint64_t nbad = 0;
    imp_kmap_joint_dist(link, joint, &nbad);
    assert_int_equal(nbad, 1);
    for (int i = 0; i < IMP_NJ; ++i) assert_float_equal(joint[i], i <= 3 ? 0.0 : 1.0, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_endpoints_and_saturation),
        cmocka_unit_test(test_smoothstep_values),
        cmocka_unit_test(test_monotone_and_c1),
        cmocka_unit_test(test_joint_follows_min_of_outer_links),
        cmocka_unit_test(test_nan_distance_counted_and_soft),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
