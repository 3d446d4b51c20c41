/* The paper's Fig. 8 experiment on the test plant: the arm holds a payload its model does not
 * know (an unmodelled constant torque on joints 2, 4, 6), an obstacle approaches the TCP cuff
 * (link 7) to 0.1 m and leaves again. Expected, with the default settings:
 *   - stiff and accurate while nothing is near, soft (25 Nm/rad, larger error) when it is;
 *   - during the leaving motion the stiffness rises only as the tank can pay: the tank runs down
 *     to epsilon and K holds (plateaus) while the target is already high -- the stepwise,
 *     non-continuous recovery of Fig. 8 -- and then reaches 1000 Nm/rad again;
 *   - without the tank the same run recovers along the slew limit with no plateau;
 *   - constant_high / constant_low give the accuracy bounds for comparison.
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
#define STEPS 6000 /* 6 s at 1 kHz */

static const double MII[N] = {2.8, 2.4, 1.0, 0.9, 0.2, 0.1, 0.02}; /* kg m^2 */
/* The 0.25 kg payload's gravity torque with the arm stretched out horizontally (levers 0.93,
 * 0.53 and 0.13 m from A2, A4, A6): the largest it gets, and unknown to the controller's model. */
static const double LOAD[N] = {0, 2.28, 0, -1.30, 0, 0.32, 0}; /* Nm */

/* Obstacle distance to link 7 (m) over time (s). */
static double dist_at(double t)
{
    if (t < 0.3) return 0.5;
    if (t < 1.3) return 0.5 - 0.4 * (t - 0.3); /* approach at 0.4 m/s */
    if (t < 1.8) return 0.1;
    if (t < 2.8) return 0.1 + 0.4 * (t - 1.8); /* leave */
    return 0.5;
}

typedef struct {
    float k2[STEPS], k2_target[STEPS], tank[STEPS], err[STEPS];
    double k_min_all[STEPS]; /* min over joints of K */
    uint64_t refused;
} trace_log;

static trace_log TR; /* large: static */

static void run_ex(imp_mode mode, bool tank_on, double load_scale, double t_max_j, trace_log *tr)
{
    imp_settings s;
    imp_settings_default(&s);
    s.mode = mode;
    s.tank_on = tank_on;
    if (t_max_j > 0.0) s.tank.t_max_j = s.tank.t_init_j = t_max_j;
    imp_ws ws;
    assert_int_equal(imp_init(&ws, &s, NULL, 0), IMP_OK);
    double m[N * N] = {0}, q0[N], v0[N] = {0};
    imp_in in;
    memset(&in, 0, sizeof in);
    for (int i = 0; i < N; ++i) {
        m[i * N + i] = MII[i];
        q0[i] = -load_scale * LOAD[i] / ws.k_nm_rad[i]; /* at rest in the loaded equilibrium */
    }
    memcpy(in.m_kgm2, m, sizeof m);
    ts_plant p;
    assert_true(ts_plant_init(&p, m, q0, v0));
    imp_out o;
    for (int n = 0; n < STEPS; ++n) {
        for (int i = 0; i < N; ++i) in.dist_link_m[i] = INFINITY;
        in.dist_link_m[6] = dist_at(n * 1e-3);
        memcpy(in.q_rad, p.q, sizeof p.q);
        memcpy(in.qd_rad_s, p.v, sizeof p.v);
        assert_int_equal(imp_process(&ws, &in, &o, 1000u), IMP_OK);
        double f[N], dq[N], e = 0.0, kmin = INFINITY;
        for (int i = 0; i < N; ++i) {
            f[i] = o.tau_nm[i] - load_scale * LOAD[i]; /* the payload pulls q away from q_des */
            kmin = fmin(kmin, o.k_nm_rad[i]);
        }
        ts_plant_step(&p, f, 1e-3, dq);
        for (int i = 0; i < N; ++i) e += fabs(in.q_des_rad[i] - p.q[i]); /* e = sum |q~_i| */
        tr->k2[n] = (float)o.k_nm_rad[1];
        tr->k2_target[n] = (float)o.k_target_nm_rad[1];
        tr->tank[n] = (float)o.tank_j;
        tr->err[n] = (float)e;
        tr->k_min_all[n] = kmin;
    }
    tr->refused = ws.tank.n_refused;
}

static void run(imp_mode mode, bool tank_on, trace_log *tr)
{
    run_ex(mode, tank_on, 1.0, 0.0, tr);
}

static float max_in(const float *v, int a, int b)
{
    float m = -INFINITY;
    for (int i = a; i < b; ++i) m = fmaxf(m, v[i]);
    return m;
}

static float min_in(const float *v, int a, int b)
{
    float m = INFINITY;
    for (int i = a; i < b; ++i) m = fminf(m, v[i]);
    return m;
}

/* Plateaus: maximal runs of >= 20 cycles where K_2 does not change although its target is at
 * least 50 Nm/rad above it (held by the tank, not by the slew limiter, which never holds). */
static int plateaus(const trace_log *tr, int a, int b, int *longest)
{
    int count = 0, run = 0;
    *longest = 0;
    for (int n = a + 1; n < b; ++n) {
        bool held = tr->k2[n] == tr->k2[n - 1] && tr->k2_target[n] > tr->k2[n] + 50.0f;
        if (held) ++run;
        if (!held || n == b - 1) {
            if (run >= 20) ++count;
            if (run > *longest) *longest = run;
            run = 0;
        }
    }
    return count;
}

static int first_at_high(const trace_log *tr, int from)
{
    for (int n = from; n < STEPS; ++n)
        if (tr->k_min_all[n] >= 1000.0 - 1e-9) return n;
    return -1;
}

static void test_fig8_variable_with_tank(void **st)
{
    (void)st;
    imp_settings s;
    imp_settings_default(&s);
    run(IMP_MODE_VARIABLE, true, &TR);
    float e_stiff = max_in(TR.err, 0, 300), e_soft = max_in(TR.err, 1300, 1800);
    int longest, np = plateaus(&TR, 1800, STEPS, &longest);
    int t_back = first_at_high(&TR, 1800);
    float t_lo = min_in(TR.tank, 1800, STEPS);
    printf("  fig8 with tank: e stiff %.4f rad, e soft %.4f rad, tank min %.4f J, %d plateaus "
           "(longest %d ms), %llu refusals, all joints back at 1000 Nm/rad at t = %.3f s, final e "
           "%.4f rad\n",
           e_stiff, e_soft, t_lo, np, longest, (unsigned long long)TR.refused, t_back * 1e-3,
           TR.err[STEPS - 1]);
    assert_true(e_stiff < 0.0045);         /* stiff: sum |LOAD| / 1000 = 3.9 mrad */
    assert_true(e_soft > 20.0f * e_stiff); /* soft under the unknown payload */
    assert_float_equal(TR.k2[1700], 25.0, 1e-6);
    assert_true(t_lo < s.tank.t_min_j + 0.001);                      /* the tank runs dry ... */
    assert_true(min_in(TR.tank, 0, STEPS) >= s.tank.t_min_j - 1e-9); /* ... but never below eps */
    assert_true(TR.refused > 0);
    assert_true(np >= 1 && longest >= 100);   /* stepwise: K held >= 0.1 s */
    assert_true(t_back > 0 && t_back < 5000); /* and it does recover */
    assert_true(TR.err[STEPS - 1] < 0.0045);
}

static void test_fig8_without_tank_is_smooth(void **st)
{
    (void)st;
    trace_log *tr = &TR;
    run(IMP_MODE_VARIABLE, true, tr);
    int t_tank = first_at_high(tr, 1800);
    run(IMP_MODE_VARIABLE, false, tr);
    int longest, np = plateaus(tr, 1800, STEPS, &longest);
    int t_free = first_at_high(tr, 1800);
    printf(
        "  fig8 without tank: %d plateaus, back at 1000 Nm/rad at t = %.3f s (with tank %.3f s)\n",
        np, t_free * 1e-3, t_tank * 1e-3);
    assert_int_equal(np, 0);
    assert_int_equal(tr->refused, 0);
    assert_true(t_free > 0 && t_free < t_tank - 200); /* the tank is what slows the recovery */
}

static void test_fig8_constant_modes(void **st)
{
    (void)st;
    run(IMP_MODE_CONSTANT_HIGH, true, &TR);
    float hi_max = max_in(TR.err, 0, STEPS);
    assert_true(hi_max < 0.0045);
    for (int n = 0; n < STEPS; ++n) assert_float_equal(TR.k2[n], 1000.0, 0.0);
    run(IMP_MODE_CONSTANT_LOW, true, &TR);
    float lo_min = min_in(TR.err, 0, STEPS);
    printf("  constant_high: max e %.4f rad; constant_low: min e %.4f rad\n", hi_max, lo_min);
    assert_true(lo_min > 0.15); /* sum |LOAD| / 25 = 0.156 rad */
    for (int n = 0; n < STEPS; ++n) assert_float_equal(TR.k2[n], 25.0, 0.0);
}

/* The sizing rule of docs/impedance.md: recovering from k_low to k_high under a static unmodelled
 * torque tau_u costs the tank 1/2 sum tau_u,i^2 (1/k_low - 1/k_high) net, which a resting arm
 * cannot refill. 1.6 x the payload needs 0.35 J > T_max - epsilon = 0.198 J: the stiffness stays
 * held below k_high (refusals keep counting) until T_max is raised. */
static void test_tank_sizing_rule(void **st)
{
    (void)st;
    double need = 0.0;
    for (int i = 0; i < N; ++i)
        need += 0.5 * (1.6 * LOAD[i]) * (1.6 * LOAD[i]) * (1 / 25.0 - 1 / 1000.0);
    assert_true(need > 0.2 - 0.002);
    run_ex(IMP_MODE_VARIABLE, true, 1.6, 0.0, &TR);
    uint64_t ref = TR.refused;
    float k_stall = TR.k2[STEPS - 1];
    assert_int_equal(first_at_high(&TR, 1800), -1);
    assert_true(TR.k2[STEPS - 1] < 100.0f && TR.k2[STEPS - 1] == TR.k2[STEPS - 500]); /* stalled */
    run_ex(IMP_MODE_VARIABLE, true, 1.6, 1.3 * need + 0.002, &TR);
    int back = first_at_high(&TR, 1800);
    printf(
        "  sizing: 1.6 x payload needs %.3f J: T_max 0.2 J stalls (K_2 held at %.1f Nm/rad, %llu "
        "refusals); T_max %.3f J recovers at t = %.3f s\n",
        need, k_stall, (unsigned long long)ref, 1.3 * need + 0.002, back * 1e-3);
    assert_true(back > 0);
}

/* The same experiment at the payload torque of the approach scenario's pose (sim/scenarios/
 * approach.ini, q0 = (0 30 0 -90 0 60 0) deg: levers about 0.56 / 0.36 / 0.02 m from A2 / A4 / A6,
 * i.e. 1.37 / 0.88 / 0.05 Nm, taken as 0.6 x LOAD) for several tank sizes: the smaller the
 * tank, the more refusals and the later the recovery (the trade-off of docs/impedance.md).
 * Printed as a table. */
static void test_tank_size_sweep(void **st)
{
    (void)st;
    static const double t_max[] = {0.06, 0.08, 0.1, 0.2, 0.4};
    uint64_t prev_ref = UINT64_MAX;
    int prev_back = 1 << 30;
    for (size_t k = 0; k < sizeof t_max / sizeof t_max[0]; ++k) {
        run_ex(IMP_MODE_VARIABLE, true, 0.6, t_max[k], &TR);
        int back = first_at_high(&TR, 1800);
        printf("  approach-pose payload, T_max %.2f J: %5llu refusals, back at 1000 Nm/rad at t = "
               "%.3f s\n",
               t_max[k], (unsigned long long)TR.refused, back * 1e-3);
        assert_true(back > 0);
        assert_true(TR.refused <= prev_ref && back <= prev_back);
        prev_ref = TR.refused;
        prev_back = back;
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fig8_variable_with_tank),
        cmocka_unit_test(test_fig8_without_tank_is_smooth),
        cmocka_unit_test(test_fig8_constant_modes),
        cmocka_unit_test(test_tank_sizing_rule),
        cmocka_unit_test(test_tank_size_sweep),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
