/* Impedance law (5) with gravity compensation, modes, slew limits, tank gating, bad input,
 * settings checks. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "host/impedance/imp.h"
#include "imp_testsim.h"

#define N     IMP_NJ
#define DT_US 1000u

static imp_in rest_input(void)
{
    imp_in in;
    memset(&in, 0, sizeof in);
    const double mii[N] = {2.8, 2.4, 1.0, 0.9, 0.2, 0.1, 0.02};
    for (int i = 0; i < N; ++i) {
        in.m_kgm2[i * N + i] = mii[i];
        in.dist_link_m[i] = INFINITY;
    }
    return in;
}

static void init_or_fail(imp_ws *ws, const imp_settings *s)
{
    char err[128];
    assert_int_equal(imp_init(ws, s, err, sizeof err), IMP_OK);
}

static void test_defaults_documented(void **st)
{
    (void)st;
    imp_settings s;
    imp_settings_default(&s);
    assert_int_equal(s.mode, IMP_MODE_VARIABLE);
    assert_float_equal(s.kmap.k_high_nm_rad, 1000.0, 0.0);
    assert_float_equal(s.kmap.k_low_nm_rad, 25.0, 0.0);
    assert_float_equal(s.kmap.d_far_m, 0.30, 0.0);
    assert_float_equal(s.kmap.d_near_m, 0.15, 0.0);
    assert_true(s.k_fall_nm_rad_s > 50 * s.k_rise_nm_rad_s); /* Fig. 5: fall fast, rise slowly */
    assert_true(s.tank.t_min_j < s.tank.t_init_j && s.tank.t_init_j <= s.tank.t_max_j);
    for (int i = 0; i < N; ++i) /* the drives' rotor inertia of sim/models/iiwa7.xml */
        assert_float_equal(s.armature_kgm2[i], i < 4 ? 0.1 : 0.05, 0.0);
    assert_int_equal(imp_settings_check(&s, NULL, 0), IMP_OK);
}

static void expect_bad(imp_settings s, const char *field)
{
    char err[160];
    imp_ws ws;
    assert_int_equal(imp_settings_check(&s, err, sizeof err), IMP_E_SETTINGS);
    assert_non_null(strstr(err, field));
    assert_int_equal(imp_init(&ws, &s, err, sizeof err), IMP_E_SETTINGS);
    assert_non_null(strstr(err, field));
}

static void test_settings_errors_name_the_field(void **st)
{
    (void)st;
    imp_settings d, s;
    imp_settings_default(&d);
    s = d;
    s.kmap.k_low_nm_rad = 0.0;
    expect_bad(s, "k_low_nm_rad");
    s = d;
    s.kmap.k_high_nm_rad = 10.0;
    expect_bad(s, "k_high_nm_rad");
    s = d;
    s.kmap.d_far_m = 0.1;
    expect_bad(s, "d_far_m");
    s = d;
    s.kmap.d_near_m = NAN;
    expect_bad(s, "d_near_m");
    s = d;
    s.k_rise_nm_rad_s = 0.0;
    expect_bad(s, "k_rise_nm_rad_s");
    s = d;
    s.k_fall_nm_rad_s = -1.0;
    expect_bad(s, "k_fall_nm_rad_s");
    s = d;
    s.zeta = -0.1;
    expect_bad(s, "zeta");
    s = d;
    s.tank.t_min_j = 0.0;
    expect_bad(s, "t_min_j");
    s = d;
    s.tank.t_max_j = s.tank.t_min_j;
    expect_bad(s, "t_max_j");
    s = d;
    s.tank.t_init_j = 1.0;
    expect_bad(s, "t_init_j");
    s = d;
    s.mode = (imp_mode)7;
    expect_bad(s, "mode");
    s = d;
    s.damping = (imp_damp_method)9;
    expect_bad(s, "damping");
    s = d;
    s.armature_kgm2[6] = -0.01;
    expect_bad(s, "armature_kgm2");
}

/* tau = g + K (q_des - q) + D (qd_des - qd), checked against an independent evaluation with the
 * DIAG damping D_ii = 2 zeta sqrt(K_i M_ii). */
static void test_law_constant_high(void **st)
{
    (void)st;
    imp_settings s;
    imp_settings_default(&s);
    s.mode = IMP_MODE_CONSTANT_HIGH;
    s.damping = IMP_DAMP_DIAG;
    imp_ws ws;
    init_or_fail(&ws, &s);
    imp_in in = rest_input();
    xrng r;
    xrng_seed(&r, 3, 0);
    for (int i = 0; i < N; ++i) {
        in.q_rad[i] = xrng_range(&r, -1, 1);
        in.q_des_rad[i] = in.q_rad[i] + xrng_range(&r, -0.01, 0.01);
        in.qd_rad_s[i] = xrng_range(&r, -1, 1);
        in.qd_des_rad_s[i] = xrng_range(&r, -1, 1);
        in.g_nm[i] = xrng_range(&r, -30, 30);
        in.dist_link_m[i] = 0.05; /* ignored in constant modes */
    }
    imp_out out;
    assert_int_equal(imp_process(&ws, &in, &out, DT_US), IMP_OK);
    for (int i = 0; i < N; ++i) {
        double d = 2 * 0.7 * sqrt(1000.0 * (in.m_kgm2[i * N + i] + s.armature_kgm2[i]));
        double tau = in.g_nm[i] + 1000.0 * (in.q_des_rad[i] - in.q_rad[i]) +
                     d * (in.qd_des_rad_s[i] - in.qd_rad_s[i]);
        assert_float_equal(out.tau_nm[i], tau, 1e-9);
        assert_float_equal(out.k_nm_rad[i], 1000.0, 0.0);
    }
}

/* At rest on target only gravity is commanded: the controller's own g(q), nothing else. */
static void test_at_rest_only_gravity(void **st)
{
    (void)st;
    imp_settings s;
    imp_settings_default(&s);
    imp_ws ws;
    init_or_fail(&ws, &s);
    imp_in in = rest_input();
    const double g[N] = {0, -40.5, 1.2, 18.0, -0.3, 2.2, 0.01};
    memcpy(in.g_nm, g, sizeof g);
    imp_out out;
    imp_process(&ws, &in, &out, DT_US);
    for (int i = 0; i < N; ++i) assert_float_equal(out.tau_nm[i], g[i], 0.0);
}

static void test_constant_low_and_variable_modes(void **st)
{
    (void)st;
    imp_settings s;
    imp_settings_default(&s);
    s.mode = IMP_MODE_CONSTANT_LOW;
    imp_ws ws;
    init_or_fail(&ws, &s);
    imp_in in = rest_input();
    imp_out out;
    imp_process(&ws, &in, &out, DT_US); /* nothing near, still soft */
    for (int i = 0; i < N; ++i) assert_float_equal(out.k_nm_rad[i], 25.0, 0.0);

    s.mode = IMP_MODE_VARIABLE;
    init_or_fail(&ws, &s);
    in.dist_link_m[2] = 0.10; /* obstacle at link 3 */
    for (int c = 0; c < 20; ++c) imp_process(&ws, &in, &out, DT_US);
    for (int i = 0; i < N; ++i) {
        assert_float_equal(out.k_target_nm_rad[i], i <= 2 ? 25.0 : 1000.0, 1e-9);
        assert_float_equal(out.k_nm_rad[i], i <= 2 ? 25.0 : 1000.0, 1e-9);
    }
    in.dist_link_m[2] = INFINITY;
    in.dist_link_m[6] = 0.225; /* obstacle at the TCP cuff, half-way: every joint at 512.5 */
    for (int c = 0; c < 1000; ++c) imp_process(&ws, &in, &out, DT_US);
    for (int i = 0; i < N; ++i) assert_float_equal(out.k_nm_rad[i], 512.5, 1e-9);
}

static void test_slew_rates(void **st)
{
    (void)st;
    imp_settings s;
    imp_settings_default(&s);
    s.k_fall_nm_rad_s = 100000.0; /* 100 Nm/rad per 1 ms cycle */
    s.k_rise_nm_rad_s = 2000.0;   /* 2 Nm/rad per cycle */
    imp_ws ws;
    init_or_fail(&ws, &s);
    imp_in in = rest_input();
    imp_out out;
    for (int i = 0; i < N; ++i) in.dist_link_m[i] = 0.0;
    for (int c = 1; c <= 12; ++c) {
        imp_process(&ws, &in, &out, DT_US);
        double want = fmax(1000.0 - 100.0 * c, 25.0);
        assert_float_equal(out.k_nm_rad[0], want, 1e-9);
    }
    for (int i = 0; i < N; ++i) in.dist_link_m[i] = INFINITY;
    for (int c = 1; c <= 100; ++c) { /* q~ = 0: increases cost nothing, only the slew limits */
        imp_process(&ws, &in, &out, DT_US);
        assert_float_equal(out.k_nm_rad[0], 25.0 + 2.0 * c, 1e-9);
        assert_int_equal(out.refused_mask, 0);
    }
    /* the same rates per second hold for another cycle time */
    imp_process(&ws, &in, &out, 250u);
    assert_float_equal(out.k_nm_rad[0], 225.0 + 0.5, 1e-9);
}

static void test_increase_refused_without_energy(void **st)
{
    (void)st;
    imp_settings s;
    imp_settings_default(&s);
    s.mode = IMP_MODE_CONSTANT_LOW;
    s.tank = (imp_tank_settings){
        .t_max_j = 0.05, .t_min_j = 0.002, .t_init_j = 0.01, .refund = true};
    imp_ws ws;
    init_or_fail(&ws, &s);
    imp_in in = rest_input();
    in.q_des_rad[1] = 0.2; /* joint 2 deflected 0.2 rad, at rest: no dissipation fills the tank */
    imp_out out;
    imp_set_mode(&ws, IMP_MODE_CONSTANT_HIGH);
    /* each 1 Nm/rad step costs 1/2 * 0.04 * 1 = 0.02 J > 0.01 - 0.002: refused every cycle */
    for (int c = 0; c < 50; ++c) {
        imp_process(&ws, &in, &out, DT_US);
        assert_float_equal(out.k_nm_rad[1], 25.0, 0.0);
        assert_int_equal(out.refused_mask, 1u << 1);
        assert_float_equal(out.tank_j, 0.01, 0.0);
        for (int i = 0; i < N; ++i)
            if (i != 1)
                assert_float_equal(out.k_nm_rad[i], fmin(1000.0, 25.0 + 1.0 * (c + 1)), 1e-9);
    }
    assert_int_equal(ws.n_refused[1], 50);
    assert_int_equal(ws.tank.n_refused, 50);

    /* without the tank the same change goes through */
    s.tank_on = false;
    init_or_fail(&ws, &s);
    imp_set_mode(&ws, IMP_MODE_CONSTANT_HIGH);
    imp_process(&ws, &in, &out, DT_US);
    assert_float_equal(out.k_nm_rad[1], 26.0, 1e-12);
    assert_float_equal(out.dk_work_j, 0.02, 1e-12);
}

static void test_decrease_free_and_refunded(void **st)
{
    (void)st;
    imp_settings s;
    imp_settings_default(&s);
    s.tank = (imp_tank_settings){
        .t_max_j = 1.0, .t_min_j = 0.002, .t_init_j = 0.002, .refund = true};
    s.k_fall_nm_rad_s = 1e6;
    imp_ws ws;
    init_or_fail(&ws, &s);
    imp_in in = rest_input();
    in.q_des_rad[0] = 0.02;
    for (int i = 0; i < N; ++i) in.dist_link_m[i] = 0.0;
    imp_out out;
    imp_process(&ws, &in, &out, DT_US); /* 1000 -> 25 at once on an empty tank: allowed */
    assert_float_equal(out.k_nm_rad[0], 25.0, 0.0);
    assert_float_equal(out.tank_j, 0.002 + 0.5 * 0.0004 * 975.0, 1e-12); /* released energy */
    assert_float_equal(out.dk_work_j, -0.5 * 0.0004 * 975.0, 1e-12);

    s.tank.refund = false;
    init_or_fail(&ws, &s);
    imp_process(&ws, &in, &out, DT_US);
    assert_float_equal(out.k_nm_rad[0], 25.0, 0.0);
    assert_float_equal(out.tank_j, 0.002, 0.0);
    assert_float_equal(out.heat_j, 0.5 * 0.0004 * 975.0, 1e-12);
}

static void test_bad_input_holds_last_command(void **st)
{
    (void)st;
    imp_settings s;
    imp_settings_default(&s);
    imp_ws ws;
    init_or_fail(&ws, &s);
    imp_in in = rest_input();
    in.g_nm[3] = 5.0;
    in.q_des_rad[3] = 0.001;
    imp_out out;
    imp_process(&ws, &in, &out, DT_US);
    double tau3 = out.tau_nm[3];
    assert_float_equal(tau3, 5.0 + 1000.0 * 0.001, 1e-12);
    imp_in badin = in;
    badin.qd_rad_s[5] = NAN;
    badin.g_nm[3] = 99.0;
    assert_int_equal(imp_process(&ws, &badin, &out, DT_US), IMP_E_INPUT);
    assert_int_equal(out.status, IMP_E_INPUT);
    assert_float_equal(out.tau_nm[3], tau3, 0.0);
    badin = in;
    badin.m_kgm2[2 * N + 2] = 0.0;
    assert_int_equal(imp_process(&ws, &badin, &out, DT_US), IMP_E_INPUT);
    badin = in;
    badin.m_kgm2[5] = INFINITY;
    assert_int_equal(imp_process(&ws, &badin, &out, DT_US), IMP_E_INPUT);
    assert_int_equal(ws.n_bad_input, 3);
    assert_int_equal(ws.n_cycles, 1);

    /* a NaN distance is soft data: counted, the joints it drives go soft, the cycle runs */
    in.dist_link_m[4] = NAN;
    for (int c = 0; c < 10; ++c) assert_int_equal(imp_process(&ws, &in, &out, DT_US), IMP_OK);
    assert_int_equal(ws.n_bad_dist, 10);
    assert_float_equal(out.k_nm_rad[4], 25.0, 0.0);
    assert_float_equal(out.k_nm_rad[5], 1000.0, 0.0);
}

static void test_mode_switch_through_slew(void **st)
{
    (void)st;
    imp_settings s;
    imp_settings_default(&s);
    imp_ws ws;
    init_or_fail(&ws, &s);
    imp_in in = rest_input();
    imp_out out;
    imp_set_mode(&ws, IMP_MODE_CONSTANT_LOW);
    imp_process(&ws, &in, &out, DT_US);
    assert_float_equal(out.k_nm_rad[0], 1000.0 - 200.0, 1e-9); /* default fall 200 per ms */
    for (int c = 0; c < 10; ++c) imp_process(&ws, &in, &out, DT_US);
    assert_float_equal(out.k_nm_rad[0], 25.0, 0.0);
    imp_set_mode(&ws, IMP_MODE_CONSTANT_HIGH);
    imp_process(&ws, &in, &out, DT_US);
    assert_float_equal(out.k_nm_rad[0], 26.0, 1e-9); /* default rise 1 per ms */
    assert_string_equal(imp_mode_name(IMP_MODE_CONSTANT_HIGH), "constant_high");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults_documented),
        cmocka_unit_test(test_settings_errors_name_the_field),
        cmocka_unit_test(test_law_constant_high),
        cmocka_unit_test(test_at_rest_only_gravity),
        cmocka_unit_test(test_constant_low_and_variable_modes),
        cmocka_unit_test(test_slew_rates),
        cmocka_unit_test(test_increase_refused_without_energy),
        cmocka_unit_test(test_decrease_free_and_refunded),
        cmocka_unit_test(test_bad_input_holds_last_command),
        cmocka_unit_test(test_mode_switch_through_slew),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
