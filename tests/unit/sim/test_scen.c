/* Scenario files: the shipped ones load and say what they should; bad files and keys stop with
 * file, line and reason; --set overrides every kind of key; [sensor_faultN] sections. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "tests/unit/sim/sim_assert.h"

#include "sim/scenario/scen.h"

static scen_scenario sc;
static char err[512];

static void test_shipped_scenarios_load(void **state)
{
    (void)state;
    static const char *const files[] = {"approach", "approach_safecfg", "impact", "free_motion",
                                        "moving_obstacle"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char path[128];
        snprintf(path, sizeof path, "sim/scenarios/%s.ini", files[i]);
        if (scen_load(&sc, path, err, sizeof err))
            fail_msg("%s", err);
        assert_string_equal(sc.name, files[i]);
        assert_true(sc.n_wp >= 1);
    }
}

static void test_approach_is_the_paper_setup(void **state)
{
    (void)state;
    assert_int_equal(scen_load(&sc, "sim/scenarios/approach.ini", err, sizeof err), 0);
    assert_false(sc.collision_avoidance);
    assert_false(sc.safecfg);
    assert_int_equal(sc.space, SCEN_SPACE_CART);
    assert_int_equal(sc.obst[0].shape, SCEN_SHAPE_BOX);
    /* the target (wp1) is 0.1 m from the obstacle's near face */
    const double face_x = sc.obst[0].pos_m[0] - sc.obst[0].size_m[0];
    assert_near(face_x - sc.wp[1].v[0], 0.1, 1e-9);
    assert_near(sc.q0_rad[3], -108.166 * 0.017453292519943295, 1e-12);
    /* the start (wp0, the flange at q0) is 0.4 m from that face: out of the 0.3 m influence zone */
    assert_near(face_x - sc.wp[0].v[0], 0.4, 1e-9);
    assert_near(sc.payload_mass_kg, 0.25, 0.0);

    assert_int_equal(scen_load(&sc, "sim/scenarios/approach_safecfg.ini", err, sizeof err), 0);
    assert_true(sc.safecfg);
    assert_false(sc.collision_avoidance);

    /* impact: the target lies behind the near face */
    assert_int_equal(scen_load(&sc, "sim/scenarios/impact.ini", err, sizeof err), 0);
    assert_true(sc.wp[1].v[0] > sc.obst[0].pos_m[0] - sc.obst[0].size_m[0]);

    assert_int_equal(scen_load(&sc, "sim/scenarios/free_motion.ini", err, sizeof err), 0);
    assert_int_equal(sc.n_obst, 0);

    assert_int_equal(scen_load(&sc, "sim/scenarios/moving_obstacle.ini", err, sizeof err), 0);
    assert_int_equal(sc.obst[0].shape, SCEN_SHAPE_CAPSULE);
    assert_int_equal(sc.obst[0].n_path, 4);
}

/* Write text to a temp file (its name into path) and load it. */
static int load_text(const char *text, char path[static 32])
{
    snprintf(path, 32, "/tmp/test_scen_XXXXXX");
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    const int rc = scen_load(&sc, path, err, sizeof err);
    unlink(path);
    return rc;
}

/* Load text, expect failure with "FILE:LINE: " (line 0: "FILE: ") and the reason. */
static void expect_error(const char *text, int line, const char *reason)
{
    char path[32];
    const int rc = load_text(text, path);
    assert_int_not_equal(rc, 0);
    char where[64];
    if (line > 0)
        snprintf(where, sizeof where, "%s:%d: ", path, line);
    else
        snprintf(where, sizeof where, "%s: ", path);
    if (strncmp(err, where, strlen(where)) || !strstr(err, reason))
        fail_msg("got '%s', want '%s...%s'", err, where, reason);
}

#define GOOD "[scenario]\nname = t\n[trajectory]\nspace = joint\nwp0 = 1 0 0 0 0 0 0 0\n"

static void test_bad_files_name_file_line_reason(void **state)
{
    (void)state;
    expect_error(GOOD "[robot]\nq0_deg = 0 0 0 0 0 0\n", 7, "expected 7 value(s), got 6");
    expect_error(GOOD "[robot]\npayload_mass_kg = heavy\n", 7, "not a finite number");
    expect_error(GOOD "[robot]\npayload_mass_kg = 0.25kg\n", 7, "junk after number");
    expect_error(GOOD "[robot]\npayload_mass_kg = -1\n", 7, "outside");
    expect_error(GOOD "[robot]\npayload_mass = 0.25\n", 7, "unknown key 'payload_mass' in [robot]");
    expect_error(GOOD "[robto]\nq0_deg = 0 0 0 0 0 0 0\n", 7, "unknown section [robto]");
    expect_error("[scenario]\nseed = 1\nseed = 2\n", 3, "duplicate key 'seed'");
    expect_error("[scenario]\nseed = -4\n", 2, "not an unsigned integer");
    expect_error("[controller]\nsafecfg = maybe\n", 2, "not a boolean");
    expect_error("[impedance]\nmode = wobbly\n", 2, "not one of the admitted names");
    expect_error("[scenario]\nthis line has no equals sign\n", 2, "syntax error");
    expect_error(GOOD "[obstacle0]\nshape = cone\n", 7, "not one of the admitted names");
    expect_error(GOOD "[obstacle9]\nshape = box\n", 7, "unknown section [obstacle9]");
    expect_error(GOOD "[obstacle0]\nwp0 = 1 2 3\n", 7, "expected 't_s x y z'");
    expect_error("[trajectory]\nwp0 = 1 2\n", 2, "expected 't_s x y z' (4 values) or 't_s q1..q7' (8)");
    /* cross-key checks: no line, but the section and the reason */
    expect_error("[scenario]\nname = t\n", 0, "[trajectory] has no waypoints");
    expect_error(GOOD "wp1 = 0.5 0 0 0 0 0 0 0\n", 0, "wp1: time 0.5 s not after wp0's");
    expect_error(GOOD "wp2 = 3 0 0 0 0 0 0 0\n", 0, "wp1 is missing");
    expect_error("[trajectory]\nspace = cartesian\nwp0 = 1 0 0 0 0 0 0 0\n", 0,
                 "wp0 has 7 values after t_s, space 'cartesian' needs 3");
    expect_error(GOOD "[obstacle0]\nshape = box\nsize_m = 0.1 0.2\n", 0, "a box takes 3 value(s), got 2");
    expect_error(GOOD "[obstacle0]\nshape = sphere\nsize_m = 0.1\nwp1 = 1 0 0 0\n", 0,
                 "[obstacle0] wp0: missing");
    expect_error(GOOD "[obstacle1]\nsize_m = 0.1\n", 0, "[obstacle1] has keys but no shape");

    assert_int_not_equal(scen_load(&sc, "/nonexistent/x.ini", err, sizeof err), 0);
    assert_non_null(strstr(err, "/nonexistent/x.ini: cannot open"));
}

static void set_ok(const char *assignment)
{
    if (scen_set(&sc, assignment, err, sizeof err))
        fail_msg("%s", err);
}

/* scen_set (validate false) or, after it, scen_validate (true) fails with reason in err. */
static void expect_set_error(const char *assignment, bool validate, const char *reason)
{
    if (validate) {
        set_ok(assignment);
        assert_int_not_equal(scen_validate(&sc, err, sizeof err), 0);
    } else {
        assert_int_not_equal(scen_set(&sc, assignment, err, sizeof err), 0);
    }
    if (!strstr(err, reason))
        fail_msg("got '%s', want '...%s'", err, reason);
}

static void test_set_overrides(void **state)
{
    (void)state;
    assert_int_equal(scen_load(&sc, "sim/scenarios/approach.ini", err, sizeof err), 0);
    assert_int_equal(scen_set(&sc, "controller.safecfg=on", err, sizeof err), 0);
    assert_true(sc.safecfg);
    assert_int_equal(sc.qp_max_iter, 50);   /* host/reactive's default */
    assert_int_equal(scen_set(&sc, "controller.qp_max_iter=0", err, sizeof err), 0);
    assert_int_equal(sc.qp_max_iter, 0);
    assert_int_equal(scen_set(&sc, "scenario.seed=77", err, sizeof err), 0);
    assert_int_equal(sc.seed, 77);
    assert_int_equal(scen_set(&sc, "sensors.tof_rate_hz=50", err, sizeof err), 0);
    assert_int_equal(sc.sens.tof_period_us, 20000);
    assert_int_equal(scen_set(&sc, "obstacle0.pos_m=1 0 0.3", err, sizeof err), 0);
    assert_near(sc.obst[0].pos_m[0], 1.0, 0.0);
    assert_int_equal(scen_set(&sc, "obstacle2.shape=sphere", err, sizeof err), 0);
    assert_int_equal(scen_set(&sc, "obstacle2.size_m=0.05", err, sizeof err), 0);
    assert_int_equal(sc.n_obst, 3);
    assert_int_equal(scen_set(&sc, "trajectory.wp1=4 0.7 0 0.36", err, sizeof err), 0);
    assert_near(sc.wp[1].v[0], 0.7, 0.0);
    assert_int_equal(scen_validate(&sc, err, sizeof err), 0);

    expect_set_error("robot.q0_deg=1 2", false, "--set 'robot.q0_deg=1 2': expected 7 value(s)");
    expect_set_error("nodot=1", false, "expected section.key=value");
    expect_set_error("robot.nokey=1", false, "unknown key 'nokey' in [robot]");
    expect_set_error("controller.qp_max_iter=1001", false, "qp_max_iter");
    /* an override that breaks a cross-key rule is caught by scen_validate */
    expect_set_error("trajectory.wp1=0.5 0.7 0 0.36", true, "wp1: time 0.5 s not after wp0's");
}

#define SF_TOF "[sensor_fault0]\nkind = stuck_tof\ncuff = 2\nstart_s = 2\nend_s = 3\n"
#define SF_CAP "[sensor_fault0]\nkind = stuck_cap\ncuff = 1\nstart_s = 2\nend_s = 2.4\n"

static void test_sensor_fault_sections(void **state)
{
    (void)state;
    char path[32];
    const int rc = load_text(GOOD "[sensor_fault0]\nkind = stuck_tof\ncuff = 2\nmodule = 3\nstart_s = 2\n"
                                  "end_s = 3.5\ntof_mm = 500\n"
                                  "[sensor_fault2]\nkind = stuck_cap\ncuff = 3\nmodule = all\nstart_s = 0.25\n"
                                  "end_s = 0.65\ncap_counts = 5000000\n"
                                  "[sensor_fault3]\ncuff = 1\nkind = stuck_cap\nend_s = 3600\nstart_s = 0\n",
                             path);
    if (rc)
        fail_msg("%s", err);
    assert_int_equal(sc.sens.n_faults, 4);
    const sens_fault *f = sc.sens.fault;
    assert_int_equal(f[0].kind, SENS_FAULT_STUCK_TOF);
    assert_int_equal(f[0].cuff, 2);
    assert_int_equal(f[0].module, 3);
    assert_int_equal(f[0].start_us, 2000000u);
    assert_int_equal(f[0].end_us, 3500000u);
    assert_int_equal(f[0].tof_mm, 500);
    assert_int_equal(f[0].cap_counts, 0);
    assert_int_equal(f[1].kind, SENS_FAULT_NONE);   /* a gap: unused */
    assert_int_equal(f[2].kind, SENS_FAULT_STUCK_CAP);
    assert_int_equal(f[2].cuff, 3);
    assert_int_equal(f[2].module, -1);
    assert_int_equal(f[2].start_us, 250000u);
    assert_int_equal(f[2].end_us, 650000u);
    assert_int_equal(f[2].cap_counts, 5000000u);
    assert_int_equal(f[3].module, -1);    /* default: all */
    assert_int_equal(f[3].cap_counts, 0);  /* absent: frozen */
    assert_int_equal(f[3].end_us, 3600000000u);
    /* the widest values */
    assert_int_equal(load_text(GOOD SF_TOF "tof_mm = 65535\nmodule = 11\n", path), 0);
    assert_int_equal(sc.sens.fault[0].tof_mm, 65535);
    assert_int_equal(sc.sens.fault[0].module, 11);
    assert_int_equal(load_text(GOOD SF_CAP "cap_counts = 4294967295\n", path), 0);
    assert_int_equal(sc.sens.fault[0].cap_counts, 4294967295u);
    /* none by default */
    assert_int_equal(scen_load(&sc, "sim/scenarios/free_motion.ini", err, sizeof err), 0);
    assert_int_equal(sc.sens.n_faults, 0);
}

static void test_sensor_fault_bad_input_named(void **state)
{
    (void)state;
    static const struct {
        const char *text;
        int line;             /* 0: a cross-key rule, "FILE: reason" */
        const char *reason;
    } cases[] = {
        /* on the line: the section, the key, what it takes */
        {GOOD SF_TOF "kind = stuck_gyro\n", 11, "duplicate key 'kind' in [sensor_fault0]"},
        {GOOD "[sensor_fault0]\nkind = stuck_gyro\n", 7,
         "[sensor_fault0] kind: 'stuck_gyro' is not one of the admitted names (stuck_tof, stuck_cap)"},
        {GOOD "[sensor_fault1]\ncuff = 4\n", 7, "[sensor_fault1] cuff: '4' is not an integer in 1..3"},
        {GOOD "[sensor_fault1]\ncuff = 0\n", 7, "[sensor_fault1] cuff: '0' is not an integer in 1..3"},
        {GOOD "[sensor_fault0]\nmodule = 12\n", 7,
         "[sensor_fault0] module: '12' is not 'all' or an integer in 0..11"},
        {GOOD "[sensor_fault0]\nmodule = -1\n", 7, "[sensor_fault0] module: '-1' is not 'all' or an integer"},
        {GOOD "[sensor_fault0]\nstart_s = -1\n", 7, "[sensor_fault0] start_s: value -1 outside [0, 3600]"},
        {GOOD "[sensor_fault0]\nend_s = 4000\n", 7, "[sensor_fault0] end_s: value 4000 outside [0, 3600]"},
        {GOOD "[sensor_fault0]\nend_s = soon\n", 7, "[sensor_fault0] end_s: 'soon' is not a finite number"},
        {GOOD "[sensor_fault0]\ntof_mm = 0\n", 7,
         "[sensor_fault0] tof_mm: '0' is not an integer in 1..65535"},
        {GOOD "[sensor_fault0]\ntof_mm = 65536\n", 7, "tof_mm: '65536' is not an integer in 1..65535"},
        {GOOD "[sensor_fault0]\ntof_mm = 5e2\n", 7, "tof_mm: '5e2' is not an integer in 1..65535"},
        {GOOD "[sensor_fault0]\ncap_counts = 0\n", 7,
         "[sensor_fault0] cap_counts: '0' is not an integer in 1..4294967295"},
        {GOOD "[sensor_fault0]\ncap_counts = 4294967296\n", 7,
         "cap_counts: '4294967296' is not an integer in 1..4294967295"},
        {GOOD "[sensor_fault0]\nstuck_for = 1\n", 7,
         "unknown key 'stuck_for' in [sensor_fault0] (kind, cuff, module, start_s, end_s, tof_mm, cap_counts)"},
        {GOOD "[sensor_fault4]\nkind = stuck_tof\n", 7,
         "unknown section [sensor_fault4] (sensor_fault0..sensor_fault3)"},
        {GOOD "[sensor_fault99999999999999999999]\nkind = stuck_tof\n", 7,
         "unknown section [sensor_fault99999999999999999999] (sensor_fault0..sensor_fault3)"},
        {GOOD "[sensor_faultX]\nkind = stuck_tof\n", 7, "unknown section [sensor_faultX]"},
        {GOOD "[obstacle8]\nshape = box\n", 7, "unknown section [obstacle8] (obstacle0..obstacle7)"},
        /* cross-key: the section, the key, what is allowed */
        {GOOD "[sensor_fault0]\ncuff = 2\nstart_s = 1\nend_s = 2\n", 0,
         "[sensor_fault0] missing required key 'kind' (stuck_tof or stuck_cap)"},
        {GOOD "[sensor_fault0]\nkind = stuck_tof\nstart_s = 1\nend_s = 2\n", 0,
         "[sensor_fault0] missing required key 'cuff' (1..3)"},
        {GOOD "[sensor_fault0]\nkind = stuck_tof\ncuff = 2\nend_s = 2\n", 0,
         "[sensor_fault0] missing required key 'start_s' (plant time, s, 0..3600)"},
        {GOOD "[sensor_fault0]\nkind = stuck_tof\ncuff = 2\nstart_s = 2\n", 0,
         "[sensor_fault0] missing required key 'end_s' (plant time, s, 0..3600)"},
        {GOOD "[sensor_fault2]\nmodule = 3\n", 0, "[sensor_fault2] missing required key 'kind'"},
        {GOOD SF_CAP "tof_mm = 500\n", 0,
         "[sensor_fault0] key 'tof_mm' is for kind stuck_tof only (this one is stuck_cap)"},
        {GOOD SF_TOF "cap_counts = 5000000\n", 0,
         "[sensor_fault0] key 'cap_counts' is for kind stuck_cap only (this one is stuck_tof)"},
        {GOOD "[sensor_fault0]\nkind = stuck_tof\ncuff = 3\nmodule = 8\nstart_s = 1\nend_s = 2\n", 0,
         "[sensor_fault0] module: cuff 3 has modules 0..7 (or all), got 8"},
        {GOOD "[sensor_fault0]\nkind = stuck_tof\ncuff = 2\nstart_s = 3\nend_s = 3\n", 0,
         "[sensor_fault0] end_s: 3 s must be after start_s (3 s)"},
        {GOOD "[sensor_fault0]\nkind = stuck_tof\ncuff = 2\nstart_s = 3\nend_s = 2.5\n", 0,
         "[sensor_fault0] end_s: 2.5 s must be after start_s (3 s)"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        expect_error(cases[i].text, cases[i].line, cases[i].reason);
}

static void test_sensor_fault_by_set(void **state)
{
    (void)state;
    assert_int_equal(scen_load(&sc, "sim/scenarios/free_motion.ini", err, sizeof err), 0);
    static const char *const sets[] = {"sensor_fault0.kind=stuck_tof", "sensor_fault0.cuff=2",
                                       "sensor_fault0.start_s=2", "sensor_fault0.end_s=3",
                                       "sensor_fault0.tof_mm=500", "sensor_fault1.kind=stuck_cap",
                                       "sensor_fault1.cuff=1", "sensor_fault1.module=all",
                                       "sensor_fault1.start_s=5", "sensor_fault1.end_s=5.4",
                                       "sensor_fault1.cap_counts=5000000"};
    for (size_t i = 0; i < sizeof sets / sizeof sets[0]; i++)
        set_ok(sets[i]);
    if (scen_validate(&sc, err, sizeof err))
        fail_msg("%s", err);
    assert_int_equal(sc.sens.n_faults, 2);
    assert_int_equal(sc.sens.fault[0].kind, SENS_FAULT_STUCK_TOF);
    assert_int_equal(sc.sens.fault[0].module, -1);
    assert_int_equal(sc.sens.fault[0].start_us, 2000000u);
    assert_int_equal(sc.sens.fault[0].tof_mm, 500);
    assert_int_equal(sc.sens.fault[1].kind, SENS_FAULT_STUCK_CAP);
    assert_int_equal(sc.sens.fault[1].end_us, 5400000u);
    assert_int_equal(sc.sens.fault[1].cap_counts, 5000000u);
    /* a later --set overrides an earlier one */
    set_ok("sensor_fault0.module=4");
    assert_int_equal(sc.sens.fault[0].module, 4);

    expect_set_error("sensor_fault0.cuff=9", false,
                     "--set 'sensor_fault0.cuff=9': [sensor_fault0] cuff: '9' is not an integer in 1..3");
    expect_set_error("sensor_fault4.kind=stuck_tof", false,
                     "unknown section [sensor_fault4] (sensor_fault0..sensor_fault3)");
    /* what only the whole section can tell: after the --set, scen_validate */
    expect_set_error("sensor_fault2.kind=stuck_tof", true, "[sensor_fault2] missing required key 'cuff'");
    set_ok("sensor_fault2.cuff=3");
    set_ok("sensor_fault2.start_s=1");
    set_ok("sensor_fault2.end_s=1.5");
    assert_int_equal(scen_validate(&sc, err, sizeof err), 0);
    expect_set_error("sensor_fault2.cap_counts=7", true,
                     "[sensor_fault2] key 'cap_counts' is for kind stuck_cap only");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shipped_scenarios_load),
        cmocka_unit_test(test_approach_is_the_paper_setup),
        cmocka_unit_test(test_bad_files_name_file_line_reason),
        cmocka_unit_test(test_set_overrides),
        cmocka_unit_test(test_sensor_fault_sections),
        cmocka_unit_test(test_sensor_fault_bad_input_named),
        cmocka_unit_test(test_sensor_fault_by_set),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
