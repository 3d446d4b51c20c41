#include "host/bench/bc_scene.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <mujoco/mujoco.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#include "firmware/node/fw_cfg.h"
#include "sim/sensors/sens_dist.h"

/* xrng stream id of the ToF noise (any constant: the bench has one stream). */
#define BC_STREAM_TOF 0xBC70Fu

int bc_scene_init(bc_scene *s, const scen_scenario *sc, char *err, size_t err_len)
{
    memset(s, 0, sizeof *s);
    s->sc = sc;
    for (uint32_t k = 0; k < sc->n_obst; k++) {
        const scen_obstacle *o = &sc->obst[k];
        if (o->shape == SCEN_SHAPE_NONE) continue;
        if (o->shape != SCEN_SHAPE_SPHERE && o->shape != SCEN_SHAPE_CAPSULE &&
            o->shape != SCEN_SHAPE_CYLINDER && o->shape != SCEN_SHAPE_BOX) {
            snprintf(err, err_len, "obstacle%u: shape %d has no analytic ray cast", k,
                     (int)o->shape);
            return -1;
        }
        /* Intrinsic x-y-z Euler angles, as the plant turns them into the mocap quaternion. */
        double q[4] = {1.0, 0.0, 0.0, 0.0};
        for (int i = 0; i < 3; i++) {
            const double h = 0.5 * o->euler_deg[i] * (M_PI / 180.0);
            double qi[4] = {cos(h), 0.0, 0.0, 0.0}, r[4];
            qi[1 + i] = sin(h);
            mju_mulQuat(r, q, qi);
            memcpy(q, r, sizeof q);
        }
        mju_quat2Mat(s->mat[k], q);
    }
    /* The firmware's default threshold, so the bench turns on where a real node would. */
    fw_cfg fc;
    fw_cfg_defaults(&fc);
    s->cap_on_counts = (double)fc.cap_on_counts;
    return 0;
}

void bc_sensors_init(bc_sensors *ss, const bc_scene *s)
{
    memset(ss, 0, sizeof *ss);
    xrng_seed(&ss->rng_tof, s->sc->seed, BC_STREAM_TOF);
    for (uint32_t i = 0; i < PERC_NMOD; i++) {
        ss->rd[i].tof_valid = 0;
        ss->rd[i].tof_range_m = 0.0;
        ss->rd[i].cap_active = 0;
        ss->true_range_m[i] = -1.0;
    }
}

void bc_obstacle_pos(const scen_obstacle *o, double t_s, double pos_m[3])
{
    if (o->n_path == 0u) {
        memcpy(pos_m, o->pos_m, 3 * sizeof(double));
        return;
    }
    const scen_path_point *a = &o->path[0];
    if (t_s <= a->t_s || o->n_path == 1u) {
        memcpy(pos_m, a->pos_m, 3 * sizeof(double));
        return;
    }
    for (uint32_t i = 1; i < o->n_path; i++) {
        const scen_path_point *b = &o->path[i];
        if (t_s < b->t_s) {
            const double u = (t_s - a->t_s) / (b->t_s - a->t_s);
            for (int k = 0; k < 3; k++) pos_m[k] = a->pos_m[k] + u * (b->pos_m[k] - a->pos_m[k]);
            return;
        }
        a = b;
    }
    memcpy(pos_m, a->pos_m, 3 * sizeof(double));
}

double bc_ray(const bc_scene *s, double t_s, const double p_m[3], const double dir[3])
{
    double best = -1.0;
    for (uint32_t k = 0; k < s->sc->n_obst; k++) {
        const scen_obstacle *o = &s->sc->obst[k];
        if (o->shape == SCEN_SHAPE_NONE) continue;
        double pos[3];
        bc_obstacle_pos(o, t_s, pos);
        const double r = mju_rayGeom(pos, s->mat[k], o->size_m, p_m, dir, o->shape);
        if (r >= 0.0 && (best < 0.0 || r < best)) best = r;
    }
    return best;
}

double bc_surface_dist(const bc_scene *s, double t_s, const double p_m[3], double *material)
{
    double dmin = INFINITY;
    *material = 0.0;
    for (uint32_t k = 0; k < s->sc->n_obst; k++) {
        const scen_obstacle *o = &s->sc->obst[k];
        if (o->shape == SCEN_SHAPE_NONE) continue;
        double pos[3];
        bc_obstacle_pos(o, t_s, pos);
        const double d = sens_dist_geom(p_m, pos, s->mat[k], o->size_m, o->shape);
        if (d < dmin) {
            dmin = d;
            *material = o->material;
        }
    }
    return dmin;
}

static void sample_tof(bc_sensors *ss, const bc_scene *s, const perc_cloud *pc, double t_s)
{
    const sens_settings *st = &s->sc->sens;
    for (uint32_t i = 0; i < PERC_NMOD; i++) {
        const double r = bc_ray(s, t_s, pc->mod_pos_w[i], pc->mod_dir_w[i]);
        /* Two draws per module whatever the branch, so the stream stays aligned (as the plant). */
        const double u = xrng_uniform(&ss->rng_tof);
        const double n = xrng_gauss(&ss->rng_tof);
        ss->true_range_m[i] = r;
        if (r >= 0.0) {
            /* The hit must lie on some obstacle's surface: mju_rayGeom checked by
             * sens_dist_geom. */
            double hit[3], material;
            for (int c = 0; c < 3; c++) hit[c] = pc->mod_pos_w[i][c] + r * pc->mod_dir_w[i][c];
            ss->n_ray_checked++;
            ss->n_ray_off_surface += !(fabs(bc_surface_dist(s, t_s, hit, &material)) <= 1e-6);
        }
        perc_reading *rd = &ss->rd[i];
        if (u < st->tof_dropout_p) continue; /* sample lost: the host keeps the previous one */
        double meas;
        if (r < 0.0 || r > st->tof_max_m) {
            rd->tof_valid = 0;
            rd->tof_range_m = 0.0;
            continue;
        } else if (r < st->tof_blind_m) {
            meas = fmax(0.5 * r + st->tof_sigma_m * n, 0.0); /* the part's crosstalk error */
        } else {
            meas = r + (st->tof_sigma_m + st->tof_sigma_rel * r) * n;
        }
        if (meas > st->tof_max_m) {
            rd->tof_valid = 0;
            rd->tof_range_m = 0.0;
            continue;
        }
        rd->tof_valid = 1;
        rd->tof_range_m = 1e-3 * round(meas * 1000.0); /* the bus carries whole millimetres */
        ss->n_tof_hits++;
    }
}

static void sample_cap(bc_sensors *ss, const bc_scene *s, const perc_cloud *pc, double t_s)
{
    const sens_settings *st = &s->sc->sens;
    for (uint32_t i = 0; i < PERC_NMOD; i++) {
        double material;
        const double d = bc_surface_dist(s, t_s, pc->mod_pos_w[i], &material);
        const double fall = isfinite(d) ? st->cap_d0_m / (fmax(d, 0.0) + st->cap_d0_m) : 0.0;
        const double signal = st->cap_gain_counts * material * fall * fall;
        ss->rd[i].cap_active = (uint8_t)(signal >= s->cap_on_counts);
        ss->n_cap_on += ss->rd[i].cap_active;
    }
}

void bc_sensors_update(bc_sensors *ss, const bc_scene *s, const perc_cloud *pc, uint64_t t_us)
{
    const sens_settings *st = &s->sc->sens;
    const double t_s = 1e-6 * (double)t_us;
    if (t_us >= ss->next_tof_us) {
        sample_tof(ss, s, pc, t_s);
        ss->next_tof_us = t_us + st->tof_period_us;
    }
    if (t_us >= ss->next_cap_us) {
        sample_cap(ss, s, pc, t_s);
        ss->next_cap_us = t_us + st->cap_period_us;
    }
}
