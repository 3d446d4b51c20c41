/* host_config, the controller's sections of a scenario file: it takes [impedance],
 * [controller] and [trajectory] and says NOT_MINE for every other section; bad keys and values
 * are refused with the reason; the cross-key checks; the mapping to ctrl_settings (and the
 * impedance check behind it); the task plan from the world's q0. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "host/config/host_config.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static host_config hc;
static char why[256];

static void set_ok(const char *section, const char *key, const char *value)
{
    if (host_config_set_key(&hc, section, key, value, why, sizeof why) != 0)
        fail_msg("[%s] %s = %s: %s", section, key, value, why);
}

/* Every [controller] key, in the order of CONTROLLER_KEYS. */
static void set_controller(const char *const values[7])
{
    static const char *const CONTROLLER_KEYS[7] = {
        "collision_avoidance", "safecfg", "safecfg_gain", "k_max_nm_rad",
        "k_min_nm_rad",        "d_far_m", "d_near_m"};
    for (uint32_t i = 0; i < 7u; i++) set_ok("controller", CONTROLLER_KEYS[i], values[i]);
}

/* Refused (-1) with reason in why. */
static void set_bad(const char *section, const char *key, const char *value, const char *reason)
{
    assert_int_equal(host_config_set_key(&hc, section, key, value, why, sizeof why), -1);
    if (!strstr(why, reason))
        fail_msg("[%s] %s = %s: got '%s', want '...%s'", section, key, value, why, reason);
}

static void expect_invalid(const char *reason)
{
    assert_int_equal(host_config_validate(&hc, why, sizeof why), -1);
    if (strcmp(why, reason)) fail_msg("got '%s', want '%s'", why, reason);
}

static void test_defaults(void **state)
{
    (void)state;
    memset(&hc, 0x5a, sizeof hc);
    host_config_defaults(&hc);
    assert_int_equal(hc.impedance_mode, HOST_CONFIG_IMP_VARIABLE);
    assert_false(hc.collision_avoidance);
    assert_false(hc.safecfg);
    assert_true(hc.safecfg_gain == 0.05);
    assert_true(hc.k_max_nm_rad == 1000.0 && hc.k_min_nm_rad == 25.0); /* Fig. 4 */
    assert_true(hc.d_far_m == 0.30 && hc.d_near_m == 0.15);
    assert_int_equal(hc.qp_max_iter, 50); /* host/reactive's default */
    assert_int_equal(hc.space, HOST_CONFIG_SPACE_JOINT);
    assert_int_equal(hc.n_wp, 0);
}

/* [controller] qp_max_iter: 0..1000, reaches the reactive QP's settings. */
static void test_qp_max_iter(void **state)
{
    (void)state;
    host_config_defaults(&hc);
    set_ok("controller", "qp_max_iter", "0");
    assert_int_equal(hc.qp_max_iter, 0);
    set_bad("controller", "qp_max_iter", "1001", "0..1000");
    set_ok("controller", "qp_max_iter", "7");
    ctrl_settings cs;
    assert_int_equal(host_config_ctrl_settings(&hc, &cs, why, sizeof why), 0);
    assert_int_equal(cs.rx.qp.max_iter, 7);
}

/* [controller] pfl (off by default) and pfl_margin (0.01..1, 0.8) reach host/pfl's settings. */
static void test_pfl_keys(void **state)
{
    (void)state;
    host_config_defaults(&hc);
    ctrl_settings cs;
    assert_int_equal(host_config_ctrl_settings(&hc, &cs, why, sizeof why), 0);
    assert_false(cs.pfl.enabled);
    assert_true(cs.pfl.margin == 0.8);
    set_ok("controller", "pfl", "on");
    set_ok("controller", "pfl_margin", "0.5");
    set_bad("controller", "pfl_margin", "1.5", "outside [0.01, 1]");
    set_bad("controller", "pfl", "maybe", "not a boolean");
    assert_int_equal(host_config_ctrl_settings(&hc, &cs, why, sizeof why), 0);
    assert_true(cs.pfl.enabled && cs.pfl.margin == 0.5);
    assert_true(cs.pfl.d_m == 0.6);
    set_ok("controller", "pfl_distance_m", "0.8");
    set_bad("controller", "pfl_distance_m", "1.5", "outside [0, 1]");
    assert_int_equal(host_config_ctrl_settings(&hc, &cs, why, sizeof why), 0);
    assert_true(cs.pfl.d_m == 0.8);
    /* the hand by default; a region of proto/body_regions.json by name, none refused */
    assert_true(cs.pfl.region.f_transient_n == 280.0 && cs.pfl.region.m_h_kg == 0.6 &&
                cs.pfl.region.k_n_m == 75e3);
    set_ok("controller", "body_region", "lower_arm");
    assert_int_equal(host_config_ctrl_settings(&hc, &cs, why, sizeof why), 0);
    assert_true(cs.pfl.region.f_transient_n == 320.0 && cs.pfl.region.m_h_kg == 2.0 &&
                cs.pfl.region.k_n_m == 40e3);
    set_bad("controller", "body_region", "foot", "foot");
    set_ok("controller", "body_region", "none");
    set_ok("trajectory", "space", "joint");
    assert_int_equal(host_config_validate(&hc, why, sizeof why), -1);
    assert_non_null(strstr(why, "body_region"));
}

static void test_other_sections_are_not_mine(void **state)
{
    (void)state;
    host_config_defaults(&hc);
    const host_config before = hc;
    static const char *const world[] = {"scenario",  "robot",         "sensors",
                                        "obstacle0", "sensor_fault3", "robto",
                                        "",          "Controller",    "trajectory0"};
    for (size_t i = 0; i < sizeof world / sizeof world[0]; i++) {
        snprintf(why, sizeof why, "untouched");
        assert_int_equal(host_config_set_key(&hc, world[i], "mode", "variable", why, sizeof why),
                         HOST_CONFIG_NOT_MINE);
        assert_string_equal(why, "untouched");
    }
    assert_memory_equal(&hc, &before, sizeof hc);
    assert_int_equal(HOST_CONFIG_NOT_MINE, 1);
    assert_string_equal(HOST_CONFIG_SECTIONS, "impedance, controller, trajectory");
}

static void test_keys_reach_their_fields(void **state)
{
    (void)state;
    host_config_defaults(&hc);
    set_ok("impedance", "mode", "constant_high");
    assert_int_equal(hc.impedance_mode, HOST_CONFIG_IMP_CONSTANT_HIGH);
    set_ok("impedance", "mode", "constant_low");
    assert_int_equal(hc.impedance_mode, HOST_CONFIG_IMP_CONSTANT_LOW);
    set_controller((const char *const[]){"on", "1", "0.2", "800", "40", "0.4", "0.1"});
    assert_true(hc.collision_avoidance && hc.safecfg);
    assert_true(hc.safecfg_gain == 0.2 && hc.k_max_nm_rad == 800.0 && hc.k_min_nm_rad == 40.0);
    assert_true(hc.d_far_m == 0.4 && hc.d_near_m == 0.1);

    set_ok("trajectory", "space", "cartesian");
    assert_int_equal(hc.space, HOST_CONFIG_SPACE_CART);
    set_ok("trajectory", "wp1", "2, 0.5 0 0.3");
    assert_int_equal(hc.n_wp, 2); /* wp0 still missing: validate says so */
    assert_int_equal(hc.wp[1].nv, 3);
    assert_true(hc.wp[1].t_s == 2.0 && hc.wp[1].v[0] == 0.5 && hc.wp[1].v[2] == 0.3);
    set_ok("trajectory", "wp0", "1 0.4 0 0.3");
    set_ok("trajectory", "wp15", "9 0 0 0 10 20 30 40");
    assert_int_equal(hc.n_wp, 16);
    assert_int_equal(hc.wp[15].nv, 7);
    assert_true(hc.wp[15].v[6] == 40.0);
    set_ok("trajectory", "wp15", "9 1 2 3"); /* given again: replaced, not merged */
    assert_int_equal(hc.wp[15].nv, 3);
    assert_true(hc.wp[15].v[3] == 0.0);
}

static void test_bad_keys_and_values(void **state)
{
    (void)state;
    host_config_defaults(&hc);
    static const struct {
        const char *section, *key, *value, *reason;
    } cases[] = {
        {"impedance", "mode", "wobbly",
         "'wobbly' is not one of the admitted names (variable, constant_high, constant_low)"},
        {"impedance", "stiffness", "3", "unknown key 'stiffness' in [impedance]"},
        {"impedance", "stability", "lyapunov",
         "'lyapunov' is not one of the admitted names (tank, kronander)"},
        {"controller", "safecfg", "maybe", "'maybe' is not a boolean (true/false, on/off, 1/0)"},
        {"controller", "d_far_m", "3", "value 3 outside [0, 2]"},
        {"controller", "k_max_nm_rad", "1e6", "outside [0, 100000]"},
        {"controller", "safecfg_gain", "0.1 0.2", "more than 1 values"},
        {"controller", "safecfg_gain", "0.1x", "junk after number: 'x'"},
        {"controller", "space", "joint", "unknown key 'space' in [controller]"},
        {"controller", "safecfg_objective", "inertia",
         "'inertia' is not one of the admitted names (manipulability, effective_mass)"},
        {"controller", "safecfg_mass_gain", "-1", "value -1 outside [0, 10]"},
        {"controller", "safecfg_qdd_max_rad_s2", "1e3", "outside [0, 100]"},
        {"trajectory", "space", "polar",
         "'polar' is not one of the admitted names (joint, cartesian)"},
        {"trajectory", "wp0", "1 2",
         "wp0: expected 't_s x y z' (4 values) or 't_s q1..q7' (8), got 2"},
        {"trajectory", "wp3", "1 2 3 4 5",
         "wp3: expected 't_s x y z' (4 values) or 't_s q1..q7' (8), got 5"},
        {"trajectory", "wp0", "1 2 3 nan", "'nan' is not a finite number"},
        {"trajectory", "wp16", "1 2 3 4", "unknown key 'wp16' in [trajectory]"},
        {"trajectory", "wpx", "1 2 3 4", "unknown key 'wpx' in [trajectory]"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        set_bad(cases[i].section, cases[i].key, cases[i].value, cases[i].reason);
    assert_int_equal(hc.n_wp, 0); /* nothing refused was kept */
    assert_int_equal(hc.impedance_mode, HOST_CONFIG_IMP_VARIABLE);
}

static void test_validate(void **state)
{
    (void)state;
    host_config_defaults(&hc);
    expect_invalid("[trajectory] has no waypoints (wp0 = t_s ...)");
    set_ok("trajectory", "wp0", "1 0 0 0 0 0 0 0");
    assert_int_equal(host_config_validate(&hc, why, sizeof why), 0);
    set_ok("trajectory", "wp2", "3 0 0 0 0 0 0 0");
    expect_invalid("[trajectory] wp1 is missing (waypoints must be wp0..wpN)");
    set_ok("trajectory", "wp1", "1 0 0 0 0 0 0 0");
    expect_invalid("[trajectory] wp1: time 1 s not after wp0's");
    set_ok("trajectory", "wp1", "2 0.5 0 0.3");
    expect_invalid("[trajectory] wp1 has 3 values after t_s, space 'joint' needs 7");
    set_ok("trajectory", "space", "cartesian");
    expect_invalid("[trajectory] wp0 has 7 values after t_s, space 'cartesian' needs 3");
    set_ok("trajectory", "space", "joint");
    set_ok("trajectory", "wp1", "2 0 0 0 0 0 0 0");
    assert_int_equal(host_config_validate(&hc, why, sizeof why), 0);

    const char *const k_d =
        "[controller] needs k_min_nm_rad <= k_max_nm_rad and d_near_m < d_far_m";
    set_ok("controller", "k_min_nm_rad", "1001");
    expect_invalid(k_d);
    set_ok("controller", "k_min_nm_rad", "1000"); /* equal: a constant map, admitted */
    assert_int_equal(host_config_validate(&hc, why, sizeof why), 0);
    set_ok("controller", "d_near_m", "0.3");
    expect_invalid(k_d);
}

/* The controller's choices as ctrl_settings carries them. */
typedef struct {
    imp_mode mode;
    bool collision_avoidance;
    uint32_t safecfg;
    double gain, k_high, k_low, d_far, d_near;
} mapped;

static void expect_mapped(const ctrl_settings *cs, mapped m)
{
    assert_int_equal(cs->imp.mode, m.mode);
    assert_int_equal(cs->rx.collision_avoidance, m.collision_avoidance);
    assert_int_equal(cs->sc.enabled, m.safecfg);
    assert_true(cs->sc.w2_gain == m.gain);
    assert_true(cs->imp.kmap.k_high_nm_rad == m.k_high && cs->imp.kmap.k_low_nm_rad == m.k_low);
    assert_true(cs->imp.kmap.d_far_m == m.d_far && cs->imp.kmap.d_near_m == m.d_near);
}

static void test_ctrl_settings_mapping(void **state)
{
    (void)state;
    ctrl_settings dflt, cs;
    ctrl_settings_default(&dflt);
    host_config_defaults(&hc);
    memset(&cs, 0x5a, sizeof cs);
    assert_int_equal(host_config_ctrl_settings(&hc, &cs, why, sizeof why), 0);
    /* the defaults are the controller's own defaults with the file's defaults on top */
    expect_mapped(&cs, (mapped){IMP_MODE_VARIABLE, false, 0u, 0.05, 1000.0, 25.0, 0.30, 0.15});
    assert_memory_equal(&cs.perc, &dflt.perc, sizeof cs.perc);
    assert_memory_equal(&cs.traj, &dflt.traj, sizeof cs.traj);
    assert_true(cs.imp.k_rise_nm_rad_s == dflt.imp.k_rise_nm_rad_s && cs.imp.zeta == dflt.imp.zeta);
    assert_true(cs.imp.tank.t_max_j == dflt.imp.tank.t_max_j);
    assert_true(cs.rx.d_influence_m == dflt.rx.d_influence_m);
    assert_true(cs.forced_dist_m == dflt.forced_dist_m);

    set_ok("impedance", "mode", "constant_high");
    set_controller((const char *const[]){"on", "on", "0.5", "700", "30", "0.5", "0.05"});
    assert_int_equal(host_config_ctrl_settings(&hc, &cs, why, sizeof why), 0);
    expect_mapped(&cs, (mapped){IMP_MODE_CONSTANT_HIGH, true, 1u, 0.5, 700.0, 30.0, 0.5, 0.05});
    set_ok("impedance", "mode", "constant_low");
    assert_int_equal(host_config_ctrl_settings(&hc, &cs, why, sizeof why), 0);
    assert_int_equal(cs.imp.mode, IMP_MODE_CONSTANT_LOW);
    set_ok("impedance", "mode", "variable");
    assert_int_equal(host_config_ctrl_settings(&hc, &cs, why, sizeof why), 0);
    assert_int_equal(cs.imp.mode, IMP_MODE_VARIABLE);

    /* the stability guard reaches host/impedance */
    assert_int_equal(cs.imp.stability, IMP_STAB_TANK);
    set_ok("impedance", "stability", "kronander");
    assert_int_equal(host_config_ctrl_settings(&hc, &cs, why, sizeof why), 0);
    assert_int_equal(cs.imp.stability, IMP_STAB_KRONANDER);
    set_ok("impedance", "stability", "tank");

    /* the safe-configuration objective and its gains reach host/safecfg */
    assert_true(cs.sc.objective == SC_OBJ_MANIPULABILITY && cs.sc.mu_gain == 0.1 &&
                cs.sc.qdd_max_rad_s2 == 0.5 && cs.sc.w1_min == dflt.sc.w1_min);
    set_ok("controller", "safecfg_objective", "effective_mass");
    set_ok("controller", "safecfg_mass_gain", "0.3");
    set_ok("controller", "safecfg_qdd_max_rad_s2", "2");
    assert_int_equal(host_config_ctrl_settings(&hc, &cs, why, sizeof why), 0);
    assert_true(cs.sc.objective == SC_OBJ_EFFECTIVE_MASS && cs.sc.mu_gain == 0.3 &&
                cs.sc.qdd_max_rad_s2 == 2.0);

    /* what the file admits but the impedance controller does not: k_min = 0 */
    set_ok("controller", "k_min_nm_rad", "0");
    assert_int_equal(host_config_ctrl_settings(&hc, &cs, why, sizeof why), -1);
    assert_string_equal(
        why, "controller settings: impedance settings: kmap.k_low_nm_rad must be finite and > 0");
}

static void test_plan(void **state)
{
    (void)state;
    static const double q0_deg[KIN_NJ] = {0, 30, 0, -90, 0, 60, 0};
    double q0[KIN_NJ];
    for (uint32_t j = 0; j < KIN_NJ; j++) q0[j] = q0_deg[j] * (M_PI / 180.0);
    static traj_plan plan;

    /* joint space: the file's degrees become radians, the start is q0 at t = 0 */
    host_config_defaults(&hc);
    set_ok("trajectory", "wp0", "1 10 20 30 -40 50 60 70");
    set_ok("trajectory", "wp1", "2.5 0 0 0 0 0 0 0");
    host_config_plan(&hc, &kin_iiwa7, q0, &plan);
    assert_int_equal(plan.space, TRAJ_JOINT);
    assert_int_equal(plan.n, 3);
    assert_true(plan.t_s[0] == 0.0 && plan.t_s[1] == 1.0 && plan.t_s[2] == 2.5);
    assert_memory_equal(plan.q_rad[0], q0, sizeof q0);
    for (uint32_t j = 0; j < KIN_NJ; j++) {
        assert_true(fabs(plan.q_rad[1][j] - (j == 3 ? -40.0 : 10.0 * (j + 1)) * (M_PI / 180.0)) <
                    1e-15);
        assert_true(plan.q_rad[2][j] == 0.0);
    }

    /* Cartesian: the start is the flange at q0, the waypoints are positions in m */
    host_config_defaults(&hc);
    set_ok("trajectory", "space", "cartesian");
    set_ok("trajectory", "wp0", "1 0.446 0 0.360");
    set_ok("trajectory", "wp1", "4 0.746 0.1 0.360");
    assert_int_equal(host_config_validate(&hc, why, sizeof why), 0);
    host_config_plan(&hc, &kin_iiwa7, q0, &plan);
    assert_int_equal(plan.space, TRAJ_CART);
    assert_int_equal(plan.n, 3);
    kin_data d;
    kin_forward(&kin_iiwa7, q0, &d);
    assert_memory_equal(plan.p_m[0], d.pos_m[KIN_FLANGE], sizeof plan.p_m[0]);
    assert_true(fabs(plan.p_m[0][0] - 0.546) < 1e-3 && fabs(plan.p_m[0][2] - 0.360) < 1e-3);
    assert_true(plan.p_m[1][0] == 0.446 && plan.p_m[1][2] == 0.360);
    assert_true(plan.p_m[2][0] == 0.746 && plan.p_m[2][1] == 0.1);
    assert_true(plan.t_s[2] == 4.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_qp_max_iter),
        cmocka_unit_test(test_pfl_keys),
        cmocka_unit_test(test_other_sections_are_not_mine),
        cmocka_unit_test(test_keys_reach_their_fields),
        cmocka_unit_test(test_bad_keys_and_values),
        cmocka_unit_test(test_validate),
        cmocka_unit_test(test_ctrl_settings_mapping),
        cmocka_unit_test(test_plan),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
