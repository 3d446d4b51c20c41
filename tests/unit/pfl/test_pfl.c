/* host/pfl: the two-body model's reduced mass, peak force and speed limit, against numbers
 * worked by hand from ISO/TS 15066 Annex A (hand: 280 N transient, 0.6 kg, 75 N/mm). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "host/pfl/pfl.h"

static void near(double a, double b, double rel)
{
    if (!(fabs(a - b) <= rel * fabs(b))) fail_msg("%.12g != %.12g", a, b);
}

static void test_reduced_mass(void **state)
{
    (void)state;
    near(pfl_reduced_mass(2.4, 0.6), 0.48, 1e-15);   /* 1 / (1/0.6 + 1/2.4) */
    near(pfl_reduced_mass(INFINITY, 0.6), 0.6, 0.0); /* a rigid robot: the hand alone */
    near(pfl_reduced_mass(NAN, 0.6), 0.6, 0.0);      /* unknown: the worst case */
    assert_true(pfl_reduced_mass(1e6, 0.6) < 0.6);
}

static void test_peak_force_and_speed_limit_are_inverse(void **state)
{
    (void)state;
    /* hand, m_R = 2.4 kg: mu = 0.48 kg, sqrt(mu k) = sqrt(0.48 * 75000) = 189.74 N s/m */
    near(pfl_peak_force(0.15, 0.48, 75e3), 0.15 * sqrt(36000.0),
         1e-15); /* 28.5 N: far below 280 N */
    pfl_settings s;
    pfl_settings_default(&s);
    assert_true(isinf(pfl_speed_limit(&s, 2.4))); /* off by default */
    s.enabled = true;
    const double v = pfl_speed_limit(&s, 2.4);
    near(v, 0.8 * 280.0 / sqrt(36000.0), 1e-15); /* 1.18 m/s */
    near(pfl_peak_force(v, pfl_reduced_mass(2.4, 0.6), 75e3), 0.8 * 280.0, 1e-12);
    /* heavier robot, lower speed; a robot that cannot move that way is the heaviest */
    assert_true(pfl_speed_limit(&s, 10.0) < v);
    near(pfl_speed_limit(&s, INFINITY), 0.8 * 280.0 / sqrt(0.6 * 75e3), 1e-15);
    assert_true(pfl_speed_limit(&s, INFINITY) < pfl_speed_limit(&s, 10.0));
}

/* The command's bound: the limit while the point is not faster; below it by the excess when
 * the compliant robot overruns its command, so its damper brakes it back. */
static void test_command_limit(void **state)
{
    (void)state;
    assert_true(pfl_command_limit(0.3, 0.1) == 0.3);
    assert_true(pfl_command_limit(0.3, 0.3) == 0.3);
    near(pfl_command_limit(0.3, 0.4), 0.2, 1e-15);
    near(pfl_command_limit(0.3, 0.7), -0.1, 1e-15);   /* far too fast: back off */
    assert_true(pfl_command_limit(0.3, -0.5) == 0.3); /* moving away: the limit */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reduced_mass),
        cmocka_unit_test(test_peak_force_and_speed_limit_are_inverse),
        cmocka_unit_test(test_command_limit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
