/* Test plant for the impedance tests: a 7-DoF mass-spring-damper whose spring and damper are the
 * controller under test. The plant is M qdd = tau_ctrl + tau_ext with a constant SPD M, integrated
 * EXACTLY over each zero-order-hold interval (constant acceleration), so that
 *   KE(n+1) - KE(n) = (tau_ctrl + tau_ext)^T (q(n+1) - q(n))
 * holds to rounding and every term of the energy balance can be computed independently.
 * Random inputs come from common/xrng (seeded, so failures reproduce).
 */
#ifndef TESTS_UNIT_IMPEDANCE_IMP_TESTSIM_H
#define TESTS_UNIT_IMPEDANCE_IMP_TESTSIM_H

#include <stdint.h>

#include "common/xrng.h"
#include "host/impedance/imp_defs.h"

#define TS_N IMP_NJ

typedef struct {
    double m[TS_N * TS_N]; /* mass matrix (7 x 7) */
    double l[TS_N * TS_N]; /* its Cholesky factor */
    double q[TS_N];        /* rad */
    double v[TS_N];        /* rad/s */
} ts_plant;

/* Random SPD mass matrix: diagonal entries within [diag_lo, diag_hi] times a coupling of up to
 * `coupling` (0: diagonal; < 1 keeps it well conditioned). */
void ts_random_mass(xrng *r, double diag_lo, double diag_hi, double coupling,
                    double m[TS_N * TS_N]);

/* Returns 0 if M is not positive definite. */
int ts_plant_init(ts_plant *p, const double m[TS_N * TS_N], const double q0[TS_N],
                  const double v0[TS_N]);

/* One ZOH step of dt_s under force f (7); dq gets q(n+1) - q(n). */
void ts_plant_step(ts_plant *p, const double f[TS_N], double dt_s, double dq[TS_N]);

double ts_kinetic(const ts_plant *p);

#endif
