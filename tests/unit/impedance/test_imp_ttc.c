/* The time-to-contact schedule (imp_ttc.h) on distance signals as perception delivers them:
 * ToF updates at 50 Hz held between updates, noise 3 mm + 1 %, 1 % dropouts (the scenario
 * defaults), at the 1 kHz control rate:
 *   - a head-on approach at 1.5 m/s: the closing speed within 15 % once the window is full,
 *     K (through the map) at K_min by the time the true time to contact is tau_near_s, earlier
 *     than the distance map gets there;
 *   - receding, and a tangential pass at 0.5 m/s missing by 0.2 m: never softened, while the
 *     distance map softens the pass;
 *   - a gap shorter than hold_s keeps the last rate; a longer one makes it unknown, and the map
 *     rules then, as in the near field;
 *   - bad settings are named.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/xrng.h"
#include "host/impedance/imp_ttc.h"

#define DT_US 1000u
#define DT_S  1e-3

static xrng rng;
static const imp_kmap MAP = {
    .k_high_nm_rad = 1000.0, .k_low_nm_rad = 25.0, .d_far_m = 0.30, .d_near_m = 0.15};

/* What perception makes of a true distance: a new noisy ToF sample every 20 ms (1 % lost),
 * held in between. */
typedef struct {
    double held;
    int have;
} tof;

static double sense(tof *t, double truth, uint32_t cycle)
{
    if (cycle % 20u == 0u) {
        if (xrng_uniform(&rng) < 0.01) return t->have ? t->held : INFINITY;
        const double sigma = 0.003 + 0.01 * truth;
        t->held = truth + sigma * xrng_gauss(&rng);
        t->have = 1;
    }
    return t->have ? t->held : INFINITY;
}

/* Runs a trajectory on link 7 (the others see nothing); returns the cycle (after the first
 * window, before which the rate is unknown and the map rules) at which the map's K
 * of link 7's equivalent distance first reached K_min (or -1), and the worst closing-speed
 * error relative to |v_true| over the cycles with a full window (v_true(t) given). */
typedef double (*traj_fn)(double t_s, double *v_true);

static int run(traj_fn f, uint32_t cycles, double *worst_rel, double *k_min_seen)
{
    imp_ttc_settings s;
    imp_ttc_settings_default(&s);
    static imp_ttc_ws ws;
    imp_ttc_init(&ws);
    imp_ttc_out out;
    tof t = {0};
    int soft_at = -1;
    *worst_rel = 0.0;
    *k_min_seen = INFINITY;
    for (uint32_t c = 0; c < cycles; c++) {
        double v_true, dist[IMP_NJ];
        const double d_true = f(c * DT_S, &v_true);
        for (int l = 0; l < IMP_NJ; l++) dist[l] = INFINITY;
        dist[6] = sense(&t, d_true, c);
        imp_ttc_process(&s, &MAP, &ws, dist, &out, DT_US);
        if (c >= 2u * IMP_TTC_WIN && isfinite(out.closing_m_s[6]) && d_true > 0.1 &&
            fabs(v_true) > 0.5) {
            const double rel = fabs(out.closing_m_s[6] - v_true) / fabs(v_true);
            if (rel > *worst_rel) *worst_rel = rel;
        }
        const double k = imp_kmap_eval(&MAP, out.dist_eff_m[6]);
        if (c > IMP_TTC_WIN && k < *k_min_seen) *k_min_seen = k;
        if (c > IMP_TTC_WIN && soft_at < 0 && k <= MAP.k_low_nm_rad) soft_at = (int)c;
    }
    return soft_at;
}

static double head_on(double t_s, double *v)
{
    *v = 1.5; /* closing speed */
    return 1.0 - 1.5 * t_s;
}

static void test_head_on_softens_before_contact(void **state)
{
    (void)state;
    double worst, kmin;
    const int soft = run(head_on, 640, &worst, &kmin); /* contact at 0.667 s */
    const double tau_at_soft = (1.0 - 1.5 * soft * DT_S) / 1.5;
    /* the distance map reaches K_min at d_near = 0.15 m, 0.1 s before contact */
    printf("  head-on 1.5 m/s: closing speed within %.1f %%, K_min %.0f ms before contact "
           "(the distance map: 100 ms)\n",
           100.0 * worst, 1e3 * tau_at_soft);
    assert_true(worst < 0.15);
    assert_true(soft > 0);
    assert_true(tau_at_soft >= 0.15 - 0.05); /* tau_near, less the window's lag */
    assert_true(tau_at_soft > 0.1);          /* earlier than the map */
}

static double receding(double t_s, double *v)
{
    *v = -1.0;
    return 0.08 + 1.0 * t_s;
}

static double passing(double t_s, double *v)
{
    const double b = 0.2, speed = 0.5, x = speed * (t_s - 1.0); /* closest at t = 1 s */
    const double d = sqrt(b * b + x * x);
    *v = -speed * x / d; /* closing speed: -dd/dt */
    return d;
}

static void test_receding_and_passing_do_not_soften(void **state)
{
    (void)state;
    double worst, kmin;
    assert_int_equal(run(receding, 300, &worst, &kmin), -1);
    assert_true(kmin >= MAP.k_high_nm_rad * 0.999 || kmin == INFINITY);
    const double kmin_receding = kmin;
    assert_int_equal(run(passing, 2000, &worst, &kmin), -1);
    printf("  receding: lowest K %.0f; pass at 0.5 m/s missing by 0.2 m: lowest K %.0f Nm/rad "
           "(the distance map: %.0f at 0.2 m)\n",
           kmin_receding, kmin, imp_kmap_eval(&MAP, 0.2));
    assert_true(kmin > 0.95 * MAP.k_high_nm_rad);
    assert_true(imp_kmap_eval(&MAP, 0.2) < 0.5 * MAP.k_high_nm_rad); /* the map would soften */
}

static void test_unknown_rate_and_near_field_use_the_map(void **state)
{
    (void)state;
    imp_ttc_settings s;
    imp_ttc_settings_default(&s);
    static imp_ttc_ws ws;
    imp_ttc_init(&ws);
    imp_ttc_out out;
    double dist[IMP_NJ];
    for (int l = 0; l < IMP_NJ; l++) dist[l] = INFINITY;
    /* a first sample: no rate yet, the map's input is the distance itself */
    dist[2] = 0.2;
    imp_ttc_process(&s, &MAP, &ws, dist, &out, DT_US);
    assert_true(isnan(out.closing_m_s[2]) && out.dist_eff_m[2] == 0.2);
    /* a still obstacle at 0.2 m for a full window: known, not closing -> K_max */
    for (uint32_t c = 0; c < IMP_TTC_WIN; c++) imp_ttc_process(&s, &MAP, &ws, dist, &out, DT_US);
    assert_true(fabs(out.closing_m_s[2]) < 1e-9 && out.dist_eff_m[2] == MAP.d_far_m);
    /* a gap shorter than hold_s: back in view, the last rate still stands (not the map) */
    dist[2] = INFINITY;
    for (uint32_t c = 0; c < 150u; c++) imp_ttc_process(&s, &MAP, &ws, dist, &out, DT_US);
    assert_true(isnan(out.closing_m_s[2]) && isinf(out.dist_eff_m[2])); /* nothing sensed */
    dist[2] = 0.2;
    imp_ttc_process(&s, &MAP, &ws, dist, &out, DT_US);
    assert_true(out.closing_m_s[2] == 0.0 && out.dist_eff_m[2] == MAP.d_far_m);
    /* a gap longer than hold_s: the rate is unknown when it reappears, the map rules */
    dist[2] = INFINITY;
    for (uint32_t c = 0; c < 400u; c++) imp_ttc_process(&s, &MAP, &ws, dist, &out, DT_US);
    dist[2] = 0.2;
    imp_ttc_process(&s, &MAP, &ws, dist, &out, DT_US);
    assert_true(isnan(out.closing_m_s[2]) && out.dist_eff_m[2] == 0.2);
    /* the near field: a capacitive virtual point at 0.02 m, still: the map (K_min), not K_max */
    dist[2] = 0.02;
    for (uint32_t c = 0; c < IMP_TTC_WIN; c++) imp_ttc_process(&s, &MAP, &ws, dist, &out, DT_US);
    assert_true(out.dist_eff_m[2] == 0.02);
    assert_true(imp_kmap_eval(&MAP, out.dist_eff_m[2]) == MAP.k_low_nm_rad);
}

static void test_settings_are_named(void **state)
{
    (void)state;
    imp_ttc_settings s;
    char why[96];
    imp_ttc_settings_default(&s);
    assert_int_equal(imp_ttc_settings_check(&s, why, sizeof why), 0);
    s.tau_far_s = 0.1;
    assert_int_equal(imp_ttc_settings_check(&s, why, sizeof why), -1);
    assert_string_equal(why, "ttc tau_far_s must be finite and > tau_near_s");
    imp_ttc_settings_default(&s);
    s.min_valid = 1000;
    assert_int_equal(imp_ttc_settings_check(&s, why, sizeof why), -1);
    assert_string_equal(why, "ttc min_valid must lie in [2, IMP_TTC_WIN]");
}

int main(void)
{
    xrng_seed(&rng, 152, 0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_head_on_softens_before_contact),
        cmocka_unit_test(test_receding_and_passing_do_not_soften),
        cmocka_unit_test(test_unknown_rate_and_near_field_use_the_map),
        cmocka_unit_test(test_settings_are_named),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
