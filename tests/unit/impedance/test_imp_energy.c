/* Property tests of item 7: under thousands of random stiffness schedules and motions of a
 * 1-DoF and a 7-DoF mass-spring-damper (the plant's mass, the controller's spring, damper and
 * tank), the energy balance closes, the tank stays within [epsilon, T_max], and the controller
 * with the tank is passive; a designed schedule pumps energy out when the tank is switched off.
 *
 * Energy balance, per run, at every step n (all J):
 *
 *   KE(n) + V(n) + T(n) + H(n)  =  E0 + W_ext(n) + S(n) [+ P(n) without the tank]
 *
 *   KE = 1/2 v^T M v          plant, exact ZOH integration (imp_testsim.h)
 *   V  = 1/2 q~^T K q~        the controller's spring, computed here from out.k_nm_rad
 *   T  = tank energy          out.tank_j
 *   H  = sum out.heat_j       dissipation the tank did not store (full tank / no refund)
 *   E0 = KE + V + T at start
 *   W_ext = sum tau_ext^T dq  work done on the robot by the environment
 *   S  = sum [ 1/2 dq^T K dq + dt qd^T D qd - qd^T D dq ]  the zero-order-hold terms: a sampled
 *        spring/damper holds its torque over the cycle while q moves, which the continuous-time
 *        analysis of (6) does not see. Computed here from dq, qd, K, D; O(dt) of the energies.
 *   P  = sum over stiffness increases of 1/2 q~_i^2 (K_new - K_old), computed here: what the
 *        variable stiffness injects when nothing pays for it.
 * Tolerance: |residual| <= 1e-9 * (E0 + sum |dW_ext| + H + P + 1e-3 J), i.e. rounding only.
 *
 * Passivity: the energy delivered to the environment, -W_ext(n), never exceeds the initial stored
 * energy E0 (plus the ZOH term S(n), which is an artefact of sampling, not of the stiffness
 * schedule, and is reported).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "host/impedance/imp.h"
#include "imp_testsim.h"

#define N     IMP_NJ
#define DT_US 1000u
#define DT_S  1e-3

typedef struct {
    double max_resid_rel;  /* max |residual| / scale over the run */
    double max_env_excess; /* max over n of -W_ext(n) - E0 - S(n) (<= 0: passive) */
    double max_env_j;      /* max over n of -W_ext(n) */
    double e0_j;
    double s_abs_max_rel; /* max |S(n)| / scale */
    double pumped_j;      /* P at the end */
    double t_min_seen, t_max_seen;
    uint64_t refused;
    bool realistic; /* zeta >= 0.5 and every M_ii >= 0.1 kg m^2 */
} run_result;

/* The environment: a constant torque (piecewise), or a spring-damper hand pulling the joint to
 * an anchor q_e(t). */
typedef struct {
    double tau_nm[N];
    double k_e, b_e, q_e[N];
} test_env;

static void env_torque(const test_env *e, const ts_plant *p, double out[N])
{
    for (int i = 0; i < N; ++i)
        out[i] = e->tau_nm[i] + e->k_e * (e->q_e[i] - p->q[i]) - e->b_e * p->v[i];
}

/* One step of the closed loop and of the bookkeeping. */
typedef struct {
    imp_ws ws;
    ts_plant pl;
    imp_in in;
    imp_out out;
    double k_prev[N];
    double w_ext, w_abs, s, heat, pumped, e0, t0;
    bool tank_on;
    run_result res;
} loop_run;

static double spring_energy(const double k[N], const double q_des[N], const double q[N])
{
    double v = 0.0;
    for (int i = 0; i < N; ++i) v += 0.5 * k[i] * (q_des[i] - q[i]) * (q_des[i] - q[i]);
    return v;
}

static void loop_init(loop_run *L, const imp_settings *s, const double m[N * N], const double q0[N],
                      const double v0[N], const double q_des[N])
{
    memset(L, 0, sizeof *L);
    char err[128];
    assert_int_equal(imp_init(&L->ws, s, err, sizeof err), IMP_OK);
    assert_true(ts_plant_init(&L->pl, m, q0, v0));
    memcpy(L->in.m_kgm2, m, sizeof L->in.m_kgm2);
    memcpy(L->in.q_des_rad, q_des, sizeof L->in.q_des_rad);
    memcpy(L->k_prev, L->ws.k_nm_rad, sizeof L->k_prev);
    L->tank_on = s->tank_on;
    L->t0 = L->ws.tank.t_j;
    /* Without the tank its (constant) content is no energy the controller can use: leave it out. */
    L->e0 = ts_kinetic(&L->pl) + spring_energy(L->k_prev, q_des, q0) + (s->tank_on ? L->t0 : 0.0);
    L->res.e0_j = L->e0;
    L->res.t_min_seen = INFINITY;
    L->res.t_max_seen = -INFINITY;
    L->res.max_env_excess = -INFINITY;
}

static void loop_step(loop_run *L, const test_env *env, const double dist_link_m[N])
{
    const imp_settings *s = &L->ws.set;
    memcpy(L->in.q_rad, L->pl.q, sizeof L->in.q_rad);
    memcpy(L->in.qd_rad_s, L->pl.v, sizeof L->in.qd_rad_s);
    memcpy(L->in.dist_link_m, dist_link_m, sizeof L->in.dist_link_m);
    assert_int_equal(imp_process(&L->ws, &L->in, &L->out, DT_US), IMP_OK);
    const imp_out *o = &L->out;

    for (int i = 0; i < N; ++i) { /* what the stiffness change injected into the spring */
        double dk = o->k_nm_rad[i] - L->k_prev[i];
        double e = L->in.q_des_rad[i] - L->in.q_rad[i];
        if (dk > 0.0) L->pumped += 0.5 * e * e * dk;
        L->k_prev[i] = o->k_nm_rad[i];
    }
    assert_true(o->heat_j >= 0.0 && o->diss_j >= 0.0);
    if (L->tank_on) {
        if (o->tank_j < L->res.t_min_seen) L->res.t_min_seen = o->tank_j;
        if (o->tank_j > L->res.t_max_seen) L->res.t_max_seen = o->tank_j;
        assert_true(o->tank_j >= s->tank.t_min_j - 1e-15);
        assert_true(o->tank_j <= s->tank.t_max_j + 1e-15);
    } else {
        assert_float_equal(o->tank_j, L->t0, 0.0);
    }

    double te[N], f[N], dq[N], v[N];
    env_torque(env, &L->pl, te);
    memcpy(v, L->pl.v, sizeof v);
    for (int i = 0; i < N; ++i)
        f[i] = o->tau_nm[i] - L->in.g_nm[i] + te[i]; /* plant g == model g */
    ts_plant_step(&L->pl, f, DT_S, dq);

    double s_k = 0.0, s_d = 0.0, dw = 0.0;
    for (int i = 0; i < N; ++i) {
        s_k += 0.5 * o->k_nm_rad[i] * dq[i] * dq[i];
        dw += te[i] * dq[i];
        for (int j = 0; j < N; ++j) s_d += v[i] * o->d_nms_rad[i * N + j] * (DT_S * v[j] - dq[j]);
    }
    L->w_ext += dw;
    L->w_abs += fabs(dw);
    L->s += s_k + s_d;
    L->heat += o->heat_j;

    double lhs = ts_kinetic(&L->pl) + spring_energy(o->k_nm_rad, L->in.q_des_rad, L->pl.q) +
                 (L->tank_on ? o->tank_j : 0.0) + L->heat;
    double rhs = L->e0 + L->w_ext + L->s + (L->tank_on ? 0.0 : L->pumped);
    double scale = L->e0 + L->w_abs + L->heat + L->pumped + 1e-3;
    double rel = fabs(lhs - rhs) / scale;
    if (rel > L->res.max_resid_rel) L->res.max_resid_rel = rel;
    if (fabs(L->s) / scale > L->res.s_abs_max_rel) L->res.s_abs_max_rel = fabs(L->s) / scale;
    double env_j = -L->w_ext;
    if (env_j > L->res.max_env_j) L->res.max_env_j = env_j;
    if (env_j - L->e0 - L->s > L->res.max_env_excess) L->res.max_env_excess = env_j - L->e0 - L->s;
    L->res.pumped_j = L->pumped;
    L->res.refused = L->ws.tank.n_refused;
}

/* ---- random trials ---- */

typedef struct {
    int n_active; /* 1: only joint 1 moves (M diagonal); 7: all joints, coupled M */
    int steps;
} trial_cfg;

static void random_settings(xrng *r, imp_settings *s, bool tank_on, imp_stability stab)
{
    imp_settings_default(s);
    s->tank_on = tank_on;
    s->stability = stab;
    s->zeta = xrng_range(r, 0.02, 1.2);
    s->damping = xrng_below(r, 2) ? IMP_DAMP_MODAL : IMP_DAMP_DIAG;
    s->k_rise_nm_rad_s = exp(xrng_range(r, log(100.0), log(1e6)));
    s->k_fall_nm_rad_s = exp(xrng_range(r, log(1000.0), log(1e7)));
    s->tank.t_max_j = exp(xrng_range(r, log(0.002), log(2.0)));
    s->tank.t_min_j = s->tank.t_max_j * xrng_range(r, 1e-3, 0.3);
    s->tank.t_init_j = xrng_range(r, s->tank.t_min_j, s->tank.t_max_j);
    s->tank.refund = xrng_below(r, 2);
}

/* Runs one random trial with the given seed, with or without the tank (same schedule: the
 * schedule's own PRNG stream is separate from the settings' one). */
static run_result random_trial(uint64_t seed, const trial_cfg *cfg, bool tank_on,
                               imp_stability stab)
{
    xrng rs, rsched;
    xrng_seed(&rs, seed, 0);
    xrng_seed(&rsched, seed, 1);
    imp_settings s;
    random_settings(&rs, &s, tank_on, stab);
    double m[N * N] = {0}, q0[N] = {0}, v0[N] = {0}, qd[N] = {0};
    if (cfg->n_active == 1) {
        for (int i = 0; i < N; ++i) m[i * N + i] = 1.0;
        m[0] = xrng_range(&rs, 0.01, 3.0);
    } else {
        ts_random_mass(&rs, 0.01, 3.0, xrng_range(&rs, 0.0, 0.9), m);
    }
    for (int i = 0; i < cfg->n_active; ++i) {
        qd[i] = xrng_range(&rs, -1.0, 1.0);
        q0[i] = qd[i] + xrng_range(&rs, -0.3, 0.3);
        v0[i] = xrng_range(&rs, -1.0, 1.0);
    }
    for (int i = cfg->n_active; i < N; ++i) q0[i] = qd[i] = xrng_range(&rs, -1.0, 1.0);

    static loop_run L; /* large: keep it off the (ASan-instrumented) stack */
    loop_init(&L, &s, m, q0, v0, qd);
    L.res.realistic = s.zeta >= 0.5;
    for (int i = 0; i < N; ++i) L.res.realistic = L.res.realistic && m[i * N + i] >= 0.1;
    test_env env = {.k_e = 0.0};
    double dist[N];
    /* 1-DoF: only link 1 sees obstacles (joint 1 follows the minimum over all links) */
    const int n_obst = cfg->n_active == 1 ? 1 : N;
    for (int i = 0; i < N; ++i) dist[i] = i < n_obst ? xrng_range(&rsched, 0.0, 0.5) : INFINITY;
    const double tau_max = xrng_range(&rsched, 0.0, 20.0);
    for (int n = 0; n < cfg->steps; ++n) {
        for (int i = 0; i < N; ++i) {
            uint32_t ev = i < n_obst ? xrng_below(&rsched, 200) : 200;
            if (ev == 0)
                dist[i] = xrng_range(&rsched, 0.0, 0.5); /* jump: obstacle appears/goes */
            else if (ev < 100)
                dist[i] += xrng_range(&rsched, -0.004, 0.004); /* drift */
            if (xrng_below(&rsched, 100) == 0)
                env.tau_nm[i] = (i < cfg->n_active && xrng_below(&rsched, 3))
                                    ? xrng_range(&rsched, -tau_max, tau_max)
                                    : 0.0;
        }
        loop_step(&L, &env, dist);
    }
    return L.res;
}

static void check_random(const trial_cfg *cfg, int trials, uint64_t seed0, const char *name)
{
    double worst_resid = 0.0, worst_excess = -INFINITY, worst_s = 0.0, t_lo = INFINITY;
    int nontrivial = 0, pumped_without = 0, s_over_1pc = 0, n_real = 0, kron_raised = 0;
    double worst_s_real = 0.0;
    uint64_t refused = 0;
    for (int t = 0; t < trials; ++t) {
        run_result a = random_trial(seed0 + (uint64_t)t, cfg, true, IMP_STAB_TANK);
        run_result b = random_trial(seed0 + (uint64_t)t, cfg, false, IMP_STAB_TANK);
        /* Kronander's condition instead of the tank: no tank, so the balance counts what the
         * (rate-bounded) increases inject, as without a guard; it bounds the unforced system's
         * Lyapunov function (test_imp_kronander), it does not make the port passive */
        run_result c = random_trial(seed0 + (uint64_t)t, cfg, false, IMP_STAB_KRONANDER);
        assert_true(a.max_resid_rel <= 1e-9);
        assert_true(b.max_resid_rel <= 1e-9);
        assert_true(c.max_resid_rel <= 1e-9);
        if (c.max_resid_rel > worst_resid) worst_resid = c.max_resid_rel;
        if (c.pumped_j > 0.0) ++kron_raised;
        assert_true(a.max_env_excess <= 1e-9 * (a.e0_j + 1.0)); /* passive with the tank */
        if (a.max_resid_rel > worst_resid) worst_resid = a.max_resid_rel;
        if (b.max_resid_rel > worst_resid) worst_resid = b.max_resid_rel;
        if (a.max_env_excess > worst_excess) worst_excess = a.max_env_excess;
        if (a.s_abs_max_rel > worst_s) worst_s = a.s_abs_max_rel;
        if (a.t_min_seen < t_lo) t_lo = a.t_min_seen;
        if (a.s_abs_max_rel > 0.01) ++s_over_1pc;
        if (a.realistic) {
            ++n_real;
            if (a.s_abs_max_rel > worst_s_real) worst_s_real = a.s_abs_max_rel;
        }
        refused += a.refused;
        if (a.pumped_j > 0.0) ++nontrivial;
        if (b.max_env_excess > 1e-6) ++pumped_without;
    }
    printf(
        "  %s: %d trials x 3 (tank on/off, kronander): worst balance residual %.2e (rel), worst "
        "(E_env - E0 - S) with tank %.3e J, max |S|/scale %.2e, %d trials raised K, %llu "
        "increases refused, %d schedules non-passive without the tank, %d runs with |S| > 1%% of "
        "scale; in the %d runs with zeta >= 0.5 and M_ii >= 0.1 max |S|/scale %.2e; %d kronander "
        "runs raised K\n",
        name, trials, worst_resid, worst_excess, worst_s, nontrivial, (unsigned long long)refused,
        pumped_without, s_over_1pc, n_real, worst_s_real, kron_raised);
    assert_true(kron_raised > trials / 2);
    assert_true(nontrivial > trials / 2); /* the schedules do exercise stiffness increases */
    assert_true(refused > 0);             /* and the tank does refuse some */
}

static void test_random_1dof(void **st)
{
    (void)st;
    trial_cfg cfg = {.n_active = 1, .steps = 600};
    check_random(&cfg, 2000, 1000, "1-DoF");
}

static void test_random_7dof(void **st)
{
    (void)st;
    trial_cfg cfg = {.n_active = 7, .steps = 400};
    check_random(&cfg, 1000, 900000, "7-DoF");
}

/* ---- a schedule that pumps energy out of the controller ----
 * A hand (spring-damper to an anchor) pushes joint 1 0.3 rad aside while an obstacle is near
 * (K low: cheap to deflect), holds while the obstacle leaves (K rises at the held deflection),
 * then gives way while the now stiff joint pushes it back. Each cycle the hand gets back far
 * more than it put in. Without the tank that is energy from nowhere; with it, bounded by E0. */
static run_result pump(bool tank_on)
{
    imp_settings s;
    imp_settings_default(&s);
    s.tank_on = tank_on;
    s.k_rise_nm_rad_s = 5000.0;
    double m[N * N] = {0}, z[N] = {0};
    for (int i = 0; i < N; ++i) m[i * N + i] = 0.5;
    static loop_run L;
    loop_init(&L, &s, m, z, z, z);
    test_env env = {.k_e = 3000.0, .b_e = 30.0};
    double dist[N];
    const int per = 1500; /* 1.5 s per cycle */
    for (int n = 0; n < 4 * per; ++n) {
        int ph = n % per;
        double near = ph < 500;
        double u = ph < 500 ? ph / 500.0 : ph < 1000 ? 1.0 : 1.0 - (ph - 1000) / 500.0;
        env.q_e[0] = 0.3 * u * u * (3 - 2 * u);
        for (int i = 0; i < N; ++i) dist[i] = near ? 0.05 : 1.0;
        loop_step(&L, &env, dist);
    }
    return L.res;
}

static void test_pumping_schedule(void **st)
{
    (void)st;
    {
        run_result off = pump(false);
        run_result on = pump(true);
        printf("  pump: without tank E0 %.4f J, delivered to the hand %.2f J, "
               "injected by K increases %.2f J; with tank E0 %.4f J, delivered %.4f J, "
               "excess over E0+S %.2e J, %llu increases refused\n",
               off.e0_j, off.max_env_j, off.pumped_j, on.e0_j, on.max_env_j, on.max_env_excess,
               (unsigned long long)on.refused);
        assert_true(off.max_resid_rel <= 1e-9 && on.max_resid_rel <= 1e-9);
        assert_true(off.max_env_j > 50.0);      /* ~24 J per cycle out of nothing */
        assert_true(off.max_env_excess > 50.0); /* not explained by E0 or by sampling */
        assert_true(on.max_env_excess <= 1e-9); /* passive */
        assert_true(on.max_env_j <= on.e0_j + 0.01);
        assert_true(on.refused > 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pumping_schedule),
        cmocka_unit_test(test_random_1dof),
        cmocka_unit_test(test_random_7dof),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
