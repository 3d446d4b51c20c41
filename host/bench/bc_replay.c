#include "host/bench/bc_replay.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "host/bench/bc_scene.h"

int bc_ctrl_start(const ctrl_model *cm, const app_config *cfg, ctrl_data *cd, char *err,
                  size_t err_len)
{
    app_config_plan(cfg, cm->km, &cd->plan);
    char why[256];
    if (ctrl_init(cm, &cfg->ctrl, cd, cfg->sf.world.q0_rad, why, sizeof why) != 0) {
        snprintf(err, err_len, "controller settings: %s", why);
        return -1;
    }
    return 0;
}

int bc_record(const ctrl_model *cm, const app_config *cfg, uint32_t n_cycles, bc_recording *rec,
              char *err, size_t err_len)
{
    if (n_cycles == 0u || n_cycles > BC_REC_MAX) {
        snprintf(err, err_len, "replay length %u cycles is outside 1 .. %u", n_cycles, BC_REC_MAX);
        return -1;
    }
    static bc_scene scene;
    if (bc_scene_init(&scene, &cfg->sf.world, err, err_len) != 0) return -1;
    static bc_sensors sens;
    bc_sensors_init(&sens, &scene);
    static ctrl_data cd;
    if (bc_ctrl_start(cm, cfg, &cd, err, err_len) != 0) return -1;

    memset(rec, 0, sizeof *rec);
    rec->min_dist_m = INFINITY;
    rec->min_tof_range_m = INFINITY;
    rec->k_min_nm_rad = INFINITY;
    double q[KIN_NJ], qd[KIN_NJ];
    memcpy(q, cfg->sf.world.q0_rad, sizeof q);
    memset(qd, 0, sizeof qd);
    kin_data d;
    static perc_cloud poses;
    for (uint32_t k = 0; k < n_cycles; k++) {
        const uint64_t t_us = (uint64_t)k * BC_CYCLE_US;
        /* The sensors look from the module poses at the measured configuration. */
        kin_forward(cm->km, q, &d);
        perc_cloud_begin(&cm->pm, &d, &poses);
        bc_sensors_update(&sens, &scene, &poses, t_us);
        for (uint32_t i = 0; i < PERC_NMOD; i++) {
            const double r = sens.true_range_m[i];
            if (r >= 0.0 && r < rec->min_tof_range_m) rec->min_tof_range_m = r;
        }

        ctrl_in *in = &rec->in[k];
        memset(in, 0, sizeof *in);
        in->t_us = t_us;
        memcpy(in->q_rad, q, sizeof q);
        memcpy(in->qd_rad_s, qd, sizeof qd);
        memcpy(in->rd, sens.rd, sizeof in->rd);
        in->speed = 1.0;
        ctrl_out out;
        ctrl_step(cm, &cfg->ctrl, &cd, in, &out, BC_CYCLE_US);

        memcpy(rec->tau_nm[k], out.tau_nm, sizeof out.tau_nm);
        memcpy(rec->q_des_rad[k], out.q_des_rad, sizeof out.q_des_rad);
        if (out.min_dist_m < rec->min_dist_m) rec->min_dist_m = out.min_dist_m;
        rec->n_points += cd.cloud.n_pts;
        if (out.min_dist_m < cfg->ctrl.rx.d_influence_m) rec->n_cycles_near++;
        if (cd.rxr.n_rows > 0) {
            rec->n_cycles_qp_rows++;
            rec->n_qp_rows += (uint64_t)cd.rxr.n_rows;
        }
        rec->n_slack += cd.rxr.mode == RX_MODE_SLACK;
        rec->n_stop += cd.rxr.mode == RX_MODE_STOP;
        for (uint32_t j = 0; j < KIN_NJ; j++)
            if (cd.impout.k_nm_rad[j] < rec->k_min_nm_rad)
                rec->k_min_nm_rad = cd.impout.k_nm_rad[j];

        /* Ideal tracking: next cycle the robot is where this one commanded it. */
        memcpy(q, out.q_des_rad, sizeof q);
        memcpy(qd, out.qd_des_rad_s, sizeof qd);
    }
    if (sens.n_ray_off_surface != 0u) {
        snprintf(err, err_len, "sensor model: %llu of %llu ToF hits are not on an obstacle surface",
                 (unsigned long long)sens.n_ray_off_surface,
                 (unsigned long long)sens.n_ray_checked);
        return -1;
    }
    rec->n = n_cycles;
    rec->n_ray_checked = sens.n_ray_checked;
    rec->n_tof_hits = sens.n_tof_hits;
    rec->n_cap_on = sens.n_cap_on;
    return 0;
}
