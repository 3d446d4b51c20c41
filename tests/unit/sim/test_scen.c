/* Scenario files: the shipped ones load and say what they should; bad files and keys stop with
 * file, line and reason; --set overrides every kind of key; [sensor_faultN] sections; each
 * section reaches its owner (host_config: the controller's, scen: the world's), from the file
 * and from --set. */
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

#include "sim/scenario/scen_file.h"

static scen_file sf;
static char err[512];

static void test_shipped_scenarios_load(void **state)
{
    (void)state;
    static const char *const files[] = {"approach", "approach_safecfg", "impact", "free_motion",
                                        "moving_obstacle"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char path[128];
        snprintf(path, sizeof path, "sim/scenarios/%s.ini", files[i]);
        if (scen_file_load(&sf, path, NULL, 0, err, sizeof err)) fail_msg("%s", err);
        assert_string_equal(sf.world.name, files[i]);
        assert_true(sf.ctrl.n_wp >= 1);
    }
}

static void test_approach_is_the_paper_setup(void **state)
{
    (void)state;
    assert_int_equal(scen_file_load(&sf, "sim/scenarios/approach.ini", NULL, 0, err, sizeof err),
                     0);
    assert_false(sf.ctrl.collision_avoidance);
    assert_false(sf.ctrl.safecfg);
    assert_int_equal(sf.ctrl.space, HOST_CONFIG_SPACE_CART);
    assert_int_equal(sf.world.obst[0].shape, SCEN_SHAPE_BOX);
    /* the target (wp1) is 0.1 m from the obstacle's near face */
    const double face_x = sf.world.obst[0].pos_m[0] - sf.world.obst[0].size_m[0];
    assert_near(face_x - sf.ctrl.wp[1].v[0], 0.1, 1e-9);
    assert_near(sf.world.q0_rad[3], -108.166 * 0.017453292519943295, 1e-12);
    /* the start (wp0, the flange at q0) is 0.4 m from that face: out of the 0.3 m influence zone */
    assert_near(face_x - sf.ctrl.wp[0].v[0], 0.4, 1e-9);
    assert_near(sf.world.payload_mass_kg, 0.25, 0.0);

    assert_int_equal(
        scen_file_load(&sf, "sim/scenarios/approach_safecfg.ini", NULL, 0, err, sizeof err), 0);
    assert_true(sf.ctrl.safecfg);
    assert_false(sf.ctrl.collision_avoidance);

    /* impact: the target lies behind the near face */
    assert_int_equal(scen_file_load(&sf, "sim/scenarios/impact.ini", NULL, 0, err, sizeof err), 0);
    assert_true(sf.ctrl.wp[1].v[0] > sf.world.obst[0].pos_m[0] - sf.world.obst[0].size_m[0]);

    assert_int_equal(scen_file_load(&sf, "sim/scenarios/free_motion.ini", NULL, 0, err, sizeof err),
                     0);
    assert_int_equal(sf.world.n_obst, 0);

    assert_int_equal(
        scen_file_load(&sf, "sim/scenarios/moving_obstacle.ini", NULL, 0, err, sizeof err), 0);
    assert_int_equal(sf.world.obst[0].shape, SCEN_SHAPE_CAPSULE);
    assert_int_equal(sf.world.obst[0].n_path, 4);
}

/* Write text to a temp file (its name into path) and load it with the overrides sets. */
static int load_text_sets(const char *text, char path[static 32], const char *const *sets,
                          uint32_t n_sets)
{
    snprintf(path, 32, "/tmp/test_scen_XXXXXX");
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    const int rc = scen_file_load(&sf, path, sets, n_sets, err, sizeof err);
    unlink(path);
    return rc;
}

static int load_text(const char *text, char path[static 32])
{
    return load_text_sets(text, path, NULL, 0);
}

/* Load text with the overrides sets, expect failure with "FILE:LINE: " (line 0: "FILE: ") and
 * the reason. */
static void expect_error_at(const char *text, const char *const *sets, uint32_t n_sets, int line,
                            const char *reason)
{
    char path[32];
    const int rc = load_text_sets(text, path, sets, n_sets);
    assert_int_not_equal(rc, 0);
    char where[64];
    if (line > 0)
        snprintf(where, sizeof where, "%s:%d: ", path, line);
    else
        snprintf(where, sizeof where, "%s: ", path);
    if (strncmp(err, where, strlen(where)) || !strstr(err, reason))
        fail_msg("got '%s', want '%s...%s'", err, where, reason);
}

static void expect_error(const char *text, int line, const char *reason)
{
    expect_error_at(text, NULL, 0, line, reason);
}

/* A cross-key rule broken by the overrides: "FILE: reason". */
static void expect_error_sets(const char *text, const char *const *sets, uint32_t n_sets,
                              const char *reason)
{
    expect_error_at(text, sets, n_sets, 0, reason);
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
    expect_error("[trajectory]\nwp0 = 1 2\n", 2,
                 "expected 't_s x y z' (4 values) or 't_s q1..q7' (8)");
    /* cross-key checks: no line, but the section and the reason */
    expect_error("[scenario]\nname = t\n", 0, "[trajectory] has no waypoints");
    expect_error(GOOD "wp1 = 0.5 0 0 0 0 0 0 0\n", 0, "wp1: time 0.5 s not after wp0's");
    expect_error(GOOD "wp2 = 3 0 0 0 0 0 0 0\n", 0, "wp1 is missing");
    expect_error("[trajectory]\nspace = cartesian\nwp0 = 1 0 0 0 0 0 0 0\n", 0,
                 "wp0 has 7 values after t_s, space 'cartesian' needs 3");
    expect_error(GOOD "[obstacle0]\nshape = box\nsize_m = 0.1 0.2\n", 0,
                 "a box takes 3 value(s), got 2");
    expect_error(GOOD "[obstacle0]\nshape = sphere\nsize_m = 0.1\nwp1 = 1 0 0 0\n", 0,
                 "[obstacle0] wp0: missing");
    expect_error(GOOD "[obstacle1]\nsize_m = 0.1\n", 0, "[obstacle1] has keys but no shape");

    assert_int_not_equal(scen_file_load(&sf, "/nonexistent/x.ini", NULL, 0, err, sizeof err), 0);
    assert_non_null(strstr(err, "/nonexistent/x.ini: cannot open"));
}

static void set_ok(const char *assignment)
{
    if (scen_file_set(&sf, assignment, err, sizeof err)) fail_msg("%s", err);
}

/* scen_file_set (validate false) or, after it, scen_file_validate (true) fails with reason in
 * err. */
static void expect_set_error(const char *assignment, bool validate, const char *reason)
{
    if (validate) {
        set_ok(assignment);
        assert_int_not_equal(scen_file_validate(&sf, err, sizeof err), 0);
    } else {
        assert_int_not_equal(scen_file_set(&sf, assignment, err, sizeof err), 0);
    }
    if (!strstr(err, reason)) fail_msg("got '%s', want '...%s'", err, reason);
}

static void test_set_overrides(void **state)
{
    (void)state;
    assert_int_equal(scen_file_load(&sf, "sim/scenarios/approach.ini", NULL, 0, err, sizeof err),
                     0);
    assert_int_equal(scen_file_set(&sf, "controller.safecfg=on", err, sizeof err), 0);
    assert_true(sf.ctrl.safecfg);
    assert_int_equal(scen_file_set(&sf, "scenario.seed=77", err, sizeof err), 0);
    assert_int_equal(sf.world.seed, 77);
    assert_int_equal(scen_file_set(&sf, "sensors.tof_rate_hz=50", err, sizeof err), 0);
    assert_int_equal(sf.world.sens.tof_period_us, 20000);
    assert_int_equal(scen_file_set(&sf, "obstacle0.pos_m=1 0 0.3", err, sizeof err), 0);
    assert_near(sf.world.obst[0].pos_m[0], 1.0, 0.0);
    assert_int_equal(scen_file_set(&sf, "obstacle2.shape=sphere", err, sizeof err), 0);
    assert_int_equal(scen_file_set(&sf, "obstacle2.size_m=0.05", err, sizeof err), 0);
    assert_int_equal(sf.world.n_obst, 3);
    assert_int_equal(scen_file_set(&sf, "trajectory.wp1=4 0.7 0 0.36", err, sizeof err), 0);
    assert_near(sf.ctrl.wp[1].v[0], 0.7, 0.0);
    assert_int_equal(scen_file_validate(&sf, err, sizeof err), 0);

    expect_set_error("robot.q0_deg=1 2", false, "--set 'robot.q0_deg=1 2': expected 7 value(s)");
    expect_set_error("nodot=1", false, "expected section.key=value");
    expect_set_error("robot.nokey=1", false, "unknown key 'nokey' in [robot]");
    /* an override that breaks a cross-key rule is caught by scen_file_validate */
    expect_set_error("trajectory.wp1=0.5 0.7 0 0.36", true, "wp1: time 0.5 s not after wp0's");
}

#define SF_TOF "[sensor_fault0]\nkind = stuck_tof\ncuff = 2\nstart_s = 2\nend_s = 3\n"
#define SF_CAP "[sensor_fault0]\nkind = stuck_cap\ncuff = 1\nstart_s = 2\nend_s = 2.4\n"

static void test_sensor_fault_sections(void **state)
{
    (void)state;
    char path[32];
    const int rc = load_text(
        GOOD "[sensor_fault0]\nkind = stuck_tof\ncuff = 2\nmodule = 3\nstart_s = 2\n"
             "end_s = 3.5\ntof_mm = 500\n"
             "[sensor_fault2]\nkind = stuck_cap\ncuff = 3\nmodule = all\nstart_s = 0.25\n"
             "end_s = 0.65\ncap_counts = 5000000\n"
             "[sensor_fault3]\ncuff = 1\nkind = stuck_cap\nend_s = 3600\nstart_s = 0\n",
        path);
    if (rc) fail_msg("%s", err);
    assert_int_equal(sf.world.sens.n_faults, 4);
    const sens_fault *f = sf.world.sens.fault;
    assert_int_equal(f[0].kind, SENS_FAULT_STUCK_TOF);
    assert_int_equal(f[0].cuff, 2);
    assert_int_equal(f[0].module, 3);
    assert_int_equal(f[0].start_us, 2000000u);
    assert_int_equal(f[0].end_us, 3500000u);
    assert_int_equal(f[0].tof_mm, 500);
    assert_int_equal(f[0].cap_counts, 0);
    assert_int_equal(f[1].kind, SENS_FAULT_NONE); /* a gap: unused */
    assert_int_equal(f[2].kind, SENS_FAULT_STUCK_CAP);
    assert_int_equal(f[2].cuff, 3);
    assert_int_equal(f[2].module, -1);
    assert_int_equal(f[2].start_us, 250000u);
    assert_int_equal(f[2].end_us, 650000u);
    assert_int_equal(f[2].cap_counts, 5000000u);
    assert_int_equal(f[3].module, -1);    /* default: all */
    assert_int_equal(f[3].cap_counts, 0); /* absent: frozen */
    assert_int_equal(f[3].end_us, 3600000000u);
    /* the widest values */
    assert_int_equal(load_text(GOOD SF_TOF "tof_mm = 65535\nmodule = 11\n", path), 0);
    assert_int_equal(sf.world.sens.fault[0].tof_mm, 65535);
    assert_int_equal(sf.world.sens.fault[0].module, 11);
    assert_int_equal(load_text(GOOD SF_CAP "cap_counts = 4294967295\n", path), 0);
    assert_int_equal(sf.world.sens.fault[0].cap_counts, 4294967295u);
    /* none by default */
    assert_int_equal(scen_file_load(&sf, "sim/scenarios/free_motion.ini", NULL, 0, err, sizeof err),
                     0);
    assert_int_equal(sf.world.sens.n_faults, 0);
}

static void test_sensor_fault_bad_input_named(void **state)
{
    (void)state;
    static const struct {
        const char *text;
        int line; /* 0: a cross-key rule, "FILE: reason" */
        const char *reason;
    } cases[] = {
        /* on the line: the section, the key, what it takes */
        {GOOD SF_TOF "kind = stuck_gyro\n", 11, "duplicate key 'kind' in [sensor_fault0]"},
        {GOOD "[sensor_fault0]\nkind = stuck_gyro\n", 7,
         "[sensor_fault0] kind: 'stuck_gyro' is not one of the admitted names (stuck_tof, "
         "stuck_cap)"},
        {GOOD "[sensor_fault1]\ncuff = 4\n", 7,
         "[sensor_fault1] cuff: '4' is not an integer in 1..3"},
        {GOOD "[sensor_fault1]\ncuff = 0\n", 7,
         "[sensor_fault1] cuff: '0' is not an integer in 1..3"},
        {GOOD "[sensor_fault0]\nmodule = 12\n", 7,
         "[sensor_fault0] module: '12' is not 'all' or an integer in 0..11"},
        {GOOD "[sensor_fault0]\nmodule = -1\n", 7,
         "[sensor_fault0] module: '-1' is not 'all' or an integer"},
        {GOOD "[sensor_fault0]\nstart_s = -1\n", 7,
         "[sensor_fault0] start_s: value -1 outside [0, 3600]"},
        {GOOD "[sensor_fault0]\nend_s = 4000\n", 7,
         "[sensor_fault0] end_s: value 4000 outside [0, 3600]"},
        {GOOD "[sensor_fault0]\nend_s = soon\n", 7,
         "[sensor_fault0] end_s: 'soon' is not a finite number"},
        {GOOD "[sensor_fault0]\ntof_mm = 0\n", 7,
         "[sensor_fault0] tof_mm: '0' is not an integer in 1..65535"},
        {GOOD "[sensor_fault0]\ntof_mm = 65536\n", 7,
         "tof_mm: '65536' is not an integer in 1..65535"},
        {GOOD "[sensor_fault0]\ntof_mm = 5e2\n", 7, "tof_mm: '5e2' is not an integer in 1..65535"},
        {GOOD "[sensor_fault0]\ncap_counts = 0\n", 7,
         "[sensor_fault0] cap_counts: '0' is not an integer in 1..4294967295"},
        {GOOD "[sensor_fault0]\ncap_counts = 4294967296\n", 7,
         "cap_counts: '4294967296' is not an integer in 1..4294967295"},
        {GOOD "[sensor_fault0]\nstuck_for = 1\n", 7,
         "unknown key 'stuck_for' in [sensor_fault0] (kind, cuff, module, start_s, end_s, tof_mm, "
         "cap_counts)"},
        {GOOD "[sensor_fault4]\nkind = stuck_tof\n", 7,
         "unknown section [sensor_fault4] (sensor_fault0..sensor_fault3)"},
        {GOOD "[sensor_fault99999999999999999999]\nkind = stuck_tof\n", 7,
         "unknown section [sensor_fault99999999999999999999] (sensor_fault0..sensor_fault3)"},
        {GOOD "[sensor_faultX]\nkind = stuck_tof\n", 7, "unknown section [sensor_faultX]"},
        {GOOD "[obstacle8]\nshape = box\n", 7,
         "unknown section [obstacle8] (obstacle0..obstacle7)"},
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
        {GOOD "[sensor_fault0]\nkind = stuck_tof\ncuff = 3\nmodule = 8\nstart_s = 1\nend_s = 2\n",
         0, "[sensor_fault0] module: cuff 3 has modules 0..7 (or all), got 8"},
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
    assert_int_equal(scen_file_load(&sf, "sim/scenarios/free_motion.ini", NULL, 0, err, sizeof err),
                     0);
    static const char *const sets[] = {"sensor_fault0.kind=stuck_tof",
                                       "sensor_fault0.cuff=2",
                                       "sensor_fault0.start_s=2",
                                       "sensor_fault0.end_s=3",
                                       "sensor_fault0.tof_mm=500",
                                       "sensor_fault1.kind=stuck_cap",
                                       "sensor_fault1.cuff=1",
                                       "sensor_fault1.module=all",
                                       "sensor_fault1.start_s=5",
                                       "sensor_fault1.end_s=5.4",
                                       "sensor_fault1.cap_counts=5000000"};
    for (size_t i = 0; i < sizeof sets / sizeof sets[0]; i++) set_ok(sets[i]);
    if (scen_file_validate(&sf, err, sizeof err)) fail_msg("%s", err);
    assert_int_equal(sf.world.sens.n_faults, 2);
    assert_int_equal(sf.world.sens.fault[0].kind, SENS_FAULT_STUCK_TOF);
    assert_int_equal(sf.world.sens.fault[0].module, -1);
    assert_int_equal(sf.world.sens.fault[0].start_us, 2000000u);
    assert_int_equal(sf.world.sens.fault[0].tof_mm, 500);
    assert_int_equal(sf.world.sens.fault[1].kind, SENS_FAULT_STUCK_CAP);
    assert_int_equal(sf.world.sens.fault[1].end_us, 5400000u);
    assert_int_equal(sf.world.sens.fault[1].cap_counts, 5000000u);
    /* a later --set overrides an earlier one */
    set_ok("sensor_fault0.module=4");
    assert_int_equal(sf.world.sens.fault[0].module, 4);

    expect_set_error(
        "sensor_fault0.cuff=9", false,
        "--set 'sensor_fault0.cuff=9': [sensor_fault0] cuff: '9' is not an integer in 1..3");
    expect_set_error("sensor_fault4.kind=stuck_tof", false,
                     "unknown section [sensor_fault4] (sensor_fault0..sensor_fault3)");
    /* what only the whole section can tell: after the --set, scen_file_validate */
    expect_set_error("sensor_fault2.kind=stuck_tof", true,
                     "[sensor_fault2] missing required key 'cuff'");
    set_ok("sensor_fault2.cuff=3");
    set_ok("sensor_fault2.start_s=1");
    set_ok("sensor_fault2.end_s=1.5");
    assert_int_equal(scen_file_validate(&sf, err, sizeof err), 0);
    expect_set_error("sensor_fault2.cap_counts=7", true,
                     "[sensor_fault2] key 'cap_counts' is for kind stuck_cap only");
}

/* The sections of both owners, as an unknown section's message lists them. */
#define ALL_SECTIONS                                                                    \
    "(controller: impedance, controller, trajectory; world: scenario, robot, sensors, " \
    "obstacle0..obstacle7, sensor_fault0..sensor_fault3)"

/* [obstacleN] body_region, contact, recoil_dir: from the file and by --set; bad values name
 * the file, the line and what is admitted; contact and recoil_dir need a body region. */
static void test_body_region_keys(void **state)
{
    (void)state;
    static const char base[] = GOOD
        "[obstacle0]\nshape = sphere\nsize_m = 0.04\npos_m = 0.8 0 0.4\n";
    char path[32], text[512];
    snprintf(text, sizeof text,
             "%sbody_region = lower_arm\ncontact = clamped\nrecoil_dir = 1 0 0\n", base);
    if (load_text(text, path)) fail_msg("%s", err);
    assert_int_equal(sf.world.obst[0].body_region, 2); /* BODY_REGION_NAMES[2] */
    assert_int_equal(sf.world.obst[0].contact, SCEN_CONTACT_CLAMPED);
    assert_near(sf.world.obst[0].recoil_dir[0], 1.0, 0.0);
    /* by --set, and the default contact is transient */
    const char *const sets[] = {"obstacle0.body_region=hand", "obstacle0.recoil_dir=0 -1 0"};
    if (load_text_sets(base, path, sets, 2)) fail_msg("%s", err);
    assert_int_equal(sf.world.obst[0].body_region, 1);
    assert_int_equal(sf.world.obst[0].contact, SCEN_CONTACT_TRANSIENT);
    assert_near(sf.world.obst[0].recoil_dir[1], -1.0, 0.0);
    snprintf(text, sizeof text, "%sbody_region = foot\n", base);
    expect_error_at(text, NULL, 0, 10,
                    "'foot' is not one of the admitted names (none, hand, "
                    "lower_arm, upper_arm, chest,");
    snprintf(text, sizeof text, "%sbody_region = hand\nrecoil_dir = 1 0 0\ncontact = soft\n", base);
    expect_error_at(text, NULL, 0, 12,
                    "'soft' is not one of the admitted names (transient, clamped)");
    snprintf(text, sizeof text, "%scontact = clamped\n", base);
    expect_error_at(text, NULL, 0, 0, "[obstacle0] contact: only for a body-region obstacle");
    snprintf(text, sizeof text, "%sbody_region = chest\n", base);
    expect_error_at(text, NULL, 0, 0, "[obstacle0] body_region chest needs recoil_dir");
}

static void test_set_reaches_each_owner(void **state)
{
    (void)state;
    char path[32];
    /* the file's values, then the overrides in order: a controller key lands in sf.ctrl
     * (host_config), a world key in sf.world (scen); neither touches the other */
    static const char *const sets[] = {
        "controller.safecfg=on",      "impedance.mode=constant_low",
        "controller.k_min_nm_rad=40", "trajectory.wp1=3 0 0 0 10 0 0 0",
        "robot.payload_mass_kg=1.5",  "scenario.seed=9",
        "controller.k_min_nm_rad=50"};
    if (load_text_sets(GOOD "[controller]\nsafecfg = off\n[robot]\npayload_mass_kg = 0.5\n", path,
                       sets, sizeof sets / sizeof sets[0]))
        fail_msg("%s", err);
    assert_true(sf.ctrl.safecfg);
    assert_int_equal(sf.ctrl.impedance_mode, HOST_CONFIG_IMP_CONSTANT_LOW);
    assert_near(sf.ctrl.k_min_nm_rad, 50.0, 0.0); /* the later --set wins */
    assert_int_equal(sf.ctrl.n_wp, 2);
    assert_near(sf.ctrl.wp[1].v[3], 10.0, 0.0);
    assert_near(sf.world.payload_mass_kg, 1.5, 0.0);
    assert_int_equal(sf.world.seed, 9);
    assert_string_equal(sf.world.name, "t");

    /* straight to the owners: each says NOT_MINE for the other's sections */
    host_config hc;
    host_config_defaults(&hc);
    char why[160] = "untouched";
    assert_int_equal(host_config_set_key(&hc, "robot", "payload_mass_kg", "1", why, sizeof why),
                     HOST_CONFIG_NOT_MINE);
    assert_string_equal(why, "untouched");
    static scen_scenario w;
    scen_defaults(&w);
    assert_int_equal(scen_set_key(&w, "controller", "safecfg", "on", why, sizeof why),
                     SCEN_NOT_MINE);
    assert_int_equal(scen_set_key(&w, "trajectory", "wp0", "1 0 0 0", why, sizeof why),
                     SCEN_NOT_MINE);
    assert_string_equal(why, "untouched");
    assert_int_equal(scen_set_key(&w, "robot", "payload_mass_kg", "1", why, sizeof why), 0);
    assert_near(w.payload_mass_kg, 1.0, 0.0);
    assert_int_equal(scen_set_key(&w, "robot", "payload_mass_kg", "-1", why, sizeof why), -1);
    assert_non_null(strstr(why, "outside"));

    /* the overrides come before the cross-key checks: a file without waypoints, given one */
    static const char *const wp0[] = {"trajectory.wp0=1 0 0 0 0 0 0 0"};
    if (load_text_sets("[scenario]\nname = t\n", path, wp0, 1)) fail_msg("%s", err);
    assert_int_equal(sf.ctrl.n_wp, 1);
    /* a bad override: "--set 'a.b=c': reason", whichever owner */
    static const char *const bad_ctrl[] = {"scenario.seed=3", "controller.d_far_m=9"};
    assert_int_not_equal(load_text_sets(GOOD, path, bad_ctrl, 2), 0);
    assert_string_equal(err, "--set 'controller.d_far_m=9': value 9 outside [0, 2]");
    static const char *const bad_world[] = {"controller.safecfg=on", "sensors.tof_max_m=fast"};
    assert_int_not_equal(load_text_sets(GOOD, path, bad_world, 2), 0);
    assert_string_equal(err, "--set 'sensors.tof_max_m=fast': 'fast' is not a finite number");
    /* an override that breaks a cross-key rule: "FILE: reason" */
    static const char *const cross[] = {"sensors.tof_blind_m=0.4", "sensors.tof_max_m=0.3"};
    expect_error_sets(GOOD, cross, 2, "[sensors] tof_blind_m must be below tof_max_m");
    static const char *const cross_ctrl[] = {"controller.d_near_m=0.3"};
    expect_error_sets(GOOD, cross_ctrl, 1,
                      "[controller] needs k_min_nm_rad <= k_max_nm_rad and d_near_m < d_far_m");
}

static void test_unknown_section_names_both_owners(void **state)
{
    (void)state;
    expect_error(GOOD "[robto]\nq0_deg = 0 0 0 0 0 0 0\n", 7,
                 "unknown section [robto] " ALL_SECTIONS);
    expect_error("[Controller]\nsafecfg = on\n", 2, "unknown section [Controller] " ALL_SECTIONS);
    expect_error(GOOD "[obstacle]\nshape = box\n", 7, "unknown section [obstacle] " ALL_SECTIONS);
    assert_int_equal(scen_file_load(&sf, "sim/scenarios/free_motion.ini", NULL, 0, err, sizeof err),
                     0);
    expect_set_error("trajectroy.wp0=1 0 0 0", false,
                     "--set 'trajectroy.wp0=1 0 0 0': unknown section [trajectroy] " ALL_SECTIONS);
    /* a numbered world section out of range is the world's: it names its own range */
    expect_set_error("obstacle8.shape=box", false,
                     "unknown section [obstacle8] (obstacle0..obstacle7)");
}

/* A bad key stops the load at its line, whichever owner's section it is in. */
static void test_file_line_in_either_owner(void **state)
{
    (void)state;
    /* controller sections (host_config) */
    expect_error(GOOD "[robot]\npayload_mass_kg = 1\n[controller]\nsafecfg = on\nd_far_m = 3\n", 10,
                 "value 3 outside [0, 2]");
    expect_error(GOOD "[impedance]\nmode = variable\nstiffness = 3\n", 8,
                 "unknown key 'stiffness' in [impedance]");
    expect_error(GOOD "wp1 = 2 0 0 0 0 0 0 0\nwp2 = 3 0 0 x\n", 7, "'x' is not a finite number");
    expect_error(GOOD "speed = 3\n", 6, "unknown key 'speed' in [trajectory]");
    expect_error(GOOD "wp16 = 3 0 0 0\n", 6, "unknown key 'wp16' in [trajectory]");
    /* world sections (scen), after controller ones */
    expect_error(GOOD "[controller]\nsafecfg = on\n[sensors]\ntof_rate_hz = 50\ntof_max_m = 20\n",
                 10, "value 20 outside [0.05, 10]");
    expect_error(GOOD "[controller]\nsafecfg = on\n[scenario]\nname = u\n", 9,
                 "duplicate key 'name' in [scenario]");
    /* a duplicate across a reopened section, in either owner's */
    expect_error(
        GOOD "[controller]\nsafecfg = on\n[robot]\ntau_noise_nm = 0\n[controller]\nsafecfg = off\n",
        11, "duplicate key 'safecfg' in [controller]");
    expect_error(
        GOOD "[robot]\ntau_noise_nm = 0\n[impedance]\nmode = variable\n[robot]\ntau_noise_nm = 1\n",
        11, "duplicate key 'tau_noise_nm' in [robot]");
    /* cross-key rules: "FILE: reason", the controller's checked first */
    expect_error("[scenario]\nname = t\n[sensors]\ntof_blind_m = 0.5\ntof_max_m = 0.3\n", 0,
                 "[trajectory] has no waypoints");
    expect_error(GOOD "[sensors]\ntof_blind_m = 0.5\ntof_max_m = 0.3\n", 0,
                 "[sensors] tof_blind_m must be below tof_max_m");
    expect_error(GOOD "[controller]\nk_min_nm_rad = 2000\n", 0,
                 "[controller] needs k_min_nm_rad <= k_max_nm_rad and d_near_m < d_far_m");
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
        cmocka_unit_test(test_body_region_keys),
        cmocka_unit_test(test_set_reaches_each_owner),
        cmocka_unit_test(test_unknown_section_names_both_owners),
        cmocka_unit_test(test_file_line_in_either_owner),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
