/* common/xrng: the published xoshiro256** sequence for a given state, streams that differ,
 * and the ranges of the bounded draws. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "common/xrng.h"

static void test_xoshiro256starstar_reference(void **st)
{
    (void)st;
    /* State {1, 2, 3, 4}: the first outputs of the reference implementation
     * (prng.di.unimi.it/xoshiro256starstar.c). */
    xrng r = {{1u, 2u, 3u, 4u}};
    static const uint64_t want[] = {11520u, 0u, 1509978240u, 1215971899390074240u};
    for (size_t i = 0; i < sizeof want / sizeof want[0]; ++i) assert_true(xrng_next(&r) == want[i]);
}

static void test_streams_differ_and_repeat(void **st)
{
    (void)st;
    xrng a, b, c;
    xrng_seed(&a, 42, 0);
    xrng_seed(&b, 42, 1);
    xrng_seed(&c, 42, 0);
    int same = 0;
    for (int i = 0; i < 1000; ++i) {
        const uint64_t x = xrng_next(&a);
        same += x == xrng_next(&b);
        assert_true(x == xrng_next(&c));
    }
    assert_int_equal(same, 0);
}

static void test_bounded_draws(void **st)
{
    (void)st;
    xrng r;
    xrng_seed(&r, 7, 0);
    uint32_t seen[7] = {0};
    for (int i = 0; i < 70000; ++i) {
        const uint32_t k = xrng_below(&r, 7u);
        assert_true(k < 7u);
        seen[k]++;
        const double u = xrng_range(&r, -2.0, 3.0);
        assert_true(u >= -2.0 && u < 3.0);
    }
    for (int k = 0; k < 7; ++k)
        assert_true(seen[k] > 9400u && seen[k] < 10600u); /* 10000 +- 6 sigma */
    assert_int_equal(xrng_below(&r, 1u), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_xoshiro256starstar_reference),
        cmocka_unit_test(test_streams_differ_and_repeat),
        cmocka_unit_test(test_bounded_draws),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
