/* common/pctl: the nearest-rank percentile, against its definition (the smallest sample with at
 * least p % of the samples at or below it) by brute force, against numpy's
 * np.percentile(x, p, method="inverted_cdf") on known cases, and its sorts. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "common/pctl.h"
#include "common/xrng.h"

/* The definition: the 0-based index of the smallest of 0..n-1 (sorted samples) such that at
 * least p % of the n samples (p in hundredths) are at or below it, in exact integers. */
static size_t by_definition(size_t n, uint32_t p_x100)
{
    for (size_t i = 0; i < n; ++i)
        if ((uint64_t)(i + 1u) * PCTL_MAX >= (uint64_t)p_x100 * n) return i;
    return n - 1u;
}

static void test_index_is_the_definition(void **st)
{
    (void)st;
    static const uint32_t ps[] = {0u,    1u,    100u,  2500u, 3333u, 5000u,
                                  5001u, 9000u, 9900u, 9950u, 9999u, 10000u};
    for (size_t n = 1; n <= 1000u; ++n)
        for (size_t k = 0; k < sizeof ps / sizeof ps[0]; ++k) {
            const size_t i = pctl_index(n, ps[k]);
            assert_true(i < n);
            assert_int_equal(i, by_definition(n, ps[k]));
        }
}

static void test_index_matches_numpy_inverted_cdf(void **st)
{
    (void)st;
    /* np.percentile(np.arange(1, n + 1), p, method="inverted_cdf") - 1 */
    assert_int_equal(pctl_index(4, PCTL_MEDIAN), 1); /* lower middle of an even count */
    assert_int_equal(pctl_index(5, PCTL_MEDIAN), 2);
    assert_int_equal(pctl_index(100, PCTL_P99), 98);
    assert_int_equal(pctl_index(101, PCTL_P99), 99);
    assert_int_equal(pctl_index(200, PCTL_P99), 197);
    assert_int_equal(pctl_index(20000, PCTL_P99), 19799);
    assert_int_equal(pctl_index(1, PCTL_P99), 0);
    assert_int_equal(pctl_index(3, 0u), 0);
    assert_int_equal(pctl_index(3, PCTL_MAX), 2);
    assert_int_equal(pctl_index(7, 3333u), 2);
}

static void test_sorts(void **st)
{
    (void)st;
    xrng r;
    xrng_seed(&r, 1, 0);
    double d[257];
    uint64_t u[257];
    uint32_t w[257];
    for (size_t i = 0; i < 257u; ++i) {
        d[i] = xrng_range(&r, -5.0, 5.0);
        u[i] = xrng_next(&r);
        w[i] = xrng_below(&r, 1000u); /* with repeats */
    }
    pctl_sort_f64(d, 257u);
    pctl_sort_u64(u, 257u);
    pctl_sort_u32(w, 257u);
    for (size_t i = 1; i < 257u; ++i) {
        assert_true(d[i - 1] <= d[i]);
        assert_true(u[i - 1] <= u[i]);
        assert_true(w[i - 1] <= w[i]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_index_is_the_definition),
        cmocka_unit_test(test_index_matches_numpy_inverted_cdf),
        cmocka_unit_test(test_sorts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
