#include "sim/scenario/scen.h"

#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DEG2RAD 0.017453292519943295

/* K_ENUM8: an enum into a uint8_t; K_U8/K_U16/K_U32: a decimal integer in [lo, hi]; K_USEC:
 * seconds in [lo, hi] into a uint64_t of microseconds; K_MODULE: "all" (-1) or an integer
 * index in [lo, hi] into an int16_t. */
typedef enum {
    K_DBL, K_RAD, K_PERIOD, K_U64, K_BOOL, K_ENUM, K_STR,
    K_ENUM8, K_U8, K_U16, K_U32, K_USEC, K_MODULE
} key_kind;

typedef struct {
    const char *name;
    key_kind kind;
    size_t off;              /* offset in the struct the section maps to */
    uint32_t n;              /* values expected (K_DBL/K_RAD); fewer are an error ... */
    uint32_t n_min;          /* ... unless n_min is set and at least n_min are given */
    double lo, hi;           /* admissible range of each value (after unit conversion) */
    const char *const *enums;  /* K_ENUM: names, index = value */
} key_def;

static const char *const IMP_NAMES[] = {"variable", "constant_high", "constant_low", NULL};
static const char *const SPACE_NAMES[] = {"joint", "cartesian", NULL};

#define SC(f) offsetof(scen_scenario, f)
#define SS(f) (offsetof(scen_scenario, sens) + offsetof(sens_settings, f))
static const key_def KEYS_SCENARIO[] = {
    {"name", K_STR, SC(name), 1, 0, 0, 0, NULL},
    {"duration_s", K_DBL, SC(duration_s), 1, 0, 1e-3, 3600.0, NULL},
    {"seed", K_U64, SC(seed), 1, 0, 0, 0, NULL},
    {NULL, K_DBL, 0, 0, 0, 0, 0, NULL},
};
static const key_def KEYS_IMPEDANCE[] = {
    {"mode", K_ENUM, SC(impedance_mode), 1, 0, 0, 0, IMP_NAMES},
    {NULL, K_DBL, 0, 0, 0, 0, 0, NULL},
};
static const key_def KEYS_CONTROLLER[] = {
    {"collision_avoidance", K_BOOL, SC(collision_avoidance), 1, 0, 0, 0, NULL},
    {"safecfg", K_BOOL, SC(safecfg), 1, 0, 0, 0, NULL},
    {"safecfg_gain", K_DBL, SC(safecfg_gain), 1, 0, 0.0, 100.0, NULL},
    {"k_max_nm_rad", K_DBL, SC(k_max_nm_rad), 1, 0, 0.0, 1e5, NULL},
    {"k_min_nm_rad", K_DBL, SC(k_min_nm_rad), 1, 0, 0.0, 1e5, NULL},
    {"d_far_m", K_DBL, SC(d_far_m), 1, 0, 0.0, 2.0, NULL},
    {"d_near_m", K_DBL, SC(d_near_m), 1, 0, 0.0, 2.0, NULL},
    {"qp_max_iter", K_U32, SC(qp_max_iter), 1, 0, 0.0, 1000.0, NULL},
    {NULL, K_DBL, 0, 0, 0, 0, 0, NULL},
};
static const key_def KEYS_TRAJECTORY[] = {
    {"space", K_ENUM, SC(space), 1, 0, 0, 0, SPACE_NAMES},
    {NULL, K_DBL, 0, 0, 0, 0, 0, NULL},
};
static const key_def KEYS_ROBOT[] = {
    {"q0_deg", K_RAD, SC(q0_rad), SCEN_NJ, 0, -3.06, 3.06, NULL},
    {"payload_mass_kg", K_DBL, SC(payload_mass_kg), 1, 0, 0.0, 7.0, NULL},
    {"payload_com_m", K_DBL, SC(payload_com_m), 3, 0, -0.5, 0.5, NULL},
    {"tau_noise_nm", K_DBL, SC(tau_noise_nm), 1, 0, 0.0, 10.0, NULL},
    {NULL, K_DBL, 0, 0, 0, 0, 0, NULL},
};
static const key_def KEYS_SENSORS[] = {
    {"tof_rate_hz", K_PERIOD, SS(tof_period_us), 1, 0, 1.0, 1000.0, NULL},
    {"cap_rate_hz", K_PERIOD, SS(cap_period_us), 1, 0, 1.0, 1000.0, NULL},
    {"tof_blind_m", K_DBL, SS(tof_blind_m), 1, 0, 0.0, 0.5, NULL},
    {"tof_max_m", K_DBL, SS(tof_max_m), 1, 0, 0.05, 10.0, NULL},
    {"tof_sigma_m", K_DBL, SS(tof_sigma_m), 1, 0, 0.0, 0.5, NULL},
    {"tof_sigma_rel", K_DBL, SS(tof_sigma_rel), 1, 0, 0.0, 1.0, NULL},
    {"tof_dropout_p", K_DBL, SS(tof_dropout_p), 1, 0, 0.0, 1.0, NULL},
    {"tof_see_floor", K_BOOL, SS(tof_see_floor), 1, 0, 0, 0, NULL},
    {"cap_base_counts", K_DBL, SS(cap_base_counts), 1, 0, 0.0, 1e9, NULL},
    {"cap_gain_counts", K_DBL, SS(cap_gain_counts), 1, 0, 0.0, 1e9, NULL},
    {"cap_d0_m", K_DBL, SS(cap_d0_m), 1, 0, 1e-4, 1.0, NULL},
    {"cap_sigma_counts", K_DBL, SS(cap_sigma_counts), 1, 0, 0.0, 1e6, NULL},
    {"cap_drift_sigma", K_DBL, SS(cap_drift_sigma), 1, 0, 0.0, 1e6, NULL},
    {"cap_drift_tau_s", K_DBL, SS(cap_drift_tau_s), 1, 0, 1e-3, 1e6, NULL},
    {NULL, K_DBL, 0, 0, 0, 0, 0, NULL},
};
static const char *const FAULT_KIND_NAMES[] = {"", "stuck_tof", "stuck_cap", NULL};
#define SF(f) offsetof(sens_fault, f)
/* [sensor_faultN]: the bit of key k in scen_scenario.fault_given is 1u << k (SF_* below). */
static const key_def KEYS_SENSOR_FAULT[] = {
    {"kind", K_ENUM8, SF(kind), 1, 0, 0, 0, FAULT_KIND_NAMES},
    {"cuff", K_U8, SF(cuff), 1, 0, 1.0, CUFF_COUNT, NULL},
    {"module", K_MODULE, SF(module), 1, 0, 0.0, CUFF_MODULES_MAX - 1u, NULL},
    {"start_s", K_USEC, SF(start_us), 1, 0, 0.0, 3600.0, NULL},
    {"end_s", K_USEC, SF(end_us), 1, 0, 0.0, 3600.0, NULL},
    {"tof_mm", K_U16, SF(tof_mm), 1, 0, 1.0, 65535.0, NULL},
    {"cap_counts", K_U32, SF(cap_counts), 1, 0, 1.0, 4294967295.0, NULL},
    {NULL, K_DBL, 0, 0, 0, 0, 0, NULL},
};
enum { SF_KIND, SF_CUFF, SF_MODULE, SF_START, SF_END, SF_TOF_MM, SF_CAP_COUNTS, SF_N };
/* Per key: required, or only for one kind (NONE: any). */
static const struct {
    bool required;
    uint8_t only_kind;
} SF_RULES[SF_N] = {
    {true, SENS_FAULT_NONE}, {true, SENS_FAULT_NONE}, {false, SENS_FAULT_NONE}, {true, SENS_FAULT_NONE},
    {true, SENS_FAULT_NONE}, {false, SENS_FAULT_STUCK_TOF}, {false, SENS_FAULT_STUCK_CAP},
};

static const char *const SHAPE_NAMES[] = {"none", "", "sphere", "capsule", "", "cylinder", "box", NULL};
#define SO(f) offsetof(scen_obstacle, f)
static const key_def KEYS_OBSTACLE[] = {
    {"shape", K_ENUM, SO(shape), 1, 0, 0, 0, SHAPE_NAMES},
    {"size_m", K_DBL, SO(size_m), 3, 1, 0.0, 5.0, NULL},
    {"pos_m", K_DBL, SO(pos_m), 3, 0, -10.0, 10.0, NULL},
    {"euler_deg", K_DBL, SO(euler_deg), 3, 0, -360.0, 360.0, NULL},
    {"material", K_DBL, SO(material), 1, 0, 0.0, 10.0, NULL},
    {"solref", K_DBL, SO(solref), 2, 0, 1e-3, 10.0, NULL},
    {NULL, K_DBL, 0, 0, 0, 0, 0, NULL},
};

void scen_defaults(scen_scenario *sc)
{
    memset(sc, 0, sizeof *sc);
    snprintf(sc->name, sizeof sc->name, "unnamed");
    sc->duration_s = 10.0;
    sc->seed = 1u;
    sc->impedance_mode = SCEN_IMP_VARIABLE;
    sc->safecfg_gain = 0.05;
    sc->k_max_nm_rad = 1000.0;   /* Fig. 4 of the paper */
    sc->k_min_nm_rad = 25.0;
    sc->d_far_m = 0.30;
    sc->d_near_m = 0.15;
    sc->qp_max_iter = 50u;       /* host/reactive's default */
    sc->space = SCEN_SPACE_JOINT;
    sc->payload_mass_kg = 0.25;
    sc->payload_com_m[0] = 0.02;   /* as in sim/models/iiwa7.xml */
    sc->payload_com_m[1] = -0.015;
    sc->payload_com_m[2] = 0.09;
    sc->tau_noise_nm = 0.05;
    sens_default_settings(&sc->sens);
    for (uint32_t i = 0; i < SCEN_OBST_MAX; i++) {
        sc->obst[i].shape = SCEN_SHAPE_NONE;
        sc->obst[i].material = 1.0;
        sc->obst[i].solref[0] = 0.02;   /* MuJoCo's default */
        sc->obst[i].solref[1] = 1.0;
    }
}

/* Up to max finite numbers separated by blanks or commas; *n gets the count. */
static int parse_numbers(const char *s, double *out, uint32_t max, uint32_t *n, char *why, size_t wl)
{
    *n = 0;
    for (;;) {
        while (*s == ' ' || *s == '\t' || *s == ',')
            s++;
        if (*s == '\0')
            return 0;
        char *end;
        errno = 0;
        const double v = strtod(s, &end);
        if (end == s || errno != 0 || !isfinite(v)) {
            snprintf(why, wl, "'%.40s' is not a finite number", s);
            return -1;
        }
        if (*end != '\0' && *end != ' ' && *end != '\t' && *end != ',') {
            snprintf(why, wl, "junk after number: '%.40s'", end);
            return -1;
        }
        if (*n == max) {
            snprintf(why, wl, "more than %u values", (unsigned)max);
            return -1;
        }
        out[(*n)++] = v;
        s = end;
    }
}

/* *n_given: how many values a numeric key was given (others: 1). */
static int set_key(void *base, const key_def *k, const char *value, uint32_t *n_given, char *why,
                   size_t wl)
{
    *n_given = 1;
    char *p = (char *)base + k->off;
    switch (k->kind) {
    case K_STR:
        if (strlen(value) >= SCEN_NAME_MAX) {
            snprintf(why, wl, "longer than %u characters", (unsigned)SCEN_NAME_MAX - 1u);
            return -1;
        }
        snprintf(p, SCEN_NAME_MAX, "%s", value);
        return 0;
    case K_BOOL:
        if (!strcmp(value, "true") || !strcmp(value, "on") || !strcmp(value, "1"))
            *(bool *)p = true;
        else if (!strcmp(value, "false") || !strcmp(value, "off") || !strcmp(value, "0"))
            *(bool *)p = false;
        else {
            snprintf(why, wl, "'%s' is not a boolean (true/false, on/off, 1/0)", value);
            return -1;
        }
        return 0;
    case K_ENUM:
    case K_ENUM8: {
        char names[128] = "";
        for (int32_t i = 0; k->enums[i]; i++) {
            if (!k->enums[i][0])
                continue;
            if (!strcmp(value, k->enums[i])) {
                if (k->kind == K_ENUM8)
                    *(uint8_t *)p = (uint8_t)i;
                else   /* "none" is index 0 of the shape names but SCEN_SHAPE_NONE (-1) as a value */
                    *(int32_t *)p = (k->enums == SHAPE_NAMES && i == 0) ? SCEN_SHAPE_NONE : i;
                return 0;
            }
            const size_t used = strlen(names);
            snprintf(names + used, sizeof names - used, "%s%s", used ? ", " : "", k->enums[i]);
        }
        snprintf(why, wl, "'%s' is not one of the admitted names (%s)", value, names);
        return -1;
    }
    case K_U8:
    case K_U16:
    case K_U32:
    case K_MODULE: {
        if (k->kind == K_MODULE && !strcmp(value, "all")) {
            *(int16_t *)p = -1;
            return 0;
        }
        char *end;
        errno = 0;
        const unsigned long long v = strtoull(value, &end, 10);
        if (end == value || *end != '\0' || errno != 0 || value[0] < '0' || value[0] > '9' ||
            (double)v < k->lo || (double)v > k->hi) {
            snprintf(why, wl, "'%s' is not %san integer in %.0f..%.0f", value,
                     k->kind == K_MODULE ? "'all' or " : "", k->lo, k->hi);
            return -1;
        }
        if (k->kind == K_U8)
            *(uint8_t *)p = (uint8_t)v;
        else if (k->kind == K_U16)
            *(uint16_t *)p = (uint16_t)v;
        else if (k->kind == K_U32)
            *(uint32_t *)p = (uint32_t)v;
        else
            *(int16_t *)p = (int16_t)v;
        return 0;
    }
    case K_U64: {
        char *end;
        errno = 0;
        const unsigned long long v = strtoull(value, &end, 0);
        if (end == value || *end != '\0' || errno != 0 || value[0] == '-') {
            snprintf(why, wl, "'%s' is not an unsigned integer", value);
            return -1;
        }
        *(uint64_t *)p = (uint64_t)v;
        return 0;
    }
    case K_DBL:
    case K_RAD:
    case K_PERIOD:
    case K_USEC: {
        double v[SCEN_NJ];
        uint32_t n;
        if (parse_numbers(value, v, k->n, &n, why, wl))
            return -1;
        /* size_m takes 1..3 values (sphere: 1); scen_validate checks the shape's count. */
        if (n != k->n && !(k->n_min && n >= k->n_min)) {
            snprintf(why, wl, "expected %u value(s), got %u", (unsigned)k->n, (unsigned)n);
            return -1;
        }
        *n_given = n;
        for (uint32_t i = 0; i < n; i++) {
            const double x = k->kind == K_RAD ? v[i] * DEG2RAD : v[i];
            if (x < k->lo || x > k->hi) {
                snprintf(why, wl, "value %g outside [%g, %g]", v[i],
                         k->kind == K_RAD ? k->lo / DEG2RAD : k->lo,
                         k->kind == K_RAD ? k->hi / DEG2RAD : k->hi);
                return -1;
            }
            if (k->kind == K_PERIOD)
                *(uint32_t *)p = (uint32_t)lround(1e6 / x);
            else if (k->kind == K_USEC)
                *(uint64_t *)p = (uint64_t)llround(x * 1e6);
            else
                ((double *)p)[i] = x;
        }
        for (uint32_t i = n; i < k->n && k->kind == K_DBL; i++)
            ((double *)p)[i] = 0.0;
        return 0;
    }
    }
    return -1;
}

static const key_def *find_key(const key_def *t, const char *name)
{
    for (; t->name; t++)
        if (!strcmp(t->name, name))
            return t;
    return NULL;
}

/* "<prefix><N>": N if N < max; -2 if N is out of range; -1 if name is not prefix + digits. */
static int prefixed_index(const char *name, const char *prefix, uint32_t max)
{
    const size_t n = strlen(prefix);
    if (strncmp(name, prefix, n) || name[n] < '0' || name[n] > '9')
        return -1;
    char *end;
    errno = 0;
    const unsigned long i = strtoul(name + n, &end, 10);
    if (*end != '\0')
        return -1;
    return (errno == 0 && i < max) ? (int)i : -2;
}

/* "wp<N>" with N < max: returns N, else -1. */
static int wp_index(const char *name, uint32_t max)
{
    const int i = prefixed_index(name, "wp", max);
    return i >= 0 ? i : -1;
}

static int set_value(scen_scenario *sc, const char *section, const char *name, const char *value,
                     char *why, size_t wl)
{
    const key_def *table = NULL;
    void *base = sc;
    const int oi = prefixed_index(section, "obstacle", SCEN_OBST_MAX);
    const int fi = prefixed_index(section, "sensor_fault", SENS_FAULTS_MAX);
    if (!strcmp(section, "scenario"))
        table = KEYS_SCENARIO;
    else if (!strcmp(section, "impedance"))
        table = KEYS_IMPEDANCE;
    else if (!strcmp(section, "controller"))
        table = KEYS_CONTROLLER;
    else if (!strcmp(section, "trajectory"))
        table = KEYS_TRAJECTORY;
    else if (!strcmp(section, "robot"))
        table = KEYS_ROBOT;
    else if (!strcmp(section, "sensors"))
        table = KEYS_SENSORS;
    else if (oi >= 0) {
        table = KEYS_OBSTACLE;
        base = &sc->obst[oi];
        if ((uint32_t)oi + 1u > sc->n_obst)
            sc->n_obst = (uint32_t)oi + 1u;
    } else if (fi >= 0) {
        table = KEYS_SENSOR_FAULT;
        base = &sc->sens.fault[fi];
        if ((uint32_t)fi + 1u > sc->sens.n_faults)
            sc->sens.n_faults = (uint32_t)fi + 1u;
    } else if (oi == -2 || fi == -2) {
        const bool o = oi == -2;
        snprintf(why, wl, "unknown section [%s] (%s0..%s%u)", section, o ? "obstacle" : "sensor_fault",
                 o ? "obstacle" : "sensor_fault", (unsigned)(o ? SCEN_OBST_MAX : SENS_FAULTS_MAX) - 1u);
        return -1;
    } else {
        snprintf(why, wl, "unknown section [%s]", section);
        return -1;
    }

    if (!strcmp(section, "trajectory") && wp_index(name, SCEN_WP_MAX) >= 0) {
        const int i = wp_index(name, SCEN_WP_MAX);
        double v[1 + SCEN_NJ];
        uint32_t n;
        if (parse_numbers(value, v, 1 + SCEN_NJ, &n, why, wl))
            return -1;
        if (n != 4 && n != 1 + SCEN_NJ) {
            snprintf(why, wl, "%s: expected 't_s x y z' (4 values) or 't_s q1..q7' (8), got %u",
                     name, (unsigned)n);
            return -1;
        }
        scen_waypoint *w = &sc->wp[i];
        memset(w, 0, sizeof *w);
        w->t_s = v[0];
        w->nv = n - 1u;
        for (uint32_t k = 1; k < n; k++)
            w->v[k - 1] = v[k];
        if ((uint32_t)i + 1u > sc->n_wp)
            sc->n_wp = (uint32_t)i + 1u;
        return 0;
    }
    if (oi >= 0 && wp_index(name, SCEN_PATH_MAX) >= 0) {
        const int i = wp_index(name, SCEN_PATH_MAX);
        double v[4];
        uint32_t n;
        if (parse_numbers(value, v, 4, &n, why, wl))
            return -1;
        if (n != 4) {
            snprintf(why, wl, "%s: expected 't_s x y z' (4 values), got %u", name, (unsigned)n);
            return -1;
        }
        scen_obstacle *o = &sc->obst[oi];
        o->path[i] = (scen_path_point){v[0], {v[1], v[2], v[3]}};
        o->path_set_mask |= 1u << i;
        if ((uint32_t)i + 1u > o->n_path)
            o->n_path = (uint32_t)i + 1u;
        return 0;
    }
    const key_def *k = find_key(table, name);
    if (!k && fi >= 0) {
        snprintf(why, wl, "unknown key '%s' in [%s] (kind, cuff, module, start_s, end_s, tof_mm, cap_counts)",
                 name, section);
        return -1;
    }
    if (!k) {
        snprintf(why, wl, "unknown key '%s' in [%s]", name, section);
        return -1;
    }
    uint32_t n_given;
    if (fi >= 0) {   /* these messages name the section and the key */
        char reason[112];   /* section and key are known (short) names here */
        if (set_key(base, k, value, &n_given, reason, sizeof reason)) {
            snprintf(why, wl, "[%.16s] %.16s: %s", section, name, reason);
            return -1;
        }
        sc->fault_given[fi] |= 1u << (uint32_t)(k - KEYS_SENSOR_FAULT);
        return 0;
    }
    if (set_key(base, k, value, &n_given, why, wl))
        return -1;
    if (k->off == SO(size_m) && table == KEYS_OBSTACLE)
        sc->obst[oi].n_size = n_given;
    return 0;
}

#define SEEN_MAX 256u

typedef struct {
    scen_scenario *sc;
    char why[160];
    bool failed;
    uint32_t n_seen;
    char seen[SEEN_MAX][64];
} load_ctx;

static int on_ini_value(void *user, const char *section, const char *name, const char *value)
{
    load_ctx *c = user;
    char why[160];
    char id[64];
    snprintf(id, sizeof id, "%s.%s", section, name);
    int rc = 0;
    for (uint32_t i = 0; i < c->n_seen; i++) {
        if (!strcmp(c->seen[i], id)) {
            snprintf(why, sizeof why, "duplicate key '%s' in [%s]", name, section);
            rc = -1;
        }
    }
    if (rc == 0 && c->n_seen == SEEN_MAX) {
        snprintf(why, sizeof why, "more than %u keys", (unsigned)SEEN_MAX);
        rc = -1;
    }
    if (rc == 0) {
        snprintf(c->seen[c->n_seen++], sizeof c->seen[0], "%s", id);
        rc = set_value(c->sc, section, name, value, why, sizeof why);
    }
    if (rc != 0 && !c->failed) {   /* keep the first reason: inih reports the first line */
        c->failed = true;
        snprintf(c->why, sizeof c->why, "%s", why);
    }
    return rc == 0;
}

int scen_load(scen_scenario *sc, const char *path, char *err, size_t err_len)
{
    scen_defaults(sc);
    static load_ctx ctx;   /* 16 kB of seen-keys: not on the stack; loading is not reentrant */
    memset(&ctx, 0, sizeof ctx);
    ctx.sc = sc;
    const int line = ini_parse(path, on_ini_value, &ctx);
    if (line == -1) {
        snprintf(err, err_len, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    if (line != 0) {
        snprintf(err, err_len, "%s:%d: %s", path, line,
                 ctx.failed ? ctx.why : "syntax error (expected [section] or key = value)");
        return -1;
    }
    char why[200];
    if (scen_validate(sc, why, sizeof why)) {
        snprintf(err, err_len, "%s: %s", path, why);
        return -1;
    }
    return 0;
}

int scen_set(scen_scenario *sc, const char *assignment, char *err, size_t err_len)
{
    char buf[256];
    if (strlen(assignment) >= sizeof buf) {
        snprintf(err, err_len, "--set: assignment too long");
        return -1;
    }
    snprintf(buf, sizeof buf, "%s", assignment);
    char *eq = strchr(buf, '=');
    char *dot = strchr(buf, '.');
    if (!eq || !dot || dot > eq || dot == buf || dot + 1 == eq) {
        snprintf(err, err_len, "--set '%s': expected section.key=value", assignment);
        return -1;
    }
    *eq = '\0';
    *dot = '\0';
    char why[160];
    if (set_value(sc, buf, dot + 1, eq + 1, why, sizeof why)) {
        snprintf(err, err_len, "--set '%s': %s", assignment, why);
        return -1;
    }
    return 0;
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

/* [sensor_faultN]: required keys, keys of the other kind, the module within its cuff, the window. */
static int validate_faults(const scen_scenario *sc, char *err, size_t err_len)
{
    for (uint32_t i = 0; i < sc->sens.n_faults && i < SENS_FAULTS_MAX; i++) {
        const sens_fault *f = &sc->sens.fault[i];
        const uint32_t given = sc->fault_given[i];
        if (given == 0u)
            continue;   /* slot unused (a higher one is) */
        for (uint32_t k = 0; k < SF_N; k++) {
            const char *key = KEYS_SENSOR_FAULT[k].name;
            if (SF_RULES[k].required && !(given & (1u << k))) {
                const key_def *d = &KEYS_SENSOR_FAULT[k];
                char takes[64];
                if (d->kind == K_ENUM8)
                    snprintf(takes, sizeof takes, "%s or %s", d->enums[1], d->enums[2]);
                else if (d->kind == K_USEC)
                    snprintf(takes, sizeof takes, "plant time, s, %g..%g", d->lo, d->hi);
                else
                    snprintf(takes, sizeof takes, "%.0f..%.0f", d->lo, d->hi);
                snprintf(err, err_len, "[sensor_fault%u] missing required key '%s' (%s)", (unsigned)i, key, takes);
                return -1;
            }
            const uint8_t only = SF_RULES[k].only_kind;
            if (only != SENS_FAULT_NONE && (given & (1u << k)) && f->kind != only) {
                snprintf(err, err_len, "[sensor_fault%u] key '%s' is for kind %s only (this one is %s)",
                         (unsigned)i, key, FAULT_KIND_NAMES[only], FAULT_KIND_NAMES[f->kind]);
                return -1;
            }
        }
        const uint32_t n_mod = CUFF_DESC[f->cuff - 1u].module_count;
        if (f->module >= 0 && (uint32_t)f->module >= n_mod) {
            snprintf(err, err_len, "[sensor_fault%u] module: cuff %u has modules 0..%u (or all), got %d",
                     (unsigned)i, (unsigned)f->cuff, (unsigned)n_mod - 1u, (int)f->module);
            return -1;
        }
        if (f->end_us <= f->start_us) {
            snprintf(err, err_len, "[sensor_fault%u] end_s: %g s must be after start_s (%g s)", (unsigned)i,
                     (double)f->end_us * 1e-6, (double)f->start_us * 1e-6);
            return -1;
        }
    }
    return 0;
}

int scen_validate(const scen_scenario *sc, char *err, size_t err_len)
{
    const uint32_t nv = sc->space == SCEN_SPACE_JOINT ? SCEN_NJ : 3u;
    if (sc->n_wp == 0) {
        snprintf(err, err_len, "[trajectory] has no waypoints (wp0 = t_s ...)");
        return -1;
    }
    for (uint32_t i = 0; i < sc->n_wp; i++) {
        const scen_waypoint *w = &sc->wp[i];
        if (w->nv == 0) {
            snprintf(err, err_len, "[trajectory] wp%u is missing (waypoints must be wp0..wpN)", (unsigned)i);
            return -1;
        }
        if (w->nv != nv) {
            snprintf(err, err_len, "[trajectory] wp%u has %u values after t_s, space '%s' needs %u",
                     (unsigned)i, (unsigned)w->nv, SPACE_NAMES[sc->space], (unsigned)nv);
            return -1;
        }
        if (i > 0 && !(w->t_s > sc->wp[i - 1].t_s)) {
            snprintf(err, err_len, "[trajectory] wp%u: time %g s not after wp%u's", (unsigned)i,
                     w->t_s, (unsigned)(i - 1));
            return -1;
        }
    }
    if (sc->k_min_nm_rad > sc->k_max_nm_rad || sc->d_near_m >= sc->d_far_m) {
        snprintf(err, err_len, "[controller] needs k_min_nm_rad <= k_max_nm_rad and d_near_m < d_far_m");
        return -1;
    }
    if (sc->sens.tof_blind_m >= sc->sens.tof_max_m) {
        snprintf(err, err_len, "[sensors] tof_blind_m must be below tof_max_m");
        return -1;
    }
    if (validate_faults(sc, err, err_len))
        return -1;
    for (uint32_t i = 0; i < sc->n_obst; i++) {
        const scen_obstacle *o = &sc->obst[i];
        if (o->shape == SCEN_SHAPE_NONE) {
            if (o->n_size || o->n_path) {
                snprintf(err, err_len, "[obstacle%u] has keys but no shape", (unsigned)i);
                return -1;
            }
            continue;
        }
        if (o->n_size != shape_sizes(o->shape)) {
            snprintf(err, err_len, "[obstacle%u] size_m: a %s takes %u value(s), got %u", (unsigned)i,
                     SHAPE_NAMES[o->shape], (unsigned)shape_sizes(o->shape), (unsigned)o->n_size);
            return -1;
        }
        for (uint32_t k = 0; k < o->n_size; k++) {
            if (!(o->size_m[k] > 0.0)) {
                snprintf(err, err_len, "[obstacle%u] size_m values must be positive", (unsigned)i);
                return -1;
            }
        }
        for (uint32_t k = 0; k < o->n_path; k++) {
            if (!(o->path_set_mask & (1u << k)) || (k > 0 && !(o->path[k].t_s > o->path[k - 1].t_s))) {
                snprintf(err, err_len, "[obstacle%u] wp%u: missing, or time not after wp%u's",
                         (unsigned)i, (unsigned)k, (unsigned)(k - 1));
                return -1;
            }
        }
    }
    return 0;
}
