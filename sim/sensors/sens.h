/* sens: sensor physics of the proximity cuffs (simulation only).
 *
 * For every sensing module (one MuJoCo site each, see sim/models/gen_model.py):
 *  - ToF: mj_ray from the site along its z axis against the active obstacles (geom group 1;
 *    the robot itself is never seen, the floor only with tof_see_floor). Below the blind
 *    zone the reading is wrong (status BLIND here, for tests; the part itself does not know);
 *    beyond the range limit (or no hit) it reads "no target"; Gaussian noise (constant +
 *    proportional part); seeded dropouts.
 *  - capacitive: raw counts = base + drift + gain * material * (d0 / (d + d0))^2, d the distance
 *    from the electrode (the site) to the nearest obstacle surface (analytic, sens_dist), the
 *    material factor that obstacle's; plus Gaussian noise and a slow Gauss-Markov drift.
 * Each kind is sampled at its own period, all modules at the same instants.
 *
 * Sensor faults (sens_settings.fault[], from the scenario's [sensor_faultN] sections): a stuck
 * part, produced by the physics at exact plant times instead of by a frame injector racing the
 * plant. A fault concerns one kind (ToF or capacitive) of one module of a cuff, or of every
 * module of that cuff (module -1), during the plant-time window [start_us, end_us); a sample
 * belongs to the window when its time sd->t_us does. Inside it, the module's output of that
 * kind is replaced after sampling:
 *  - stuck ToF with tof_mm > 0: range tof_mm with status OK, every sample. A stuck part still
 *    answers, so this replaces a dropout, a blind-zone and a no-target reading too.
 *  - stuck ToF with tof_mm 0 ("frozen"): the module's last ToF reading before the window, its
 *    status too (a dropout is no reading and is never frozen; a module that gave no reading
 *    yet freezes at its first reading in the window, which passes as it is).
 *  - stuck capacitive with cap_counts > 0: cap_counts; with 0: frozen at the last counts before
 *    the window (a module sampled for the first time in the window: its first counts).
 * The first fault of the table that matches a module wins. Sampling itself is unchanged (the
 * random draws are the same with and without a fault), so a run with a fault is bit-identical
 * to the run without it outside the window; truth_range_m / truth_dist_m stay the truth.
 * sd->n_fault_samples counts overridden module samples; sd->fault[i][kind - 1].active says
 * which fault, if any, set module i's last reading of that kind.
 *
 * The output is raw values per module, independent of any frame encoding: the stimulus
 * encoder (sim/sensors/stim_enc.h) turns them into frames.
 *
 * Style: settings / model / data, as MuJoCo and OSQP do; sens_process(..., dt_us) advances
 * the sensors by one control period. No heap, bounded loops. */
#ifndef SIM_SENSORS_SENS_H
#define SIM_SENSORS_SENS_H

#include <stdbool.h>
#include <stdint.h>

#include <mujoco/mujoco.h>

#include "cuff_desc.h"
#include "common/xrng.h"

#define SENS_MODULES    CUFF_MODULES_TOTAL
#define SENS_OBST_MAX   8u
#define SENS_FAULTS_MAX 4u

typedef enum {
    SENS_FAULT_NONE = 0,
    SENS_FAULT_STUCK_TOF = 1,
    SENS_FAULT_STUCK_CAP = 2
} sens_fault_kind;

typedef struct {
    uint8_t kind;              /* sens_fault_kind; NONE: slot unused */
    uint8_t cuff;              /* 1..CUFF_COUNT */
    int16_t module;            /* index within the cuff, or -1: every module of the cuff */
    uint64_t start_us, end_us; /* plant-time window [start_us, end_us) */
    uint16_t tof_mm;           /* stuck ToF: range reported with status OK; 0: frozen */
    uint32_t cap_counts;       /* stuck capacitive: counts reported; 0: frozen */
} sens_fault;

typedef struct {
    uint32_t tof_period_us;  /* ToF sample period (50 Hz -> 20000) */
    uint32_t cap_period_us;  /* capacitive sample period (200 S/s -> 5000) */
    double tof_blind_m;      /* below this the ToF reading is wrong (0.04) */
    double tof_max_m;        /* beyond this: no target (1.0) */
    double tof_sigma_m;      /* noise, constant part (1 sigma) */
    double tof_sigma_rel;    /* noise, part proportional to range */
    double tof_dropout_p;    /* probability that a sample is lost */
    bool tof_see_floor;      /* rays also hit the floor (off: the host has no ground filter) */
    double cap_base_counts;  /* raw counts with nothing near */
    double cap_gain_counts;  /* counts added by a material-1 object touching the electrode */
    double cap_d0_m;         /* distance scale of the (d0 / (d + d0))^2 fall-off */
    double cap_sigma_counts; /* white noise (1 sigma) */
    double cap_drift_sigma;  /* drift diffusion, counts / sqrt(s) */
    double cap_drift_tau_s;  /* drift correlation time */
    uint32_t n_faults;       /* slots of fault[] in use (unused ones have kind NONE); 0 */
    sens_fault fault[SENS_FAULTS_MAX];
} sens_settings;

void sens_default_settings(sens_settings *s);

typedef enum {
    SENS_TOF_OK = 0,
    SENS_TOF_BLIND = 1,     /* target closer than the blind zone: range is wrong */
    SENS_TOF_NO_TARGET = 2, /* nothing within range */
    SENS_TOF_DROPOUT = 3,   /* sample lost: no frame should be sent for it */
} sens_tof_status;

typedef struct {
    uint32_t n_modules;
    int32_t site[SENS_MODULES];   /* MuJoCo site id per module */
    uint8_t cuff[SENS_MODULES];   /* 1..CUFF_COUNT */
    uint8_t module[SENS_MODULES]; /* index within its cuff */
    uint32_t n_obst;              /* active obstacles */
    int32_t obst_geom[SENS_OBST_MAX];
    double obst_material[SENS_OBST_MAX];
} sens_model;

typedef struct {
    uint16_t tof_mm;     /* reported range */
    uint8_t tof_status;  /* sens_tof_status */
    bool tof_new;        /* sampled in the last sens_process */
    uint32_t cap_counts; /* raw capacitive counts */
    bool cap_new;
    double truth_range_m; /* ray range, -1 no hit (for tests and telemetry, not for the host) */
    double truth_dist_m;  /* distance to the nearest obstacle surface, INFINITY none */
} sens_module_out;

/* Per module and fault kind: what the faults need (see the file comment). A reading as one
 * number: ToF (status << 16) | mm, capacitive counts. */
typedef struct {
    uint8_t active;  /* 1 + index of the fault that set the last reading, 0: none */
    bool seen;       /* a true reading was taken (a ToF dropout is none) */
    bool frozen_set; /* the active frozen fault has its value */
    uint32_t last;   /* the last true reading */
    uint32_t frozen; /* what the active frozen fault reports */
} sens_fault_state;

typedef struct {
    uint64_t t_us;
    uint64_t next_tof_us, next_cap_us;
    xrng rng_tof, rng_cap;
    double drift_counts[SENS_MODULES];
    sens_module_out out[SENS_MODULES];
    uint64_t n_tof_samples, n_cap_samples, n_dropouts;
    sens_fault_state fault[SENS_MODULES][2]; /* [module][kind - 1] */
    uint64_t n_fault_samples;                /* module samples (either kind) a fault replaced */
} sens_data;

/* Find every module's site (named cuff<C>_m<M>) in m. Returns 0, or -1 with a message naming
 * the missing site in err. Obstacles start empty (sens_set_obstacles). */
int sens_model_init(sens_model *sm, const mjModel *m, char *err, uint32_t err_len);
void sens_set_obstacles(sens_model *sm, uint32_t n, const int32_t geom[], const double material[]);

void sens_reset(sens_data *sd, uint64_t seed);
/* Advance by dt_us; samples whatever kind is due (at most one sample per kind per call).
 * m/d must have up-to-date kinematics (site_xpos, site_xmat, geom_xpos, geom_xmat). */
void sens_process(sens_data *sd, const sens_model *sm, const sens_settings *s, const mjModel *m,
                  const mjData *d, uint32_t dt_us);
/* Sample both kinds now, whatever is due (benchmark, tests). */
/* Whether the next sens_process(sd, ..., dt_us) takes a sample of either kind (the schedule
 * alone: known before the step, e.g. to skip waiting for a step's sensors that sample nothing). */
bool sens_will_sample(const sens_data *sd, const sens_settings *s, uint32_t dt_us);
void sens_sample_all(sens_data *sd, const sens_model *sm, const sens_settings *s, const mjModel *m,
                     const mjData *d);

#endif
