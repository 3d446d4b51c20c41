#include "sim/scenario/scen.h"

#include <stdio.h>
#include <string.h>

#include "body_regions.h"
#include "common/ini_keys.h"

#define SC(f) offsetof(scen_scenario, f)
#define SS(f) (offsetof(scen_scenario, sens) + offsetof(sens_settings, f))
static const ini_keys_def KEYS_SCENARIO[] = {
    {"name", IK_STR, SC(name), SCEN_NAME_MAX, 0, 0, 0, NULL},
    {"duration_s", IK_DBL, SC(duration_s), 1, 0, 1e-3, 3600.0, NULL},
    {"seed", IK_U64, SC(seed), 1, 0, 0, 0, NULL},
    {NULL, IK_DBL, 0, 0, 0, 0, 0, NULL},
};
static const ini_keys_def KEYS_ROBOT[] = {
    {"q0_deg", IK_RAD, SC(q0_rad), SCEN_NJ, 0, -3.06, 3.06, NULL},
    {"payload_mass_kg", IK_DBL, SC(payload_mass_kg), 1, 0, 0.0, 7.0, NULL},
    {"payload_com_m", IK_DBL, SC(payload_com_m), 3, 0, -0.5, 0.5, NULL},
    {"tau_noise_nm", IK_DBL, SC(tau_noise_nm), 1, 0, 0.0, 10.0, NULL},
    {NULL, IK_DBL, 0, 0, 0, 0, 0, NULL},
};
static const ini_keys_def KEYS_SENSORS[] = {
    {"tof_rate_hz", IK_PERIOD, SS(tof_period_us), 1, 0, 1.0, 1000.0, NULL},
    {"cap_rate_hz", IK_PERIOD, SS(cap_period_us), 1, 0, 1.0, 1000.0, NULL},
    {"tof_blind_m", IK_DBL, SS(tof_blind_m), 1, 0, 0.0, 0.5, NULL},
    {"tof_max_m", IK_DBL, SS(tof_max_m), 1, 0, 0.05, 10.0, NULL},
    {"tof_sigma_m", IK_DBL, SS(tof_sigma_m), 1, 0, 0.0, 0.5, NULL},
    {"tof_sigma_rel", IK_DBL, SS(tof_sigma_rel), 1, 0, 0.0, 1.0, NULL},
    {"tof_dropout_p", IK_DBL, SS(tof_dropout_p), 1, 0, 0.0, 1.0, NULL},
    {"tof_see_floor", IK_BOOL, SS(tof_see_floor), 1, 0, 0, 0, NULL},
    {"cap_base_counts", IK_DBL, SS(cap_base_counts), 1, 0, 0.0, 1e9, NULL},
    {"cap_gain_counts", IK_DBL, SS(cap_gain_counts), 1, 0, 0.0, 1e9, NULL},
    {"cap_d0_m", IK_DBL, SS(cap_d0_m), 1, 0, 1e-4, 1.0, NULL},
    {"cap_sigma_counts", IK_DBL, SS(cap_sigma_counts), 1, 0, 0.0, 1e6, NULL},
    {"cap_drift_sigma", IK_DBL, SS(cap_drift_sigma), 1, 0, 0.0, 1e6, NULL},
    {"cap_drift_tau_s", IK_DBL, SS(cap_drift_tau_s), 1, 0, 1e-3, 1e6, NULL},
    {NULL, IK_DBL, 0, 0, 0, 0, 0, NULL},
};
static const char *const FAULT_KIND_NAMES[] = {"", "stuck_tof", "stuck_cap", NULL};
#define SF(f) offsetof(sens_fault, f)
/* [sensor_faultN]: the bit of key k in scen_scenario.fault_given is 1u << k (SF_* below). */
static const ini_keys_def KEYS_SENSOR_FAULT[] = {
    {"kind", IK_ENUM8, SF(kind), 1, 0, 0, 0, FAULT_KIND_NAMES},
    {"cuff", IK_U8, SF(cuff), 1, 0, 1.0, CUFF_COUNT, NULL},
    {"module", IK_MODULE, SF(module), 1, 0, 0.0, CUFF_MODULES_MAX - 1u, NULL},
    {"start_s", IK_USEC, SF(start_us), 1, 0, 0.0, 3600.0, NULL},
    {"end_s", IK_USEC, SF(end_us), 1, 0, 0.0, 3600.0, NULL},
    {"tof_mm", IK_U16, SF(tof_mm), 1, 0, 1.0, 65535.0, NULL},
    {"cap_counts", IK_U32, SF(cap_counts), 1, 0, 1.0, 4294967295.0, NULL},
    {NULL, IK_DBL, 0, 0, 0, 0, 0, NULL},
};
enum { SF_KIND, SF_CUFF, SF_MODULE, SF_START, SF_END, SF_TOF_MM, SF_CAP_COUNTS, SF_N };
/* Per key: required, or only for one kind (NONE: any). */
static const struct {
    bool required;
    uint8_t only_kind;
} SF_RULES[SF_N] = {
    {true, SENS_FAULT_NONE},       {true, SENS_FAULT_NONE}, {false, SENS_FAULT_NONE},
    {true, SENS_FAULT_NONE},       {true, SENS_FAULT_NONE}, {false, SENS_FAULT_STUCK_TOF},
    {false, SENS_FAULT_STUCK_CAP},
};

static const char *const SHAPE_NAMES[] = {"none", "",         "sphere", "capsule",
                                          "",     "cylinder", "box",    NULL};
static const char *const CONTACT_NAMES[] = {"transient", "clamped", NULL};
#define SO(f) offsetof(scen_obstacle, f)
static const ini_keys_def KEYS_OBSTACLE[] = {
    {"shape", IK_ENUM, SO(shape), 1, 0, 0, 0, SHAPE_NAMES},
    {"size_m", IK_DBL, SO(size_m), 3, 1, 0.0, 5.0, NULL},
    {"pos_m", IK_DBL, SO(pos_m), 3, 0, -10.0, 10.0, NULL},
    {"euler_deg", IK_DBL, SO(euler_deg), 3, 0, -360.0, 360.0, NULL},
    {"material", IK_DBL, SO(material), 1, 0, 0.0, 10.0, NULL},
    {"solref", IK_DBL, SO(solref), 2, 0, 1e-3, 10.0, NULL},
    {"body_region", IK_ENUM, SO(body_region), 1, 0, 0, 0, BODY_REGION_NAMES},
    {"contact", IK_ENUM, SO(contact), 1, 0, 0, 0, CONTACT_NAMES},
    {"recoil_dir", IK_DBL, SO(recoil_dir), 3, 0, -1.0, 1.0, NULL},
    {NULL, IK_DBL, 0, 0, 0, 0, 0, NULL},
};
#define BODY_GIVEN_CONTACT    1u
#define BODY_GIVEN_RECOIL_DIR 2u

void scen_defaults(scen_scenario *sc)
{
    memset(sc, 0, sizeof *sc);
    snprintf(sc->name, sizeof sc->name, "unnamed");
    sc->duration_s = 10.0;
    sc->seed = 1u;
    sc->payload_mass_kg = 0.25;
    sc->payload_com_m[0] = 0.02; /* as in sim/models/iiwa7.xml */
    sc->payload_com_m[1] = -0.015;
    sc->payload_com_m[2] = 0.09;
    sc->tau_noise_nm = 0.05;
    sens_default_settings(&sc->sens);
    for (uint32_t i = 0; i < SCEN_OBST_MAX; i++) {
        sc->obst[i].shape = SCEN_SHAPE_NONE;
        sc->obst[i].material = 1.0;
        sc->obst[i].solref[0] = 0.02; /* MuJoCo's default */
        sc->obst[i].solref[1] = 1.0;
    }
}

int scen_set_key(scen_scenario *sc, const char *section, const char *name, const char *value,
                 char *why, size_t why_len)
{
    const ini_keys_def *table = NULL;
    void *base = sc;
    const int oi = ini_keys_prefixed_index(section, "obstacle", SCEN_OBST_MAX);
    const int fi = ini_keys_prefixed_index(section, "sensor_fault", SENS_FAULTS_MAX);
    if (!strcmp(section, "scenario"))
        table = KEYS_SCENARIO;
    else if (!strcmp(section, "robot"))
        table = KEYS_ROBOT;
    else if (!strcmp(section, "sensors"))
        table = KEYS_SENSORS;
    else if (oi >= 0) {
        table = KEYS_OBSTACLE;
        base = &sc->obst[oi];
        if ((uint32_t)oi + 1u > sc->n_obst) sc->n_obst = (uint32_t)oi + 1u;
    } else if (fi >= 0) {
        table = KEYS_SENSOR_FAULT;
        base = &sc->sens.fault[fi];
        if ((uint32_t)fi + 1u > sc->sens.n_faults) sc->sens.n_faults = (uint32_t)fi + 1u;
    } else if (oi == -2 || fi == -2) {
        const bool o = oi == -2;
        snprintf(why, why_len, "unknown section [%s] (%s0..%s%u)", section,
                 o ? "obstacle" : "sensor_fault", o ? "obstacle" : "sensor_fault",
                 (unsigned)(o ? SCEN_OBST_MAX : SENS_FAULTS_MAX) - 1u);
        return -1;
    } else {
        return SCEN_NOT_MINE;
    }

    const int pi = oi >= 0 ? ini_keys_prefixed_index(name, "wp", SCEN_PATH_MAX) : -1;
    if (pi >= 0) { /* [obstacleN] wpK = t_s x y z */
        double v[4];
        uint32_t n;
        if (ini_keys_parse_numbers(value, v, 4, &n, why, why_len)) return -1;
        if (n != 4) {
            snprintf(why, why_len, "%s: expected 't_s x y z' (4 values), got %u", name,
                     (unsigned)n);
            return -1;
        }
        scen_obstacle *o = &sc->obst[oi];
        o->path[pi] = (scen_path_point){v[0], {v[1], v[2], v[3]}};
        o->path_set_mask |= 1u << pi;
        if ((uint32_t)pi + 1u > o->n_path) o->n_path = (uint32_t)pi + 1u;
        return 0;
    }
    const ini_keys_def *k = ini_keys_find(table, name);
    if (!k && fi >= 0) {
        snprintf(
            why, why_len,
            "unknown key '%s' in [%s] (kind, cuff, module, start_s, end_s, tof_mm, cap_counts)",
            name, section);
        return -1;
    }
    if (!k) {
        snprintf(why, why_len, "unknown key '%s' in [%s]", name, section);
        return -1;
    }
    uint32_t n_given;
    if (fi >= 0) {        /* these messages name the section and the key */
        char reason[112]; /* section and key are known (short) names here */
        if (ini_keys_set(base, k, value, &n_given, reason, sizeof reason)) {
            snprintf(why, why_len, "[%.16s] %.16s: %s", section, name, reason);
            return -1;
        }
        sc->fault_given[fi] |= 1u << (uint32_t)(k - KEYS_SENSOR_FAULT);
        return 0;
    }
    if (ini_keys_set(base, k, value, &n_given, why, why_len)) return -1;
    if (table == KEYS_OBSTACLE && k->off == SO(size_m)) sc->obst[oi].n_size = n_given;
    if (table == KEYS_OBSTACLE && k->off == SO(contact))
        sc->obst[oi].body_given |= BODY_GIVEN_CONTACT;
    if (table == KEYS_OBSTACLE && k->off == SO(recoil_dir))
        sc->obst[oi].body_given |= BODY_GIVEN_RECOIL_DIR;
    /* "none" is index 0 of the shape names but SCEN_SHAPE_NONE (-1) as a value */
    if (table == KEYS_OBSTACLE && k->off == SO(shape) && sc->obst[oi].shape == 0)
        sc->obst[oi].shape = SCEN_SHAPE_NONE;
    return 0;
}

void scen_sections(char *buf, size_t len)
{
    snprintf(buf, len,
             "scenario, robot, sensors, obstacle0..obstacle%u, sensor_fault0..sensor_fault%u",
             (unsigned)SCEN_OBST_MAX - 1u, (unsigned)SENS_FAULTS_MAX - 1u);
}

static uint32_t shape_sizes(int32_t shape)
{
    switch (shape) {
    case SCEN_SHAPE_SPHERE: return 1;
    case SCEN_SHAPE_CAPSULE:
    case SCEN_SHAPE_CYLINDER: return 2;
    case SCEN_SHAPE_BOX: return 3;
    default: return 0;
    }
}

/* [sensor_faultN]: required keys, keys of the other kind, the module within its cuff, the
 * window. */
static int validate_faults(const scen_scenario *sc, char *err, size_t err_len)
{
    for (uint32_t i = 0; i < sc->sens.n_faults && i < SENS_FAULTS_MAX; i++) {
        const sens_fault *f = &sc->sens.fault[i];
        const uint32_t given = sc->fault_given[i];
        if (given == 0u) continue; /* slot unused (a higher one is) */
        for (uint32_t k = 0; k < SF_N; k++) {
            const char *key = KEYS_SENSOR_FAULT[k].name;
            if (SF_RULES[k].required && !(given & (1u << k))) {
                const ini_keys_def *d = &KEYS_SENSOR_FAULT[k];
                char takes[64];
                if (d->kind == IK_ENUM8)
                    snprintf(takes, sizeof takes, "%s or %s", d->enums[1], d->enums[2]);
                else if (d->kind == IK_USEC)
                    snprintf(takes, sizeof takes, "plant time, s, %g..%g", d->lo, d->hi);
                else
                    snprintf(takes, sizeof takes, "%.0f..%.0f", d->lo, d->hi);
                snprintf(err, err_len, "[sensor_fault%u] missing required key '%s' (%s)",
                         (unsigned)i, key, takes);
                return -1;
            }
            const uint8_t only = SF_RULES[k].only_kind;
            if (only != SENS_FAULT_NONE && (given & (1u << k)) && f->kind != only) {
                snprintf(err, err_len,
                         "[sensor_fault%u] key '%s' is for kind %s only (this one is %s)",
                         (unsigned)i, key, FAULT_KIND_NAMES[only], FAULT_KIND_NAMES[f->kind]);
                return -1;
            }
        }
        const uint32_t n_mod = CUFF_DESC[f->cuff - 1u].module_count;
        if (f->module >= 0 && (uint32_t)f->module >= n_mod) {
            snprintf(err, err_len,
                     "[sensor_fault%u] module: cuff %u has modules 0..%u (or all), got %d",
                     (unsigned)i, (unsigned)f->cuff, (unsigned)n_mod - 1u, (int)f->module);
            return -1;
        }
        if (f->end_us <= f->start_us) {
            snprintf(err, err_len, "[sensor_fault%u] end_s: %g s must be after start_s (%g s)",
                     (unsigned)i, (double)f->end_us * 1e-6, (double)f->start_us * 1e-6);
            return -1;
        }
    }
    return 0;
}

/* [obstacleN] body_region, contact, recoil_dir: contact and recoil_dir belong to a body
 * region, which needs a recoil direction (a unit vector is not required: the plant
 * normalises it). */
static int validate_body_region(const scen_obstacle *o, uint32_t i, char *err, size_t err_len)
{
    if (!o->body_region) {
        if (o->body_given) {
            snprintf(err, err_len,
                     "[obstacle%u] %s: only for a body-region obstacle (set body_region)",
                     (unsigned)i, o->body_given & BODY_GIVEN_CONTACT ? "contact" : "recoil_dir");
            return -1;
        }
        return 0;
    }
    const double *r = o->recoil_dir;
    if (!(o->body_given & BODY_GIVEN_RECOIL_DIR) ||
        r[0] * r[0] + r[1] * r[1] + r[2] * r[2] < 1e-6) {
        snprintf(err, err_len,
                 "[obstacle%u] body_region %s needs recoil_dir = x y z (world direction the "
                 "body part recoils in, away from the robot; not zero)",
                 (unsigned)i, BODY_REGION_NAMES[o->body_region]);
        return -1;
    }
    if (o->n_path) {
        snprintf(err, err_len,
                 "[obstacle%u] a body-region obstacle is static (pos_m): wp keys are not "
                 "admitted",
                 (unsigned)i);
        return -1;
    }
    return 0;
}

int scen_validate(const scen_scenario *sc, char *err, size_t err_len)
{
    if (sc->sens.tof_blind_m >= sc->sens.tof_max_m) {
        snprintf(err, err_len, "[sensors] tof_blind_m must be below tof_max_m");
        return -1;
    }
    if (validate_faults(sc, err, err_len)) return -1;
    for (uint32_t i = 0; i < sc->n_obst; i++) {
        const scen_obstacle *o = &sc->obst[i];
        if (o->shape == SCEN_SHAPE_NONE) {
            if (o->n_size || o->n_path || o->body_region || o->body_given) {
                snprintf(err, err_len, "[obstacle%u] has keys but no shape", (unsigned)i);
                return -1;
            }
            continue;
        }
        if (o->n_size != shape_sizes(o->shape)) {
            snprintf(err, err_len, "[obstacle%u] size_m: a %s takes %u value(s), got %u",
                     (unsigned)i, SHAPE_NAMES[o->shape], (unsigned)shape_sizes(o->shape),
                     (unsigned)o->n_size);
            return -1;
        }
        for (uint32_t k = 0; k < o->n_size; k++) {
            if (!(o->size_m[k] > 0.0)) {
                snprintf(err, err_len, "[obstacle%u] size_m values must be positive", (unsigned)i);
                return -1;
            }
        }
        if (validate_body_region(o, i, err, err_len)) return -1;
        for (uint32_t k = 0; k < o->n_path; k++) {
            if (!(o->path_set_mask & (1u << k)) ||
                (k > 0 && !(o->path[k].t_s > o->path[k - 1].t_s))) {
                snprintf(err, err_len, "[obstacle%u] wp%u: missing, or time not after wp%u's",
                         (unsigned)i, (unsigned)k, (unsigned)(k - 1));
                return -1;
            }
        }
    }
    return 0;
}
