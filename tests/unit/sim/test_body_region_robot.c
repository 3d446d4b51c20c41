/* Issue 13 item 2, the robot: the iiwa in the plant (sim/plant/plant.h, the body-region model)
 * strikes a transient ISO/TS 15066 body-region surrogate with a cuff, the contact point moving
 * at v along the contact normal s, and the peak force in the region's spring is checked against
 * the two-body closed form F = v sqrt(mu k), mu = (1/m_H + 1/m_R)^-1, with m_R = the controller's
 * effective mass at the contact point along s (host/kin kin_effective_mass, issue 13 item 3):
 * within 20 %. Prints the table docs/plant.md shows ("The robot against the closed form").
 *
 * The strike: the arm starts at rest, a computed-torque run-up (MuJoCo's M and bias, PD on the
 * joint-space path) brings it to q_c with qd_c, the minimum-norm joint velocity with
 * J_c(q_c) qd_c = v s (the contact point moves along s only, no tangential slip at first
 * touch); from the first contact on, the torque is the controller model's gravity alone: no
 * joint stiffness or damping acts through the ~10 ms of the impact, so the arm along s is the
 * free mass m_u the two-body model assumes. The plant keeps its own joint damping and friction.
 * The payload is removed (payload_mass_kg = 0): m_u is the controller's (it never knows the
 * payload), so the plant's arm is then the arm m_u describes. The last test puts the payload back
 * at the tool and reports what the controller's m_u misses. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "tests/unit/sim/plant_fixture.h"
#include "tests/unit/sim/sim_assert.h"

#include "body_regions.h"
#include "host/kin/kin.h"

#define TOL      0.20
#define SKIN_R_M 0.04  /* the surrogate's sphere */
#define T_RAMP_S 0.15  /* run-up: cosine velocity ramp from rest ... */
#define T_COAST  0.05  /* ... then constant qd_c until q_c */
#define KP_NM    300.0 /* run-up PD about the path (Nm/rad, Nm s/rad) */
#define KD_NM    30.0
#define DEG      0.017453292519943295

/* One robot point: a cuff (MuJoCo geom on a link) at pose q_deg, struck on its side along s. */
typedef struct {
    const char *name;
    const char *geom;
    uint32_t link;
    double q_deg[KIN_NJ];
    double s_want[3]; /* desired direction; its part normal to the cuff's axis is used */
} robot_point;

/* Tool down, flange at (0.600, 0, 0.360) m (A1 = A3 = A5 = A7 = 0, the arm in the x-z plane):
 * the impact scenario's pose region, elbow well bent (A4 -79 deg), away from every singularity. */
#define POSE_TOOL_DOWN                      \
    {                                       \
        0, 36.847, 0, -78.953, 0, 64.200, 0 \
    }

static const robot_point POINTS[] = {
    {"cuff3 +x (tool)", "cuff3", 7, POSE_TOOL_DOWN, {1, 0, 0}},
    {"cuff2 +y (forearm)", "cuff2", 5, POSE_TOOL_DOWN, {0, 1, 0}},
    {"cuff1 +y (upper arm)", "cuff1", 3, POSE_TOOL_DOWN, {0, 1, 0}},
};
#define N_POINTS (sizeof POINTS / sizeof POINTS[0])

typedef struct {
    double p_c[3], s[3]; /* contact point on the cuff at q_c (world), unit normal */
    double q_c[KIN_NJ], qd_c[KIN_NJ];
} strike_plan;

typedef struct {
    double v_m_s;     /* s^T J_c qd one step before the first contact */
    double v_t_m_s;   /* the contact point's speed normal to s then (slip) */
    double m_u_kg;    /* the controller's effective mass there (host/kin) */
    double m_mj_kg;   /* the same from the plant's MuJoCo M (payload included when present) */
    double f_peak_n;  /* first peak of the region's spring force */
    double cos_n;     /* |cos| of contact normal vs s at first contact */
    int32_t link;     /* robot link of the contact */
    uint32_t n_multi; /* steps with more than one robot contact point */
} strike_result;

static double det3(const double a[3][3])
{
    return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
           a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
           a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
}

static void mat3_solve(const double a[3][3], const double b[3], double x[3])
{
    const double det = det3(a);
    for (int c = 0; c < 3; c++) {
        double t[3][3];
        memcpy(t, a, sizeof t);
        for (int r = 0; r < 3; r++) t[r][c] = b[r];
        x[c] = (t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[2][1]) -
                t[0][1] * (t[1][0] * t[2][2] - t[1][2] * t[2][0]) +
                t[0][2] * (t[1][0] * t[2][1] - t[1][1] * t[2][0])) /
               det;
    }
}

/* Contact point and normal of point rp at its pose, and qd_c = J^T (J J^T)^-1 v s. */
static strike_plan plan(const robot_point *rp, double v)
{
    strike_plan pl;
    const mjModel *m = plant_mj_model(p);
    const int g = mj_name2id(m, mjOBJ_GEOM, rp->geom);
    assert_true(g >= 0 && m->geom_bodyid[g] == plant_mj_link_body(p, rp->link));
    assert_int_equal(m->geom_type[g], mjGEOM_CYLINDER);
    assert_near(m->geom_quat[4 * g], 1.0, 1e-12); /* axis = the link's z */
    for (uint32_t j = 0; j < KIN_NJ; j++) pl.q_c[j] = rp->q_deg[j] * DEG;
    kin_data kd;
    kin_forward(&kin_iiwa7, pl.q_c, &kd);
    double centre[3], axis[3], sn = 0.0;
    kin_frame_point(&kd, rp->link, m->geom_pos + 3 * g, centre);
    for (int i = 0; i < 3; i++) axis[i] = kd.rot[rp->link][i][2];
    const double sa = rp->s_want[0] * axis[0] + rp->s_want[1] * axis[1] + rp->s_want[2] * axis[2];
    for (int i = 0; i < 3; i++) {
        pl.s[i] = rp->s_want[i] - sa * axis[i];
        sn += pl.s[i] * pl.s[i];
    }
    assert_true(sn > 0.25); /* the side of the cuff faces s */
    for (int i = 0; i < 3; i++) {
        pl.s[i] /= sqrt(sn);
        pl.p_c[i] = centre[i] + m->geom_size[3 * g] * pl.s[i];
    }
    double jc[3][KIN_NJ], jjt[3][3], y[3];
    kin_jacp_point(&kd, rp->link, pl.p_c, jc);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            jjt[r][c] = 0.0;
            for (uint32_t j = 0; j < KIN_NJ; j++) jjt[r][c] += jc[r][j] * jc[c][j];
        }
    const double tr = jjt[0][0] + jjt[1][1] + jjt[2][2];
    if (det3((const double(*)[3])jjt) > 1e-6 * tr * tr * tr) {
        const double b[3] = {v * pl.s[0], v * pl.s[1], v * pl.s[2]};
        mat3_solve((const double(*)[3])jjt, b, y);
    } else {
        /* J_c of rank 2 (a link-3 point: A1..A3 meet at the shoulder, a spherical joint; the
         * point cannot move along the line to the shoulder): the minimum-norm qd with
         * s^T J_c qd = v, the point then also slides (v_t) */
        double sws = 0.0;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) sws += pl.s[r] * jjt[r][c] * pl.s[c];
        for (int i = 0; i < 3; i++) y[i] = v * pl.s[i] / sws;
    }
    for (uint32_t j = 0; j < KIN_NJ; j++)
        pl.qd_c[j] = jc[0][j] * y[0] + jc[1][j] * y[1] + jc[2][j] * y[2];
    return pl;
}

/* The run-up path: at rest at t = 0, q_c with qd_c at T_RAMP_S + T_COAST. */
static void path(const strike_plan *pl, double t, double q[KIN_NJ], double qd[KIN_NJ],
                 double qdd[KIN_NJ])
{
    const double w = 3.141592653589793 / T_RAMP_S, t_c = T_RAMP_S + T_COAST;
    /* position along the path relative to q_c, in units of qd_c (s) */
    double x, xd, xdd;
    if (t < T_RAMP_S) {
        x = 0.5 * (t - sin(w * t) / w) - (0.5 * T_RAMP_S + T_COAST);
        xd = 0.5 * (1.0 - cos(w * t));
        xdd = 0.5 * w * sin(w * t);
    } else {
        x = t - t_c;
        xd = 1.0;
        xdd = 0.0;
    }
    for (uint32_t j = 0; j < KIN_NJ; j++) {
        q[j] = pl->q_c[j] + x * pl->qd_c[j];
        qd[j] = xd * pl->qd_c[j];
        qdd[j] = xdd * pl->qd_c[j];
    }
}

/* m_u at point c on link along s: the controller's model, or the plant's MuJoCo M (links,
 * armature and whatever payload the plant carries) when mj is set. */
static double effective_mass(const double q[KIN_NJ], uint32_t link, const double c[3],
                             const double s[3], int mj)
{
    kin_data kd;
    double mass[KIN_NJ][KIN_NJ], jc[3][KIN_NJ];
    kin_forward(&kin_iiwa7, q, &kd);
    kin_jacp_point(&kd, link, c, jc);
    if (!mj) {
        kin_mass_matrix(&kin_iiwa7, &kd, mass);
    } else {
        const mjModel *m = plant_mj_model(p);
        const mjData *d = plant_mj_data(p);
        enum { NV_MAX = 64 };
        assert_true(m->nv <= NV_MAX);
        static mjtNum full[NV_MAX * NV_MAX];
        mj_fullM(m, full, d->qM);
        /* kin_effective_mass adds the armature: hand it MuJoCo's M without */
        for (uint32_t r = 0; r < KIN_NJ; r++)
            for (uint32_t k = 0; k < KIN_NJ; k++)
                mass[r][k] = full[r * (uint32_t)m->nv + k] - (r == k ? m->dof_armature[r] : 0.0);
    }
    return kin_effective_mass(&kin_iiwa7, mass, (const double(*)[KIN_NJ])jc, s);
}

static strike_result strike(const robot_point *rp, const body_region *r, double v,
                            double payload_kg, double phase)
{
    strike_plan pl = plan(rp, v);
    scen_scenario *sc = &sf.world;
    scen_defaults(sc);
    snprintf(sc->name, sizeof sc->name, "body_region_robot");
    sc->tau_noise_nm = 0.0;
    sc->payload_mass_kg = payload_kg;
    double q[KIN_NJ], qd[KIN_NJ], qdd[KIN_NJ];
    path(&pl, 0.0, q, qd, qdd);
    for (uint32_t j = 0; j < KIN_NJ; j++) sc->q0_rad[j] = q[j];
    sc->n_obst = 1;
    scen_obstacle *o = &sc->obst[0];
    o->shape = SCEN_SHAPE_SPHERE;
    o->n_size = 1;
    o->size_m[0] = SKIN_R_M;
    o->body_region = (int32_t)(r - BODY_REGIONS) + 1;
    o->contact = SCEN_CONTACT_TRANSIENT;
    for (int i = 0; i < 3; i++) {
        /* touching the cuff at q_c, or the onset phase's fraction of a step's travel later */
        o->pos_m[i] = pl.p_c[i] + (SKIN_R_M + phase * v * (PLANT_DT_US * 1e-6)) * pl.s[i];
        o->recoil_dir[i] = pl.s[i];
    }
    o->body_given = 3u;
    if (plant_reset(p, sc, err, sizeof err)) fail_msg("%s", err);

    const mjModel *m = plant_mj_model(p);
    const mjData *d = plant_mj_data(p);
    enum { NV_MAX = 64 };
    assert_true(m->nv <= NV_MAX);
    static mjtNum full[NV_MAX * NV_MAX];
    strike_result out = {0};
    plant_state st, prev;
    plant_get_state(p, &st);
    int touched = 0;
    const uint32_t steps = (uint32_t)((T_RAMP_S + T_COAST + 0.3) / (PLANT_DT_US * 1e-6));
    for (uint32_t k = 0; k < steps; k++) {
        double tau[PLANT_NJ];
        if (!touched) {
            path(&pl, st.t_s, q, qd, qdd);
            mj_fullM(m, full, d->qM);
            for (uint32_t j = 0; j < PLANT_NJ; j++) {
                /* the plant's own joint losses fed forward: viscous and Coulomb */
                const double fric = qd[j] > 1e-6    ? m->dof_frictionloss[j]
                                    : qd[j] < -1e-6 ? -m->dof_frictionloss[j]
                                                    : 0.0;
                tau[j] = d->qfrc_bias[j] + m->dof_damping[j] * qd[j] + fric +
                         KP_NM * (q[j] - st.q_rad[j]) + KD_NM * (qd[j] - st.qd_rad_s[j]);
                for (uint32_t i = 0; i < PLANT_NJ; i++)
                    tau[j] += full[j * (uint32_t)m->nv + i] * qdd[i];
            }
        } else {
            kin_data kd;
            kin_forward(&kin_iiwa7, st.q_rad, &kd);
            kin_gravity(&kin_iiwa7, &kd, tau); /* the controller's gravity, nothing else */
        }
        prev = st;
        plant_apply_torque(p, tau);
        plant_step(p);
        plant_get_state(p, &st);
        plant_contact ct;
        plant_get_contact(p, &ct);
        if (ct.n_points > 1u) out.n_multi++;
        if (!touched && (ct.n_points > 0u || ct.body_force_n > 0.0)) {
            touched = 1;
            assert_true(ct.n_points > 0u);
            out.link = ct.link;
            assert_int_equal(ct.link, (int32_t)rp->link); /* the cuff's link, not the payload */
            /* the state one step before: the approach, not yet the impact */
            kin_data kd;
            double jc[3][KIN_NJ];
            kin_forward(&kin_iiwa7, prev.q_rad, &kd);
            kin_jacp_point(&kd, (uint32_t)ct.link, ct.point_m, jc);
            out.v_m_s = 0.0;
            double vc[3] = {0, 0, 0};
            for (uint32_t j = 0; j < KIN_NJ; j++)
                for (int i = 0; i < 3; i++) vc[i] += jc[i][j] * prev.qd_rad_s[j];
            for (int i = 0; i < 3; i++) out.v_m_s += pl.s[i] * vc[i];
            double vt2 = 0.0;
            for (int i = 0; i < 3; i++)
                vt2 += (vc[i] - out.v_m_s * pl.s[i]) * (vc[i] - out.v_m_s * pl.s[i]);
            out.v_t_m_s = sqrt(vt2);
            /* at the first contact's configuration, where the plant's M (d->qM) is */
            out.m_u_kg = effective_mass(st.q_rad, (uint32_t)ct.link, ct.point_m, pl.s, 0);
            out.m_mj_kg = effective_mass(st.q_rad, (uint32_t)ct.link, ct.point_m, pl.s, 1);
            const mjtNum *n = d->contact[0].frame;
            out.cos_n = fabs(n[0] * pl.s[0] + n[1] * pl.s[1] + n[2] * pl.s[2]);
        }
        if (touched) {
            if (ct.body_force_n > out.f_peak_n)
                out.f_peak_n = ct.body_force_n;
            else if (ct.body_force_n < 0.5 * out.f_peak_n)
                break; /* past the first peak */
        }
    }
    assert_true(touched);
    plant_stats ps;
    plant_get_stats(p, &ps);
    assert_int_equal(ps.physics_warnings, 0);
    for (uint32_t j = 0; j < PLANT_NJ; j++) assert_int_equal(ps.saturations[j], 0);
    return out;
}

static const double SPEEDS[] = {0.1, 0.25, 0.5};
static const char *const REGIONS[] = {"hand", "lower_arm", "upper_arm", "chest"};

static const body_region *region(const char *name)
{
    for (uint32_t i = 0; i < BODY_REGION_COUNT; i++)
        if (!strcmp(BODY_REGIONS[i].name, name)) return &BODY_REGIONS[i];
    fail_msg("no body region %s", name);
    return NULL;
}

/* Closed form at the measured approach speed and m_R; relative error of the plant's peak. */
static double rel_error(const body_region *r, const strike_result *s, double m_r_kg, double *f_cf)
{
    const double mu = 1.0 / (1.0 / r->m_h_kg + 1.0 / m_r_kg);
    *f_cf = s->v_m_s * sqrt(mu * r->k_n_m);
    return s->f_peak_n / *f_cf - 1.0;
}

/* Where in a 1 ms step the first touch falls: the obstacle moved by these fractions of a step's
 * travel. The hand's mode (omega dt ~0.4) resolves its peak in a few samples, so the phase moves
 * the sampled peak by several per cent: every phase is checked, phase 0 is the table's F. */
static const double PHASES[] = {0.0, 0.25, 0.5, 0.75};
#define N_PHASES (sizeof PHASES / sizeof PHASES[0])

static void test_robot_matches_the_two_body_model(void **state)
{
    (void)state;
    printf("| region | robot point | v m/s | slip m/s | m_u kg | F closed form N | F plant N | "
           "error | error, onset phase 0..0.75 |\n"
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    double worst = 0.0;
    uint32_t bad = 0;
    for (uint32_t ri = 0; ri < sizeof REGIONS / sizeof REGIONS[0]; ri++)
        for (uint32_t pi = 0; pi < N_POINTS; pi++)
            for (uint32_t vi = 0; vi < 3; vi++) {
                const robot_point *rp = &POINTS[pi];
                const body_region *r = region(REGIONS[ri]);
                const double v = SPEEDS[vi];
                strike_result s0 = {0};
                double f0 = 0.0, e0 = 0.0, lo = INFINITY, hi = -INFINITY;
                for (uint32_t ki = 0; ki < N_PHASES; ki++) {
                    const strike_result s = strike(rp, r, v, 0.0, PHASES[ki]);
                    /* the cuff hit, on its side, along s, at the speed asked for */
                    assert_int_equal(s.link, (int32_t)rp->link);
                    assert_true(s.cos_n > 0.999);
                    if (!(fabs(s.v_m_s / v - 1.0) < 0.02))
                        fail_msg("%s: approach %.4f m/s, asked %g", rp->name, s.v_m_s, v);
                    /* without the payload the controller's m_u is the plant's */
                    assert_true(fabs(s.m_u_kg / s.m_mj_kg - 1.0) < 1e-3);
                    double f_cf;
                    const double e = rel_error(r, &s, s.m_u_kg, &f_cf);
                    if (ki == 0) s0 = s, f0 = f_cf, e0 = e;
                    lo = fmin(lo, e);
                    hi = fmax(hi, e);
                    if (fabs(e) > TOL) {
                        print_error("%s at %s, v %g m/s, phase %g: %+.1f %%\n", r->name, rp->name,
                                    v, PHASES[ki], 100.0 * e);
                        bad++;
                    }
                    worst = fmax(worst, fabs(e));
                }
                printf("| %s | %s | %g | %.3f | %.2f | %.1f | %.1f | %+.1f %% | %+.1f .. %+.1f %% "
                       "|\n",
                       r->name, rp->name, v, s0.v_t_m_s, s0.m_u_kg, f0, s0.f_peak_n, 100.0 * e0,
                       100.0 * lo, 100.0 * hi);
            }
    printf("worst relative error %.1f %%\n", 100.0 * worst);
    assert_int_equal(bad, 0);
}

/* With the plant's payload (0.25 kg at the tool, unknown to the controller) the arm at the tool
 * is heavier than the controller's m_u: the closed form with the controller's m_u and with the
 * plant's (MuJoCo's M with the payload) against the same strikes. */
static void test_payload_the_controller_does_not_know(void **state)
{
    (void)state;
    printf("| region | robot point | v m/s | m_u kg controller | m_u kg plant | F plant N | "
           "error, controller's m_u | error, plant's m_u |\n"
           "| --- | --- | --- | --- | --- | --- | --- | --- |\n");
    const robot_point *rp = &POINTS[0];
    const body_region *r = region("hand");
    for (uint32_t vi = 0; vi < 3; vi++) {
        const strike_result s = strike(rp, r, SPEEDS[vi], 0.25, 0.0);
        assert_int_equal(s.link, (int32_t)rp->link);
        assert_true(s.m_mj_kg > 1.1 * s.m_u_kg); /* the payload adds mass at the tool */
        double f_ctrl, f_true;
        const double e_ctrl = rel_error(r, &s, s.m_u_kg, &f_ctrl);
        const double e_true = rel_error(r, &s, s.m_mj_kg, &f_true);
        printf("| %s | %s | %g | %.2f | %.2f | %.1f | %+.1f %% | %+.1f %% |\n", r->name, rp->name,
               SPEEDS[vi], s.m_u_kg, s.m_mj_kg, s.f_peak_n, 100.0 * e_ctrl, 100.0 * e_true);
        assert_true(fabs(e_true) <= TOL);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_robot_matches_the_two_body_model),
        cmocka_unit_test(test_payload_the_controller_does_not_know),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
