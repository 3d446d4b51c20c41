/* host/kin self-consistency: known poses, Jacobians against finite differences of kin_forward,
 * g(q) against finite differences of the potential energy, M(q) symmetric positive definite and
 * equal to the kinetic-energy Hessian seen through finite-difference link velocities, the effective
 * mass from a factor equal to kin_effective_mass and its gradient against finite differences. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "common/xrng.h"
#include "host/kin/kin.h"
#include "tests/unit/kin/assert_near.h"

#define PI 3.14159265358979323846

static xrng rng; /* the tests' one stream, seeded in main() */
static double urand(void)
{
    return xrng_uniform(&rng);
}

static void random_q(double q[KIN_NJ])
{
    for (uint32_t j = 0; j < KIN_NJ; ++j)
        q[j] = xrng_range(&rng, kin_iiwa7.q_min_rad[j], kin_iiwa7.q_max_rad[j]);
}

/* q +- h e_j, for central differences */
static void q_plus_minus(const double q[KIN_NJ], uint32_t j, double h, double qp[KIN_NJ],
                         double qm[KIN_NJ])
{
    memcpy(qp, q, sizeof(double) * KIN_NJ);
    memcpy(qm, q, sizeof(double) * KIN_NJ);
    qp[j] += h;
    qm[j] -= h;
}

static void test_q0_pose(void **state)
{
    (void)state;
    const double q[KIN_NJ] = {0};
    kin_data d;
    kin_forward(&kin_iiwa7, q, &d);
    assert_near(d.pos_m[KIN_FLANGE][0], 0.0, 1e-12);
    assert_near(d.pos_m[KIN_FLANGE][1], 0.0, 1e-12);
    assert_near(d.pos_m[KIN_FLANGE][2], 1.266, 1e-12);
    /* joint axes 2, 4, 6 at heights 0.34, 0.74, 1.14; all frames with base orientation */
    assert_near(d.pos_m[2][2], 0.34, 1e-12);
    assert_near(d.pos_m[4][2], 0.74, 1e-12);
    assert_near(d.pos_m[6][2], 1.14, 1e-12);
    for (uint32_t f = 0; f < KIN_NFRAME; ++f) {
        for (uint32_t r = 0; r < 3; ++r) {
            for (uint32_t c = 0; c < 3; ++c) {
                assert_near(d.rot[f][r][c], r == c ? 1.0 : 0.0, 1e-15);
            }
        }
    }
    assert_near(d.axis_w[3][1], -1.0, 1e-15); /* A4 turns about -y */
}

static void test_known_bent_poses(void **state)
{
    (void)state;
    kin_data d;
    /* A2 at +90 deg: everything above A2 lies along +x at the A2 height */
    double q[KIN_NJ] = {0, PI / 2, 0, 0, 0, 0, 0};
    kin_forward(&kin_iiwa7, q, &d);
    assert_near(d.pos_m[KIN_FLANGE][0], 1.266 - 0.34, 1e-12);
    assert_near(d.pos_m[KIN_FLANGE][1], 0.0, 1e-12);
    assert_near(d.pos_m[KIN_FLANGE][2], 0.34, 1e-12);
    /* A4 at +90 deg about -y: the forearm points along -x from the A4 axis at 0.74 m */
    double q4[KIN_NJ] = {0, 0, 0, PI / 2, 0, 0, 0};
    kin_forward(&kin_iiwa7, q4, &d);
    assert_near(d.pos_m[KIN_FLANGE][0], -(1.266 - 0.74), 1e-12);
    assert_near(d.pos_m[KIN_FLANGE][2], 0.74, 1e-12);
    /* A1 rotates the bent arm about z: +90 deg takes +x to +y */
    double q14[KIN_NJ] = {PI / 2, PI / 2, 0, 0, 0, 0, 0};
    kin_forward(&kin_iiwa7, q14, &d);
    assert_near(d.pos_m[KIN_FLANGE][0], 0.0, 1e-12);
    assert_near(d.pos_m[KIN_FLANGE][1], 1.266 - 0.34, 1e-12);
}

/* rotation-matrix difference to angular velocity: W = dR R^T, w = vee(W) */
static void omega_fd(const double R0[3][3], const double R1[3][3], const double R[3][3], double h,
                     double w[3])
{
    double W[3][3];
    for (uint32_t r = 0; r < 3; ++r) {
        for (uint32_t c = 0; c < 3; ++c) {
            W[r][c] = 0.0;
            for (uint32_t k = 0; k < 3; ++k) {
                W[r][c] += (R1[r][k] - R0[r][k]) / (2 * h) * R[c][k];
            }
        }
    }
    w[0] = W[2][1];
    w[1] = W[0][2];
    w[2] = W[1][0];
}

static void test_jacobians_vs_finite_differences(void **state)
{
    (void)state;
    const double h = 1e-6;
    for (uint32_t trial = 0; trial < 50; ++trial) {
        double q[KIN_NJ];
        random_q(q);
        kin_data d;
        kin_forward(&kin_iiwa7, q, &d);
        /* a point fixed on link `link`, given in its frame */
        const uint32_t link = 1u + xrng_below(&rng, 7u);
        const double p_loc[3] = {urand() - 0.5, urand() - 0.5, urand() - 0.5};
        double p_w[3], J[6][KIN_NJ], Jp[3][KIN_NJ], Jf[6][KIN_NJ];
        kin_frame_point(&d, link, p_loc, p_w);
        kin_jac_point(&d, link, p_w, J);
        kin_jacp_point(&d, link, p_w, Jp);
        kin_jac_flange(&d, Jf);
        for (uint32_t j = 0; j < KIN_NJ; ++j) {
            double qp[KIN_NJ], qm[KIN_NJ];
            q_plus_minus(q, j, h, qp, qm);
            kin_data dp, dm;
            kin_forward(&kin_iiwa7, qp, &dp);
            kin_forward(&kin_iiwa7, qm, &dm);
            double pp[3], pm[3], w[3], wf[3];
            kin_frame_point(&dp, link, p_loc, pp);
            kin_frame_point(&dm, link, p_loc, pm);
            omega_fd(dm.rot[link], dp.rot[link], d.rot[link], h, w);
            omega_fd(dm.rot[KIN_FLANGE], dp.rot[KIN_FLANGE], d.rot[KIN_FLANGE], h, wf);
            for (uint32_t k = 0; k < 3; ++k) {
                const double v = (pp[k] - pm[k]) / (2 * h);
                assert_near(J[k][j], v, 1e-8);
                assert_near(Jp[k][j], v, 1e-8);
                assert_near(J[3 + k][j], w[k], 1e-8);
                const double vf = (dp.pos_m[KIN_FLANGE][k] - dm.pos_m[KIN_FLANGE][k]) / (2 * h);
                assert_near(Jf[k][j], vf, 1e-8);
                assert_near(Jf[3 + k][j], wf[k], 1e-8);
            }
            if (j >= link) {
                for (uint32_t k = 0; k < 6; ++k) {
                    assert_true(J[k][j] == 0.0);
                }
            }
        }
    }
}

static void test_gravity_is_gradient_of_potential(void **state)
{
    (void)state;
    const double h = 1e-6;
    for (uint32_t trial = 0; trial < 50; ++trial) {
        double q[KIN_NJ], g[KIN_NJ];
        random_q(q);
        kin_data d;
        kin_forward(&kin_iiwa7, q, &d);
        kin_gravity(&kin_iiwa7, &d, g);
        for (uint32_t j = 0; j < KIN_NJ; ++j) {
            double qp[KIN_NJ], qm[KIN_NJ];
            q_plus_minus(q, j, h, qp, qm);
            kin_data dp, dm;
            kin_forward(&kin_iiwa7, qp, &dp);
            kin_forward(&kin_iiwa7, qm, &dm);
            const double num = (kin_potential(&kin_iiwa7, &dp) - kin_potential(&kin_iiwa7, &dm)) /
                               (2 * h);
            assert_near(g[j], num, 1e-6);
        }
    }
    /* upright arm: gravity acts along every z axis and through the y axes' offsets only via COMs;
     * A1 and A7 (vertical axes) never feel it */
    double q0[KIN_NJ] = {0}, g0[KIN_NJ];
    kin_data d0;
    kin_forward(&kin_iiwa7, q0, &d0);
    kin_gravity(&kin_iiwa7, &d0, g0);
    assert_near(g0[0], 0.0, 1e-12);
    assert_near(g0[6], 0.0, 1e-12);
}

/* Cholesky succeeds iff SPD (fixed size, no heap) */
static int spd(const double A[KIN_NJ][KIN_NJ], double *min_pivot)
{
    double L[KIN_NJ][KIN_NJ] = {{0}};
    *min_pivot = INFINITY;
    for (uint32_t i = 0; i < KIN_NJ; ++i) {
        for (uint32_t j = 0; j <= i; ++j) {
            double s = A[i][j];
            for (uint32_t k = 0; k < j; ++k) {
                s -= L[i][k] * L[j][k];
            }
            if (i == j) {
                if (s <= 0.0) {
                    return 0;
                }
                if (s < *min_pivot) {
                    *min_pivot = s;
                }
                L[i][i] = sqrt(s);
            } else {
                L[i][j] = s / L[j][j];
            }
        }
    }
    return 1;
}

static void test_mass_matrix_spd_and_energy(void **state)
{
    (void)state;
    const double h = 1e-6;
    for (uint32_t trial = 0; trial < 50; ++trial) {
        double q[KIN_NJ], M[KIN_NJ][KIN_NJ], qd[KIN_NJ];
        random_q(q);
        for (uint32_t j = 0; j < KIN_NJ; ++j) {
            qd[j] = xrng_range(&rng, -1.0, 1.0);
        }
        kin_data d;
        kin_forward(&kin_iiwa7, q, &d);
        kin_mass_matrix(&kin_iiwa7, &d, M);
        double piv;
        assert_true(spd(M, &piv));
        assert_true(piv > 1e-4);
        for (uint32_t i = 0; i < KIN_NJ; ++i) {
            for (uint32_t j = 0; j < KIN_NJ; ++j) {
                assert_true(M[i][j] == M[j][i]);
            }
        }
        /* kinetic energy 1/2 qd^T M qd from finite-difference link twists */
        double qp[KIN_NJ], qm[KIN_NJ];
        for (uint32_t j = 0; j < KIN_NJ; ++j) {
            qp[j] = q[j] + h * qd[j];
            qm[j] = q[j] - h * qd[j];
        }
        kin_data dp, dm;
        kin_forward(&kin_iiwa7, qp, &dp);
        kin_forward(&kin_iiwa7, qm, &dm);
        double ke = 0.0;
        for (uint32_t k = 1; k < KIN_NLINK; ++k) {
            const kin_inertial *in = &kin_iiwa7.link[k];
            double v[3], w[3], wl[3];
            for (uint32_t r = 0; r < 3; ++r) {
                v[r] = (dp.com_m[k][r] - dm.com_m[k][r]) / (2 * h);
            }
            omega_fd(dm.rot[k], dp.rot[k], d.rot[k], h, w);
            /* w in link axes: R^T w */
            for (uint32_t r = 0; r < 3; ++r) {
                wl[r] = d.rot[k][0][r] * w[0] + d.rot[k][1][r] * w[1] + d.rot[k][2][r] * w[2];
            }
            const double *t = in->inertia_kgm2;
            const double Iw[3] = {t[0] * wl[0] + t[3] * wl[1] + t[4] * wl[2],
                                  t[3] * wl[0] + t[1] * wl[1] + t[5] * wl[2],
                                  t[4] * wl[0] + t[5] * wl[1] + t[2] * wl[2]};
            ke += 0.5 * in->mass_kg * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) +
                  0.5 * (wl[0] * Iw[0] + wl[1] * Iw[1] + wl[2] * Iw[2]);
        }
        double qMq = 0.0;
        for (uint32_t i = 0; i < KIN_NJ; ++i) {
            for (uint32_t j = 0; j < KIN_NJ; ++j) {
                qMq += qd[i] * M[i][j] * qd[j];
            }
        }
        assert_near(0.5 * qMq, ke, 1e-6 * (1.0 + ke));
    }
}

static void test_limits_are_those_of_the_data_sheet(void **state)
{
    (void)state;
    const double deg = PI / 180.0;
    const double qmax[KIN_NJ] = {170, 120, 170, 120, 170, 120, 175};
    const double qdmax[KIN_NJ] = {98, 98, 100, 130, 140, 180, 180};
    const double taumax[KIN_NJ] = {176, 176, 110, 110, 110, 40, 40};
    for (uint32_t j = 0; j < KIN_NJ; ++j) {
        assert_near(kin_iiwa7.q_max_rad[j], qmax[j] * deg, 1e-12);
        assert_near(kin_iiwa7.q_min_rad[j], -qmax[j] * deg, 1e-12);
        assert_near(kin_iiwa7.qd_max_rad_s[j], qdmax[j] * deg, 1e-12);
        assert_near(kin_iiwa7.tau_max_nm[j], taumax[j], 1e-12);
    }
}

/* m_u at q of the point p_loc (link frame of `link`) along s_hat, all recomputed from q */
static double m_u_at(const double q[KIN_NJ], uint32_t link, const double p_loc[3],
                     const double s_hat[3])
{
    kin_data d;
    double mass[KIN_NJ][KIN_NJ], c[3], jc[3][KIN_NJ];
    kin_forward(&kin_iiwa7, q, &d);
    kin_mass_matrix(&kin_iiwa7, &d, mass);
    kin_frame_point(&d, link, p_loc, c);
    kin_jacp_point(&d, link, c, jc);
    return kin_effective_mass(&kin_iiwa7, (const double(*)[KIN_NJ])mass,
                              (const double(*)[KIN_NJ])jc, s_hat);
}

static void random_unit(double s[3])
{
    double n = 0.0;
    do {
        for (uint32_t i = 0; i < 3; ++i) s[i] = xrng_range(&rng, -1.0, 1.0);
        n = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    } while (!(n > 0.1 && n <= 1.0));
    for (uint32_t i = 0; i < 3; ++i) s[i] /= n;
}

/* The factored effective mass and the gradient's m_u are kin_effective_mass, bit for bit, at
 * random configurations, links 1..7, points and directions. */
static void test_effective_mass_factored_and_grad_value_are_the_wrapper(void **state)
{
    (void)state;
    for (uint32_t trial = 0; trial < 200; ++trial) {
        double q[KIN_NJ], s_hat[3], c[3], jc[3][KIN_NJ], mass[KIN_NJ][KIN_NJ], grad[KIN_NJ];
        random_q(q);
        const uint32_t link = 1u + xrng_below(&rng, KIN_NJ);
        const double p_loc[3] = {0.3 * urand() - 0.15, 0.3 * urand() - 0.15, 0.3 * urand() - 0.15};
        random_unit(s_hat);
        kin_data d;
        kin_forward(&kin_iiwa7, q, &d);
        kin_mass_matrix(&kin_iiwa7, &d, mass);
        kin_frame_point(&d, link, p_loc, c);
        kin_jacp_point(&d, link, c, jc);
        const double want = kin_effective_mass(&kin_iiwa7, (const double(*)[KIN_NJ])mass,
                                               (const double(*)[KIN_NJ])jc, s_hat);
        kin_mass_factor f;
        kin_mass_factorize(&kin_iiwa7, (const double(*)[KIN_NJ])mass, &f);
        const double got = kin_effective_mass_factored(&f, (const double(*)[KIN_NJ])jc, s_hat);
        const double got_g = kin_effective_mass_grad(&kin_iiwa7, &d, &f, link, c, s_hat, grad);
        assert_true(isfinite(want) && want > 0.0);
        if (!(got == want && got_g == want))
            fail_msg("link %u: factored %.17g, grad's %.17g, kin_effective_mass %.17g",
                     (unsigned)link, got, got_g, want);
    }
}

/* d m_u / dq against central differences of kin_effective_mass (h = 1e-6 rad; FK, M, the point
 * and J_c recomputed at q +- h e_l, s_hat fixed), at 50 random configurations, a point on each of
 * links 3..7 and four directions: relative error <= 1e-6 of the gradient's norm. */
static void test_effective_mass_grad_vs_finite_differences(void **state)
{
    (void)state;
    const double h = 1e-6;
    const double p_loc[KIN_NJ + 1u][3] = {
        [3] = {0.06, -0.04, 0.10}, [4] = {-0.05, 0.07, 0.03},  [5] = {0.04, 0.05, -0.08},
        [6] = {0.07, -0.02, 0.02}, [7] = {-0.03, -0.06, 0.05},
    };
    const double r3 = 1.0 / sqrt(3.0);
    const double dirs[4][3] = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, -1.0}, {r3, -r3, r3}};
    double worst = 0.0, lo = INFINITY, hi = 0.0;
    for (uint32_t trial = 0; trial < 50; ++trial) {
        double q[KIN_NJ], mass[KIN_NJ][KIN_NJ];
        random_q(q);
        kin_data d;
        kin_forward(&kin_iiwa7, q, &d);
        kin_mass_matrix(&kin_iiwa7, &d, mass);
        kin_mass_factor f;
        kin_mass_factorize(&kin_iiwa7, (const double(*)[KIN_NJ])mass, &f);
        for (uint32_t link = 3; link <= KIN_NJ; ++link) {
            double c[3];
            kin_frame_point(&d, link, p_loc[link], c);
            for (uint32_t s = 0; s < 4; ++s) {
                double grad[KIN_NJ], fd[KIN_NJ];
                const double m_u = kin_effective_mass_grad(&kin_iiwa7, &d, &f, link, c, dirs[s],
                                                           grad);
                assert_true(m_u == m_u_at(q, link, p_loc[link], dirs[s]));
                double gn = 0.0, en = 0.0;
                for (uint32_t l = 0; l < KIN_NJ; ++l) {
                    double qp[KIN_NJ], qm[KIN_NJ];
                    q_plus_minus(q, l, h, qp, qm);
                    fd[l] = (m_u_at(qp, link, p_loc[link], dirs[s]) -
                             m_u_at(qm, link, p_loc[link], dirs[s])) /
                            (2 * h);
                    gn += grad[l] * grad[l];
                    en += (grad[l] - fd[l]) * (grad[l] - fd[l]);
                }
                const double rel = sqrt(en) / sqrt(gn);
                if (!(rel <= 1e-6))
                    fail_msg("trial %u link %u dir %u: m_u %.6g kg, |grad| %.6g kg/rad, "
                             "|grad - fd| %.3g",
                             (unsigned)trial, (unsigned)link, (unsigned)s, m_u, sqrt(gn), sqrt(en));
                worst = fmax(worst, rel);
                lo = fmin(lo, m_u);
                hi = fmax(hi, m_u);
            }
        }
    }
    printf("  effective mass %.3g .. %.3g kg, gradient worst relative error %.3g\n", lo, hi, worst);
}

/* Where no joint moves the point along s_hat: INFINITY and a zero gradient. A point on A1's axis
 * (link 1) along z, and the flange of the stretched arm (q = 0) along z: every joint moves it
 * sideways only. */
static void test_effective_mass_grad_infinite_where_the_robot_cannot_push(void **state)
{
    (void)state;
    const double s_hat[3] = {0.0, 0.0, 1.0};
    const double q_bent[KIN_NJ] = {0.3, 0.5, 0, -1.5, 0, 1.0, 0}, q_up[KIN_NJ] = {0};
    const double on_a1[3] = {0.0, 0.0, 0.1}, flange[3] = {0.0, 0.0, 0.0};
    const struct {
        const double *q;
        uint32_t link, frame;
        const double *p_loc;
    } cases[] = {{q_bent, 1u, 1u, on_a1}, {q_up, KIN_NJ, KIN_FLANGE, flange}};
    for (uint32_t n = 0; n < 2; ++n) {
        kin_data d;
        double mass[KIN_NJ][KIN_NJ], c[3], grad[KIN_NJ];
        kin_forward(&kin_iiwa7, cases[n].q, &d);
        kin_mass_matrix(&kin_iiwa7, &d, mass);
        kin_mass_factor f;
        kin_mass_factorize(&kin_iiwa7, (const double(*)[KIN_NJ])mass, &f);
        kin_frame_point(&d, cases[n].frame, cases[n].p_loc, c);
        for (uint32_t l = 0; l < KIN_NJ; ++l) grad[l] = 1.0;
        const double m_u = kin_effective_mass_grad(&kin_iiwa7, &d, &f, cases[n].link, c, s_hat,
                                                   grad);
        assert_true(isinf(m_u) && m_u > 0.0);
        for (uint32_t l = 0; l < KIN_NJ; ++l) assert_true(grad[l] == 0.0);
        /* the same point along x can be pushed: finite (the case above is not trivially inf) */
        const double s_x[3] = {1.0, 0.0, 0.0};
        if (n == 1) {
            assert_true(
                isfinite(kin_effective_mass_grad(&kin_iiwa7, &d, &f, cases[n].link, c, s_x, grad)));
        }
    }
}

int main(void)
{
    xrng_seed(&rng, 1, 0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_q0_pose),
        cmocka_unit_test(test_known_bent_poses),
        cmocka_unit_test(test_jacobians_vs_finite_differences),
        cmocka_unit_test(test_gravity_is_gradient_of_potential),
        cmocka_unit_test(test_mass_matrix_spd_and_energy),
        cmocka_unit_test(test_limits_are_those_of_the_data_sheet),
        cmocka_unit_test(test_effective_mass_factored_and_grad_value_are_the_wrapper),
        cmocka_unit_test(test_effective_mass_grad_vs_finite_differences),
        cmocka_unit_test(test_effective_mass_grad_infinite_where_the_robot_cannot_push),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
