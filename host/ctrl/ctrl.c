#include "host/ctrl/ctrl.h"

#include <assert.h>
#include <math.h>
#include <string.h>

void ctrl_model_init(ctrl_model *cm)
{
    cm->km = &kin_iiwa7;
    perc_model_init(&cm->pm);
    rx_model_iiwa7(&cm->rxm);
}

void ctrl_settings_default(ctrl_settings *cs)
{
    perc_settings_default(&cs->perc);
    rx_settings_default(&cs->rx);
    imp_settings_default(&cs->imp);
    traj_settings_default(&cs->traj);
    sc_settings_default(&cs->sc);
    cs->sc.enabled = 0;
    cs->sc.w1_min = cs->rx.w1[0]; /* the term's rate bound acts through the QP's regularisation */
    for (uint32_t j = 1; j < KIN_NJ; j++)
        if (cs->rx.w1[j] < cs->sc.w1_min) cs->sc.w1_min = cs->rx.w1[j];
    pfl_settings_default(&cs->pfl);
    cs->forced_dist_m = 0.0;
}

int ctrl_init(const ctrl_model *cm, const ctrl_settings *cs, ctrl_data *cd,
              const double q0_rad[KIN_NJ], char *err, size_t err_len)
{
    (void)cm;
    /* the safe-configuration rate bound holds only against the QP's real regularisation */
    for (uint32_t j = 0; j < KIN_NJ; j++) assert(cs->sc.w1_min <= cs->rx.w1[j]);
    memcpy(cd->q_des_rad, q0_rad, sizeof cd->q_des_rad);
    rx_workspace_init(&cd->rxw);
    cd->n_cycles = 0;
    cd->traj_t_s = 0.0;
    cd->n_perc_soft_errors = 0;
    memset(cd->f_sc, 0, sizeof cd->f_sc);
    imp_ttc_init(&cd->ttc);
    for (uint32_t l = 0; l < KIN_NJ; l++) /* nothing known before the first cycle */
        cd->ttcout.closing_m_s[l] = cd->ttcout.ttc_s[l] = NAN;
    return (int)imp_init(&cd->imp, &cs->imp, err, err_len);
}

/* s_hat^T J_c qd (m/s): how fast joint rates qd_rad_s move the closest point c towards its
 * obstacle. */
static double approach_speed(const perc_link_closest *c, const double qd_rad_s[KIN_NJ])
{
    double v = 0.0;
    for (uint32_t i = 0; i < 3; i++)
        for (uint32_t j = 0; j < KIN_NJ; j++) v += c->s_hat[i] * c->jc[i][j] * qd_rad_s[j];
    return v;
}

/* Rows of (3): one per link whose closest obstacle is inside the influence distance (or, with
 * PFL, inside pfl.d_m), each with its PFL speed limit from the effective mass at that point
 * (mf: the factor of the mass matrix at the measured q, where perception found the point) and
 * the point's measured approach speed (qd_rad_s). */
static void fill_obstacles(const ctrl_settings *cs, const perc_result *pr,
                           const kin_mass_factor *mf, const double qd_rad_s[KIN_NJ], rx_input *in)
{
    in->n_obs = 0;
    in->has_v_limit = cs->pfl.enabled;
    for (uint32_t l = 0; l < KIN_NJ && in->n_obs < RX_OBS_MAX; l++) {
        const perc_link_closest *c = &pr->link[l];
        const bool near_pfl = cs->pfl.enabled && c->dist_m < cs->pfl.d_m;
        if (!c->valid || !(c->dist_m < cs->rx.d_influence_m || near_pfl)) continue;
        const int32_t k = in->n_obs++;
        in->dist_m[k] = c->dist_m;
        memcpy(in->s_hat[k], c->s_hat, sizeof in->s_hat[k]);
        memcpy(in->Jc[k], c->jc, sizeof in->Jc[k]);
        in->v_limit_m_s[k] = INFINITY;
        if (near_pfl) {
            const double v_max = pfl_speed_limit(&cs->pfl,
                                                 kin_effective_mass_factored(mf, c->jc, c->s_hat));
            /* against the point's measured approach speed */
            in->v_limit_m_s[k] = pfl_command_limit(v_max, approach_speed(c, qd_rad_s));
        }
    }
    in->has_ja = pr->nearest_link != 0;
    memcpy(in->Ja, pr->ja, sizeof in->Ja);
}

void ctrl_step(const ctrl_model *cm, const ctrl_settings *cs, ctrl_data *cd, const ctrl_in *in,
               ctrl_out *out, uint32_t dt_us)
{
    const double dt_s = 1e-6 * (double)dt_us;
    double speed = in->speed;
    if (!(speed >= 0.0)) speed = 0.0; /* NaN counts as stop */
    if (speed > 1.0) speed = 1.0;

    /* Perception at the measured configuration. */
    cd->n_perc_soft_errors += perc_cycle(&cs->perc, cm->km, &cm->pm, in->q_rad, in->rd, &cd->d,
                                         &cd->cloud, &cd->closest);

    /* Reactive motion at the commanded configuration. */
    kin_forward(cm->km, cd->q_des_rad, &cd->d_des);
    /* Slowing down stretches the task's time; stopping freezes it, so the reference holds. */
    cd->traj_t_s += speed * dt_s;
    traj_eval(&cd->plan, cm->km, cd->traj_t_s, &cd->ref);
    for (int i = 0; i < 3; i++) {
        cd->ref.v_m_s[i] *= speed;
        cd->ref.w_rad_s[i] *= speed;
    }
    traj_twist(&cs->traj, &cd->ref, &cd->d_des, cd->xd);
    rx_input *rx = &cd->rxin;
    kin_jac_flange(&cd->d_des, rx->J);
    memcpy(rx->xd, cd->xd, sizeof rx->xd);
    memcpy(rx->q_rad, cd->q_des_rad, sizeof rx->q_rad);
    /* The controller's own (payload-free) M(q) at the measured configuration: the PFL limits
     * of the QP rows, the effective mass, and the impedance law's damping. Factored (with the
     * drives' armature) once a cycle for every effective mass the cycle needs. */
    double mass[KIN_NJ][KIN_NJ];
    kin_mass_matrix(cm->km, &cd->d, mass);
    kin_mass_factor mf;
    kin_mass_factorize(cm->km, (const double(*)[KIN_NJ])mass, &mf);
    fill_obstacles(cs, &cd->closest, &mf, in->qd_rad_s, rx);
    /* Safe configuration (12): m_c and J_mc at the nearest link's anticipated contact. */
    sc_settings on = cs->sc;
    on.enabled = 1;
    sc_from_perception(&on, &cd->d, &cd->closest, &cd->sc);
    cd->m_c_sum = 0.0;
    for (uint32_t j = 0; j < KIN_NJ; j++) cd->m_c_sum += cd->sc.m_c[j];
    /* The effective-mass objective replaces the term by mu_gain d ln(m_u)/dq (m_c stays). */
    if (cs->sc.enabled && cs->sc.objective == SC_OBJ_EFFECTIVE_MASS)
        sc_mass_from_perception(&cs->sc, cm->km, &cd->d, &mf, &cd->closest, &cd->sc);
    /* Gated by the nearest obstacle's distance and rate-limited (sc_gate_step): the term acts
     * in the pre-impact phase only and never steps q̇_des, also when points appear, vanish or
     * the nearest link changes (sc.f_lin is zero then and the applied term ramps to it). */
    if (cs->sc.enabled) {
        sc_gate_step(&cs->sc, cd->closest.min_dist_m, cd->sc.f_lin, dt_s, cd->f_sc);
        rx->has_f_extra = true;
        memcpy(rx->f_extra, cd->f_sc, sizeof rx->f_extra);
    } else {
        rx->has_f_extra = false;
    }
    rx_process(&cm->rxm, &cs->rx, rx, &cd->rxw, &cd->rxr, dt_us);
    for (uint32_t j = 0; j < KIN_NJ; j++) {
        out->qd_des_rad_s[j] = cd->rxr.qd_rad_s[j];
        cd->q_des_rad[j] += dt_s * cd->rxr.qd_rad_s[j];
    }

    /* Distances that drive the stiffness; fail-safe links count as touching. */
    out->min_dist_m = INFINITY;
    for (uint32_t l = 0; l < KIN_NJ; l++) {
        const perc_link_closest *c = &cd->closest.link[l];
        double dl = c->valid ? c->dist_m : INFINITY;
        if (in->link_forced_near[l] && cs->forced_dist_m < dl) dl = cs->forced_dist_m;
        out->dist_link_m[l] = dl;
        if (dl < out->min_dist_m) out->min_dist_m = dl;
    }

    /* Variable impedance with the controller's own (payload-free) dynamics. */
    imp_in *ii = &cd->impin;
    memcpy(ii->q_rad, in->q_rad, sizeof ii->q_rad);
    memcpy(ii->qd_rad_s, in->qd_rad_s, sizeof ii->qd_rad_s);
    memcpy(ii->q_des_rad, cd->q_des_rad, sizeof ii->q_des_rad);
    memcpy(ii->qd_des_rad_s, out->qd_des_rad_s, sizeof ii->qd_des_rad_s);
    /* The time-to-contact schedule turns each link's distance into the one the map should see
     * (imp_ttc.h); the published per-link distances stay the measured ones. */
    if (cs->imp.schedule == IMP_SCHED_TTC) {
        imp_ttc_process(&cs->imp.ttc, &cs->imp.kmap, &cd->ttc, out->dist_link_m, &cd->ttcout,
                        dt_us);
        memcpy(ii->dist_link_m, cd->ttcout.dist_eff_m, sizeof ii->dist_link_m);
    } else {
        memcpy(ii->dist_link_m, out->dist_link_m, sizeof ii->dist_link_m);
    }
    /* With safe configuration on, J'' moves the joints beyond the contact link (the flange held,
     * they turn what lies before them) to absorb the impact: they must be compliant too, so the
     * links beyond the contact link count as near as it (the joint map takes each joint's
     * nearest over the links it moves). The published per-link distances stay the true ones. */
    if (cs->sc.enabled && cd->closest.nearest_link != 0) {
        const double d_contact = ii->dist_link_m[cd->closest.nearest_link - 1u]; /* as scheduled */
        for (uint32_t l = cd->closest.nearest_link; l < KIN_NJ; l++)
            if (d_contact < ii->dist_link_m[l]) ii->dist_link_m[l] = d_contact;
    }
    kin_gravity(cm->km, &cd->d, ii->g_nm);
    memcpy(ii->m_kgm2, mass, sizeof ii->m_kgm2);
    cd->m_u_kg = cd->v_pfl_m_s = cd->approach_speed_m_s = NAN;
    if (cd->closest.nearest_link != 0) {
        const perc_link_closest *c = &cd->closest.link[cd->closest.nearest_link - 1u];
        cd->m_u_kg = kin_effective_mass_factored(&mf, c->jc, c->s_hat);
        cd->v_pfl_m_s = pfl_speed_limit(&cs->pfl, cd->m_u_kg);
        cd->approach_speed_m_s = approach_speed(c, out->qd_des_rad_s); /* the commanded one */
    }
    imp_process(&cd->imp, ii, &cd->impout, dt_us);

    out->e_sum_rad = 0.0;
    for (uint32_t j = 0; j < KIN_NJ; j++) {
        out->tau_nm[j] = cd->impout.tau_nm[j];
        out->q_des_rad[j] = cd->q_des_rad[j];
        out->e_sum_rad += fabs(cd->q_des_rad[j] - in->q_rad[j]);
    }
    cd->n_cycles++;
}
