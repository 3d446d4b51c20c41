/* host_config -> host/ctrl: controller settings and the task plan. */
#include "host/config/host_config.h"

#include "body_regions.h"

#include <stdio.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

int host_config_ctrl_settings(const host_config *c, ctrl_settings *cs, char *why, size_t why_len)
{
    ctrl_settings_default(cs);
    cs->rx.collision_avoidance = c->collision_avoidance;
    cs->rx.qp.max_iter = (int32_t)c->qp_max_iter;
    cs->sc.enabled = c->safecfg ? 1u : 0u;
    cs->sc.w2_gain = c->safecfg_gain;
    cs->sc.objective = (uint8_t)c->safecfg_objective;
    cs->sc.mu_gain = c->safecfg_mass_gain;
    cs->sc.qdd_max_rad_s2 = c->safecfg_qdd_max_rad_s2;
    cs->pfl.enabled = c->pfl;
    cs->pfl.margin = c->pfl_margin;
    cs->pfl.d_m = c->pfl_distance_m;
    if (c->body_region >= 1 && c->body_region <= (int32_t)BODY_REGION_COUNT) {
        const body_region *r = &BODY_REGIONS[c->body_region - 1];
        cs->pfl.region = (pfl_region){
            .f_transient_n = r->f_transient_n, .m_h_kg = r->m_h_kg, .k_n_m = r->k_n_m};
    }
    cs->imp.kmap.k_high_nm_rad = c->k_max_nm_rad;
    cs->imp.kmap.k_low_nm_rad = c->k_min_nm_rad;
    cs->imp.kmap.d_far_m = c->d_far_m;
    cs->imp.kmap.d_near_m = c->d_near_m;
    /* the safe-configuration term is gated by the same schedule: the pre-impact phase */
    cs->sc.d_far_m = c->d_far_m;
    cs->sc.d_near_m = c->d_near_m;
    cs->imp.stability = c->impedance_stability == 1 ? IMP_STAB_KRONANDER : IMP_STAB_TANK;
    cs->imp.schedule = c->impedance_schedule == 1 ? IMP_SCHED_TTC : IMP_SCHED_DISTANCE;
    switch (c->impedance_mode) {
    case HOST_CONFIG_IMP_CONSTANT_HIGH: cs->imp.mode = IMP_MODE_CONSTANT_HIGH; break;
    case HOST_CONFIG_IMP_CONSTANT_LOW: cs->imp.mode = IMP_MODE_CONSTANT_LOW; break;
    default: cs->imp.mode = IMP_MODE_VARIABLE; break;
    }
    char reason[256];
    if (imp_settings_check(&cs->imp, reason, sizeof reason) != IMP_OK) {
        snprintf(why, why_len, "controller settings: %s", reason);
        return -1;
    }
    return 0;
}

void host_config_plan(const host_config *c, const kin_model *km, const double q0_rad[KIN_NJ],
                      traj_plan *plan)
{
    traj_begin(plan, c->space == HOST_CONFIG_SPACE_JOINT ? TRAJ_JOINT : TRAJ_CART, km, q0_rad);
    for (uint32_t i = 0; i < c->n_wp; i++) {
        const host_config_waypoint *w = &c->wp[i];
        double v[KIN_NJ];
        if (c->space == HOST_CONFIG_SPACE_JOINT) {
            for (uint32_t j = 0; j < KIN_NJ; j++) v[j] = w->v[j] * (M_PI / 180.0);
        } else {
            for (uint32_t j = 0; j < 3; j++) v[j] = w->v[j];
        }
        /* host_config_validate guarantees increasing times and at most HOST_CONFIG_WP_MAX
         * points. */
        (void)traj_add(plan, w->t_s, v);
    }
}
