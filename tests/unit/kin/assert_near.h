/* Double-precision closeness assertion for cmocka tests (cmocka 1.1's assert_float_equal
 * works in float, too coarse for 1e-12 checks). Include after <cmocka.h>. NaN never passes. */
#ifndef TESTS_UNIT_KIN_ASSERT_NEAR_H
#define TESTS_UNIT_KIN_ASSERT_NEAR_H

#include <math.h>

#define assert_near(a, b, tol)                                                                \
    do {                                                                                      \
        const double an_a = (a), an_b = (b), an_t = (tol);                                    \
        if (!(fabs(an_a - an_b) <= an_t)) {                                                   \
            fail_msg("%s = %.17g, expected %s = %.17g (tol %.3g)", #a, an_a, #b, an_b, an_t); \
        }                                                                                     \
    } while (0)

#endif
