/* host/safecfg: m_c of (10) against J_c^T s_hat, the closed-form J_mc of (13)-(19) against
 * numerical differentiation at random configurations (base as root for joints 1..i; flange held
 * fixed for joints i+1..n, by re-rooting the finite-difference poses on the flange), w2 and the
 * linear term of (12), the switch, and the hand-over from perception. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>

#include "common/xrng.h"
#include "host/safecfg/sc.h"
#include "tests/unit/kin/assert_near.h"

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

static void random_unit(double u[3])
{
    double n;
    do {
        for (int k = 0; k < 3; ++k) u[k] = xrng_range(&rng, -1.0, 1.0);
        n = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    } while (n < 0.1 || n > 1.0);
    u[0] /= n;
    u[1] /= n;
    u[2] /= n;
}

/* world -> local of frame f: R^T (p - o) */
static void to_local(const kin_data *d, uint32_t f, const double p[3], double out[3])
{
    double r[3] = {p[0] - d->pos_m[f][0], p[1] - d->pos_m[f][1], p[2] - d->pos_m[f][2]};
    for (uint32_t i = 0; i < 3; ++i) {
        out[i] = d->rot[f][0][i] * r[0] + d->rot[f][1][i] * r[1] + d->rot[f][2][i] * r[2];
    }
}

/* m_k = 1/2 (s . (z x (c - p)))^2 */
static double m_elem(const double z[3], const double p[3], const double c[3], const double s[3])
{
    const double r[3] = {c[0] - p[0], c[1] - p[1], c[2] - p[2]};
    const double j[3] = {z[1] * r[2] - z[2] * r[1], z[2] * r[0] - z[0] * r[2],
                         z[0] * r[1] - z[1] * r[0]};
    const double a = s[0] * j[0] + s[1] * j[1] + s[2] * j[2];
    return 0.5 * a * a;
}

/* m_c numerically at q: c fixed on `link` (c_loc in its frame), s fixed in the world. With
 * flange_root, all poses are first moved rigidly so the flange keeps its pose at q_ref (d_ref). */
static void m_numeric(const double q[KIN_NJ], uint32_t link, const double c_loc[3],
                      const double s[3], int flange_root, const kin_data *d_ref, double m[KIN_NJ])
{
    kin_data d;
    kin_forward(&kin_iiwa7, q, &d);
    /* T = T_f(ref) T_f(q)^-1: x -> R_ref R^T (x - o) + o_ref */
    double c[3];
    kin_frame_point(&d, link, c_loc, c);
    for (uint32_t k = 0; k < KIN_NJ; ++k) {
        double z[3], p[3], cc[3];
        memcpy(z, d.axis_w[k], sizeof z);
        memcpy(p, d.pos_m[k + 1u], sizeof p);
        memcpy(cc, c, sizeof cc);
        if (flange_root) {
            double zl[3], pl[3], cl[3];
            const double zero[3] = {0, 0, 0};
            double tmp[3];
            /* directions: R_ref R^T z */
            for (uint32_t i = 0; i < 3; ++i) {
                zl[i] = d.rot[KIN_FLANGE][0][i] * z[0] + d.rot[KIN_FLANGE][1][i] * z[1] +
                        d.rot[KIN_FLANGE][2][i] * z[2];
            }
            to_local(&d, KIN_FLANGE, p, pl);
            to_local(&d, KIN_FLANGE, c, cl);
            kin_frame_point(d_ref, KIN_FLANGE, zl, tmp);
            kin_frame_point(d_ref, KIN_FLANGE, zero, z);
            for (uint32_t i = 0; i < 3; ++i) {
                z[i] = tmp[i] - z[i];
            }
            kin_frame_point(d_ref, KIN_FLANGE, pl, p);
            kin_frame_point(d_ref, KIN_FLANGE, cl, cc);
        }
        m[k] = m_elem(z, p, cc, s);
    }
}

static void test_mc_matches_definition(void **state)
{
    (void)state;
    for (uint32_t trial = 0; trial < 30; ++trial) {
        double q[KIN_NJ], s[3], c_loc[3] = {0.1 * urand(), 0.1 * urand(), 0.2 * urand()}, c[3];
        random_q(q);
        random_unit(s);
        const uint32_t link = 1u + trial % 7u;
        kin_data d;
        kin_forward(&kin_iiwa7, q, &d);
        kin_frame_point(&d, link, c_loc, c);
        double m[KIN_NJ], J[KIN_NJ][KIN_NJ], jc[3][KIN_NJ];
        sc_manipulability(&d, link, c, s, m, J);
        kin_jacp_point(&d, link, c, jc);
        for (uint32_t k = 0; k < link; ++k) { /* (10): 1/2 (J_c^T s) o (J_c^T s) */
            const double a = jc[0][k] * s[0] + jc[1][k] * s[1] + jc[2][k] * s[2];
            assert_near(m[k], 0.5 * a * a, 1e-14);
        }
    }
}

static void test_jmc_vs_numerical(void **state)
{
    (void)state;
    const double h = 1e-6;
    for (uint32_t trial = 0; trial < 70; ++trial) {
        double q[KIN_NJ], s[3],
            c_loc[3] = {0.15 * urand() - 0.075, 0.15 * urand() - 0.075, 0.2 * urand()};
        random_q(q);
        random_unit(s);
        const uint32_t link = 1u + trial % 7u;
        kin_data d;
        kin_forward(&kin_iiwa7, q, &d);
        double c[3];
        kin_frame_point(&d, link, c_loc, c);
        double m[KIN_NJ], J[KIN_NJ][KIN_NJ];
        sc_manipulability(&d, link, c, s, m, J);

        double m0f[KIN_NJ], m0r[KIN_NJ];
        m_numeric(q, link, c_loc, s, 0, &d, m0f);
        m_numeric(q, link, c_loc, s, 1, &d, m0r);
        for (uint32_t k = 0; k < KIN_NJ; ++k) {
            assert_near(m[k], m0f[k], 1e-14);
            assert_near(m0r[k], m0f[k], 1e-12); /* re-rooting at q itself changes nothing */
        }
        double scale = 0.0;
        for (uint32_t l = 0; l < KIN_NJ; ++l) {
            double qp[KIN_NJ], qm[KIN_NJ], mpf[KIN_NJ], mmf[KIN_NJ], mpr[KIN_NJ], mmr[KIN_NJ];
            memcpy(qp, q, sizeof qp);
            memcpy(qm, q, sizeof qm);
            qp[l] += h;
            qm[l] -= h;
            m_numeric(qp, link, c_loc, s, 0, &d, mpf);
            m_numeric(qm, link, c_loc, s, 0, &d, mmf);
            m_numeric(qp, link, c_loc, s, 1, &d, mpr);
            m_numeric(qm, link, c_loc, s, 1, &d, mmr);
            for (uint32_t k = 0; k < KIN_NJ; ++k) {
                /* rows 1..i: base as root; rows i+1..n: flange as root (J'') */
                const double num = k < link ? (mpf[k] - mmf[k]) / (2 * h)
                                            : (mpr[k] - mmr[k]) / (2 * h);
                assert_near(J[k][l], num, 1e-8);
                scale += fabs(num);
            }
        }
        assert_true(scale > 1e-3); /* the check is not vacuous */
        /* block structure: J' only in columns 1..i, J'' only in i+1..n */
        for (uint32_t k = 0; k < KIN_NJ; ++k) {
            for (uint32_t l = 0; l < KIN_NJ; ++l) {
                if ((k < link) != (l < link)) {
                    assert_near(J[k][l], 0.0, 0.0);
                }
            }
        }
    }
}

static void test_weights_and_linear_term(void **state)
{
    (void)state;
    sc_settings st;
    sc_settings_default(&st);
    st.w2_gain = 0.2;
    st.w2_decay = 0.5;
    double w[KIN_NJ];
    sc_weights(&st, 3, w); /* contact on link 3: joints 3 and 4 most, then 2 and 5, ... */
    const double expect[KIN_NJ] = {0.05, 0.1, 0.2, 0.2, 0.1, 0.05, 0.025};
    for (uint32_t k = 0; k < KIN_NJ; ++k) {
        assert_near(w[k], expect[k], 1e-15);
    }
    sc_weights(&st, 7, w); /* at the TCP: joint 7 and (beyond the chain) nothing */
    assert_near(w[6], 0.2, 1e-15);
    assert_near(w[0], 0.2 * pow(0.5, 6), 1e-15);

    double q[KIN_NJ], s[3];
    random_q(q);
    random_unit(s);
    kin_data d;
    kin_forward(&kin_iiwa7, q, &d);
    const double c_loc[3] = {0.07, 0.0, 0.1};
    double c[3];
    kin_frame_point(&d, 5, c_loc, c);
    sc_result r;
    sc_compute(&st, &d, 5, c, s, &r);
    assert_int_equal(r.link, 5);
    double fnorm = 0.0;
    for (uint32_t l = 0; l < KIN_NJ; ++l) {
        double acc = 0.0;
        for (uint32_t k = 0; k < KIN_NJ; ++k) {
            acc += r.w2[k] * r.j_mc[k][l];
        }
        assert_near(r.f_lin[l], -acc, 1e-15);
        fnorm += r.f_lin[l] * r.f_lin[l];
    }
    assert_true(fnorm > 0.0);
    /* the base-rooted half: a small step along -f_lin (what minimising f^T qd prefers) raises
     * w2' . m' to first order */
    double qs[KIN_NJ], m_before = 0.0, m_after = 0.0;
    for (uint32_t k = 0; k < 5; ++k) {
        m_before += r.w2[k] * r.m_c[k];
    }
    sc_result r_fwd = r;
    for (uint32_t l = 0; l < KIN_NJ; ++l) {
        qs[l] = q[l] - 1e-4 * (l < 5 ? r_fwd.f_lin[l] : 0.0) / sqrt(fnorm);
    }
    kin_data d2;
    kin_forward(&kin_iiwa7, qs, &d2);
    double c2[3], m2[KIN_NJ], J2[KIN_NJ][KIN_NJ];
    kin_frame_point(&d2, 5, c_loc, c2);
    sc_manipulability(&d2, 5, c2, s, m2, J2);
    for (uint32_t k = 0; k < 5; ++k) {
        m_after += r.w2[k] * m2[k];
    }
    assert_true(m_after > m_before);
}

static void test_switch_and_no_contact(void **state)
{
    (void)state;
    sc_settings st;
    sc_settings_default(&st);
    double q[KIN_NJ];
    random_q(q);
    kin_data d;
    kin_forward(&kin_iiwa7, q, &d);
    const double c[3] = {0.1, 0.1, 0.8}, s[3] = {1.0, 0.0, 0.0};
    sc_result r;
    st.enabled = 0;
    sc_compute(&st, &d, 4, c, s, &r);
    for (uint32_t k = 0; k < KIN_NJ; ++k) {
        assert_near(r.f_lin[k], 0.0, 0.0);
        assert_near(r.m_c[k], 0.0, 0.0);
    }
    st.enabled = 1;
    sc_compute(&st, &d, 0, c, s, &r);
    for (uint32_t k = 0; k < KIN_NJ; ++k) {
        assert_near(r.f_lin[k], 0.0, 0.0);
    }
}

/* Perception at one pose with an empty cloud: the two hand-over tests add their obstacle
 * (perc_cloud_add_point, then perc_closest) to it. */
typedef struct {
    perc_settings ps;
    perc_model pm;
    double q[KIN_NJ];
    kin_data d;
    perc_cloud pc;
    perc_result pr;
} perc_rig;

static void perc_rig_init(perc_rig *g)
{
    static const double Q[KIN_NJ] = {0.3, 0.5, -0.2, -1.0, 0.4, 0.8, 0.1};
    perc_settings_default(&g->ps);
    perc_model_init(&g->pm);
    memcpy(g->q, Q, sizeof g->q);
    kin_forward(&kin_iiwa7, g->q, &g->d);
    perc_cloud_begin(&g->pm, &g->d, &g->pc);
    perc_closest(&g->ps, &g->pm, &g->d, &g->pc, &g->pr);
}

static void test_from_perception(void **state)
{
    (void)state;
    sc_settings st;
    sc_settings_default(&st);
    static perc_rig g; /* large: off the (ASan-instrumented) stack */
    perc_rig_init(&g);
    sc_result r;
    sc_from_perception(&st, &g.d, &g.pr, &r);
    assert_int_equal(r.link, 0);
    /* an obstacle 0.1 m beside link 4's capsule middle */
    const double mid_l[3] = {0.17, -0.0105, 0.1};
    double p[3];
    kin_frame_point(&g.d, 4, mid_l, p);
    perc_cloud_add_point(&g.pc, p);
    perc_closest(&g.ps, &g.pm, &g.d, &g.pc, &g.pr);
    sc_from_perception(&st, &g.d, &g.pr, &r);
    assert_int_equal(r.link, g.pr.nearest_link);
    assert_int_equal(r.link, 4);
    sc_result direct;
    sc_compute(&st, &g.d, 4, g.pr.link[3].c_w, g.pr.link[3].s_hat, &direct);
    for (uint32_t k = 0; k < KIN_NJ; ++k) {
        assert_near(r.f_lin[k], direct.f_lin[k], 0.0);
    }
}

/* SC_OBJ_EFFECTIVE_MASS: the term is mu_gain x d ln(m_u)/dq of kin_effective_mass_grad at the
 * nearest link's closest point, so a small step of q along -f lowers m_u (the QP minimises
 * f'qd); m_c stays computed for telemetry; no contact or disabled gives a zero term; the rate
 * limit is the objective's own: a bound on the change of q̇_des. */
static void test_effective_mass_objective(void **state)
{
    (void)state;
    sc_settings st;
    sc_settings_default(&st);
    st.objective = SC_OBJ_EFFECTIVE_MASS;
    assert_string_equal(sc_objective_name(st.objective), "effective_mass");
    assert_string_equal(sc_objective_name(SC_OBJ_MANIPULABILITY), "manipulability");
    static perc_rig g; /* large: off the (ASan-instrumented) stack */
    perc_rig_init(&g);
    double mass[KIN_NJ][KIN_NJ];
    kin_mass_matrix(&kin_iiwa7, &g.d, mass);
    kin_mass_factor f;
    kin_mass_factorize(&kin_iiwa7, (const double(*)[KIN_NJ])mass, &f);
    sc_result r;
    sc_from_perception(&st, &g.d, &g.pr, &r);
    sc_mass_from_perception(&st, &kin_iiwa7, &g.d, &f, &g.pr, &r);
    assert_true(isnan(r.m_u_kg));
    for (uint32_t k = 0; k < KIN_NJ; ++k) assert_true(r.f_lin[k] == 0.0);

    const double mid_l[3] = {0.17, -0.0105, 0.1}; /* 0.1 m beside link 4's capsule */
    double p[3];
    kin_frame_point(&g.d, 4, mid_l, p);
    perc_cloud_add_point(&g.pc, p);
    perc_closest(&g.ps, &g.pm, &g.d, &g.pc, &g.pr);
    sc_from_perception(&st, &g.d, &g.pr, &r);
    double m_c_sum = 0.0;
    for (uint32_t k = 0; k < KIN_NJ; ++k) m_c_sum += r.m_c[k];
    sc_mass_from_perception(&st, &kin_iiwa7, &g.d, &f, &g.pr, &r);
    assert_int_equal(r.link, 4);
    double m_c_after = 0.0, fn = 0.0;
    for (uint32_t k = 0; k < KIN_NJ; ++k) m_c_after += r.m_c[k];
    assert_near(m_c_after, m_c_sum, 0.0); /* m_c kept for telemetry */
    double grad[KIN_NJ];
    const double m_u = kin_effective_mass_grad(&kin_iiwa7, &g.d, &f, 4, g.pr.link[3].c_w,
                                               g.pr.link[3].s_hat, grad);
    assert_near(r.m_u_kg, m_u, 0.0);
    assert_near(r.m_u_kg,
                kin_effective_mass(&kin_iiwa7, (const double(*)[KIN_NJ])mass,
                                   (const double(*)[KIN_NJ])g.pr.link[3].jc, g.pr.link[3].s_hat),
                1e-12 * m_u);
    for (uint32_t k = 0; k < KIN_NJ; ++k) {
        assert_near(r.f_lin[k], st.mu_gain * grad[k] / m_u, 1e-15);
        fn += r.f_lin[k] * r.f_lin[k];
    }
    assert_true(fn > 0.0);
    /* a step along -f lowers m_u (c fixed on link 4, s_hat fixed) */
    double c_loc[3], q2[KIN_NJ], jac[6][KIN_NJ];
    to_local(&g.d, 4, g.pr.link[3].c_w, c_loc);
    for (uint32_t k = 0; k < KIN_NJ; ++k) q2[k] = g.q[k] - 1e-3 * r.f_lin[k] / sqrt(fn);
    kin_data d2;
    kin_forward(&kin_iiwa7, q2, &d2);
    double mass2[KIN_NJ][KIN_NJ], c2[3];
    kin_mass_matrix(&kin_iiwa7, &d2, mass2);
    kin_frame_point(&d2, 4, c_loc, c2);
    kin_jac_point(&d2, 4, c2, jac);
    const double m_u2 = kin_effective_mass(&kin_iiwa7, (const double(*)[KIN_NJ])mass2,
                                           (const double(*)[KIN_NJ])jac, g.pr.link[3].s_hat);
    assert_true(m_u2 < m_u);
    /* switched off: a zero term */
    st.enabled = 0;
    sc_mass_from_perception(&st, &kin_iiwa7, &g.d, &f, &g.pr, &r);
    for (uint32_t k = 0; k < KIN_NJ; ++k) assert_true(r.f_lin[k] == 0.0);
    /* the rate limit: qdd_max x w1_min x dt per element, whatever the objective */
    st.enabled = 1;
    double f_lin[KIN_NJ], f_app[KIN_NJ] = {0};
    for (uint32_t k = 0; k < KIN_NJ; ++k) f_lin[k] = 1.0;
    sc_gate_step(&st, 0.0, f_lin, 1e-3, f_app);
    assert_near(f_app[0], st.qdd_max_rad_s2 * st.w1_min * 1e-3, 1e-18);
}

int main(void)
{
    xrng_seed(&rng, 1, 0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mc_matches_definition),
        cmocka_unit_test(test_jmc_vs_numerical),
        cmocka_unit_test(test_weights_and_linear_term),
        cmocka_unit_test(test_switch_and_no_contact),
        cmocka_unit_test(test_from_perception),
        cmocka_unit_test(test_effective_mass_objective),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
