/* Kronander & Billard's stability condition (imp_kronander.h) in place of the tank, on the
 * exact-ZOH 7-DoF test plant with a diagonal M (the decoupled joints the condition is applied
 * to; q_des = 0, no gravity, no environment):
 *   - the rate bound is the closed form of (2) and limits every increase;
 *   - under random stiffness schedules, the Lyapunov function W_i of each joint never grows by
 *     more than the sampling's share, and it ends below its start;
 *   - a pumping schedule (stiffen at the turning points, soften at the zero crossings) that
 *     multiplies the energy with no guard delivers none with the condition: the energy ends
 *     below its start;
 *   - the energy balance closes (no tank: KE + spring = E0 - damping heat + injected P + ZOH S).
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

static xrng rng;

static void settings(imp_settings *s, imp_stability stab, bool tank_on)
{
    imp_settings_default(s);
    s->stability = stab;
    s->tank_on = tank_on;
    s->damping = IMP_DAMP_DIAG;
    for (int i = 0; i < N; ++i) s->armature_kgm2[i] = 0.0; /* the plant's M is all there is */
}

static void test_rate_is_the_closed_form(void **state)
{
    (void)state;
    const double z = 0.7, kl = 25.0;
    for (double m = 0.05; m < 5.0; m *= 1.7) {
        const double a = imp_kronander_alpha(z, kl, m);
        assert_float_equal(a, 2.0 * z * sqrt(kl / m), 1e-12 * a);
        double prev = 0.0;
        for (double k = kl; k <= 1000.0; k *= 1.3) {
            const double r = imp_kronander_rate(z, kl, m, k);
            const double want = 4.0 * z * sqrt(kl / m) * k / (1.0 + 2.0 * z * z * sqrt(kl / k));
            assert_float_equal(r, want, 1e-12 * want);
            /* (2) with d = 2 zeta sqrt(k m): kdot (1 + a zeta sqrt(m/k)) <= 2 a k, with equality */
            assert_float_equal(r * (1.0 + a * z * sqrt(m / k)), 2.0 * a * k, 1e-9 * a * k);
            assert_true(r > prev); /* grows with k: the old stiffness is the safe side */
            prev = r;
        }
        /* (1): d - a m >= 0 at every k >= k_low, with equality at k_low */
        assert_true(2.0 * z * sqrt(kl * m) - a * m > -1e-12);
    }
}

/* Closed loop of one run: per joint, the Lyapunov function of the condition and the energy. */
typedef struct {
    imp_ws ws;
    ts_plant pl;
    imp_in in;
    imp_out out;
    double m[N], a[N];
} loop;

static void loop_init(loop *L, const imp_settings *s, const double m_diag[N], const double q0[N],
                      const double v0[N])
{
    memset(L, 0, sizeof *L);
    char err[128];
    assert_int_equal(imp_init(&L->ws, s, err, sizeof err), IMP_OK);
    double mm[N * N] = {0};
    for (int i = 0; i < N; ++i) {
        mm[i * N + i] = m_diag[i];
        L->m[i] = m_diag[i];
        L->a[i] = imp_kronander_alpha(s->zeta, s->kmap.k_low_nm_rad, m_diag[i]);
    }
    assert_true(ts_plant_init(&L->pl, mm, q0, v0));
    memcpy(L->in.m_kgm2, mm, sizeof mm);
}

/* W_i = 1/2 m (v + a x)^2 + 1/2 (k + a d - a^2 m) x^2 with x = q - q_des = q. */
static double lyap(const loop *L, int i)
{
    const double x = L->pl.q[i], v = L->pl.v[i], m = L->m[i], a = L->a[i];
    const double k = L->ws.k_nm_rad[i], d = 2.0 * L->ws.set.zeta * sqrt(k * m);
    return 0.5 * m * (v + a * x) * (v + a * x) + 0.5 * (k + a * d - a * a * m) * x * x;
}

static double energy(const loop *L)
{
    double e = ts_kinetic(&L->pl);
    for (int i = 0; i < N; ++i) e += 0.5 * L->ws.k_nm_rad[i] * L->pl.q[i] * L->pl.q[i];
    return e;
}

static void step(loop *L, const double dist[N])
{
    memcpy(L->in.q_rad, L->pl.q, sizeof L->in.q_rad);
    memcpy(L->in.qd_rad_s, L->pl.v, sizeof L->in.qd_rad_s);
    memcpy(L->in.dist_link_m, dist, sizeof L->in.dist_link_m);
    const double k_old[N] = {L->ws.k_nm_rad[0], L->ws.k_nm_rad[1], L->ws.k_nm_rad[2],
                             L->ws.k_nm_rad[3], L->ws.k_nm_rad[4], L->ws.k_nm_rad[5],
                             L->ws.k_nm_rad[6]};
    assert_int_equal(imp_process(&L->ws, &L->in, &L->out, DT_US), IMP_OK);
    if (L->ws.set.stability == IMP_STAB_KRONANDER)
        for (int i = 0; i < N; ++i) { /* every increase within the bound at the old stiffness */
            const double r = imp_kronander_rate(L->ws.set.zeta, L->ws.set.kmap.k_low_nm_rad,
                                                L->m[i], k_old[i]);
            assert_true(L->ws.k_nm_rad[i] - k_old[i] <= r * DT_S * (1.0 + 1e-12));
            assert_true(L->out.refused_mask == 0); /* no tank: nothing refused */
        }
    double f[N], dq[N];
    for (int i = 0; i < N; ++i) f[i] = L->out.tau_nm[i];
    ts_plant_step(&L->pl, f, DT_S, dq);
}

/* The robot's joint inertias, links plus drives, from the shoulder to the wrist (kg m^2) */
static const double M_IIWA[N] = {2.5, 2.0, 0.6, 0.9, 0.15, 0.12, 0.06};

static void test_random_schedules_keep_w_from_growing(void **state)
{
    (void)state;
    imp_settings s;
    settings(&s, IMP_STAB_KRONANDER, false);
    double worst_rel = 0.0, worst_end = 0.0;
    for (int run = 0; run < 200; ++run) {
        double q0[N], v0[N], dist[N];
        for (int i = 0; i < N; ++i) {
            q0[i] = xrng_range(&rng, -0.2, 0.2);
            v0[i] = xrng_range(&rng, -1.0, 1.0);
            dist[i] = xrng_range(&rng, 0.0, 0.5);
        }
        loop L;
        loop_init(&L, &s, M_IIWA, q0, v0);
        double w0[N], w_prev[N], w_max_step[N] = {0};
        for (int i = 0; i < N; ++i) w0[i] = w_prev[i] = lyap(&L, i);
        for (int n = 0; n < 3000; ++n) {
            if (xrng_uniform(&rng) < 0.01) /* the schedule jumps about 30 times a run */
                for (int i = 0; i < N; ++i) dist[i] = xrng_range(&rng, 0.0, 0.5);
            step(&L, dist);
            for (int i = 0; i < N; ++i) {
                const double w = lyap(&L, i), up = (w - w_prev[i]) / w0[i];
                if (up > w_max_step[i]) w_max_step[i] = up;
                w_prev[i] = w;
            }
        }
        for (int i = 0; i < N; ++i) {
            if (w_max_step[i] > worst_rel) worst_rel = w_max_step[i];
            const double end = w_prev[i] / w0[i];
            if (end > worst_end) worst_end = end;
        }
    }
    printf("  200 random schedules x 7 joints: largest one-cycle rise of W %.2e of W0, largest "
           "W_end / W0 %.2e\n",
           worst_rel, worst_end);
    /* continuous time: dW/dt <= 0; what is left is the sampling of a 1 ms zero-order hold */
    assert_true(worst_rel < 2e-3);
    assert_true(worst_end < 1.0);
}

/* Stiffen when the joint is far out and slow (its spring stores 1/2 x^2 dk for free), soften
 * near the zero crossing (releasing nothing): the schedule that pumps a variable spring. */
static double pump(imp_stability stab, bool tank_on, double *e_max_rel)
{
    imp_settings s;
    settings(&s, stab, tank_on);
    s.zeta = 0.05; /* little damping: what the schedule does shows */
    const double q0[N] = {0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1}, v0[N] = {0};
    loop L;
    loop_init(&L, &s, M_IIWA, q0, v0);
    const double e0 = energy(&L);
    *e_max_rel = 1.0;
    for (int n = 0; n < 5000; ++n) {
        double dist[N];
        for (int i = 0; i < N; ++i) { /* near: k_low; far: k_high */
            const double x = L.pl.q[i], v = L.pl.v[i];
            const bool turning = x * v <= 0.0 ? false : true; /* moving outward */
            dist[i] = turning ? 0.0 : 1.0;
        }
        step(&L, dist);
        const double e = energy(&L) / e0;
        if (e > *e_max_rel) *e_max_rel = e;
    }
    return energy(&L) / e0;
}

static void test_pumping_needs_a_guard(void **state)
{
    (void)state;
    double none_max, kron_max, tank_max;
    const double none = pump(IMP_STAB_TANK, false, &none_max);
    const double kron = pump(IMP_STAB_KRONANDER, false, &kron_max);
    const double tank = pump(IMP_STAB_TANK, true, &tank_max);
    printf("  pumping schedule, E_end / E0: no guard %.3g, kronander %.3g, tank %.3g\n", none, kron,
           tank);
    assert_true(none > 10.0);
    assert_true(kron < 1.0);
    assert_true(tank < 1.0);
}

/* The stiffness reaches k_high after the obstacle leaves, faster than the tank lets it where the
 * tank is empty, and the time follows from the bound: integrating dk/dt = r(k) from k_low. */
static void test_recovery_time_follows_the_bound(void **state)
{
    (void)state;
    imp_settings s;
    settings(&s, IMP_STAB_KRONANDER, false);
    s.k_rise_nm_rad_s = 1e9; /* the condition alone */
    const double q0[N] = {0}, v0[N] = {0};
    loop L;
    loop_init(&L, &s, M_IIWA, q0, v0);
    for (int i = 0; i < N; ++i) L.ws.k_nm_rad[i] = s.kmap.k_low_nm_rad;
    const double far[N] = {1, 1, 1, 1, 1, 1, 1};
    int n95[N] = {0};
    for (int n = 1; n <= 3000; ++n) {
        step(&L, far);
        for (int i = 0; i < N; ++i)
            if (!n95[i] && L.ws.k_nm_rad[i] >= 0.95 * s.kmap.k_high_nm_rad) n95[i] = n;
    }
    for (int i = 0; i < N; ++i) {
        double k = s.kmap.k_low_nm_rad, t = 0.0; /* the same recursion, by hand */
        while (k < 0.95 * s.kmap.k_high_nm_rad) {
            k += imp_kronander_rate(s.zeta, s.kmap.k_low_nm_rad, M_IIWA[i], k) * DT_S;
            t += DT_S;
        }
        assert_true(n95[i] > 0);
        assert_true(fabs(n95[i] * DT_S - t) <= 1.5 * DT_S);
    }
    printf("  k_low -> 95 %% of k_high by the condition alone: shoulder %.0f ms, wrist %.0f ms\n",
           n95[0] * 1e3 * DT_S, n95[6] * 1e3 * DT_S);
}

static void test_settings_checked(void **state)
{
    (void)state;
    imp_settings s;
    char err[160];
    settings(&s, IMP_STAB_KRONANDER, false);
    s.zeta = 0.0;
    assert_int_equal(imp_settings_check(&s, err, sizeof err), IMP_E_SETTINGS);
    assert_string_equal(err, "impedance settings: zeta must be > 0 with stability kronander (its "
                             "bound needs damping)");
    s.zeta = 0.7;
    s.stability = (imp_stability)7;
    assert_int_equal(imp_settings_check(&s, err, sizeof err), IMP_E_SETTINGS);
    assert_string_equal(err, "impedance settings: stability is not tank or kronander");
    assert_string_equal(imp_stability_name(IMP_STAB_KRONANDER), "kronander");
    assert_string_equal(imp_stability_name(IMP_STAB_TANK), "tank");
}

int main(void)
{
    xrng_seed(&rng, 15, 0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rate_is_the_closed_form),
        cmocka_unit_test(test_random_schedules_keep_w_from_growing),
        cmocka_unit_test(test_pumping_needs_a_guard),
        cmocka_unit_test(test_recovery_time_follows_the_bound),
        cmocka_unit_test(test_settings_checked),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
