/* Unit tests of host/ctrl: the task trajectory (traj) and the controller cycle (ctrl_step).
 *
 * traj: minimum-jerk blends hit their waypoints at rest, with the closed-form midpoint and peak
 * speed; the velocity is the derivative of the position and continuous across waypoints; the
 * pose is held after the last waypoint. ctrl_step, on a robot held still at q = q_des, qd = 0:
 * with nothing near, K stays k_high and the torque is exactly the controller's gravity torque;
 * with one ToF point 0.1 m from link 7, K of every joint link 7 drives falls to k_low (slew
 * limited, not at once), while an obstacle at link 3 leaves the distal joints alone; with speed 0
 * the reference freezes and q_des comes to rest (after closing its small lag: see the test); the
 * QP's solve time comes through the clock the settings lend it, and without one nothing changes. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "host/ctrl/ctrl.h"
#include "tests/unit/qp/qp_fake_clock.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define DT_US 1000u
#define DT_S  1e-3

/* The approach scenario's start (sim/scenarios/approach.ini): tool down, flange at
 * (0.546, 0, 0.360) m. */
static void q_start(double q[KIN_NJ])
{
    static const double deg[KIN_NJ] = {0, 30, 0, -90, 0, 60, 0};
    for (uint32_t j = 0; j < KIN_NJ; j++) q[j] = deg[j] * (M_PI / 180.0);
}

static double norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static void assert_near(double a, double b, double tol)
{
    if (!(fabs(a - b) <= tol)) fail_msg("%.15g != %.15g (tolerance %g)", a, b, tol);
}

/* ---------------------------------------------------------------- traj */

static void cart_plan(traj_plan *tp, double p0[3])
{
    double q0[KIN_NJ];
    q_start(q0);
    traj_begin(tp, TRAJ_CART, &kin_iiwa7, q0);
    memcpy(p0, tp->p_m[0], 3 * sizeof(double));
    const double w1[3] = {p0[0] + 0.2, p0[1], p0[2]};
    const double w2[3] = {p0[0] + 0.2, p0[1] + 0.1, p0[2] - 0.05};
    assert_int_equal(traj_add(tp, 1.0, w1), 0);
    assert_int_equal(traj_add(tp, 3.0, w2), 0);
}

static void test_traj_start_is_robot_pose(void **state)
{
    (void)state;
    double q0[KIN_NJ];
    q_start(q0);
    traj_plan tp;
    traj_begin(&tp, TRAJ_CART, &kin_iiwa7, q0);
    /* CONVENTIONS / approach.ini: flange at (0.546, 0, 0.360) m at the approach start. */
    assert_near(tp.p_m[0][0], 0.546, 2e-3);
    assert_near(tp.p_m[0][1], 0.0, 1e-9);
    assert_near(tp.p_m[0][2], 0.360, 2e-3);
}

static void test_traj_min_jerk_endpoints(void **state)
{
    (void)state;
    traj_plan tp;
    double p0[3];
    cart_plan(&tp, p0);
    traj_ref r;
    /* Each waypoint reached exactly, at rest. */
    const double at[3] = {0.0, 1.0, 3.0};
    for (int w = 0; w < 3; w++) {
        traj_eval(&tp, &kin_iiwa7, at[w], &r);
        for (int i = 0; i < 3; i++) {
            assert_near(r.p_m[i], tp.p_m[w][i], 1e-12);
            assert_near(r.v_m_s[i], 0.0, 1e-12);
            assert_near(r.w_rad_s[i], 0.0, 0.0);
        }
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) assert_near(r.rot[a][b], tp.rot0[a][b], 0.0);
    }
    /* Midpoint of segment 1 (T = 1 s, 0.2 m along x): s(1/2) = 1/2, peak speed 15/8 dp / T. */
    traj_eval(&tp, &kin_iiwa7, 0.5, &r);
    assert_near(r.p_m[0], p0[0] + 0.1, 1e-12);
    assert_near(r.v_m_s[0], 1.875 * 0.2 / 1.0, 1e-12);
    assert_near(r.v_m_s[1], 0.0, 1e-12);
    /* Segment 2 (T = 2 s): at a quarter, s(1/4) = 10/64 - 15/256 + 6/1024 = 0.103515625. */
    traj_eval(&tp, &kin_iiwa7, 1.5, &r);
    assert_near(r.p_m[1], p0[1] + 0.103515625 * 0.1, 1e-12);
    assert_near(r.p_m[2], p0[2] - 0.103515625 * 0.05, 1e-12);
    assert_near(r.p_m[0], p0[0] + 0.2, 1e-12);
}

/* v is dp/dt (central differences) and continuous everywhere, waypoints included. */
static void check_velocity_continuity(const traj_plan *tp, double t_end)
{
    const double h = 1e-5;
    traj_ref a, b, m;
    double vmax = 0.0;
    for (double t = h; t < t_end; t += 1e-3) {
        traj_eval(tp, &kin_iiwa7, t - h, &a);
        traj_eval(tp, &kin_iiwa7, t + h, &b);
        traj_eval(tp, &kin_iiwa7, t, &m);
        for (int i = 0; i < 3; i++) {
            assert_near(m.v_m_s[i], (b.p_m[i] - a.p_m[i]) / (2.0 * h), 1e-6);
            /* a jump in v would show as a difference of order |v| over 2h */
            assert_near(b.v_m_s[i], a.v_m_s[i], 1e-3);
            assert_near(b.w_rad_s[i], a.w_rad_s[i], 1e-3);
        }
        if (norm3(m.v_m_s) > vmax) vmax = norm3(m.v_m_s);
    }
    /* The check is not vacuous: the plan does move. */
    assert_true(vmax > 0.1);
    /* Exactly at the waypoint times, both sides agree (at rest). */
    for (uint32_t k = 1; k < tp->n; k++) {
        traj_eval(tp, &kin_iiwa7, tp->t_s[k] - 1e-9, &a);
        traj_eval(tp, &kin_iiwa7, tp->t_s[k] + 1e-9, &b);
        assert_true(norm3(a.v_m_s) < 1e-6);
        assert_true(norm3(b.v_m_s) < 1e-6);
    }
}

static void test_traj_velocity_continuity_cartesian(void **state)
{
    (void)state;
    traj_plan tp;
    double p0[3];
    cart_plan(&tp, p0);
    check_velocity_continuity(&tp, 3.5);
}

static void joint_plan(traj_plan *tp, double q1[KIN_NJ], double q2[KIN_NJ])
{
    double q0[KIN_NJ];
    q_start(q0);
    traj_begin(tp, TRAJ_JOINT, &kin_iiwa7, q0);
    for (uint32_t j = 0; j < KIN_NJ; j++) {
        q1[j] = q0[j] + 0.3 * (j % 2 ? 1.0 : -1.0);
        q2[j] = q1[j] - 0.2;
    }
    assert_int_equal(traj_add(tp, 1.0, q1), 0);
    assert_int_equal(traj_add(tp, 2.5, q2), 0);
}

static void test_traj_velocity_continuity_joint(void **state)
{
    (void)state;
    traj_plan tp;
    double q1[KIN_NJ], q2[KIN_NJ];
    joint_plan(&tp, q1, q2);
    check_velocity_continuity(&tp, 3.0);
    /* Joint waypoints: the reference pose is their forward kinematics, reached exactly. */
    traj_ref r;
    kin_data d;
    traj_eval(&tp, &kin_iiwa7, 1.0, &r);
    kin_forward(&kin_iiwa7, q1, &d);
    for (int i = 0; i < 3; i++) assert_near(r.p_m[i], d.pos_m[KIN_FLANGE][i], 1e-12);
    /* Angular velocity: the orientation's derivative, dR/dt = [w]x R, column by column. */
    const double h = 1e-6, t = 1.7;
    traj_ref a, b;
    traj_eval(&tp, &kin_iiwa7, t - h, &a);
    traj_eval(&tp, &kin_iiwa7, t + h, &b);
    traj_eval(&tp, &kin_iiwa7, t, &r);
    for (int c = 0; c < 3; c++) {
        const double col[3] = {r.rot[0][c], r.rot[1][c], r.rot[2][c]};
        const double w_x_col[3] = {r.w_rad_s[1] * col[2] - r.w_rad_s[2] * col[1],
                                   r.w_rad_s[2] * col[0] - r.w_rad_s[0] * col[2],
                                   r.w_rad_s[0] * col[1] - r.w_rad_s[1] * col[0]};
        for (int i = 0; i < 3; i++)
            assert_near(w_x_col[i], (b.rot[i][c] - a.rot[i][c]) / (2.0 * h), 1e-6);
    }
    assert_true(norm3(r.w_rad_s) > 0.05);
}

static void test_traj_hold_after_last(void **state)
{
    (void)state;
    traj_plan tp;
    double p0[3];
    cart_plan(&tp, p0);
    const double after[4] = {3.0, 3.001, 10.0, 1e6};
    traj_ref r;
    for (int k = 0; k < 4; k++) {
        traj_eval(&tp, &kin_iiwa7, after[k], &r);
        for (int i = 0; i < 3; i++) {
            assert_near(r.p_m[i], tp.p_m[2][i], 0.0);
            assert_near(r.v_m_s[i], 0.0, 0.0);
        }
    }
    double q1[KIN_NJ], q2[KIN_NJ];
    joint_plan(&tp, q1, q2);
    kin_data d;
    kin_forward(&kin_iiwa7, q2, &d);
    for (int k = 0; k < 4; k++) {
        traj_eval(&tp, &kin_iiwa7, 2.5 + after[k], &r);
        for (int i = 0; i < 3; i++) {
            assert_near(r.p_m[i], d.pos_m[KIN_FLANGE][i], 0.0);
            assert_near(r.v_m_s[i], 0.0, 0.0);
            assert_near(r.w_rad_s[i], 0.0, 0.0);
        }
    }
    /* A plan with no waypoint holds the start pose. */
    double q0[KIN_NJ];
    q_start(q0);
    traj_begin(&tp, TRAJ_CART, &kin_iiwa7, q0);
    traj_eval(&tp, &kin_iiwa7, 5.0, &r);
    for (int i = 0; i < 3; i++) assert_near(r.p_m[i], tp.p_m[0][i], 0.0);
}

static void test_traj_add_refuses(void **state)
{
    (void)state;
    double q0[KIN_NJ];
    q_start(q0);
    traj_plan tp;
    traj_begin(&tp, TRAJ_CART, &kin_iiwa7, q0);
    const double w[3] = {0.5, 0.0, 0.4};
    assert_int_equal(traj_add(&tp, 0.0, w), -1); /* not after the start */
    assert_int_equal(traj_add(&tp, 1.0, w), 0);
    assert_int_equal(traj_add(&tp, 1.0, w), -1); /* time does not increase */
    assert_int_equal(traj_add(&tp, NAN, w), -1);
    for (uint32_t k = 2; k < TRAJ_WP_MAX; k++) assert_int_equal(traj_add(&tp, (double)k, w), 0);
    assert_int_equal(tp.n, TRAJ_WP_MAX);
    assert_int_equal(traj_add(&tp, 100.0, w), -1); /* full */
}

/* ---------------------------------------------------------------- ctrl_step */

typedef struct {
    ctrl_model cm;
    ctrl_settings cs;
    ctrl_data cd;
    ctrl_in in;
    ctrl_out out;
} rig;

static rig g_rig; /* large: kept out of the test's stack */

/* Robot at q0, nothing seen, plan = hold the start pose. */
static rig *rig_at(const double q0[KIN_NJ])
{
    rig *r = &g_rig;
    memset(r, 0, sizeof *r);
    ctrl_model_init(&r->cm);
    ctrl_settings_default(&r->cs);
    traj_begin(&r->cd.plan, TRAJ_CART, r->cm.km, q0);
    char err[256];
    assert_int_equal(ctrl_init(&r->cm, &r->cs, &r->cd, q0, err, sizeof err), 0);
    memcpy(r->in.q_rad, q0, sizeof r->in.q_rad);
    r->in.speed = 1.0;
    for (uint32_t k = 0; k < PERC_NMOD; k++) r->in.rd[k].tof_valid = 0; /* no target anywhere */
    return r;
}

/* ... at the approach scenario's start. */
static rig *rig_start(void)
{
    double q0[KIN_NJ];
    q_start(q0);
    return rig_at(q0);
}

static void test_ctrl_static_free_space(void **state)
{
    (void)state;
    rig *r = rig_start();
    double q0[KIN_NJ], g[KIN_NJ];
    memcpy(q0, r->in.q_rad, sizeof q0);
    kin_data d;
    kin_forward(&kin_iiwa7, q0, &d);
    kin_gravity(&kin_iiwa7, &d, g);
    assert_true(fabs(g[1]) > 10.0); /* A2 carries the arm: the comparison below is not 0 == 0 */
    for (uint32_t c = 0; c < 500; c++) {
        r->in.t_us = (uint64_t)c * DT_US;
        ctrl_step(&r->cm, &r->cs, &r->cd, &r->in, &r->out, DT_US);
        for (uint32_t j = 0; j < KIN_NJ; j++) {
            assert_near(r->cd.impout.k_nm_rad[j], r->cs.imp.kmap.k_high_nm_rad, 0.0);
            assert_near(r->out.tau_nm[j], g[j], 1e-9);
            assert_near(r->out.q_des_rad[j], q0[j], 1e-12);
            assert_true(isinf(r->out.dist_link_m[j]));
        }
        assert_true(isinf(r->out.min_dist_m));
        assert_near(r->out.e_sum_rad, 0.0, 1e-11);
    }
    assert_int_equal(r->cd.n_cycles, 500);
    assert_int_equal(r->cd.n_perc_soft_errors, 0);
}

/* A module on link `link` and the ToF range that puts its point dist_m from that link's capsule
 * (bisection on perc_point_to_link along the module's viewing direction). Of the link's modules,
 * the one whose point is farthest from the links beyond `link` (so that the point drives `link`
 * and not a distal one); *distal_m is that clearance (INFINITY for link 7). */
static uint32_t reading_at(const rig *r, uint32_t link, double dist_m, double *range_m,
                           double *distal_m)
{
    kin_data d;
    kin_forward(r->cm.km, r->in.q_rad, &d);
    uint32_t best = PERC_NMOD;
    double best_clear = -1.0;
    for (uint32_t k = 0; k < PERC_NMOD; k++) {
        if (r->cm.pm.mod_link[k] != link) continue;
        double p[3], dir[3], pt[3];
        kin_frame_point(&d, link, r->cm.pm.mod_pos_m[k], p);
        for (int i = 0; i < 3; i++) {
            dir[i] = 0.0;
            for (int c = 0; c < 3; c++) dir[i] += d.rot[link][i][c] * r->cm.pm.mod_dir[k][c];
        }
        double lo = r->cs.perc.tof_min_m, hi = 0.9 * r->cs.perc.tof_max_m;
        perc_link_closest c;
        for (int it = 0; it < 200; it++) {
            const double mid = 0.5 * (lo + hi);
            for (int i = 0; i < 3; i++) pt[i] = p[i] + mid * dir[i];
            perc_point_to_link(&r->cm.pm, &d, link, pt, dir, &c);
            if (c.dist_m < dist_m)
                lo = mid;
            else
                hi = mid;
        }
        const double range = 0.5 * (lo + hi);
        for (int i = 0; i < 3; i++) pt[i] = p[i] + range * dir[i];
        double clear = INFINITY;
        for (uint32_t l = link + 1u; l <= KIN_NJ; l++) {
            perc_point_to_link(&r->cm.pm, &d, l, pt, dir, &c);
            if (c.dist_m < clear) clear = c.dist_m;
        }
        if (clear > best_clear) {
            best_clear = clear;
            best = k;
            *range_m = range;
        }
    }
    if (best == PERC_NMOD) fail_msg("no module on link %u", link);
    *distal_m = best_clear;
    return best;
}

static void test_ctrl_obstacle_near_link7_softens(void **state)
{
    (void)state;
    rig *r = rig_start();
    r->cs.rx.collision_avoidance = false; /* as in the paper's experiments: the robot holds still */
    double range, distal;
    const uint32_t k = reading_at(r, 7u, 0.1, &range, &distal);
    r->in.rd[k].tof_valid = 1;
    r->in.rd[k].tof_range_m = range;
    const double k_high = r->cs.imp.kmap.k_high_nm_rad, k_low = r->cs.imp.kmap.k_low_nm_rad;

    ctrl_step(&r->cm, &r->cs, &r->cd, &r->in, &r->out, DT_US);
    assert_near(r->out.dist_link_m[6], 0.1, 1e-9);
    /* Slew-limited: one cycle lowers K by at most k_fall dt. */
    for (uint32_t j = 0; j < KIN_NJ; j++) {
        assert_near(r->cd.impout.k_nm_rad[j], k_high - r->cs.imp.k_fall_nm_rad_s * DT_S, 1e-9);
        assert_near(r->cd.impout.k_target_nm_rad[j], k_low, 1e-9);
    }
    /* Enough cycles for the full fall (k_high - k_low) / k_fall, plus margin. */
    const uint32_t n_fall = (uint32_t)ceil((k_high - k_low) / (r->cs.imp.k_fall_nm_rad_s * DT_S)) +
                            2u;
    for (uint32_t c = 1; c < n_fall; c++) ctrl_step(&r->cm, &r->cs, &r->cd, &r->in, &r->out, DT_US);
    /* Link 7 is beyond every joint, so it drives all seven (imp_kmap_joint_dist). */
    for (uint32_t j = 0; j < KIN_NJ; j++) {
        assert_near(r->cd.impout.dist_joint_m[j], r->out.min_dist_m, 0.0);
        assert_true(r->cd.impout.dist_joint_m[j] <= 0.1 + 1e-9);
        assert_near(r->cd.impout.k_nm_rad[j], k_low, 1e-9);
    }
    /* Still at rest and on target: the softer spring changes nothing of the torque here. */
    double g[KIN_NJ];
    kin_gravity(r->cm.km, &r->cd.d, g);
    for (uint32_t j = 0; j < KIN_NJ; j++) assert_near(r->out.tau_nm[j], g[j], 1e-9);
}

/* m_u at the nearest obstacle's closest point: NAN with nothing sensed; with a point near link
 * 7, the effective mass of kin_effective_mass at that point along s_hat (computed here
 * independently from the same geometry), of a plausible size for the iiwa's tool. */
static void test_ctrl_effective_mass_at_the_nearest_obstacle(void **state)
{
    (void)state;
    rig *r = rig_start();
    ctrl_step(&r->cm, &r->cs, &r->cd, &r->in, &r->out, DT_US);
    assert_true(isnan(r->cd.m_u_kg));
    double range, distal;
    const uint32_t k = reading_at(r, 7u, 0.1, &range, &distal);
    r->in.rd[k].tof_valid = 1;
    r->in.rd[k].tof_range_m = range;
    ctrl_step(&r->cm, &r->cs, &r->cd, &r->in, &r->out, DT_US);
    assert_int_equal(r->cd.closest.nearest_link, 7);
    const perc_link_closest *c = &r->cd.closest.link[6];
    kin_data d;
    double mass[KIN_NJ][KIN_NJ], jac[6][KIN_NJ];
    kin_forward(r->cm.km, r->in.q_rad, &d);
    kin_mass_matrix(r->cm.km, &d, mass);
    kin_jac_point(&d, 7u, c->c_w, jac);
    const double want = kin_effective_mass(r->cm.km, mass, (const double(*)[KIN_NJ])jac, c->s_hat);
    assert_near(r->cd.m_u_kg, want, 1e-9 * want);
    assert_true(want > 0.3 && want < 20.0);
}

/* Points appear, vanish and switch links (link 7 at 0.1 m, nothing, link 5 at 0.12 m, link 7
 * again): the safe-configuration term changes by at most qdd_max w1_min dt per element and
 * cycle,
 * so q̇_des moves smoothly; run ungated (no distance schedule, no rate limit) the same sequence
 * steps q̇_des. Returns the largest change of q̇_des between two cycles (rad/s). */
static double sc_sequence_max_jump(bool gated)
{
    rig *r = rig_start();
    r->cs.sc.enabled = 1;
    r->cs.rx.collision_avoidance = false; /* q̇_des from the task and this term alone */
    if (!gated) {
        r->cs.sc.d_far_m = 1e3, r->cs.sc.d_near_m = 1e2; /* full weight at every distance */
        r->cs.sc.qdd_max_rad_s2 = 1e12;
    }
    double range7, range5, distal;
    const uint32_t k7 = reading_at(r, 7u, 0.10, &range7, &distal);
    const uint32_t k5 = reading_at(r, 5u, 0.12, &range5, &distal);
    double prev[KIN_NJ] = {0}, f_prev[KIN_NJ] = {0}, worst = 0.0;
    for (uint32_t c = 0; c < 500; c++) {
        for (uint32_t k = 0; k < PERC_NMOD; k++) r->in.rd[k].tof_valid = 0;
        const uint32_t phase = c / 100u; /* none, link 7, none, link 5, link 7 */
        if (phase == 1 || phase == 4) r->in.rd[k7] = (perc_reading){range7, 1, 0};
        if (phase == 3) r->in.rd[k5] = (perc_reading){range5, 1, 0};
        ctrl_step(&r->cm, &r->cs, &r->cd, &r->in, &r->out, DT_US);
        for (uint32_t j = 0; j < KIN_NJ; j++) {
            if (c > 0) worst = fmax(worst, fabs(r->out.qd_des_rad_s[j] - prev[j]));
            if (gated)
                assert_true(fabs(r->cd.f_sc[j] - f_prev[j]) <=
                            r->cs.sc.qdd_max_rad_s2 * r->cs.sc.w1_min * DT_S + 1e-15);
            prev[j] = r->out.qd_des_rad_s[j];
            f_prev[j] = r->cd.f_sc[j];
        }
        if (phase == 0) /* nothing sensed yet: no term */
            for (uint32_t j = 0; j < KIN_NJ; j++) assert_true(r->cd.f_sc[j] == 0.0);
    }
    return worst;
}

static void test_ctrl_safecfg_gated_and_rate_limited(void **state)
{
    (void)state;
    const double gated = sc_sequence_max_jump(true), ungated = sc_sequence_max_jump(false);
    printf("  largest q̇_des step between cycles: gated %.3g rad/s, ungated %.3g rad/s\n", gated,
           ungated);
    assert_true(ungated > 0.0);
    assert_true(gated < 0.1 * ungated && gated <= 5e-4);
}

static void test_ctrl_safecfg_gate_schedule(void **state)
{
    (void)state;
    sc_settings s;
    sc_settings_default(&s);
    assert_true(sc_gate(&s, INFINITY) == 0.0 && sc_gate(&s, 0.30) == 0.0 &&
                sc_gate(&s, 0.5) == 0.0);
    assert_true(sc_gate(&s, 0.15) == 1.0 && sc_gate(&s, 0.0) == 1.0);
    assert_near(sc_gate(&s, 0.225), 0.5, 1e-15); /* smoothstep's midpoint */
    assert_true(sc_gate(&s, NAN) == 0.0);
    double prev = 0.0; /* monotone from far to near */
    for (double d = 0.30; d >= 0.15; d -= 0.001) {
        const double g = sc_gate(&s, d);
        assert_true(g >= prev - 1e-15);
        prev = g;
    }
}

/* With safe configuration on, the same obstacle near link 3 softens joints 4..7 as well: J''
 * moves exactly those to absorb an impact on link 3 (issue 14 item 2). */
static void test_ctrl_safecfg_softens_the_joints_jpp_moves(void **state)
{
    (void)state;
    const double q_up[KIN_NJ] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    rig *r = rig_at(q_up);
    r->cs.rx.collision_avoidance = false;
    r->cs.sc.enabled = 1;
    double range, distal;
    const uint32_t k = reading_at(r, 3u, 0.1, &range, &distal);
    r->in.rd[k].tof_valid = 1;
    r->in.rd[k].tof_range_m = range;
    for (uint32_t c = 0; c < 20; c++) ctrl_step(&r->cm, &r->cs, &r->cd, &r->in, &r->out, DT_US);
    assert_int_equal(r->cd.closest.nearest_link, 3);
    assert_true(r->out.dist_link_m[6] >= distal - 1e-9); /* telemetry keeps the true distances */
    for (uint32_t j = 0; j < KIN_NJ; j++) {
        assert_near(r->cd.impout.dist_joint_m[j], 0.1, 1e-9);
        assert_near(r->cd.impout.k_nm_rad[j], r->cs.imp.kmap.k_low_nm_rad, 1e-9);
    }
}

static void test_ctrl_obstacle_near_link3_spares_distal_joints(void **state)
{
    (void)state;
    /* Arm stretched up: links 4..7 lie well above link 3's cuff. */
    const double q_up[KIN_NJ] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    rig *r = rig_at(q_up);
    r->cs.rx.collision_avoidance = false;
    double range, distal;
    const uint32_t k = reading_at(r, 3u, 0.1, &range, &distal);
    assert_true(distal > 0.12); /* the geometry this test needs: links 4..7 are not as near */
    r->in.rd[k].tof_valid = 1;
    r->in.rd[k].tof_range_m = range;
    for (uint32_t c = 0; c < 20; c++) ctrl_step(&r->cm, &r->cs, &r->cd, &r->in, &r->out, DT_US);
    assert_near(r->out.dist_link_m[2], 0.1, 1e-9);
    /* Joints 1..3 move link 3: driven by its 0.1 m, soft. Joints 4..7 move only links beyond
     * it: they follow those links' own distances (the elbow's link 4 is close, the wrist far, so
     * the flange joint stays fully stiff). */
    for (uint32_t j = 0; j < 3; j++) {
        assert_near(r->cd.impout.dist_joint_m[j], 0.1, 1e-9);
        assert_near(r->cd.impout.k_nm_rad[j], r->cs.imp.kmap.k_low_nm_rad, 1e-9);
    }
    for (uint32_t j = 3; j < KIN_NJ; j++) {
        const double dj = r->cd.impout.dist_joint_m[j];
        double dmin = INFINITY;
        for (uint32_t l = j; l < KIN_NJ; l++) dmin = fmin(dmin, r->out.dist_link_m[l]);
        assert_near(dj, dmin, 0.0);
        assert_true(dj >= distal - 1e-9);
        assert_near(r->cd.impout.k_nm_rad[j], imp_kmap_eval(&r->cs.imp.kmap, dj), 1e-9);
    }
    assert_near(r->cd.impout.k_nm_rad[6], r->cs.imp.kmap.k_high_nm_rad, 0.0);
}

/* Fail-safe: a link the supervisor flags counts as touching (forced_dist_m), with no points. */
static void test_ctrl_forced_near_link(void **state)
{
    (void)state;
    rig *r = rig_start();
    r->in.link_forced_near[4] = true; /* link 5 (the middle cuff's link) */
    for (uint32_t c = 0; c < 20; c++) ctrl_step(&r->cm, &r->cs, &r->cd, &r->in, &r->out, DT_US);
    assert_int_equal(r->cd.cloud.n_pts, 0);
    assert_near(r->out.dist_link_m[4], r->cs.forced_dist_m, 0.0);
    assert_near(r->out.min_dist_m, r->cs.forced_dist_m, 0.0);
    /* Joints 1..5 move link 5: soft. Joints 6, 7 move only links 6, 7, where nothing is: stiff. */
    for (uint32_t j = 0; j < 5; j++)
        assert_near(r->cd.impout.k_nm_rad[j], r->cs.imp.kmap.k_low_nm_rad, 1e-9);
    for (uint32_t j = 5; j < KIN_NJ; j++) {
        assert_true(isinf(r->out.dist_link_m[j]));
        assert_near(r->cd.impout.k_nm_rad[j], r->cs.imp.kmap.k_high_nm_rad, 0.0);
    }
    /* Flag cleared: stiffness recovers, slowly (k_rise), and only as the tank allows. */
    r->in.link_forced_near[4] = false;
    ctrl_step(&r->cm, &r->cs, &r->cd, &r->in, &r->out, DT_US);
    assert_true(isinf(r->out.dist_link_m[4]));
    for (uint32_t j = 0; j < 5; j++) {
        assert_true(r->cd.impout.k_nm_rad[j] <=
                    r->cs.imp.kmap.k_low_nm_rad + r->cs.imp.k_rise_nm_rad_s * DT_S + 1e-9);
        assert_near(r->cd.impout.k_target_nm_rad[j], r->cs.imp.kmap.k_high_nm_rad, 0.0);
    }
}

static double flange_dist(const double qa[KIN_NJ], const double qb[KIN_NJ])
{
    kin_data a, b;
    kin_forward(&kin_iiwa7, qa, &a);
    kin_forward(&kin_iiwa7, qb, &b);
    double d[3];
    for (int i = 0; i < 3; i++) d[i] = a.pos_m[KIN_FLANGE][i] - b.pos_m[KIN_FLANGE][i];
    return norm3(d);
}

/* Kinematic loop: the robot is where the controller commanded it a cycle ago. */
static void step_tracking(rig *r, uint32_t n, double speed)
{
    for (uint32_t c = 0; c < n; c++) {
        r->in.speed = speed;
        r->in.t_us += DT_US;
        ctrl_step(&r->cm, &r->cs, &r->cd, &r->in, &r->out, DT_US);
        memcpy(r->in.q_rad, r->out.q_des_rad, sizeof r->in.q_rad);
        memcpy(r->in.qd_rad_s, r->out.qd_des_rad_s, sizeof r->in.qd_rad_s);
    }
}

static void test_ctrl_speed_zero_freezes_reference(void **state)
{
    (void)state;
    rig *r = rig_start();
    const double w1[3] = {r->cd.plan.p_m[0][0] + 0.2, r->cd.plan.p_m[0][1], r->cd.plan.p_m[0][2]};
    assert_int_equal(traj_add(&r->cd.plan, 2.0, w1), 0);

    /* Halfway, at full speed (0.19 m/s), then stop. */
    step_tracking(r, 1000, 1.0);
    const double t_stop = r->cd.traj_t_s;
    assert_near(t_stop, 1.0, 1e-9);
    const traj_ref ref_stop = r->cd.ref;
    double q_stop[KIN_NJ];
    memcpy(q_stop, r->out.q_des_rad, sizeof q_stop);

    /* What the same 0.5 s would have done at full speed, for comparison. */
    static rig saved;
    saved = *r;
    step_tracking(r, 500, 1.0);
    const double moved_going = flange_dist(q_stop, r->out.q_des_rad);
    *r = saved;

    /* The command lags the reference a little (the QP's regularisation w1 shortens the
     * feed-forward): that lag is all q_des may still cover after the stop. */
    kin_data d_stop;
    kin_forward(r->cm.km, q_stop, &d_stop);
    double lag[3];
    for (int i = 0; i < 3; i++) lag[i] = ref_stop.p_m[i] - d_stop.pos_m[KIN_FLANGE][i];
    const double lag_m = norm3(lag);
    assert_true(lag_m < 0.01);

    step_tracking(r, 2000, 0.0);
    /* The reference is frozen exactly, and asks for no motion. */
    assert_near(r->cd.traj_t_s, t_stop, 0.0);
    for (int i = 0; i < 3; i++) {
        assert_near(r->cd.ref.p_m[i], ref_stop.p_m[i], 0.0);
        assert_near(r->cd.ref.v_m_s[i], 0.0, 0.0);
        assert_near(r->cd.ref.w_rad_s[i], 0.0, 0.0);
    }
    /* q_des comes to rest on the frozen reference, having closed no more than the lag. */
    const double moved_stopped = flange_dist(q_stop, r->out.q_des_rad);
    assert_true(moved_going > 10.0 * lag_m);
    assert_true(moved_stopped <= 1.05 * lag_m + 1e-4);
    kin_data d_rest;
    kin_forward(r->cm.km, r->out.q_des_rad, &d_rest);
    for (int i = 0; i < 3; i++) assert_near(d_rest.pos_m[KIN_FLANGE][i], ref_stop.p_m[i], 2e-4);
    double qd_max = 0.0;
    for (uint32_t j = 0; j < KIN_NJ; j++)
        if (fabs(r->out.qd_des_rad_s[j]) > qd_max) qd_max = fabs(r->out.qd_des_rad_s[j]);
    assert_true(qd_max < 2e-4);
    double q_rest[KIN_NJ];
    memcpy(q_rest, r->out.q_des_rad, sizeof q_rest);
    step_tracking(r, 100, 0.0);
    assert_true(flange_dist(q_rest, r->out.q_des_rad) < 2e-5);

    /* A NaN speed counts as a stop too. */
    step_tracking(r, 10, NAN);
    assert_near(r->cd.traj_t_s, t_stop, 0.0);
    /* And speed 1 resumes where the task was left. */
    step_tracking(r, 100, 1.0);
    assert_near(r->cd.traj_t_s, t_stop + 0.1, 1e-9);
}

static void test_ctrl_qp_timed_through_the_settings_clock(void **state)
{
    (void)state;
    rig *r = rig_start();
    assert_null(r->cs.rx.qp.clock.now_ns); /* the default: not timed */
    const double w1[3] = {r->cd.plan.p_m[0][0] + 0.2, r->cd.plan.p_m[0][1], r->cd.plan.p_m[0][2]};
    assert_int_equal(traj_add(&r->cd.plan, 1.0, w1), 0);
    static rig untimed;
    untimed = *r;
    qp_fake_clock f = {.t_ns = 0u, .step_ns = 125u};
    r->cs.rx.qp.clock = qp_fake_clock_of(&f);
    for (uint32_t c = 0; c < 300; c++) {
        step_tracking(r, 1, 1.0);
        step_tracking(&untimed, 1, 1.0);
        /* one exact QP a cycle, timed on the lent clock: two reads, one step apart */
        assert_int_equal(r->cd.rxr.n_solved, 1);
        assert_true(r->cd.rxr.solve_ns == 125u);
        assert_true(untimed.cd.rxr.solve_ns == 0u);
        /* timing changes nothing the controller does */
        assert_memory_equal(r->out.tau_nm, untimed.out.tau_nm, sizeof r->out.tau_nm);
        assert_memory_equal(r->out.q_des_rad, untimed.out.q_des_rad, sizeof r->out.q_des_rad);
    }
    assert_int_equal(f.reads, 600);
    double q0[KIN_NJ];
    q_start(q0);
    assert_true(flange_dist(untimed.out.q_des_rad, q0) > 0.02); /* it did move (0.033 m by 0.3 s) */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_traj_start_is_robot_pose),
        cmocka_unit_test(test_traj_min_jerk_endpoints),
        cmocka_unit_test(test_traj_velocity_continuity_cartesian),
        cmocka_unit_test(test_traj_velocity_continuity_joint),
        cmocka_unit_test(test_traj_hold_after_last),
        cmocka_unit_test(test_traj_add_refuses),
        cmocka_unit_test(test_ctrl_static_free_space),
        cmocka_unit_test(test_ctrl_obstacle_near_link7_softens),
        cmocka_unit_test(test_ctrl_effective_mass_at_the_nearest_obstacle),
        cmocka_unit_test(test_ctrl_safecfg_gated_and_rate_limited),
        cmocka_unit_test(test_ctrl_safecfg_gate_schedule),
        cmocka_unit_test(test_ctrl_safecfg_softens_the_joints_jpp_moves),
        cmocka_unit_test(test_ctrl_obstacle_near_link3_spares_distal_joints),
        cmocka_unit_test(test_ctrl_forced_near_link),
        cmocka_unit_test(test_ctrl_speed_zero_freezes_reference),
        cmocka_unit_test(test_ctrl_qp_timed_through_the_settings_clock),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
