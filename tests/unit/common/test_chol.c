/* common/chol: the factor reproduces A, the solve inverts it, and a matrix that is not positive
 * definite is refused. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "common/chol.h"
#include "common/xrng.h"

#define N 7u

/* A = B B^T + 0.1 I: symmetric positive definite. */
static void random_spd(xrng *r, double a[N * N])
{
    double b[N * N];
    for (uint32_t i = 0; i < N * N; i++) b[i] = 2.0 * xrng_uniform(r) - 1.0;
    for (uint32_t i = 0; i < N; i++)
        for (uint32_t j = 0; j < N; j++) {
            double t = (i == j) ? 0.1 : 0.0;
            for (uint32_t p = 0; p < N; p++) t += b[i * N + p] * b[j * N + p];
            a[i * N + j] = t;
        }
}

static void test_factor_and_solve_random_spd(void **state)
{
    (void)state;
    xrng r;
    xrng_seed(&r, 11, 0);
    for (int n = 0; n < 200; n++) {
        double a[N * N], l[N * N], b[N], x[N];
        random_spd(&r, a);
        assert_int_equal(chol_factor(N, a, l), 1);
        for (uint32_t i = 0; i < N; i++)
            for (uint32_t j = 0; j < N; j++) {
                double t = 0.0;
                for (uint32_t p = 0; p < N; p++) t += l[i * N + p] * l[j * N + p];
                assert_true(fabs(t - a[i * N + j]) <= 1e-12 * (1.0 + fabs(a[i * N + j])));
                if (j > i) assert_true(l[i * N + j] == 0.0);
            }
        for (uint32_t i = 0; i < N; i++) b[i] = 2.0 * xrng_uniform(&r) - 1.0;
        chol_solve(N, l, b, x);
        for (uint32_t i = 0; i < N; i++) {
            double t = 0.0;
            for (uint32_t p = 0; p < N; p++) t += a[i * N + p] * x[p];
            assert_true(fabs(t - b[i]) <= 1e-9);
        }
        chol_solve(N, l, b, b); /* in place */
        for (uint32_t i = 0; i < N; i++) assert_true(b[i] == x[i]);
    }
}

static void test_not_positive_definite_is_refused(void **state)
{
    (void)state;
    const double indefinite[4] = {1.0, 2.0, 2.0, 1.0}; /* eigenvalues 3 and -1 */
    const double singular[4] = {1.0, 1.0, 1.0, 1.0};
    const double nan[4] = {NAN, 0.0, 0.0, 1.0};
    double l[4];
    assert_int_equal(chol_factor(2, indefinite, l), 0);
    assert_int_equal(chol_factor(2, singular, l), 0);
    assert_int_equal(chol_factor(2, nan, l), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_factor_and_solve_random_spd),
        cmocka_unit_test(test_not_positive_definite_is_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
