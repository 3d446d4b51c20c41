/* Scenario files: the shipped ones load and say what they should; bad files and keys stop with
 * file, line and reason; --set overrides every kind of key. */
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

/* Write text to a temp file, load it, expect failure with "FILE:LINE: " and the reason. */
static void expect_error(const char *text, int line, const char *reason)
{
    char path[] = "/tmp/test_scen_XXXXXX";
    const int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    fputs(text, f);
    fclose(f);
    const int rc = scen_load(&sc, path, err, sizeof err);
    unlink(path);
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

static void test_set_overrides(void **state)
{
    (void)state;
    assert_int_equal(scen_load(&sc, "sim/scenarios/approach.ini", err, sizeof err), 0);
    assert_int_equal(scen_set(&sc, "controller.safecfg=on", err, sizeof err), 0);
    assert_true(sc.safecfg);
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

    assert_int_not_equal(scen_set(&sc, "robot.q0_deg=1 2", err, sizeof err), 0);
    assert_non_null(strstr(err, "--set 'robot.q0_deg=1 2': expected 7 value(s)"));
    assert_int_not_equal(scen_set(&sc, "nodot=1", err, sizeof err), 0);
    assert_non_null(strstr(err, "expected section.key=value"));
    assert_int_not_equal(scen_set(&sc, "robot.nokey=1", err, sizeof err), 0);
    assert_non_null(strstr(err, "unknown key 'nokey' in [robot]"));
    /* an override that breaks a cross-key rule is caught by scen_validate */
    assert_int_equal(scen_set(&sc, "trajectory.wp1=0.5 0.7 0 0.36", err, sizeof err), 0);
    assert_int_not_equal(scen_validate(&sc, err, sizeof err), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shipped_scenarios_load),
        cmocka_unit_test(test_approach_is_the_paper_setup),
        cmocka_unit_test(test_bad_files_name_file_line_reason),
        cmocka_unit_test(test_set_overrides),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
