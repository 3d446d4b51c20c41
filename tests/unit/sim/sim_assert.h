/* Double-precision closeness for the sim tests: cmocka's assert_float_equal casts to float,
 * which would hide errors below ~1e-7 (and binds the cast to the first operand only). */
#ifndef TESTS_UNIT_SIM_SIM_ASSERT_H
#define TESTS_UNIT_SIM_SIM_ASSERT_H

#include <math.h>

#define assert_near(a, b, tol)                                                                    \
    do {                                                                                          \
        const double a_ = (a), b_ = (b), t_ = (tol);                                              \
        if (!(fabs(a_ - b_) <= t_))                                                               \
            fail_msg("%s = %.17g, %s = %.17g: |diff| %.3g > %.3g", #a, a_, #b, b_, fabs(a_ - b_), \
                     t_);                                                                         \
    } while (0)

#endif
