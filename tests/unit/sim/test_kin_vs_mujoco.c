/* The host's robot model (host/kin) against the plant's MuJoCo model: frame poses at random
 * configurations to 1e-6 m, gravity torques without the payload, and the effective mass at a
 * point along a direction against MuJoCo's mj_fullM / mj_solveM to 1e-6 relative. With the
 * payload the two differ: that is the disturbance the paper's accuracy case is about. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <cmocka.h>

#include "tests/unit/sim/sim_assert.h"

#include <mujoco/mujoco.h>

#include "common/xrng.h"
#include "host/kin/kin.h"

#define MODEL "build/gen/sim/iiwa7_cuffs.xml"

static mjModel *m;
static mjData *d;
static int body[KIN_NFRAME]; /* MuJoCo body of kin frames 0..7; flange via its site */
static int flange, payload;

static int setup(void **state)
{
    (void)state;
    char err[512];
    m = mj_loadXML(MODEL, NULL, err, sizeof err);
    if (!m) {
        fprintf(stderr, "%s: %s\n", MODEL, err);
        return -1;
    }
    d = mj_makeData(m);
    for (uint32_t i = 0; i < 8; i++) {
        char name[16];
        snprintf(name, sizeof name, "link%u", (unsigned)i);
        body[i] = mj_name2id(m, mjOBJ_BODY, name);
    }
    flange = mj_name2id(m, mjOBJ_SITE, "flange");
    payload = mj_name2id(m, mjOBJ_BODY, "payload");
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    mj_deleteData(d);
    mj_deleteModel(m);
    return 0;
}

static void random_q(xrng *r, double q[KIN_NJ])
{
    for (uint32_t j = 0; j < KIN_NJ; j++)
        q[j] = kin_iiwa7.q_min_rad[j] +
               xrng_uniform(r) * (kin_iiwa7.q_max_rad[j] - kin_iiwa7.q_min_rad[j]);
}

static void at(const double q[KIN_NJ])
{
    mj_resetData(m, d);
    for (uint32_t j = 0; j < KIN_NJ; j++) d->qpos[j] = q[j];
    mj_forward(m, d); /* qvel = 0: qfrc_bias is gravity alone */
}

static void test_forward_kinematics_matches_mujoco(void **state)
{
    (void)state;
    xrng r;
    xrng_seed(&r, 7, 0);
    kin_data kd;
    double worst = 0.0;
    for (int n = 0; n < 1000; n++) {
        double q[KIN_NJ];
        random_q(&r, q);
        at(q);
        kin_forward(&kin_iiwa7, q, &kd);
        for (uint32_t f = 0; f < KIN_NFRAME; f++) {
            const mjtNum *p = f < 8 ? d->xpos + 3 * body[f] : d->site_xpos + 3 * flange;
            const mjtNum *R = f < 8 ? d->xmat + 9 * body[f] : d->site_xmat + 9 * flange;
            for (int i = 0; i < 3; i++) {
                assert_near(kd.pos_m[f][i], p[i], 1e-6);
                worst = fmax(worst, fabs(kd.pos_m[f][i] - p[i]));
                for (int c = 0; c < 3; c++) assert_near(kd.rot[f][i][c], R[3 * i + c], 1e-9);
            }
        }
    }
    printf("  worst frame position difference %.3g m\n", worst);
}

static void test_gravity_matches_mujoco_without_payload(void **state)
{
    (void)state;
    const double mass0 = m->body_mass[payload];
    m->body_mass[payload] = 0.0;
    xrng r;
    xrng_seed(&r, 8, 0);
    kin_data kd;
    for (int n = 0; n < 500; n++) {
        double q[KIN_NJ], g[KIN_NJ];
        random_q(&r, q);
        at(q);
        kin_forward(&kin_iiwa7, q, &kd);
        kin_gravity(&kin_iiwa7, &kd, g);
        for (uint32_t j = 0; j < KIN_NJ; j++) assert_near(g[j], d->qfrc_bias[j], 1e-6);
    }
    /* with the payload the plant needs more torque than the controller's model knows of */
    m->body_mass[payload] = mass0;
    const double q[KIN_NJ] = {0, 0.5, 0, -1.5, 0, 1.0, 0};
    double g[KIN_NJ];
    at(q);
    kin_forward(&kin_iiwa7, q, &kd);
    kin_gravity(&kin_iiwa7, &kd, g);
    assert_true(fabs(d->qfrc_bias[1] - g[1]) > 0.5); /* 0.25 kg at ~0.5 m: ~1.2 Nm on A2 */
}

static void unit_vector(xrng *r, double v[3])
{
    double n;
    do {
        for (int i = 0; i < 3; i++) v[i] = 2.0 * xrng_uniform(r) - 1.0;
        n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    } while (n < 0.1 || n > 1.0);
    for (int i = 0; i < 3; i++) v[i] /= n;
}

/* m_u = 1 / (s^T J_c M^-1 J_c^T s) with MuJoCo's own M (links and armature, without payload:
 * the controller does not know it) and Jacobian, at random q, link, point and direction. */
static void test_effective_mass_matches_mujoco_without_payload(void **state)
{
    (void)state;
    /* the payload out of M: its mass and its inertia (a failed check below ends the test with
     * them zero; main runs this test last) */
    m->body_mass[payload] = 0.0;
    for (int i = 0; i < 3; i++) m->body_inertia[3 * payload + i] = 0.0;
    for (uint32_t j = 0; j < KIN_NJ; j++)
        assert_true(m->dof_armature[j] == kin_iiwa7.armature_kgm2[j]); /* the same drives */
    xrng r;
    xrng_seed(&r, 9, 0);
    kin_data kd;
    double worst = 0.0, lo = INFINITY, hi = 0.0;
    enum { NV_MAX = 64 };
    assert_true(m->nv <= NV_MAX);
    mjtNum jacp[3 * NV_MAX], u[NV_MAX], x[NV_MAX];
    for (int n = 0; n < 500; n++) {
        double q[KIN_NJ], s_hat[3], p_local[3], p_w[3], mass[KIN_NJ][KIN_NJ], jac[6][KIN_NJ];
        random_q(&r, q);
        const uint32_t link = 1u + (uint32_t)xrng_below(&r, KIN_NJ);
        for (int i = 0; i < 3; i++) p_local[i] = 0.3 * xrng_uniform(&r) - 0.15;
        unit_vector(&r, s_hat);
        at(q);
        kin_forward(&kin_iiwa7, q, &kd);
        kin_frame_point(&kd, link, p_local, p_w);
        kin_mass_matrix(&kin_iiwa7, &kd, mass);
        kin_jac_point(&kd, link, p_w, jac);
        const double m_u = kin_effective_mass(&kin_iiwa7, mass, (const double(*)[KIN_NJ])jac,
                                              s_hat);

        mj_jac(m, d, jacp, NULL, p_w, body[link]);
        for (int k = 0; k < m->nv; k++)
            u[k] = jacp[k] * s_hat[0] + jacp[m->nv + k] * s_hat[1] + jacp[2 * m->nv + k] * s_hat[2];
        mj_solveM(m, d, x, u, 1); /* qLD of mj_forward's mj_factorM */
        const double ref = 1.0 / mju_dot(u, x, m->nv);
        assert_true(isfinite(m_u) && m_u > 0.0);
        const double rel = fabs(m_u - ref) / ref;
        if (!(rel <= 1e-6))
            fail_msg("link %u: m_u %.9g kg, MuJoCo %.9g kg", (unsigned)link, m_u, ref);
        worst = fmax(worst, rel);
        lo = fmin(lo, ref);
        hi = fmax(hi, ref);
    }
    printf("  effective mass %.3g .. %.3g kg, worst relative difference %.3g\n", lo, hi, worst);
}

/* A direction no joint can push along (the base link's points do not move): no limit. */
static void test_effective_mass_infinite_where_the_robot_cannot_push(void **state)
{
    (void)state;
    const double q[KIN_NJ] = {0, 0.5, 0, -1.5, 0, 1.0, 0};
    kin_data kd;
    double mass[KIN_NJ][KIN_NJ], jac[6][KIN_NJ];
    kin_forward(&kin_iiwa7, q, &kd);
    kin_mass_matrix(&kin_iiwa7, &kd, mass);
    const double p_local[3] = {0.0, 0.0, 0.1}, s_hat[3] = {0.0, 0.0, 1.0};
    double p_w[3];
    kin_frame_point(&kd, 1, p_local, p_w); /* on link 1's axis: A1 moves it nowhere */
    kin_jac_point(&kd, 1, p_w, jac);
    assert_true(isinf(kin_effective_mass(&kin_iiwa7, mass, (const double(*)[KIN_NJ])jac, s_hat)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_effective_mass_infinite_where_the_robot_cannot_push),
        cmocka_unit_test(test_forward_kinematics_matches_mujoco),
        cmocka_unit_test(test_gravity_matches_mujoco_without_payload),
        cmocka_unit_test(test_effective_mass_matches_mujoco_without_payload),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
