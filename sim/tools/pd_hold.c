#include "sim/tools/pd_hold.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#define DEG2RAD 0.017453292519943295

void pd_default_settings(pd_settings *s)
{
    *s = (pd_settings){.kq_nm_rad = 800.0,
                       .dq_nm_s_rad = 40.0,
                       .kx_n_m = 3000.0,
                       .dx_n_s_m = 150.0,
                       .kn_nm_rad = 30.0};
}

void pd_reset(pd_data *pd, const plant *p, const scen_file *sf)
{
    memset(pd, 0, sizeof *pd);
    if (sf->ctrl.space == HOST_CONFIG_SPACE_JOINT) {
        memcpy(pd->start, sf->world.q0_rad, sizeof sf->world.q0_rad);
    } else {
        const mjData *d = plant_mj_data(p);
        memcpy(pd->start, d->site_xpos + 3 * plant_mj_flange_site(p), 3 * sizeof(double));
    }
}

/* waypoint k in reference units (rad or m) */
static void wp_value(const scen_file *sf, uint32_t k, double out[PLANT_NJ])
{
    const double scale = sf->ctrl.space == HOST_CONFIG_SPACE_JOINT ? DEG2RAD : 1.0;
    for (uint32_t j = 0; j < PLANT_NJ; j++) out[j] = sf->ctrl.wp[k].v[j] * scale;
}

void pd_reference(const pd_data *pd, const scen_file *sf, double t_s, double ref[PLANT_NJ])
{
    double a[PLANT_NJ], b[PLANT_NJ];
    double ta = 0.0;
    memcpy(a, pd->start, sizeof a);
    for (uint32_t k = 0; k < sf->ctrl.n_wp; k++) {
        wp_value(sf, k, b);
        const double tb = sf->ctrl.wp[k].t_s;
        if (t_s < tb) {
            const double s = tb > ta ? (t_s - ta) / (tb - ta) : 1.0;
            for (uint32_t j = 0; j < PLANT_NJ; j++) ref[j] = a[j] + s * (b[j] - a[j]);
            return;
        }
        memcpy(a, b, sizeof a);
        ta = tb;
    }
    memcpy(ref, a, sizeof a);
}

#define PD_NV_MAX 64u /* dofs of the largest model (the arm's 7 and 8 surrogates' 2 each) */

void pd_torque(pd_data *pd, const pd_settings *s, const plant *p, const scen_file *sf,
               double tau_nm[PLANT_NJ])
{
    const mjModel *m = plant_mj_model(p);
    const mjData *d = plant_mj_data(p);
    plant_state st;
    plant_get_state(p, &st);
    double ref[PLANT_NJ];
    pd_reference(pd, sf, st.t_s, ref);
    for (uint32_t j = 0; j < PLANT_NJ; j++)
        tau_nm[j] = d->qfrc_bias[j] - s->dq_nm_s_rad * st.qd_rad_s[j];
    if (sf->ctrl.space == HOST_CONFIG_SPACE_JOINT) {
        double e = 0.0;
        for (uint32_t j = 0; j < PLANT_NJ; j++) {
            tau_nm[j] += s->kq_nm_rad * (ref[j] - st.q_rad[j]);
            e += fabs(ref[j] - st.q_rad[j]);
        }
        pd->err_max = fmax(pd->err_max, e);
        return;
    }
    /* Cartesian: translational Jacobian of the flange site (3 x nv, row-major; the arm's dofs
     * come first, the body-region model adds its surrogates' after them). */
    mjtNum jp[3 * PD_NV_MAX];
    assert(m->nv <= (int)PD_NV_MAX);
    const uint32_t nv = (uint32_t)m->nv;
    mj_jacSite(m, d, jp, NULL, plant_mj_flange_site(p));
    const mjtNum *x = d->site_xpos + 3 * plant_mj_flange_site(p);
    double f[3], e2 = 0.0;
    for (int i = 0; i < 3; i++) {
        double xd = 0.0;
        for (uint32_t j = 0; j < PLANT_NJ; j++) xd += jp[i * nv + j] * st.qd_rad_s[j];
        f[i] = s->kx_n_m * (ref[i] - x[i]) - s->dx_n_s_m * xd;
        e2 += (ref[i] - x[i]) * (ref[i] - x[i]);
    }
    pd->err_max = fmax(pd->err_max, sqrt(e2));
    for (uint32_t j = 0; j < PLANT_NJ; j++) {
        for (int i = 0; i < 3; i++) tau_nm[j] += jp[i * nv + j] * f[i];
        tau_nm[j] += s->kn_nm_rad * (sf->world.q0_rad[j] - st.q_rad[j]);
    }
}
