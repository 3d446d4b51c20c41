/* Unit tests of the reactive-motion QP builder: the damper, each constraint kind of (3)-(4),
 * the switch, the extra linear term, conflicts (slack) and the stop fallback, warm starts, and
 * what a cycle reports of its QPs (each one's outcome, how many ran, their time on a clock). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "common/xrng.h"
#include "host/reactive/reactive.h"
#include "tests/unit/qp/qp_fake_clock.h"

static rx_model M;
static rx_settings S;
static rx_input IN;
static rx_workspace W;
static rx_result R;

static xrng rng; /* the tests' one stream, seeded in main() */
static double nrand(void)
{
    return xrng_range(&rng, -1.0, 1.0);
}

/* A random, well-conditioned 6 x 7 Jacobian and a mid-range posture. */
static void setup_input(void)
{
    memset(&IN, 0, sizeof IN);
    for (int32_t k = 0; k < 6; ++k)
        for (int32_t j = 0; j < RX_N; ++j) IN.J[k][j] = (k == j ? 1.0 : 0.0) + 0.3 * nrand();
    for (int32_t j = 0; j < RX_N; ++j) IN.q_rad[j] = 0.3 * nrand();
}

static int setup(void **st)
{
    (void)st;
    rx_model_iiwa7(&M);
    rx_settings_default(&S);
    rx_workspace_init(&W);
    setup_input();
    return 0;
}

static double row_dot(const double *a, const double *x)
{
    double s = 0.0;
    for (int32_t j = 0; j < RX_N; ++j) s += a[j] * x[j];
    return s;
}

/* s_hat' J_c qd for obstacle i */
static double approach_speed(int32_t i, const double *qd)
{
    double v = 0.0;
    for (int32_t k = 0; k < 3; ++k) v += IN.s_hat[i][k] * row_dot(IN.Jc[i][k], qd);
    return v;
}

/* gradient of the objective (2) at qd: (J'J + diag w1) qd - J'xd + f_extra */
static void objective_gradient(const double *qd, double *g)
{
    for (int32_t i = 0; i < RX_N; ++i) {
        double s = S.w1[i] * qd[i] + (IN.has_f_extra ? IN.f_extra[i] : 0.0);
        for (int32_t k = 0; k < 6; ++k) s += IN.J[k][i] * (row_dot(IN.J[k], qd) - IN.xd[k]);
        g[i] = s;
    }
}

static void test_damper(void **st)
{
    (void)st;
    assert_true(fabs(rx_approach_limit(&S, S.d_influence_m) - S.xi_m_s) < 1e-15);
    assert_true(fabs(rx_approach_limit(&S, S.d_safe_m)) < 1e-15);
    assert_true(rx_approach_limit(&S, 0.5 * S.d_safe_m) < 0.0);
    double mid = 0.5 * (S.d_influence_m + S.d_safe_m);
    assert_true(fabs(rx_approach_limit(&S, mid) - 0.5 * S.xi_m_s) < 1e-15);
}

static void test_free_motion(void **st)
{
    (void)st;
    for (int32_t k = 0; k < 6; ++k) IN.xd[k] = 0.1 * nrand();
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_QP);
    assert_int_equal(R.n_rows, 0);
    double g[RX_N];
    objective_gradient(R.qd_rad_s, g);
    for (int32_t j = 0; j < RX_N; ++j) assert_true(fabs(g[j]) < 1e-12);
    /* the task twist is tracked up to the small regularisation */
    for (int32_t k = 0; k < 6; ++k)
        assert_true(fabs(row_dot(IN.J[k], R.qd_rad_s) - IN.xd[k]) < 2e-3);
}

/* Obstacle 0 straight along the direction the task pushes the robot point. */
static void one_obstacle(double d_m)
{
    IN.n_obs = 1;
    IN.dist_m[0] = d_m;
    IN.s_hat[0][0] = 1.0;
    for (int32_t k = 0; k < 3; ++k)
        for (int32_t j = 0; j < RX_N; ++j) IN.Jc[0][k][j] = IN.J[k][j];
    for (int32_t k = 0; k < 6; ++k) IN.xd[k] = 0.0;
    IN.xd[0] = 0.5; /* 0.5 m/s towards the obstacle */
}

/* Two obstacles on opposite sides of the same robot point, both inside d_s: it must retreat
 * from both, which no qd can do (the exact QP is infeasible). */
static void pinch(void)
{
    one_obstacle(0.02);
    IN.n_obs = 2;
    IN.dist_m[1] = 0.02;
    IN.s_hat[1][0] = -1.0;
    memcpy(IN.Jc[1], IN.Jc[0], sizeof IN.Jc[0]);
}

static void test_obstacle_row(void **st)
{
    (void)st;
    double d = 0.15;
    one_obstacle(d);
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_QP);
    assert_int_equal(R.n_rows, 1);
    double lim = rx_approach_limit(&S, d);
    assert_true(fabs(R.xd_a_m_s[0] - lim) < 1e-15);
    assert_true(R.obs_active[0]);
    assert_true(fabs(approach_speed(0, R.qd_rad_s) - lim) < 1e-9); /* on the limit */
    /* switched off: the robot drives on at the commanded speed */
    S.collision_avoidance = false;
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_QP);
    assert_int_equal(R.n_rows, 0);
    assert_true(approach_speed(0, R.qd_rad_s) > 0.45);
    /* out of the influence zone: no row */
    S.collision_avoidance = true;
    IN.dist_m[0] = S.d_influence_m + 0.01;
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_QP);
    assert_int_equal(R.n_rows, 0);
    assert_true(isnan(R.xd_a_m_s[0]));
    /* inside d_s: the robot point must retreat even though the task says approach */
    IN.dist_m[0] = 0.5 * S.d_safe_m;
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_QP);
    assert_true(approach_speed(0, R.qd_rad_s) <= rx_approach_limit(&S, IN.dist_m[0]) + 1e-9);
    assert_true(approach_speed(0, R.qd_rad_s) < 0.0);
}

/* The speed limit (PFL): with collision avoidance off, the robot point approaches at the limit,
 * not at the task's 0.5 m/s, and the motion across it goes on; with the damper on, the smaller
 * of the two bounds the row; without has_v_limit nothing changes. */
static void test_speed_limit_row(void **st)
{
    (void)st;
    one_obstacle(0.15);
    IN.xd[1] = 0.2; /* and 0.2 m/s across */
    S.collision_avoidance = false;
    IN.has_v_limit = true;
    IN.v_limit_m_s[0] = 0.1;
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_QP);
    assert_int_equal(R.n_rows, 1);
    assert_true(R.xd_a_m_s[0] == 0.1 && R.obs_active[0]);
    assert_true(fabs(approach_speed(0, R.qd_rad_s) - 0.1) < 1e-9); /* slowed, not stopped */
    assert_true(fabs(row_dot(IN.J[1], R.qd_rad_s) - 0.2) < 5e-3);  /* across: as the task says */
    /* the damper's limit at 0.15 m is lower than 0.3 m/s: it wins; 0.01 m/s: the speed limit */
    S.collision_avoidance = true;
    IN.v_limit_m_s[0] = 0.3;
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_QP);
    assert_true(R.xd_a_m_s[0] == rx_approach_limit(&S, 0.15) && R.xd_a_m_s[0] < 0.3);
    IN.v_limit_m_s[0] = 0.01;
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_QP);
    assert_true(R.xd_a_m_s[0] == 0.01);
    assert_true(approach_speed(0, R.qd_rad_s) <= 0.01 + 1e-9);
    /* no limit for this obstacle (INFINITY), or none at all: the task's speed */
    S.collision_avoidance = false;
    IN.v_limit_m_s[0] = INFINITY;
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_QP);
    assert_int_equal(R.n_rows, 0);
    assert_true(approach_speed(0, R.qd_rad_s) > 0.45);
    /* a NaN limit is bad input: a stop, counted */
    IN.v_limit_m_s[0] = NAN;
    const uint32_t bad = W.n_bad_input;
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_STOP);
    assert_int_equal(W.n_bad_input, bad + 1u);
    IN.has_v_limit = false;
    S.collision_avoidance = true;
}

static void test_ja_row(void **st)
{
    (void)st;
    /* the task asks for qd along -Ja; the row -Ja qd <= 0 forbids the distance sum to fall */
    IN.has_ja = true;
    for (int32_t j = 0; j < RX_N; ++j) IN.Ja[j] = IN.J[1][j];
    IN.xd[1] = -0.3;
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_QP);
    assert_int_equal(R.n_rows, 1);
    assert_true(row_dot(IN.Ja, R.qd_rad_s) > -1e-12);
    assert_true(fabs(row_dot(IN.Ja, R.qd_rad_s)) < 1e-9); /* held at the boundary */
    S.collision_avoidance = false;
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_QP);
    assert_true(row_dot(IN.Ja, R.qd_rad_s) < -0.2);
}

static void test_joint_limits(void **st)
{
    (void)st;
    /* joint 3 (index 2) at its upper limit, pushed further: (4) gives b_u = 0 */
    IN.q_rad[2] = M.q_ub_rad[2];
    for (int32_t k = 0; k < 6; ++k) IN.xd[k] = 0.0;
    for (int32_t k = 0; k < 6; ++k) IN.xd[k] = 0.5 * IN.J[k][2]; /* wants qd_3 > 0 */
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 0), RX_MODE_QP);
    assert_true(R.qd_rad_s[2] <= 1e-12);
    /* beyond the lower limit: qd may not go further down */
    IN.q_rad[2] = M.q_lb_rad[2] - 0.01;
    for (int32_t k = 0; k < 6; ++k) IN.xd[k] = -IN.xd[k];
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 0), RX_MODE_QP);
    assert_true(R.qd_rad_s[2] >= -1e-12);
    /* 1 mrad below the upper limit with a 1 ms cycle: at most 1 rad/s, and with dt = 0
     * (pure (4)) the velocity limit itself */
    IN.q_rad[2] = M.q_ub_rad[2] - 1e-3;
    for (int32_t k = 0; k < 6; ++k) IN.xd[k] = 3.0 * IN.J[k][2];
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_QP);
    assert_true(R.qd_rad_s[2] <= 1.0 + 1e-12 && R.qd_rad_s[2] > 0.99);
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 0), RX_MODE_QP);
    assert_true(fabs(R.qd_rad_s[2] - M.qd_ub_rad_s[2]) < 1e-9);
    /* velocity limits hold everywhere */
    for (int32_t j = 0; j < RX_N; ++j)
        assert_true(R.qd_rad_s[j] <= M.qd_ub_rad_s[j] + 1e-12 &&
                    R.qd_rad_s[j] >= M.qd_lb_rad_s[j] - 1e-12);
}

static void test_f_extra(void **st)
{
    (void)st;
    IN.has_f_extra = true;
    for (int32_t j = 0; j < RX_N; ++j) IN.f_extra[j] = 0.05 * nrand();
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_QP);
    double g[RX_N];
    objective_gradient(R.qd_rad_s, g);
    for (int32_t j = 0; j < RX_N; ++j) assert_true(fabs(g[j]) < 1e-12);
    assert_true(fabs(R.qd_rad_s[0]) + fabs(R.qd_rad_s[3]) > 1e-3); /* it moved at all */
}

static void test_conflict_slack(void **st)
{
    (void)st;
    /* the same robot point inside d_s between two obstacles on opposite sides: it must
     * retreat from both, which no qd can do */
    pinch();
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_SLACK);
    assert_int_equal(R.qp_status, QP_INFEASIBLE);
    double c = -rx_approach_limit(&S, 0.02); /* both rows want retreat at c m/s */
    assert_true(c > 0.0);
    /* rows a qd <= -c + sigma and -a qd <= -c + sigma: the least sigma is c, with a qd = 0 */
    assert_true(fabs(R.slack_m_s - c) < 1e-9);
    assert_true(fabs(approach_speed(0, R.qd_rad_s)) < 1e-9);
    assert_int_equal(W.n_conflicts, 1);
    for (int32_t j = 0; j < RX_N; ++j) assert_true(isfinite(R.qd_rad_s[j]));
    /* the other joints' task motion still happens: not a stop */
    double s = 0.0;
    for (int32_t j = 0; j < RX_N; ++j) s += fabs(R.qd_rad_s[j]);
    IN.xd[2] = 0.2;
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_SLACK);
    double s2 = 0.0;
    for (int32_t j = 0; j < RX_N; ++j) s2 += fabs(R.qd_rad_s[j]);
    assert_true(s2 > s + 0.05);
}

static void test_stop_fallback(void **st)
{
    (void)st;
    /* non-finite input: a counted soft error and a stop */
    one_obstacle(0.2);
    IN.dist_m[0] = NAN;
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_STOP);
    assert_int_equal(W.n_bad_input, 1);
    for (int32_t j = 0; j < RX_N; ++j) assert_true(R.qd_rad_s[j] == 0.0);
    /* neither QP finishes within its step bound: stop */
    pinch();
    S.qp.max_iter = 1;
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), RX_MODE_STOP);
    assert_int_equal(W.n_stops, 2);
    for (int32_t j = 0; j < RX_N; ++j) assert_true(R.qd_rad_s[j] == 0.0);
}

/* One cycle and what it must report of its QPs; reads: the clock's count of reads after it. */
static void expect_cycle(const qp_fake_clock *f, rx_mode mode, int32_t n_solved, qp_status exact,
                         qp_status slack, uint32_t reads, uint64_t solve_ns)
{
    assert_int_equal(rx_process(&M, &S, &IN, &W, &R, 1000), mode);
    assert_int_equal(R.n_solved, n_solved);
    assert_int_equal(R.qp_status, exact);
    assert_int_equal(R.slack_status, slack);
    assert_int_equal(f->reads, reads);
    assert_true(R.solve_ns == solve_ns);
}

static void test_cycle_reports_each_qp_and_its_time(void **st)
{
    (void)st;
    /* No clock (the default): nothing timed; the exact QP alone ran. */
    qp_fake_clock f = {.t_ns = 7u, .step_ns = 300u};
    one_obstacle(0.2);
    expect_cycle(&f, RX_MODE_QP, 1, QP_OPTIMAL, QP_INVALID, 0, 0);
    const rx_result untimed = R;
    /* With a clock: one qp_solve, two reads; the same command to the bit. */
    S.qp.clock = qp_fake_clock_of(&f);
    rx_workspace_init(&W);
    expect_cycle(&f, RX_MODE_QP, 1, QP_OPTIMAL, QP_INVALID, 2, 300);
    assert_memory_equal(R.qd_rad_s, untimed.qd_rad_s, sizeof R.qd_rad_s);
    /* A conflict: the exact QP infeasible, the slack QP optimal; both timed, summed. */
    pinch();
    expect_cycle(&f, RX_MODE_SLACK, 2, QP_INFEASIBLE, QP_OPTIMAL, 6, 600);
    /* Both hit the step bound (cold: a warm start would keep the slack QP's answer): a stop,
     * after two solves. */
    rx_workspace_init(&W);
    S.qp.max_iter = 1;
    expect_cycle(&f, RX_MODE_STOP, 2, QP_MAX_ITER, QP_MAX_ITER, 10, 600);
    /* Non-finite input: a stop without any QP, nothing timed. */
    IN.dist_m[0] = NAN;
    expect_cycle(&f, RX_MODE_STOP, 0, QP_INVALID, QP_INVALID, 10, 0);
}

static void test_random_cycles_warm(void **st)
{
    (void)st;
    /* a moving scene: obstacles enter and leave the zone; warm answers equal cold ones */
    static rx_workspace cold;
    rx_result rc;
    int32_t it_warm = 0, it_cold = 0, n_rows_seen = 0;
    for (int32_t k = 0; k < 6; ++k) IN.xd[k] = 0.3 * nrand();
    IN.n_obs = 4;
    for (int32_t i = 0; i < 4; ++i) {
        for (int32_t k = 0; k < 3; ++k)
            for (int32_t j = 0; j < RX_N; ++j) IN.Jc[i][k][j] = IN.J[k][j] * (0.3 + 0.2 * i);
        IN.s_hat[i][i % 3] = (i & 1) ? 1.0 : -1.0;
    }
    for (int32_t t = 0; t < 300; ++t) {
        for (int32_t i = 0; i < 4; ++i) IN.dist_m[i] = 0.2 + 0.15 * sin(0.02 * t + 1.7 * i);
        rx_workspace_init(&cold);
        rx_mode mw = rx_process(&M, &S, &IN, &W, &R, 1000);
        rx_mode mc = rx_process(&M, &S, &IN, &cold, &rc, 1000);
        assert_int_equal(mw, mc);
        assert_int_equal(mw, RX_MODE_QP);
        for (int32_t j = 0; j < RX_N; ++j) assert_true(fabs(R.qd_rad_s[j] - rc.qd_rad_s[j]) < 1e-9);
        for (int32_t i = 0; i < 4; ++i)
            if (!isnan(R.xd_a_m_s[i]))
                assert_true(approach_speed(i, R.qd_rad_s) <= R.xd_a_m_s[i] + 1e-9);
        it_warm += R.iterations;
        it_cold += rc.iterations;
        n_rows_seen += R.n_rows;
    }
    print_message("reactive: %d rows over 300 cycles, steps cold %d warm %d\n", n_rows_seen,
                  it_cold, it_warm);
    assert_true(n_rows_seen > 300 && n_rows_seen < 1200); /* rows come and go */
    assert_true(it_warm < it_cold);
}

static void test_random_scenes_always_commanded(void **st)
{
    (void)st;
    /* crowded random scenes, many points inside d_s from all sides: the answer is always a
     * finite command within the joint bounds, exact rows hold in RX_MODE_QP and hold up to
     * sigma in RX_MODE_SLACK; both modes occur */
    int32_t n_mode[3] = {0, 0, 0};
    for (int32_t t = 0; t < 2000; ++t) {
        setup_input();
        for (int32_t k = 0; k < 6; ++k) IN.xd[k] = 0.5 * nrand();
        IN.n_obs = 1 + (int32_t)(8.0 * (0.5 + 0.5 * nrand()));
        if (IN.n_obs > RX_OBS_MAX) IN.n_obs = RX_OBS_MAX;
        for (int32_t i = 0; i < IN.n_obs; ++i) {
            IN.dist_m[i] = 0.16 * (0.5 + 0.5 * nrand());
            double v[3] = {nrand(), nrand(), nrand()};
            double nv = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + 1e-12;
            for (int32_t k = 0; k < 3; ++k) IN.s_hat[i][k] = v[k] / nv;
            int32_t link = (int32_t)(3.5 + 3.5 * nrand()); /* joints beyond the link: 0 */
            for (int32_t k = 0; k < 3; ++k)
                for (int32_t j = 0; j < RX_N; ++j) IN.Jc[i][k][j] = j <= link ? 0.4 * nrand() : 0.0;
        }
        IN.has_ja = t % 2 == 0;
        for (int32_t j = 0; j < RX_N; ++j) IN.Ja[j] = 0.2 * nrand();
        rx_mode md = rx_process(&M, &S, &IN, &W, &R, 1000);
        assert_true(md == RX_MODE_QP || md == RX_MODE_SLACK);
        n_mode[md] += 1;
        double sig = md == RX_MODE_SLACK ? R.slack_m_s : 0.0;
        assert_true(sig >= 0.0);
        for (int32_t j = 0; j < RX_N; ++j) {
            assert_true(isfinite(R.qd_rad_s[j]));
            assert_true(R.qd_rad_s[j] <= M.qd_ub_rad_s[j] + 1e-9 &&
                        R.qd_rad_s[j] >= M.qd_lb_rad_s[j] - 1e-9);
        }
        for (int32_t i = 0; i < IN.n_obs; ++i)
            assert_true(approach_speed(i, R.qd_rad_s) <=
                        rx_approach_limit(&S, IN.dist_m[i]) + sig + 1e-8);
        if (IN.has_ja) assert_true(-row_dot(IN.Ja, R.qd_rad_s) <= sig + 1e-8);
    }
    print_message("random scenes: %d exact, %d slack, %d stop\n", n_mode[0], n_mode[1], n_mode[2]);
    assert_true(n_mode[RX_MODE_QP] > 100 && n_mode[RX_MODE_SLACK] > 40);
    assert_int_equal(W.n_stops, 0);
}

int main(void)
{
    xrng_seed(&rng, 1, 0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_damper, setup),
        cmocka_unit_test_setup(test_free_motion, setup),
        cmocka_unit_test_setup(test_obstacle_row, setup),
        cmocka_unit_test_setup(test_speed_limit_row, setup),
        cmocka_unit_test_setup(test_ja_row, setup),
        cmocka_unit_test_setup(test_joint_limits, setup),
        cmocka_unit_test_setup(test_f_extra, setup),
        cmocka_unit_test_setup(test_conflict_slack, setup),
        cmocka_unit_test_setup(test_stop_fallback, setup),
        cmocka_unit_test_setup(test_cycle_reports_each_qp_and_its_time, setup),
        cmocka_unit_test_setup(test_random_cycles_warm, setup),
        cmocka_unit_test_setup(test_random_scenes_always_commanded, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
