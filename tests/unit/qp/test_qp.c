/* Unit tests of the Goldfarb-Idnani QP solver: hand-solved problems, status codes, KKT
 * conditions on random problems (an oracle independent of the method), warm starts. The
 * comparison with quadprog/osqp on thousands of problems is tests/py/qp/. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "common/xrng.h"
#include "host/qp/qp.h"
#include "tests/unit/qp/qp_fake_clock.h"

static qp_problem P;
static qp_settings S;
static qp_workspace W;
static qp_result R;

static void reset(int32_t n, int32_t m)
{
    memset(&P, 0, sizeof P);
    P.n = n;
    P.m = m;
    for (int32_t i = 0; i < n; ++i) {
        P.lb[i] = -INFINITY;
        P.ub[i] = INFINITY;
    }
    qp_settings_default(&S);
    qp_workspace_init(&W);
}

/* Reproducible random data: the tests' one stream (stream 0, seeded in main()). */
static xrng rng;
static double urand(void)
{
    return xrng_uniform(&rng);
}
static double nrand(void)
{
    return xrng_range(&rng, -1.0, 1.0);
}

static void random_problem(int32_t n, int32_t m)
{
    reset(n, m);
    double M[QP_N_MAX][QP_N_MAX];
    for (int32_t i = 0; i < n; ++i)
        for (int32_t j = 0; j < n; ++j) M[i][j] = nrand();
    for (int32_t i = 0; i < n; ++i)
        for (int32_t j = 0; j < n; ++j) {
            double s = (i == j) ? 0.1 : 0.0;
            for (int32_t k = 0; k < n; ++k) s += M[i][k] * M[j][k];
            P.H[i][j] = s;
        }
    for (int32_t i = 0; i < n; ++i) {
        P.f[i] = 2.0 * nrand();
        P.lb[i] = -0.5 - urand();
        P.ub[i] = 0.5 + urand();
    }
    for (int32_t k = 0; k < m; ++k) {
        for (int32_t j = 0; j < n; ++j) P.A[k][j] = nrand();
        P.b[k] = 0.3 * urand() - 0.1; /* x = 0 near-feasible: both kinds of problem */
    }
}

/* Asserts the KKT conditions of R for P: stationarity H x + f + A'l_A + l_ub - l_lb = 0,
 * primal feasibility, l >= 0 and complementary slackness. */
static void assert_kkt(double tol)
{
    int32_t n = P.n, m = P.m;
    double g[QP_N_MAX];
    double scale = 1.0;
    for (int32_t i = 0; i < n; ++i) {
        double s = P.f[i];
        for (int32_t j = 0; j < n; ++j) s += P.H[i][j] * R.x[j];
        g[i] = s;
        scale = fmax(scale, fabs(P.f[i]));
    }
    for (int32_t k = 0; k < m; ++k) {
        double ax = 0.0;
        for (int32_t j = 0; j < n; ++j) ax += P.A[k][j] * R.x[j];
        assert_true(ax <= P.b[k] + tol);
        assert_true(R.lambda[k] >= 0.0);
        assert_true(R.lambda[k] * fabs(ax - P.b[k]) <= tol * (1.0 + R.lambda[k]));
        for (int32_t j = 0; j < n; ++j) g[j] += R.lambda[k] * P.A[k][j];
    }
    for (int32_t j = 0; j < n; ++j) {
        double lu = R.lambda[m + j], ll = R.lambda[m + n + j];
        assert_true(R.x[j] <= P.ub[j] + tol && R.x[j] >= P.lb[j] - tol);
        assert_true(lu >= 0.0 && ll >= 0.0);
        if (lu > 0.0) assert_true(fabs(R.x[j] - P.ub[j]) <= tol);
        if (ll > 0.0) assert_true(fabs(R.x[j] - P.lb[j]) <= tol);
        g[j] += lu - ll;
    }
    for (int32_t j = 0; j < n; ++j) assert_true(fabs(g[j]) <= tol * scale * 10.0);
}

static void test_unconstrained(void **st)
{
    (void)st;
    reset(2, 0);
    P.H[0][0] = 4.0;
    P.H[0][1] = 1.0;
    P.H[1][0] = 1.0;
    P.H[1][1] = 3.0;
    P.f[0] = 1.0;
    P.f[1] = 2.0;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
    /* H x = -f: x = (-1/11, -7/11) */
    assert_true(fabs(R.x[0] + 1.0 / 11.0) < 1e-14);
    assert_true(fabs(R.x[1] + 7.0 / 11.0) < 1e-14);
    assert_int_equal(R.n_active, 0);
    assert_int_equal(R.iterations, 0);
}

static void test_one_row(void **st)
{
    (void)st;
    /* min 1/2 |x - (1,1)|^2 s.t. x1 + x2 <= 1 -> x = (1/2, 1/2), lambda = 1/2 */
    reset(2, 1);
    P.H[0][0] = P.H[1][1] = 1.0;
    P.f[0] = P.f[1] = -1.0;
    P.A[0][0] = P.A[0][1] = 1.0;
    P.b[0] = 1.0;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
    assert_true(fabs(R.x[0] - 0.5) < 1e-14 && fabs(R.x[1] - 0.5) < 1e-14);
    assert_true(fabs(R.lambda[0] - 0.5) < 1e-14);
    assert_true(fabs(R.obj - (0.25 - 1.0)) < 1e-14);
    assert_int_equal(R.n_active, 1);
    assert_int_equal(R.active[0], 0);
}

static void test_bounds(void **st)
{
    (void)st;
    /* min 1/2 |x|^2 - 3 x1 + 3 x2, -1 <= x <= 2 -> x = (2, -1), lambda_ub1 = 1, lambda_lb2 = 2 */
    reset(2, 0);
    P.H[0][0] = P.H[1][1] = 1.0;
    P.f[0] = -3.0;
    P.f[1] = 3.0;
    P.lb[0] = P.lb[1] = -1.0;
    P.ub[0] = P.ub[1] = 2.0;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
    assert_true(fabs(R.x[0] - 2.0) < 1e-14 && fabs(R.x[1] + 1.0) < 1e-14);
    assert_true(fabs(R.lambda[0] - 1.0) < 1e-14);     /* slot m + 0: ub of x1 */
    assert_true(fabs(R.lambda[2 + 1] - 2.0) < 1e-14); /* slot m + n + 1: lb of x2 */
    assert_true(R.lambda[1] == 0.0 && R.lambda[2] == 0.0);
}

static void test_equal_bounds_and_duplicates(void **st)
{
    (void)st;
    /* lb == ub pins x1; the same row three times (redundant) must not break the factors */
    reset(3, 3);
    for (int32_t i = 0; i < 3; ++i) P.H[i][i] = 1.0;
    P.f[0] = P.f[1] = P.f[2] = -1.0;
    P.lb[0] = P.ub[0] = 0.25;
    for (int32_t k = 0; k < 3; ++k) {
        P.A[k][1] = 1.0;
        P.A[k][2] = 1.0;
        P.b[k] = 1.0;
    }
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
    assert_true(fabs(R.x[0] - 0.25) < 1e-12);
    assert_true(fabs(R.x[1] - 0.5) < 1e-12 && fabs(R.x[2] - 0.5) < 1e-12);
    assert_kkt(1e-10);
}

static void test_infeasible(void **st)
{
    (void)st;
    reset(2, 2);
    P.H[0][0] = P.H[1][1] = 1.0;
    /* x1 + x2 <= -1 and -(x1 + x2) <= -1 */
    P.A[0][0] = P.A[0][1] = 1.0;
    P.b[0] = -1.0;
    P.A[1][0] = P.A[1][1] = -1.0;
    P.b[1] = -1.0;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INFEASIBLE);
    assert_int_equal(R.status, QP_INFEASIBLE);
    /* a row against bounds: x1 <= -2 with x1 >= -1 */
    reset(2, 1);
    P.H[0][0] = P.H[1][1] = 1.0;
    P.A[0][0] = 1.0;
    P.b[0] = -2.0;
    P.lb[0] = -1.0;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INFEASIBLE);
    /* crossed bounds */
    reset(1, 0);
    P.H[0][0] = 1.0;
    P.lb[0] = 1.0;
    P.ub[0] = 0.0;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INFEASIBLE);
    /* a zero row with a negative right-hand side: 0 <= -1 */
    reset(2, 1);
    P.H[0][0] = P.H[1][1] = 1.0;
    P.b[0] = -1.0;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INFEASIBLE);
    /* ... but with b >= 0 the zero row is harmless */
    P.b[0] = 0.0;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
}

static void test_not_convex_and_invalid(void **st)
{
    (void)st;
    reset(2, 0);
    P.H[0][0] = 1.0;
    P.H[1][0] = 2.0;
    P.H[0][1] = 2.0;
    P.H[1][1] = 1.0; /* indefinite */
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_NOT_CONVEX);
    P.H[1][0] = P.H[0][1] = 1.0; /* singular */
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_NOT_CONVEX);
    P.H[0][0] = P.H[1][1] = 0.0;
    P.H[1][0] = P.H[0][1] = 0.0;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_NOT_CONVEX);
    reset(2, 0);
    P.H[0][0] = P.H[1][1] = 1.0;
    P.f[1] = NAN;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
    P.f[1] = 0.0;
    P.n = 0;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
    P.n = QP_N_MAX + 1;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
    P.n = 2;
    P.m = QP_M_MAX + 1;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
    P.m = 0;
    P.lb[0] = INFINITY;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
}

/* Every non-finite entry the solver reads is refused, at the specialised sizes (7, 8) and a
 * generic one; what it does not read (H's upper triangle) and open bounds are not. */
static void test_invalid_entries(void **st)
{
    (void)st;
    const double bad[] = {NAN, INFINITY, -INFINITY};
    const int32_t sizes[] = {7, 8, 3};
    for (uint32_t z = 0; z < 3; ++z) {
        const int32_t n = sizes[z], m = 5;
        random_problem(n, m);
        const qp_problem good = P;
        P.H[0][n - 1] = NAN; /* upper triangle: not read */
        assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
        for (uint32_t k = 0; k < 3; ++k) {
            const double v = bad[k];
            P = good;
            P.H[n - 1][1] = v;
            assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
            P = good;
            P.H[2][2] = v;
            assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
            P = good;
            P.f[n - 1] = v;
            assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
            P = good;
            P.A[m - 1][n - 1] = v;
            assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
            P = good;
            P.A[0][0] = v;
            assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
            P = good;
            P.b[m - 1] = v;
            assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
        }
        P = good;
        P.lb[n - 1] = NAN;
        assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
        P = good;
        P.ub[0] = NAN;
        assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
        P = good;
        P.ub[1] = -INFINITY;
        assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
        P = good;
        P.lb[1] = -INFINITY;
        P.ub[1] = INFINITY;
        assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
    }
}

static void test_near_parallel_hands_over(void **st)
{
    (void)st;
    /* min 1/2 |x|^2 s.t. x1 <= -1 (row 0) and x1 + 1e-7 x2 <= -1 - 1e-7 (row 1), warm
     * started from {row 0}: at its optimum (-1, 0, 0) row 1 is violated, and its normal lies
     * within 1e-7 of row 0's direction, nearer than RS_TOL, so the range-space form hands
     * the solve to the null-space form. The optimum has row 1 alone active:
     * x = -t (1, 1e-7, 0), t = (1 + 1e-7) / (1 + 1e-14). */
    reset(3, 2);
    for (int32_t i = 0; i < 3; ++i) P.H[i][i] = 1.0;
    P.A[0][0] = 1.0;
    P.b[0] = -1.0;
    P.A[1][0] = 1.0;
    P.A[1][1] = 1e-7;
    P.b[1] = -1.0 - 1e-7;
    const int32_t row0 = 0;
    qp_workspace_set_warm(&W, 3, 2, &row0, 1);
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
    assert_true(R.fallback);
    assert_kkt(1e-12);
    const double t = (1.0 + 1e-7) / (1.0 + 1e-14);
    assert_true(fabs(R.x[0] + t) < 1e-15 && fabs(R.x[1] + 1e-7 * t) < 1e-20 && R.x[2] == 0.0);
    assert_int_equal(R.n_active, 1);
    assert_int_equal(R.active[0], 1);
    /* the same start with row 1 at a right angle stays in the range-space form */
    P.A[1][0] = 0.0;
    P.A[1][1] = 1.0;
    P.b[1] = -1.0;
    qp_workspace_set_warm(&W, 3, 2, &row0, 1);
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
    assert_false(R.fallback);
    assert_int_equal(R.n_active, 2);
    assert_true(fabs(R.x[0] + 1.0) < 1e-15 && fabs(R.x[1] + 1.0) < 1e-15);
}

static void test_max_iter(void **st)
{
    (void)st;
    /* needs three rows active: with max_iter = 2 it must stop and say so */
    reset(3, 0);
    for (int32_t i = 0; i < 3; ++i) {
        P.H[i][i] = 1.0;
        P.f[i] = -5.0;
        P.ub[i] = 1.0;
    }
    S.max_iter = 2;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_MAX_ITER);
    assert_int_equal(R.iterations, 2);
    S.max_iter = 3;
    qp_workspace_init(&W); /* cold again: a warm start would need fewer steps */
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
    assert_int_equal(R.iterations, 3);
}

static void test_random_kkt(void **st)
{
    (void)st;
    int32_t n_opt = 0, n_inf = 0, n_opt_fallback = 0;
    for (int32_t t = 0; t < 3000; ++t) {
        int32_t n = 1 + (int32_t)(urand() * QP_N_MAX);
        int32_t m = (int32_t)(urand() * 40.0);
        random_problem(n, m);
        if (m > 2 && t % 4 == 0) { /* nearly parallel pair */
            for (int32_t j = 0; j < n; ++j) P.A[1][j] = P.A[0][j] + 1e-7 * nrand();
            P.b[1] = P.b[0];
        }
        qp_status s = qp_solve(&P, &S, &W, &R);
        assert_true(s == QP_OPTIMAL || s == QP_INFEASIBLE);
        if (s == QP_OPTIMAL) {
            assert_kkt(1e-8);
            ++n_opt;
            n_opt_fallback += R.fallback;
        } else {
            ++n_inf;
        }
    }
    print_message("random: %d optimal (%d of them ended in the null-space form), %d infeasible\n",
                  n_opt, n_opt_fallback, n_inf);
    /* the generator makes both kinds: a solver that answers one way only fails here */
    assert_true(n_opt > 1000);
    assert_true(n_inf > 50);
    /* both forms of the method reach optima here: the nearly parallel pairs hand over */
    assert_true(n_opt_fallback > 20);
    assert_true(n_opt_fallback < n_opt / 2);
}

static void test_full_size(void **st)
{
    (void)st;
    random_problem(QP_N_MAX, QP_M_MAX);
    for (int32_t k = 0; k < QP_M_MAX; ++k) P.b[k] = 0.3 + urand(); /* x = 0 strictly feasible */
    for (int32_t i = 0; i < QP_N_MAX; ++i) P.f[i] = 20.0 * nrand();
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
    assert_true(R.n_active > 3);
    assert_kkt(1e-8);
}

static void test_warm_start(void **st)
{
    (void)st;
    /* a slowly changing sequence, like the controller's: warm answers equal cold answers and
     * take fewer steps overall */
    static qp_workspace cold;
    qp_result rc;
    random_problem(7, 20);
    for (int32_t i = 0; i < 7; ++i) P.f[i] = 6.0 * nrand();
    for (int32_t k = 0; k < P.m; ++k) P.b[k] = 0.2 + 0.5 * urand();
    qp_problem base = P;
    int32_t it_cold = 0, it_warm = 0, kept = 0;
    qp_settings sc = S;
    sc.warm_start = false;
    qp_workspace_init(&cold);
    for (int32_t t = 0; t < 200; ++t) {
        P = base;
        for (int32_t i = 0; i < 7; ++i) P.f[i] += 2.0 * sin(0.05 * t + i);
        for (int32_t k = 0; k < P.m; ++k) P.b[k] += 0.1 * cos(0.03 * t + k);
        qp_status s = qp_solve(&P, &S, &W, &R);
        assert_int_equal(s, qp_solve(&P, &sc, &cold, &rc));
        if (s != QP_OPTIMAL) continue;
        for (int32_t i = 0; i < 7; ++i) assert_true(fabs(R.x[i] - rc.x[i]) < 1e-9);
        assert_kkt(1e-8);
        it_cold += rc.iterations;
        it_warm += R.iterations;
        kept += R.warm_kept;
        if (R.warm_kept) {
            assert_true(R.n_active > 0);
            assert_int_equal(R.iterations, 0);
            assert_int_equal(R.n_active, rc.n_active);
        }
        assert_false(rc.warm_kept);
    }
    print_message("warm start: %d steps cold, %d warm; %d of 200 kept the remembered set\n",
                  it_cold, it_warm, kept);
    assert_true(it_cold > 100);
    assert_true(it_warm * 2 < it_cold);
    assert_true(kept > 120); /* the remembered set, factored in qp_setup, ends most of them */
}

static void test_warm_start_bad_guess(void **st)
{
    (void)st;
    /* a stale guess (wrong rows, dependent rows, an absent bound, out of range slots) must
     * still give the optimum */
    random_problem(5, 10);
    P.ub[2] = INFINITY;
    int32_t junk[] = {0, 1, 2, 3, 4, 0, 10 + 2, 99, -1, 10 + 5 + 1};
    qp_workspace_set_warm(&W, 5, 10, junk, (int32_t)(sizeof junk / sizeof junk[0]));
    assert_int_equal(W.n_warm, 5);
    qp_status s = qp_solve(&P, &S, &W, &R);
    qp_result rw = R;
    qp_workspace c;
    qp_workspace_init(&c);
    qp_settings sc = S;
    sc.warm_start = false;
    assert_int_equal(s, qp_solve(&P, &sc, &c, &R));
    if (s == QP_OPTIMAL)
        for (int32_t i = 0; i < 5; ++i) assert_true(fabs(R.x[i] - rw.x[i]) < 1e-9);
    /* a guess for other sizes is not used */
    qp_workspace_set_warm(&W, 6, 10, junk, 3);
    assert_int_equal(qp_solve(&P, &S, &W, &R), s);
}

static void test_setup_then_solve(void **st)
{
    (void)st;
    /* the two phases give what qp_solve gives; setup reports the statuses it decides */
    random_problem(6, 12);
    qp_result r1;
    qp_workspace w2;
    qp_workspace_init(&w2);
    assert_int_equal(qp_solve(&P, &S, &W, &r1), QP_OPTIMAL);
    assert_int_equal(qp_setup(&P, &S, &w2), QP_OPTIMAL);
    assert_int_equal(qp_solve_setup(&P, &S, &w2, &R), QP_OPTIMAL);
    assert_memory_equal(R.x, r1.x, sizeof R.x);
    assert_int_equal(R.iterations, r1.iterations);
    assert_null(w2.ready_for); /* the factors are used up */
    P.H[0][0] = -1.0;
    assert_int_equal(qp_setup(&P, &S, &w2), QP_NOT_CONVEX);
    assert_null(w2.ready_for);
    P.H[0][0] = 1.0;
    P.lb[1] = P.ub[1] + 1.0;
    assert_int_equal(qp_setup(&P, &S, &w2), QP_INFEASIBLE);
    P.n = 0;
    assert_int_equal(qp_setup(&P, &S, &w2), QP_INVALID);
}

/* min 1/2 |x - (1,1)|^2 s.t. x1 + x2 <= 1 (test_one_row's), for the clock test: no random
 * numbers, so the other tests' random sequences stay as they were. */
static void one_row_problem(void)
{
    reset(2, 1);
    P.H[0][0] = P.H[1][1] = 1.0;
    P.f[0] = P.f[1] = -1.0;
    P.A[0][0] = P.A[0][1] = 1.0;
    P.b[0] = 1.0;
}

static void test_solve_timed_by_the_callers_clock(void **st)
{
    (void)st;
    /* No clock (the default): not timed, solve_ns 0. */
    one_row_problem();
    R.solve_ns = 12345u;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
    assert_true(R.solve_ns == 0u);
    const qp_result untimed = R;
    /* A clock: read once on entry and once before returning, the difference reported; the
     * answer is the same to the bit. */
    qp_fake_clock f = {.t_ns = 1000u, .step_ns = 250u};
    S.clock = qp_fake_clock_of(&f);
    qp_workspace_init(&W);
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
    assert_int_equal(f.reads, 2);
    assert_true(R.solve_ns == 250u);
    assert_memory_equal(R.x, untimed.x, sizeof R.x);
    assert_int_equal(R.iterations, untimed.iterations);
    assert_int_equal(R.iterations, 1);
    /* Timed on every way out: a problem refused in the setup phase too. */
    P.n = 0;
    f.step_ns = 40u;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_INVALID);
    assert_int_equal(f.reads, 4);
    assert_true(R.solve_ns == 40u);
    /* The phases alone read no clock and report 0. */
    one_row_problem();
    S.clock = qp_fake_clock_of(&f);
    assert_int_equal(qp_setup(&P, &S, &W), QP_OPTIMAL);
    assert_int_equal(qp_solve_setup(&P, &S, &W, &R), QP_OPTIMAL);
    assert_int_equal(f.reads, 4);
    assert_true(R.solve_ns == 0u);
    /* A clock that steps back gives 0, not a wrapped 2^64 - 5. */
    f.step_ns = (uint64_t)0 - 5u;
    assert_int_equal(qp_solve(&P, &S, &W, &R), QP_OPTIMAL);
    assert_true(R.solve_ns == 0u);
}

static void test_active_rows_hold_when_nearly_dependent(void **st)
{
    (void)st;
    /* Rows that are near copies of one base row (or its negative), perturbed by 1e-1 down to
     * 1e-9, over small n: the active sets are as ill-conditioned as they get. Every optimum
     * must still satisfy its active rows to 1e-7 relative to the row's terms (the range-space
     * form's incremental steps alone, without its check of the active rows before it
     * answers, left 1.4e-5 here, the null-space form 7.8e-9, both on an earlier generator's
     * draws; xrng's leave 1.2e-8). Its own stream, so the other tests' random sequences do
     * not depend on this one. */
    xrng g;
    xrng_seed(&g, 1, 1);
#define NEXT_U() xrng_uniform(&g)
    static qp_workspace w;
    qp_workspace_init(&w);
    qp_settings_default(&S);
    double worst = 0.0;
    int32_t n_opt = 0;
    for (int32_t t = 0; t < 100000; ++t) {
        const int32_t n = 1 + (int32_t)(NEXT_U() * 4.0), m = (int32_t)(NEXT_U() * 20.0);
        memset(&P, 0, sizeof P);
        P.n = n;
        P.m = m;
        for (int32_t i = 0; i < n; ++i)
            for (int32_t j = 0; j <= i; ++j) {
                const double v = (i == j) ? (0.01 + NEXT_U()) : 0.3 * (NEXT_U() - 0.5);
                P.H[i][j] = P.H[j][i] = v;
            }
        for (int32_t i = 0; i < n; ++i) P.H[i][i] += 0.2 * n;
        for (int32_t i = 0; i < n; ++i) {
            P.f[i] = 4.0 * (NEXT_U() - 0.5);
            P.lb[i] = NEXT_U() < 0.3 ? -INFINITY : -0.5 - NEXT_U();
            P.ub[i] = NEXT_U() < 0.3 ? INFINITY : 0.5 + NEXT_U();
        }
        double base[QP_N_MAX];
        for (int32_t j = 0; j < n; ++j) base[j] = NEXT_U() - 0.5;
        for (int32_t k = 0; k < m; ++k) {
            const double e = pow(10.0, -1.0 - 8.0 * NEXT_U());
            for (int32_t j = 0; j < n; ++j) {
                const double along = NEXT_U() < 0.7 ? base[j] * ((k % 2) ? -1.0 : 1.0) : 0.0;
                P.A[k][j] = along + e * (NEXT_U() - 0.5);
            }
            P.b[k] = 0.2 * (NEXT_U() - 0.6);
        }
        if (t % 3 == 0) qp_workspace_init(&w); /* cold now and then, warm otherwise */
        if (qp_solve(&P, &S, &w, &R) != QP_OPTIMAL) continue;
        ++n_opt;
        for (int32_t i = 0; i < R.n_active; ++i) {
            const int32_t k = R.active[i];
            if (k >= m) continue;
            double ax = 0.0, mag = fabs(P.b[k]), a1 = 0.0;
            for (int32_t j = 0; j < n; ++j) {
                ax += P.A[k][j] * R.x[j];
                mag += fabs(P.A[k][j] * R.x[j]);
                a1 += fabs(P.A[k][j]);
            }
            worst = fmax(worst, fabs(ax - P.b[k]) / (mag + S.tol_feas * a1));
        }
    }
#undef NEXT_U
    print_message(
        "nearly dependent rows: %d optima, worst relative residual of an active row %.3g\n", n_opt,
        worst);
    assert_true(n_opt > 10000);
    assert_true(worst < 1e-7);
}

int main(void)
{
    xrng_seed(&rng, 1, 0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_unconstrained),
        cmocka_unit_test(test_one_row),
        cmocka_unit_test(test_bounds),
        cmocka_unit_test(test_equal_bounds_and_duplicates),
        cmocka_unit_test(test_infeasible),
        cmocka_unit_test(test_not_convex_and_invalid),
        cmocka_unit_test(test_near_parallel_hands_over),
        cmocka_unit_test(test_max_iter),
        cmocka_unit_test(test_random_kkt),
        cmocka_unit_test(test_full_size),
        cmocka_unit_test(test_invalid_entries),
        cmocka_unit_test(test_warm_start),
        cmocka_unit_test(test_warm_start_bad_guess),
        cmocka_unit_test(test_setup_then_solve),
        cmocka_unit_test(test_active_rows_hold_when_nearly_dependent),
        cmocka_unit_test(test_solve_timed_by_the_callers_clock),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
