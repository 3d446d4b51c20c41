/* run_verdict: a run is a result unless the simulator warned (any mode) or a lockstep run's
 * telemetry was not all written; each reason named, both when both hold. */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "host/app/run_verdict.h"

static char why[512];

/* world counters of a run the simulator warned in: n warnings, the first at t_s saying text */
static world_stats warned(uint64_t n, double t_s, const char *text)
{
    world_stats w = {.physics_warnings = n, .first_warning_t_s = t_s};
    snprintf(w.first_warning, sizeof w.first_warning, "%s", text);
    return w;
}

static void test_clean_run_is_a_result(void **state)
{
    (void)state;
    const world_stats w = {.steps = 1000, .collision_skips = 12, .bad_commands = 0};
    const run_verdict_telem t = {.where = "/tmp/x.lcmlog"};
    assert_int_equal(run_verdict(&w, &t, why, sizeof why), 0);
    assert_string_equal(why, "");
}

static void test_simulator_warning_fails_any_mode(void **state)
{
    (void)state;
    const world_stats w = warned(27, 1.495, "Pre-allocated contact buffer is full.");
    for (int rt = 0; rt < 2; rt++) {
        const run_verdict_telem t = {.where = "memq://", .realtime = rt};
        assert_int_equal(run_verdict(&w, &t, why, sizeof why), 1);
        assert_non_null(strstr(why, "the simulation is not valid: 27 simulator warnings, the first "
                                    "at t = 1.495 s: Pre-allocated contact buffer is full."));
        assert_null(strchr(why, '\n'));
    }
}

static void test_lost_telemetry_fails_lockstep_only(void **state)
{
    (void)state;
    const world_stats w = {.steps = 10};
    run_verdict_telem t = {.failures = 9, .log_errno = ENOSPC, .where = "/dev/full"};
    assert_int_equal(run_verdict(&w, &t, why, sizeof why), 1);
    assert_non_null(strstr(why, "the run's telemetry is incomplete: 9 failed writes"));
    assert_non_null(strstr(why, "to /dev/full (No space left on device);"));
    t.log_errno = 0; /* LCM refused: no errno to name */
    assert_int_equal(run_verdict(&w, &t, why, sizeof why), 1);
    assert_non_null(strstr(why, "to /dev/full;"));
    t.realtime = true; /* dropped by design, counted in the summary */
    assert_int_equal(run_verdict(&w, &t, why, sizeof why), 0);
    assert_string_equal(why, "");
}

static void test_both_reasons_one_line_each_and_truncated_safely(void **state)
{
    (void)state;
    const world_stats w = warned(1, 0.001, "bad qacc");
    const run_verdict_telem t = {.failures = 2, .log_errno = ENOSPC, .where = "/dev/full"};
    assert_int_equal(run_verdict(&w, &t, why, sizeof why), 1);
    const char *nl = strchr(why, '\n');
    assert_non_null(nl);
    assert_true(strstr(why, "simulation is not valid") < nl);
    assert_true(strstr(why, "telemetry is incomplete") > nl);
    assert_null(strchr(nl + 1, '\n'));
    char small[16];
    assert_int_equal(run_verdict(&w, &t, small, sizeof small), 1);
    assert_int_equal(strlen(small), sizeof small - 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clean_run_is_a_result),
        cmocka_unit_test(test_simulator_warning_fails_any_mode),
        cmocka_unit_test(test_lost_telemetry_fails_lockstep_only),
        cmocka_unit_test(test_both_reasons_one_line_each_and_truncated_safely),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
