/* Issue 13 item 2, the plain mass: a free mass m_R on a slide joint, launched at v into each
 * ISO/TS 15066 body-region surrogate of the plant (sim/plant/plant_body.h, on the bodies
 * gen_model.py adds; rig build/gen/sim/body_region_striker.xml), transient, at 0.1, 0.25 and
 * 0.5 m/s. The peak force in the region's spring against the two-body closed form of Annex A
 * F = v sqrt(mu k), mu = (1/m_H + 1/m_R)^-1, and the energy it stores at the peak, 1/2 k x^2,
 * against 1/2 mu v^2 = F^2 / (2k): each within 10 %. Then clamped (mu = m_R). Prints the table
 * docs/plant.md shows (one line per case, "| region | ..."). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <cmocka.h>

#include <mujoco/mujoco.h>

#include "sim/plant/plant_body.h"

#define RIG       "build/gen/sim/body_region_striker.xml"
#define GAP_M     0.002 /* striker surface to skin at launch */
#define STRIKER_R 0.02  /* the rig's striker sphere radius */
#define SKIN_R    0.03
#define TOL       0.10

typedef struct {
    double f_peak_n, e_spring_j, e_kin_lost_j;
} strike;

/* Launch m_R at v into region r (clamped or not); peak spring force, the spring's energy at that
 * instant and the kinetic energy the bodies have lost by then. */
static strike run(mjModel *m, mjData *d, const body_region *r, int clamped, double m_r_kg, double v)
{
    plant_body_slot s;
    char err[128];
    if (plant_body_bind(m, 0, &s, err, sizeof err)) fail_msg("%s", err);
    const double dir[3] = {1, 0, 0};
    plant_body_configure(m, &s, r, clamped, dir);
    const int g = s.skin_geom;
    m->geom_type[g] = mjGEOM_SPHERE;
    m->geom_size[3 * g] = SKIN_R;
    m->geom_rbound[g] = SKIN_R;
    const int sb = mj_name2id(m, mjOBJ_BODY, "striker");
    const int sj = mj_name2id(m, mjOBJ_JOINT, "striker");
    assert_true(sb > 0 && sj >= 0);
    m->body_mass[sb] = m_r_kg;
    mj_setConst(m, d);
    mj_resetData(m, d);
    plant_body_hold_gravity(m, d, &s);
    d->mocap_pos[3 * s.anchor_mocap] = STRIKER_R + SKIN_R + GAP_M;
    d->mocap_pos[3 * s.anchor_mocap + 2] = 1.0;
    d->qvel[m->jnt_dofadr[sj]] = v;
    const double ke0 = 0.5 * m_r_kg * v * v;
    strike out = {0, 0, 0};
    const uint32_t steps = (uint32_t)(0.3 / m->opt.timestep);
    for (uint32_t i = 0; i < steps; i++) {
        mj_step(m, d);
        const double f = plant_body_spring_force(m, d, &s);
        if (f > out.f_peak_n) {
            const double vr = d->qvel[m->jnt_dofadr[sj]], vh = d->qvel[s.recoil_dof];
            const double vs = vh + d->qvel[s.spring_dof];
            const double ms = m->body_mass[s.skin_body];
            out.f_peak_n = f;
            out.e_spring_j = 0.5 * f * f / m->jnt_stiffness[s.spring_jnt];
            out.e_kin_lost_j = ke0 - 0.5 * (m_r_kg * vr * vr + r->m_h_kg * vh * vh + ms * vs * vs);
        }
    }
    assert_int_equal(d->warning[mjWARN_BADQACC].number, 0);
    return out;
}

static void check_table(int clamped)
{
    char err[512] = "";
    mjModel *m = mj_loadXML(RIG, NULL, err, sizeof err);
    if (!m) fail_msg("%s: %s", RIG, err);
    mjData *d = mj_makeData(m);
    static const double masses[] = {2.0, 5.0, 10.0};
    static const double speeds[] = {0.1, 0.25, 0.5};
    double worst = 0.0;
    printf("| region | contact | m_H kg | k N/mm | m_R kg | v m/s | F closed form N | F plant N | "
           "error | E closed form J | E plant J | error |\n");
    for (uint32_t ri = 0; ri < BODY_REGION_COUNT; ri++) {
        const body_region *r = &BODY_REGIONS[ri];
        for (uint32_t mi = 0; mi < 3; mi++) {
            for (uint32_t vi = 0; vi < 3; vi++) {
                const double mr = masses[mi], v = speeds[vi];
                const double mu = clamped ? mr : 1.0 / (1.0 / r->m_h_kg + 1.0 / mr);
                const double f_cf = v * sqrt(mu * r->k_n_m), e_cf = 0.5 * mu * v * v;
                const strike s = run(m, d, r, clamped, mr, v);
                const double ef = s.f_peak_n / f_cf - 1.0, ee = s.e_spring_j / e_cf - 1.0;
                printf("| %s | %s | %g | %g | %g | %g | %.2f | %.2f | %+.1f %% | %.4f | %.4f | "
                       "%+.1f %% |\n",
                       r->name, clamped ? "clamped" : "transient", r->m_h_kg, r->k_n_m * 1e-3, mr,
                       v, f_cf, s.f_peak_n, 100.0 * ef, e_cf, s.e_spring_j, 100.0 * ee);
                if (fabs(ef) > TOL || fabs(ee) > TOL)
                    print_error("%s %s m_R %g kg v %g m/s: F %g N vs %g N, E %g J vs %g J\n",
                                r->name, clamped ? "clamped" : "transient", mr, v, s.f_peak_n, f_cf,
                                s.e_spring_j, e_cf);
                /* the bodies lost the kinetic energy the spring holds (dampers took more) */
                assert_true(s.e_kin_lost_j >= s.e_spring_j * 0.98);
                worst = fmax(worst, fmax(fabs(ef), fabs(ee)));
            }
        }
    }
    printf("worst relative error %.1f %%\n", 100.0 * worst);
    assert_true(worst <= TOL);
    mj_deleteData(d);
    mj_deleteModel(m);
}

static void test_transient_matches_the_two_body_model(void **state)
{
    (void)state;
    check_table(0);
}

static void test_clamped_matches_the_rigidly_backed_spring(void **state)
{
    (void)state;
    check_table(1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_transient_matches_the_two_body_model),
        cmocka_unit_test(test_clamped_matches_the_rigidly_backed_spring),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
