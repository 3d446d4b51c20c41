/* Consistency of sim/models/iiwa7.xml (as built with the cuffs) with the published numbers of
 * docs/CONVENTIONS.md and ../shared/robot/iiwa7.md, and with proto/cuffs.json.
 * Forward kinematics is checked against the DH table (an independent oracle). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <cmocka.h>

#include "tests/unit/sim/sim_assert.h"

#include <mujoco/mujoco.h>

#include "cuff_geom.h"
#include "common/xrng.h"

#define MODEL "build/gen/sim/iiwa7_cuffs.xml"
#define D2R   0.017453292519943295
#define PI_   3.14159265358979323846

static mjModel *m;
static mjData *d;

/* docs/CONVENTIONS.md */
static const double ORIGIN[8][3] = {{0, 0, 0.1475},      {0, -0.0105, 0.1925}, {0, 0.0105, 0.2075},
                                    {0, 0.0105, 0.1925}, {0, -0.0105, 0.2075}, {0, -0.0707, 0.1925},
                                    {0, 0.0707, 0.091},  {0, 0, 0.035}};
static const double AXIS[7][3] = {{0, 0, 1}, {0, 1, 0}, {0, 0, 1}, {0, -1, 0},
                                  {0, 0, 1}, {0, 1, 0}, {0, 0, 1}};
static const double MASS[8] = {4.855658, 3.394011, 4.031991, 3.394011,
                               4.031989, 1.529239, 2.403626, 0.259474};
static const double COM[8][3] = {{-0.012857, 0, 0.069964}, {0, -0.034819, 0.123299},
                                 {0, 0.039793, 0.086944},  {0, 0.034819, 0.123299},
                                 {0, -0.039793, 0.086944}, {0, -0.029824, 0.076267},
                                 {0, 0.07102, 0.00495},    {3e-06, -2e-06, 0.013782}};
/* ixx iyy izz iyz (ixy = 0; ixz = 0 except link 0) */
static const double INERTIA[8][4] = {
    {0.017839, 0.022294, 0.021334, 0},         {0.021383, 0.020403, 0.007563, 0.003797},
    {0.031697, 0.03008, 0.009666, 0.005889},   {0.021383, 0.020403, 0.007563, -0.003797},
    {0.031695, 0.030079, 0.009665, -0.005889}, {0.008485, 0.007136, 0.003848, 0.002806},
    {0.007067, 0.006804, 0.004629, 0.000311},  {0.000171, 0.000171, 0.000299, 0}};
static const double RANGE_DEG[7] = {170, 120, 170, 120, 170, 120, 175};
static const double TORQUE_NM[7] = {176, 176, 110, 110, 110, 40, 40};

static int setup(void **state)
{
    (void)state;
    char err[512];
    m = mj_loadXML(MODEL, NULL, err, sizeof err);
    if (!m) {
        fprintf(stderr, "cannot load %s: %s\n", MODEL, err);
        return -1;
    }
    d = mj_makeData(m);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    mj_deleteData(d);
    mj_deleteModel(m);
    return 0;
}

static int body(int link)
{
    char name[16];
    snprintf(name, sizeof name, "link%d", link);
    const int id = mj_name2id(m, mjOBJ_BODY, name);
    assert_true(id >= 0);
    return id;
}

static void test_loads_with_7_torque_joints(void **state)
{
    (void)state;
    assert_int_equal(m->nq, 7);
    assert_int_equal(m->nv, 7);
    assert_int_equal(m->nu, 7);
    assert_int_equal(m->nsite, (int)CUFF_MODULES_TOTAL + 1); /* + flange */
}

static void test_link_origins_and_axes(void **state)
{
    (void)state;
    for (int l = 1; l <= 7; l++) {
        const int b = body(l);
        for (int i = 0; i < 3; i++) assert_near(m->body_pos[3 * b + i], ORIGIN[l - 1][i], 1e-12);
        assert_near(m->body_quat[4 * b], 1.0, 1e-12); /* no rotation at q = 0 */
        const int j = m->body_jntadr[b];
        assert_int_equal(m->body_jntnum[b], 1);
        for (int i = 0; i < 3; i++) assert_near(m->jnt_axis[3 * j + i], AXIS[l - 1][i], 1e-12);
    }
    mj_resetData(m, d);
    mj_forward(m, d);
    const int fl = mj_name2id(m, mjOBJ_SITE, "flange");
    assert_near(d->site_xpos[3 * fl + 2], 1.266, 1e-12);
}

static void test_masses_and_inertias(void **state)
{
    (void)state;
    double total = 0.0;
    for (int l = 0; l <= 7; l++) {
        const int b = body(l);
        assert_near(m->body_mass[b], MASS[l], 1e-9);
        for (int i = 0; i < 3; i++) assert_near(m->body_ipos[3 * b + i], COM[l][i], 1e-12);
        /* MuJoCo stores principal moments and axes: rebuild the full tensor R diag(I) R^T. */
        double R[9], I[9] = {0};
        mju_quat2Mat(R, m->body_iquat + 4 * b);
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                for (int k = 0; k < 3; k++)
                    I[3 * r + c] += R[3 * r + k] * m->body_inertia[3 * b + k] * R[3 * c + k];
        assert_near(I[0], INERTIA[l][0], 1e-9);
        assert_near(I[4], INERTIA[l][1], 1e-9);
        assert_near(I[8], INERTIA[l][2], 1e-9);
        assert_near(I[5], INERTIA[l][3], 1e-9);
        assert_near(I[1], 0.0, 1e-9);
        assert_near(I[2], l == 0 ? 0.000781 : 0.0, 1e-9);
        total += MASS[l];
        printf("  link %d: %.6f kg\n", l, m->body_mass[b]);
    }
    const int pb = mj_name2id(m, mjOBJ_BODY, "payload");
    assert_near(m->body_mass[pb], 0.25, 1e-12);
    /* offset COM: the controller's model (which has none) must see a real disturbance */
    assert_true(hypot(m->body_ipos[3 * pb], m->body_ipos[3 * pb + 1]) > 0.01);
    assert_near(mj_getTotalmass(m), total + 0.25, 1e-9);
    printf("  arm %.6f kg (links 1..7 %.6f kg), with payload %.6f kg\n", total, total - MASS[0],
           mj_getTotalmass(m));
}

static void test_joint_ranges_and_torque_limits(void **state)
{
    (void)state;
    for (int j = 0; j < 7; j++) {
        assert_true(m->jnt_limited[j]);
        assert_near(m->jnt_range[2 * j], -RANGE_DEG[j] * D2R, 1e-12);
        assert_near(m->jnt_range[2 * j + 1], RANGE_DEG[j] * D2R, 1e-12);
        assert_int_equal(m->actuator_trntype[j], mjTRN_JOINT);
        assert_int_equal(m->actuator_trnid[2 * j], j);
        assert_near(m->actuator_gear[6 * j], 1.0, 0.0);
        assert_true(m->actuator_ctrllimited[j] && m->actuator_forcelimited[j]);
        assert_near(m->actuator_ctrlrange[2 * j + 1], TORQUE_NM[j], 0.0);
        assert_near(m->actuator_ctrlrange[2 * j], -TORQUE_NM[j], 0.0);
        assert_near(m->actuator_forcerange[2 * j + 1], TORQUE_NM[j], 0.0);
        assert_near(m->actuator_forcerange[2 * j], -TORQUE_NM[j], 0.0);
        /* modest joint losses */
        assert_true(m->dof_damping[j] > 0.0 && m->dof_damping[j] <= 2.0);
        assert_true(m->dof_frictionloss[j] > 0.0 && m->dof_frictionloss[j] <= 1.0);
    }
}

static void test_cuff_sites_match_description(void **state)
{
    (void)state;
    for (uint32_t c = 0; c < CUFF_COUNT; c++) {
        char name[32];
        snprintf(name, sizeof name, "cuff%u", (unsigned)CUFF_DESC[c].cuff);
        const int g = mj_name2id(m, mjOBJ_GEOM, name);
        assert_true(g >= 0);
        assert_int_equal(m->geom_bodyid[g], body(CUFF_DESC[c].link));
        assert_int_equal(m->geom_type[g], mjGEOM_CYLINDER);
        assert_near(m->geom_size[3 * g], CUFF_GEOM[c].radius_m, 1e-12);
        for (uint32_t k = 0; k < CUFF_DESC[c].module_count; k++) {
            snprintf(name, sizeof name, "cuff%u_m%u", (unsigned)CUFF_DESC[c].cuff, (unsigned)k);
            const int s = mj_name2id(m, mjOBJ_SITE, name);
            assert_true(s >= 0);
            assert_int_equal(m->site_bodyid[s], body(CUFF_DESC[c].link));
            const cuff_module_geom *mg = &CUFF_GEOM[c].modules[k];
            double z[3];
            const double ez[3] = {0, 0, 1};
            mju_rotVecQuat(z, ez, m->site_quat + 4 * s);
            for (int i = 0; i < 3; i++) {
                assert_near(m->site_pos[3 * s + i], mg->pos_m[i], 1e-12);
                assert_near(z[i], mg->dir[i], 1e-9);
            }
            /* the module sits on the cuff's surface, inside its axial extent */
            const double zc = m->geom_pos[3 * g + 2], hh = m->geom_size[3 * g + 1];
            assert_true(fabs(mg->pos_m[2] - zc) < hh);
        }
    }
}

/* Standard DH, all a = 0 (../shared/robot/iiwa7.md); joint 4 turns the other way there. */
static void dh_forward(const double q[7], double T[16], double pts[7][3])
{
    static const double DH_D[7] = {0.34, 0, 0.4, 0, 0.4, 0, 0.126};
    static const double DH_ALPHA[7] = {-PI_ / 2, PI_ / 2, -PI_ / 2, PI_ / 2, -PI_ / 2, PI_ / 2, 0};
    double A[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    for (int i = 0; i < 7; i++) {
        const double th = i == 3 ? -q[i] : q[i];
        const double ct = cos(th), st = sin(th), ca = cos(DH_ALPHA[i]), sa = sin(DH_ALPHA[i]);
        const double Ti[16] = {ct, -st * ca, st * sa, 0,       st, ct * ca, -ct * sa, 0,
                               0,  sa,       ca,      DH_D[i], 0,  0,       0,        1};
        double B[16] = {0};
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++)
                for (int k = 0; k < 4; k++) B[4 * r + c] += A[4 * r + k] * Ti[4 * k + c];
        for (int k = 0; k < 16; k++) A[k] = B[k];
        pts[i][0] = A[3], pts[i][1] = A[7], pts[i][2] = A[11];
    }
    for (int k = 0; k < 16; k++) T[k] = A[k];
}

static void test_forward_kinematics_matches_dh_oracle(void **state)
{
    (void)state;
    xrng r;
    xrng_seed(&r, 42, 0);
    const int fl = mj_name2id(m, mjOBJ_SITE, "flange");
    for (int n = 0; n < 500; n++) {
        double q[7];
        for (int j = 0; j < 7; j++) q[j] = (2.0 * xrng_uniform(&r) - 1.0) * RANGE_DEG[j] * D2R;
        mj_resetData(m, d);
        for (int j = 0; j < 7; j++) d->qpos[j] = q[j];
        mj_kinematics(m, d);
        double T[16], pts[7][3];
        dh_forward(q, T, pts);
        for (int i = 0; i < 3; i++) {
            assert_near(d->site_xpos[3 * fl + i], T[4 * i + 3], 1e-6);
            for (int c = 0; c < 3; c++)
                assert_near(d->site_xmat[9 * fl + 3 * i + c], T[4 * i + c], 1e-9);
        }
        /* DH origins 1, 3, 5 (shoulder, elbow, wrist) lie on the axes of A2, A4, A6. */
        for (int k = 1; k <= 5; k += 2) {
            const mjtNum *a = d->xanchor + 3 * k, *u = d->xaxis + 3 * k;
            double w[3], t = 0.0, dist2 = 0.0;
            for (int i = 0; i < 3; i++) w[i] = pts[k - 1][i] - a[i], t += w[i] * u[i];
            for (int i = 0; i < 3; i++) dist2 += (w[i] - t * u[i]) * (w[i] - t * u[i]);
            assert_true(sqrt(dist2) < 1e-6);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_loads_with_7_torque_joints),
        cmocka_unit_test(test_link_origins_and_axes),
        cmocka_unit_test(test_masses_and_inertias),
        cmocka_unit_test(test_joint_ranges_and_torque_limits),
        cmocka_unit_test(test_cuff_sites_match_description),
        cmocka_unit_test(test_forward_kinematics_matches_dh_oracle),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
