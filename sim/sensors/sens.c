#include "sim/sensors/sens.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sim/sensors/sens_dist.h"

enum { RNG_STREAM_TOF = 1, RNG_STREAM_CAP = 2 };

/* Geom groups the rays see (sim/models/iiwa7.xml): active obstacles, and the floor if asked.
 * MuJoCo 2.2's mj_ray does not apply the group filter to planes, so the floor (the only geom of
 * the world body) is kept out by excluding body 0 as well. */
static const mjtByte SENS_RAY_GROUPS[mjNGROUP] = {0, 1, 0, 0, 0, 0};
static const mjtByte SENS_RAY_GROUPS_FLOOR[mjNGROUP] = {0, 1, 1, 0, 0, 0};

void sens_default_settings(sens_settings *s)
{
    *s = (sens_settings){
        .tof_period_us = 20000u, /* 50 Hz, docs/can-bus.md and the firmware's default */
        .cap_period_us = 5000u,  /* 200 S/s */
        .tof_blind_m = 0.040,
        .tof_max_m = 1.0,
        .tof_sigma_m = 0.003,
        .tof_sigma_rel = 0.01,
        .tof_dropout_p = 0.01,
        .tof_see_floor = false,
        /* 1 count = 1 aF (proto/stimulus.dbc). A 2 pF electrode; a hand (material 1) adds
         * 47 fF at 40 mm and 25 fF at 62 mm, around the firmware's default on/off thresholds
         * (40000 / 25000 counts above baseline), so the near flag covers the ToF blind zone. */
        .cap_base_counts = 2.0e6,
        .cap_gain_counts = 4.2e5,
        .cap_d0_m = 0.02,
        .cap_sigma_counts = 300.0,
        .cap_drift_sigma = 200.0, /* stationary spread sigma sqrt(tau/2): about 1100 counts */
        .cap_drift_tau_s = 60.0,
        .n_faults = 0u,
    };
    for (uint32_t i = 0; i < SENS_FAULTS_MAX; i++)
        s->fault[i].module = -1; /* a fault's default: every module of its cuff */
}

int sens_model_init(sens_model *sm, const mjModel *m, char *err, uint32_t err_len)
{
    memset(sm, 0, sizeof *sm);
    uint32_t n = 0;
    for (uint32_t c = 0; c < CUFF_COUNT; c++) {
        for (uint32_t k = 0; k < CUFF_DESC[c].module_count; k++) {
            char name[32];
            snprintf(name, sizeof name, "cuff%u_m%u", (unsigned)CUFF_DESC[c].cuff, (unsigned)k);
            const int id = mj_name2id(m, mjOBJ_SITE, name);
            if (id < 0) {
                snprintf(err, err_len,
                         "model has no site '%s' (was it built from proto/cuffs.json?)", name);
                return -1;
            }
            assert(n < SENS_MODULES);
            sm->site[n] = id;
            sm->cuff[n] = CUFF_DESC[c].cuff;
            sm->module[n] = (uint8_t)k;
            n++;
        }
    }
    sm->n_modules = n;
    return 0;
}

void sens_set_obstacles(sens_model *sm, uint32_t n, const int32_t geom[], const double material[])
{
    assert(n <= SENS_OBST_MAX);
    sm->n_obst = n;
    for (uint32_t i = 0; i < n; i++) {
        sm->obst_geom[i] = geom[i];
        sm->obst_material[i] = material[i];
    }
}

void sens_reset(sens_data *sd, uint64_t seed)
{
    memset(sd, 0, sizeof *sd);
    xrng_seed(&sd->rng_tof, seed, RNG_STREAM_TOF);
    xrng_seed(&sd->rng_cap, seed, RNG_STREAM_CAP);
    for (uint32_t i = 0; i < SENS_MODULES; i++) {
        sd->out[i].truth_range_m = -1.0;
        sd->out[i].truth_dist_m = INFINITY;
        sd->out[i].tof_status = SENS_TOF_NO_TARGET;
    }
}

static uint32_t clamp_u32(double v, double hi)
{
    return (uint32_t)lround(fmin(fmax(v, 0.0), hi));
}

/* The first fault of that kind whose window holds t_us and that covers the module, or -1. */
static int32_t fault_for(const sens_settings *s, uint8_t kind, uint8_t cuff, uint8_t module,
                         uint64_t t_us)
{
    for (uint32_t f = 0; f < s->n_faults && f < SENS_FAULTS_MAX; f++) {
        const sens_fault *fl = &s->fault[f];
        if (fl->kind == kind && fl->cuff == cuff &&
            (fl->module < 0 || fl->module == (int16_t)module) && t_us >= fl->start_us &&
            t_us < fl->end_us)
            return (int32_t)f;
    }
    return -1;
}

/* A module's reading of one kind as one number: ToF (status << 16) | mm, capacitive counts. */
static uint32_t reading_get(const sens_module_out *o, uint8_t kind)
{
    return kind == SENS_FAULT_STUCK_TOF ? ((uint32_t)o->tof_status << 16) | o->tof_mm
                                        : o->cap_counts;
}

static void reading_put(sens_module_out *o, uint8_t kind, uint32_t v)
{
    if (kind == SENS_FAULT_STUCK_TOF) {
        o->tof_mm = (uint16_t)(v & 0xffffu);
        o->tof_status = (uint8_t)(v >> 16);
    } else {
        o->cap_counts = v;
    }
}

/* After a sample of one kind: stuck modules report the stuck reading instead (file comment of
 * sens.h). The truth of this sample is kept for a fault that freezes later. */
static void apply_faults(sens_data *sd, const sens_model *sm, const sens_settings *s, uint8_t kind)
{
    if (s->n_faults == 0u) /* constant during a run: no state to keep either */
        return;
    for (uint32_t i = 0; i < sm->n_modules; i++) {
        sens_module_out *o = &sd->out[i];
        sens_fault_state *fs = &sd->fault[i][kind - 1u];
        const int32_t f = fault_for(s, kind, sm->cuff[i], sm->module[i], sd->t_us);
        const uint8_t tag = (uint8_t)(f + 1);
        if (tag !=
            fs->active) { /* a fault begins (or another takes over): freeze the last reading */
            fs->active = tag;
            fs->frozen_set = fs->seen;
            fs->frozen = fs->last;
        }
        const uint32_t truth = reading_get(o, kind);
        const bool reading = kind != SENS_FAULT_STUCK_TOF || o->tof_status != SENS_TOF_DROPOUT;
        if (reading) {
            fs->seen = true;
            fs->last = truth;
        }
        if (f < 0) continue;
        const sens_fault *fl = &s->fault[f];
        /* the stuck value; 0: frozen (a set ToF range has status OK = 0 in the upper half) */
        const uint32_t stuck = kind == SENS_FAULT_STUCK_TOF ? fl->tof_mm : fl->cap_counts;
        if (stuck > 0u) {
            reading_put(o, kind, stuck);
        } else if (fs->frozen_set) {
            reading_put(o, kind, fs->frozen);
        } else { /* nothing read before the window: this reading (if it is one) is frozen */
            fs->frozen_set = reading;
            fs->frozen = truth;
            continue;
        }
        sd->n_fault_samples++;
    }
}

static void sample_tof(sens_data *sd, const sens_model *sm, const sens_settings *s,
                       const mjModel *m, const mjData *d)
{
    for (uint32_t i = 0; i < sm->n_modules; i++) {
        const int32_t site = sm->site[i];
        const mjtNum *p = d->site_xpos + 3 * site;
        const mjtNum *R = d->site_xmat + 9 * site;
        const mjtNum dir[3] = {R[2], R[5], R[8]}; /* the site's z axis: the viewing direction */
        int geomid = -1;
        const double r = s->tof_see_floor
                             ? mj_ray(m, d, p, dir, SENS_RAY_GROUPS_FLOOR, 1, -1, &geomid)
                             : mj_ray(m, d, p, dir, SENS_RAY_GROUPS, 1, 0, &geomid);
        /* Fixed number of draws per module, whatever the branch: the stream stays aligned. */
        const double u = xrng_uniform(&sd->rng_tof);
        const double n = xrng_gauss(&sd->rng_tof);
        sens_module_out *o = &sd->out[i];
        o->truth_range_m = r;
        o->tof_new = true;
        double meas = 0.0;
        if (u < s->tof_dropout_p) {
            o->tof_status = SENS_TOF_DROPOUT;
            sd->n_dropouts++;
        } else if (r < 0.0 || r > s->tof_max_m) {
            o->tof_status = SENS_TOF_NO_TARGET;
        } else if (r < s->tof_blind_m) {
            /* Too close: the return drowns in cover-glass crosstalk and the part reports a
             * range that is wrong (here: half the true one, noisy) with a "valid" status;
             * only a plausibility test on the range (the firmware's min_mm) can catch it. */
            o->tof_status = SENS_TOF_BLIND;
            meas = fmax(0.5 * r + s->tof_sigma_m * n, 0.0);
        } else {
            meas = r + (s->tof_sigma_m + s->tof_sigma_rel * r) * n;
            o->tof_status = meas > s->tof_max_m ? SENS_TOF_NO_TARGET : SENS_TOF_OK;
        }
        o->tof_mm = o->tof_status == SENS_TOF_OK || o->tof_status == SENS_TOF_BLIND
                        ? (uint16_t)clamp_u32(meas * 1000.0, 65535.0)
                        : 0u;
    }
    apply_faults(sd, sm, s, SENS_FAULT_STUCK_TOF);
    sd->n_tof_samples++;
}

static void sample_cap(sens_data *sd, const sens_model *sm, const sens_settings *s,
                       const mjModel *m, const mjData *d)
{
    const double dt_s = (double)s->cap_period_us * 1e-6;
    const double decay = exp(-dt_s / s->cap_drift_tau_s);
    const double step_sigma = s->cap_drift_sigma * sqrt(dt_s);
    for (uint32_t i = 0; i < sm->n_modules; i++) {
        const mjtNum *p = d->site_xpos + 3 * sm->site[i];
        double dmin = INFINITY, mat = 0.0;
        for (uint32_t k = 0; k < sm->n_obst; k++) {
            const int32_t g = sm->obst_geom[k];
            const double dist = sens_dist_geom(p, d->geom_xpos + 3 * g, d->geom_xmat + 9 * g,
                                               m->geom_size + 3 * g, m->geom_type[g]);
            if (dist < dmin) {
                dmin = dist;
                mat = sm->obst_material[k];
            }
        }
        sd->drift_counts[i] = sd->drift_counts[i] * decay + step_sigma * xrng_gauss(&sd->rng_cap);
        const double n = xrng_gauss(&sd->rng_cap);
        /* (d0 / (d + d0))^2: flat while touching, falling like 1/d^2 beyond the electrode size */
        const double fall = isfinite(dmin) ? s->cap_d0_m / (fmax(dmin, 0.0) + s->cap_d0_m) : 0.0;
        const double signal = s->cap_gain_counts * mat * fall * fall;
        sens_module_out *o = &sd->out[i];
        o->truth_dist_m = dmin;
        o->cap_counts = clamp_u32(s->cap_base_counts + sd->drift_counts[i] + signal +
                                      s->cap_sigma_counts * n,
                                  4294967295.0);
        o->cap_new = true;
    }
    apply_faults(sd, sm, s, SENS_FAULT_STUCK_CAP);
    sd->n_cap_samples++;
}

/* sens_process's schedule, without its side effects: keep the two in step. */
bool sens_will_sample(const sens_data *sd, const sens_settings *s, uint32_t dt_us)
{
    const uint64_t t = sd->t_us + dt_us;
    const uint64_t next_tof = sd->t_us == 0u ? s->tof_period_us : sd->next_tof_us;
    const uint64_t next_cap = sd->t_us == 0u ? s->cap_period_us : sd->next_cap_us;
    return t >= next_tof || t >= next_cap;
}

void sens_process(sens_data *sd, const sens_model *sm, const sens_settings *s, const mjModel *m,
                  const mjData *d, uint32_t dt_us)
{
    assert(s->tof_period_us > 0u && s->cap_period_us > 0u);
    for (uint32_t i = 0; i < sm->n_modules; i++) {
        sd->out[i].tof_new = false;
        sd->out[i].cap_new = false;
    }
    if (sd->t_us == 0u) { /* first call after reset: first samples one period in */
        sd->next_tof_us = s->tof_period_us;
        sd->next_cap_us = s->cap_period_us;
    }
    sd->t_us += dt_us;
    if (sd->t_us >= sd->next_tof_us) {
        sample_tof(sd, sm, s, m, d);
        sd->next_tof_us += s->tof_period_us;
        if (sd->next_tof_us <= sd->t_us) /* dt longer than the period: keep the grid, skip */
            sd->next_tof_us = sd->t_us + s->tof_period_us;
    }
    if (sd->t_us >= sd->next_cap_us) {
        sample_cap(sd, sm, s, m, d);
        sd->next_cap_us += s->cap_period_us;
        if (sd->next_cap_us <= sd->t_us) sd->next_cap_us = sd->t_us + s->cap_period_us;
    }
}

void sens_sample_all(sens_data *sd, const sens_model *sm, const sens_settings *s, const mjModel *m,
                     const mjData *d)
{
    sample_tof(sd, sm, s, m, d);
    sample_cap(sd, sm, s, m, d);
}
