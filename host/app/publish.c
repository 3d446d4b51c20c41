#include "host/app/publish.h"

#include <math.h>
#include <string.h>

#include "cuff_desc.h"

void publish_run(telem *tm, const publish_run_info *ri, const ctrl_settings *cs, const char *mode,
                 int64_t utime, int finished)
{
    cuffsafe_run_t r = {.utime = utime,
                        .scenario = (char *)ri->scenario,
                        .mode = (char *)mode,
                        .impedance_mode = (char *)imp_mode_name(cs->imp.mode),
                        .seed = (int64_t)ri->seed,
                        .finished = finished ? 1 : 0,
                        .settings_json = (char *)ri->settings_json};
    telem_run(tm, &r);
}

_Static_assert(sizeof(((cuffsafe_world_stats_t *)0)->torque_saturations) / sizeof(int64_t) ==
                   WORLD_NJ,
               "world_stats_t.torque_saturations has one entry per joint");

void publish_world_stats(telem *tm, const world_stats *ws, int64_t utime)
{
    cuffsafe_world_stats_t m = {.utime = utime,
                                .steps = (int64_t)ws->steps,
                                .bad_commands = (int64_t)ws->bad_commands,
                                .physics_warnings = (int64_t)ws->physics_warnings,
                                .collision_skips = (int64_t)ws->collision_skips};
    for (uint32_t j = 0; j < WORLD_NJ; j++) m.torque_saturations[j] = (int64_t)ws->saturations[j];
    telem_world_stats(tm, &m);
}

void publish_sup_events(telem *tm, supervisor *sv)
{
    for (uint32_t i = 0; i < sv->events.n; i++) {
        const sup_event *e = &sv->events.ev[i];
        telem_event(tm, (int64_t)e->t_us, e->kind, e->node, e->latency_ms, e->detail);
    }
    sup_events_clear(sv);
}

/* qp_t carries host/reactive's mode and host/qp's status codes as they are. */
_Static_assert(CUFFSAFE_QP_T_MODE_EXACT == RX_MODE_QP &&
                   CUFFSAFE_QP_T_MODE_SLACK == RX_MODE_SLACK &&
                   CUFFSAFE_QP_T_MODE_STOP == RX_MODE_STOP,
               "qp_t.mode is rx_mode");
_Static_assert(CUFFSAFE_QP_T_STATUS_OPTIMAL == QP_OPTIMAL &&
                   CUFFSAFE_QP_T_STATUS_INFEASIBLE == QP_INFEASIBLE &&
                   CUFFSAFE_QP_T_STATUS_MAX_ITER == QP_MAX_ITER &&
                   CUFFSAFE_QP_T_STATUS_NOT_CONVEX == QP_NOT_CONVEX &&
                   CUFFSAFE_QP_T_STATUS_INVALID == QP_INVALID,
               "qp_t.exact_status and slack_status are qp_status");

/* Distances in telemetry are finite: "nothing seen" is 1000 m. */
static double finite_dist(double d)
{
    return isfinite(d) ? d : 1e3;
}

void publish_cycle(telem *tm, const ctrl_settings *cs, const ctrl_data *cd, const world_state *ws,
                   const world_truth *wt, const ctrl_out *out, const canrx_state *rx,
                   const supervisor *sv, const cuffsafe_cycle_t *cy, uint64_t t_us, uint64_t k)
{
    const int64_t ut = (int64_t)t_us;
    cuffsafe_robot_state_t rs;
    memset(&rs, 0, sizeof rs);
    rs.utime = ut;
    for (uint32_t j = 0; j < 7; j++) {
        rs.q_rad[j] = ws->q_rad[j];
        rs.qd_rad_s[j] = ws->qd_rad_s[j];
        rs.q_des_rad[j] = out->q_des_rad[j];
        rs.qd_des_rad_s[j] = out->qd_des_rad_s[j];
        rs.tau_cmd_nm[j] = out->tau_nm[j];
        rs.tau_ext_nm[j] = ws->tau_ext_nm[j];
    }
    rs.e_sum_rad = out->e_sum_rad;
    memcpy(rs.tcp_pos_m, cd->d.pos_m[KIN_FLANGE], sizeof rs.tcp_pos_m);
    memcpy(rs.tcp_ref_m, cd->ref.p_m, sizeof rs.tcp_ref_m);
    rs.contact_force_n = wt->force_n;
    rs.contact_impulse_ns = wt->impulse_ns;
    telem_robot_state(tm, &rs);

    static double pts[PERC_NPTS][3];
    static double *rows[PERC_NPTS]; /* LCM's C type of double[n][3] is double ** */
    static int8_t pcuff[PERC_NPTS], pkind[PERC_NPTS];
    const uint32_t np = cd->cloud.n_pts;
    for (uint32_t i = 0; i < np; i++) {
        memcpy(pts[i], cd->cloud.pt_w[i], sizeof pts[i]);
        rows[i] = pts[i];
        const uint8_t mod = cd->cloud.pt_module[i];
        int8_t cuff = 0;
        for (uint32_t c = 0, base = 0; c < CUFF_COUNT && mod != PERC_NO_MODULE;
             base += CUFF_DESC[c].module_count, c++)
            if (mod < base + CUFF_DESC[c].module_count) {
                cuff = (int8_t)CUFF_DESC[c].cuff;
                break;
            }
        pcuff[i] = cuff;
        pkind[i] = cd->cloud.pt_kind[i] == PERC_PT_CAP   ? 1
                   : cd->cloud.pt_kind[i] == PERC_PT_TOF ? 0
                                                         : 2;
    }
    cuffsafe_proximity_t px = {.utime = ut,
                               .n_points = (int16_t)np,
                               .points_m = np ? rows : NULL,
                               .point_cuff = np ? pcuff : NULL,
                               .point_kind = np ? pkind : NULL};
    for (uint32_t l = 0; l < 7; l++) {
        px.link_distance_m[l] = finite_dist(out->dist_link_m[l]);
        memcpy(px.link_dir[l], cd->closest.link[l].s_hat, sizeof px.link_dir[l]);
    }
    px.min_distance_m = finite_dist(out->min_dist_m);
    telem_proximity(tm, &px);

    cuffsafe_impedance_t im = {.utime = ut,
                               .mode = (char *)imp_mode_name(cd->imp.mode),
                               .tank_energy_j = cd->impout.tank_j,
                               .tank_floor_j = cs->imp.tank.t_min_j,
                               .tank_max_j = cs->imp.tank.t_max_j,
                               .refused_increases = (int32_t)cd->imp.tank.n_refused,
                               .stability = (char *)imp_stability_name(cd->imp.set.stability),
                               .k_work_j = cd->impout.dk_work_j,
                               .schedule = (char *)imp_schedule_name(cd->imp.set.schedule)};
    for (uint32_t j = 0; j < 7; j++) {
        im.k_nm_rad[j] = cd->impout.k_nm_rad[j];
        im.k_target_nm_rad[j] = cd->impout.k_target_nm_rad[j];
        im.d_nms_rad[j] = cd->impout.d_nms_rad[j * 7 + j];
        const bool ttc = cd->imp.set.schedule == IMP_SCHED_TTC;
        im.closing_m_s[j] = ttc ? cd->ttcout.closing_m_s[j] : NAN;
        im.ttc_s[j] = ttc ? (isinf(cd->ttcout.ttc_s[j]) ? 1e3 : cd->ttcout.ttc_s[j]) : NAN;
    }
    telem_impedance(tm, &im);

    static int16_t active[RX_OBS_MAX];
    int16_t na = 0;
    for (int32_t i = 0; i < cd->rxr.n_rows && i < (int32_t)RX_OBS_MAX; i++)
        if (cd->rxr.obs_active[i]) active[na++] = (int16_t)i;
    const rx_result *rr = &cd->rxr;
    cuffsafe_qp_t q = {.utime = ut,
                       .mode = (int8_t)rr->mode,
                       .exact_status = rr->n_solved >= 1 ? (int8_t)rr->qp_status
                                                         : CUFFSAFE_QP_T_STATUS_NOT_SOLVED,
                       .slack_status = rr->n_solved >= 2 ? (int8_t)rr->slack_status
                                                         : CUFFSAFE_QP_T_STATUS_NOT_SOLVED,
                       .iterations = (int16_t)rr->iterations,
                       .solve_us = (float)((double)rr->solve_ns * 1e-3),
                       .n_constraints = (int16_t)rr->n_rows,
                       .n_active = na,
                       .active_set = na ? active : NULL,
                       .slack = rr->slack_m_s};
    telem_qp(tm, &q);

    cuffsafe_manip_t mc = {.utime = ut,
                           .m_c = cd->m_c_sum,
                           .distance_m = finite_dist(cd->closest.min_dist_m),
                           .link = (int8_t)cd->sc.link,
                           .safecfg_on = cs->sc.enabled ? 1 : 0,
                           .safecfg_objective = (char *)sc_objective_name(cs->sc.objective),
                           .effective_mass_kg = cd->m_u_kg,
                           .pfl_v_max_m_s = cd->v_pfl_m_s,
                           .approach_speed_m_s = cd->approach_speed_m_s};
    telem_manip(tm, &mc);
    telem_cycle(tm, cy);

    if (k % 10 == 0) {
        for (uint32_t i = 0; i < CUFF_COUNT; i++) {
            const canrx_node *n = &rx->node[i];
            cuffsafe_node_health_t h = {
                .utime = ut,
                .node = (int8_t)CUFF_DESC[i].cuff,
                .state = (int8_t)n->state,
                .trusted = sv->node[i].untrusted ? 0 : 1,
                .frames_ok = (int32_t)n->cnt.frames_ok,
                .frames_lost = (int32_t)n->cnt.lost,
                .frames_repeated = (int32_t)n->cnt.repeated,
                .frames_wrong_sequence = (int32_t)n->cnt.wrong_seq,
                .frames_bad_crc = (int32_t)n->cnt.bad_crc,
                .frames_bad_dlc = (int32_t)n->cnt.bad_dlc,
                .frames_unknown_id = (int32_t)n->cnt.unknown_id,
                .frames_late = (int32_t)n->cnt.late,
                .heartbeat_age_ms = n->hb_seen
                                        ? (int32_t)((int64_t)(rx->sync_us - n->hb_rx_us) / 1000)
                                        : -1};
            telem_node_health(tm, &h);
        }
    }
}
