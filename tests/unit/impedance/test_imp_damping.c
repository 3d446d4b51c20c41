/* Damping from damping ratio and mass matrix: diagonal and double-diagonalisation (modal). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "host/impedance/imp_damping.h"
#include "imp_testsim.h"

#define N IMP_NJ

/* Gauss-Jordan inverse with partial pivoting (independent of the module's Cholesky). */
static void inv(const double a_in[N * N], double out[N * N])
{
    double a[N * N];
    memcpy(a, a_in, sizeof a);
    for (int i = 0; i < N * N; ++i) out[i] = (i % (N + 1) == 0) ? 1.0 : 0.0;
    for (int c = 0; c < N; ++c) {
        int p = c;
        for (int r = c + 1; r < N; ++r)
            if (fabs(a[r * N + c]) > fabs(a[p * N + c])) p = r;
        for (int k = 0; k < N; ++k) {
            double t = a[c * N + k];
            a[c * N + k] = a[p * N + k];
            a[p * N + k] = t;
            t = out[c * N + k];
            out[c * N + k] = out[p * N + k];
            out[p * N + k] = t;
        }
        double piv = a[c * N + c];
        for (int k = 0; k < N; ++k) {
            a[c * N + k] /= piv;
            out[c * N + k] /= piv;
        }
        for (int r = 0; r < N; ++r) {
            if (r == c) continue;
            double f = a[r * N + c];
            for (int k = 0; k < N; ++k) {
                a[r * N + k] -= f * a[c * N + k];
                out[r * N + k] -= f * out[c * N + k];
            }
        }
    }
}

static void mul(const double a[N * N], const double b[N * N], double c[N * N])
{
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) {
            double t = 0.0;
            for (int k = 0; k < N; ++k) t += a[i * N + k] * b[k * N + j];
            c[i * N + j] = t;
        }
}

static void test_diag_formula(void **st)
{
    (void)st;
    xrng r;
    xrng_seed(&r, 1, 0);
    double m[N * N], d[N * N], k[N];
    ts_random_mass(&r, 0.01, 3.0, 0.5, m);
    for (int i = 0; i < N; ++i) k[i] = xrng_range(&r, 25.0, 1000.0);
    imp_damp_ws ws;
    imp_damp_ws_init(&ws);
    assert_int_equal(imp_damping(IMP_DAMP_DIAG, 0.7, k, m, d, &ws), IMP_DAMP_OK);
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j)
            assert_float_equal(d[i * N + j], i == j ? 1.4 * sqrt(k[i] * m[i * N + i]) : 0.0, 1e-12);
}

static void test_modal_equals_diag_for_diagonal_mass(void **st)
{
    (void)st;
    double m[N * N] = {0}, d1[N * N], d2[N * N];
    const double k[N] = {1000, 800, 500, 200, 100, 50, 25};
    const double mii[N] = {3.1, 2.5, 0.9, 0.8, 0.1, 0.05, 0.01};
    for (int i = 0; i < N; ++i) m[i * N + i] = mii[i];
    imp_damp_ws ws;
    imp_damp_ws_init(&ws);
    assert_int_equal(imp_damping(IMP_DAMP_MODAL, 0.7, k, m, d1, &ws), IMP_DAMP_OK);
    imp_damping(IMP_DAMP_DIAG, 0.7, k, m, d2, &ws);
    for (int i = 0; i < N * N; ++i) assert_float_equal(d1[i], d2[i], 1e-9 * (1 + fabs(d2[i])));
}

/* The defining property of the modal (double-diagonalisation) damping: D symmetric PSD and
 * D M^-1 D = 4 zeta^2 K, which has exactly one PSD solution and makes every mode of
 * M qdd + D qd + K q = 0 damped with ratio zeta; also D M^-1 K = K M^-1 D (classical damping). */
static void test_modal_property_random(void **st)
{
    (void)st;
    xrng r;
    xrng_seed(&r, 42, 0);
    imp_damp_ws ws;
    imp_damp_ws_init(&ws);
    uint32_t max_sweeps = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        double m[N * N], d[N * N], k[N], kk[N * N] = {0}, mi[N * N], t1[N * N], t2[N * N];
        ts_random_mass(&r, 0.005, 4.0, xrng_range(&r, 0.0, 0.95), m);
        double zeta = xrng_range(&r, 0.05, 1.5);
        for (int i = 0; i < N; ++i) {
            k[i] = (trial % 7 == 0 && i == 3) ? 0.0 : xrng_range(&r, 25.0, 1000.0);
            kk[i * N + i] = k[i];
        }
        assert_int_equal(imp_damping(IMP_DAMP_MODAL, zeta, k, m, d, &ws), IMP_DAMP_OK);
        if (ws.sweeps > max_sweeps) max_sweeps = ws.sweeps;
        inv(m, mi);
        mul(d, mi, t1);
        mul(t1, d, t2); /* D M^-1 D */
        double kmax = 1000.0;
        for (int i = 0; i < N; ++i)
            for (int j = 0; j < N; ++j) {
                assert_float_equal(d[i * N + j], d[j * N + i], 1e-12 * (1 + fabs(d[i * N + j])));
                assert_float_equal(t2[i * N + j], 4 * zeta * zeta * kk[i * N + j], 1e-7 * kmax);
            }
        mul(t1, kk, t2); /* D M^-1 K */
        double t3[N * N], t4[N * N];
        mul(kk, mi, t3);
        mul(t3, d, t4); /* K M^-1 D */
        double scale = 0.0;
        for (int i = 0; i < N * N; ++i) scale = fmax(scale, fabs(t2[i]));
        for (int i = 0; i < N * N; ++i) assert_float_equal(t2[i], t4[i], 1e-8 * scale);
        for (int s = 0; s < 5; ++s) { /* PSD */
            double x[N], q = 0.0;
            for (int i = 0; i < N; ++i) x[i] = xrng_range(&r, -1, 1);
            for (int i = 0; i < N; ++i)
                for (int j = 0; j < N; ++j) q += x[i] * d[i * N + j] * x[j];
            assert_true(q >= -1e-9);
        }
    }
    assert_true(max_sweeps < IMP_DAMP_MAX_SWEEPS); /* converged, never stopped by the bound */
}

static void test_scalar_case(void **st)
{
    (void)st;
    /* one joint coupled to nothing: D = 2 zeta sqrt(K M) = 2 * 0.5 * sqrt(400 * 0.25) = 10 */
    double m[N * N] = {0}, d[N * N];
    double k[N] = {400, 0, 0, 0, 0, 0, 0};
    for (int i = 0; i < N; ++i) m[i * N + i] = i == 0 ? 0.25 : 1.0;
    imp_damp_ws ws;
    imp_damp_ws_init(&ws);
    imp_damping(IMP_DAMP_MODAL, 0.5, k, m, d, &ws);
    assert_float_equal(d[0], 10.0, 1e-12);
    for (int i = 1; i < N * N; ++i) assert_float_equal(d[i], 0.0, 1e-12);
}

static void test_not_positive_definite_falls_back(void **st)
{
    (void)st;
    /* positive diagonal but indefinite (m_01 > sqrt(m_00 m_11)): Cholesky fails -> DIAG */
    double m[N * N] = {0}, d[N * N];
    for (int i = 0; i < N; ++i) m[i * N + i] = 1.0;
    m[1] = m[N] = 1.5;
    double k[N] = {100, 100, 100, 100, 100, 100, 100};
    imp_damp_ws ws;
    imp_damp_ws_init(&ws);
    assert_int_equal(imp_damping(IMP_DAMP_MODAL, 0.7, k, m, d, &ws), IMP_DAMP_FELL_BACK);
    assert_float_equal(d[0], 14.0, 1e-12);
    assert_float_equal(d[1], 0.0, 0.0);
}

/* Warm start: along a smooth sequence (M drifting as a moving arm's does, K slewing down and
 * up), D from the carried workspace equals D from a fresh one on every call, and the warm
 * calls need fewer sweeps. */
static void test_warm_start_same_result_fewer_sweeps(void **st)
{
    (void)st;
    xrng r;
    xrng_seed(&r, 7, 0);
    double m0[N * N], m1[N * N];
    ts_random_mass(&r, 0.01, 3.0, 0.6, m0);
    ts_random_mass(&r, 0.01, 3.0, 0.6, m1);
    imp_damp_ws warm, cold;
    imp_damp_ws_init(&warm);
    uint32_t sw_warm = 0, sw_cold = 0;
    const int steps = 1000;
    for (int n = 0; n < steps; ++n) {
        const double u = (double)n / steps, w = 0.5 - 0.5 * cos(6.283185307179586 * u);
        double m[N * N], k[N], dw[N * N], dc[N * N];
        for (int i = 0; i < N * N; ++i) m[i] = (1.0 - u) * m0[i] + u * m1[i]; /* stays PD */
        for (int i = 0; i < N; ++i) k[i] = 1000.0 - 975.0 * w * (i + 1) / N;
        assert_int_equal(imp_damping(IMP_DAMP_MODAL, 0.7, k, m, dw, &warm), IMP_DAMP_OK);
        imp_damp_ws_init(&cold);
        assert_int_equal(imp_damping(IMP_DAMP_MODAL, 0.7, k, m, dc, &cold), IMP_DAMP_OK);
        double scale = 0.0;
        for (int i = 0; i < N * N; ++i) scale = fmax(scale, fabs(dc[i]));
        for (int i = 0; i < N * N; ++i) assert_float_equal(dw[i], dc[i], 1e-11 * scale);
        if (n > 0) {
            sw_warm += warm.sweeps;
            sw_cold += cold.sweeps;
        }
    }
    print_message("  sweeps per call: warm %.2f, cold %.2f\n", (double)sw_warm / (steps - 1),
                  (double)sw_cold / (steps - 1));
    assert_true(2 * sw_warm < sw_cold + sw_cold / 4); /* well under two thirds */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_diag_formula),
        cmocka_unit_test(test_modal_equals_diag_for_diagonal_mass),
        cmocka_unit_test(test_modal_property_random),
        cmocka_unit_test(test_scalar_case),
        cmocka_unit_test(test_not_positive_definite_falls_back),
        cmocka_unit_test(test_warm_start_same_result_fewer_sweeps),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
