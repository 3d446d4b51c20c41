#include "host/config/host_config.h"

#include <stdio.h>
#include <string.h>

#include "body_regions.h"
#include "common/ini_keys.h"

static const char *const IMP_NAMES[] = {"variable", "constant_high", "constant_low", NULL};
/* index = host/impedance's imp_stability */
static const char *const STABILITY_NAMES[] = {"tank", "kronander", NULL};
static const char *const SCHEDULE_NAMES[] = {"distance", "ttc", NULL}; /* imp_schedule */
static const char *const SPACE_NAMES[] = {"joint", "cartesian", NULL};
/* index = host/safecfg's sc_objective */
static const char *const SC_OBJECTIVE_NAMES[] = {"manipulability", "effective_mass", NULL};

#define HC(f) offsetof(host_config, f)
static const ini_keys_def KEYS_IMPEDANCE[] = {
    {"mode", IK_ENUM, HC(impedance_mode), 1, 0, 0, 0, IMP_NAMES},
    {"stability", IK_ENUM, HC(impedance_stability), 1, 0, 0, 0, STABILITY_NAMES},
    {"schedule", IK_ENUM, HC(impedance_schedule), 1, 0, 0, 0, SCHEDULE_NAMES},
    {NULL, IK_DBL, 0, 0, 0, 0, 0, NULL},
};
static const ini_keys_def KEYS_CONTROLLER[] = {
    {"collision_avoidance", IK_BOOL, HC(collision_avoidance), 1, 0, 0, 0, NULL},
    {"safecfg", IK_BOOL, HC(safecfg), 1, 0, 0, 0, NULL},
    {"safecfg_gain", IK_DBL, HC(safecfg_gain), 1, 0, 0.0, 100.0, NULL},
    {"safecfg_objective", IK_ENUM, HC(safecfg_objective), 1, 0, 0, 0, SC_OBJECTIVE_NAMES},
    {"safecfg_mass_gain", IK_DBL, HC(safecfg_mass_gain), 1, 0, 0.0, 10.0, NULL},
    {"safecfg_qdd_max_rad_s2", IK_DBL, HC(safecfg_qdd_max_rad_s2), 1, 0, 0.0, 100.0, NULL},
    {"k_max_nm_rad", IK_DBL, HC(k_max_nm_rad), 1, 0, 0.0, 1e5, NULL},
    {"k_min_nm_rad", IK_DBL, HC(k_min_nm_rad), 1, 0, 0.0, 1e5, NULL},
    {"d_far_m", IK_DBL, HC(d_far_m), 1, 0, 0.0, 2.0, NULL},
    {"d_near_m", IK_DBL, HC(d_near_m), 1, 0, 0.0, 2.0, NULL},
    {"qp_max_iter", IK_U32, HC(qp_max_iter), 1, 0, 0.0, 1000.0, NULL},
    {"pfl", IK_BOOL, HC(pfl), 1, 0, 0, 0, NULL},
    {"pfl_margin", IK_DBL, HC(pfl_margin), 1, 0, 0.01, 1.0, NULL},
    {"pfl_distance_m", IK_DBL, HC(pfl_distance_m), 1, 0, 0.0, 1.0, NULL},
    {"body_region", IK_ENUM, HC(body_region), 1, 0, 0, 0, BODY_REGION_NAMES},
    {NULL, IK_DBL, 0, 0, 0, 0, 0, NULL},
};
static const ini_keys_def KEYS_TRAJECTORY[] = {
    {"space", IK_ENUM, HC(space), 1, 0, 0, 0, SPACE_NAMES},
    {NULL, IK_DBL, 0, 0, 0, 0, 0, NULL},
};

void host_config_defaults(host_config *c)
{
    memset(c, 0, sizeof *c);
    c->impedance_mode = HOST_CONFIG_IMP_VARIABLE;
    c->safecfg_gain = 0.05; /* host/safecfg's defaults */
    c->safecfg_mass_gain = 0.1;
    c->safecfg_qdd_max_rad_s2 = 0.5;
    c->k_max_nm_rad = 1000.0; /* Fig. 4 of the paper */
    c->k_min_nm_rad = 25.0;
    c->d_far_m = 0.30;
    c->d_near_m = 0.15;
    c->qp_max_iter = 50u; /* host/reactive's default */
    c->pfl_margin = 0.8;  /* host/pfl's defaults */
    c->pfl_distance_m = 0.6;
    c->body_region = 1; /* BODY_REGION_NAMES[1]: the hand, the most sensitive of the arm's */
    c->space = HOST_CONFIG_SPACE_JOINT;
}

/* [trajectory] wpN = t_s x y z | t_s q1..q7 */
static int set_waypoint(host_config *c, uint32_t i, const char *key, const char *value, char *why,
                        size_t why_len)
{
    double v[1 + KIN_NJ];
    uint32_t n;
    if (ini_keys_parse_numbers(value, v, 1 + KIN_NJ, &n, why, why_len)) return -1;
    if (n != 4 && n != 1 + KIN_NJ) {
        snprintf(why, why_len, "%s: expected 't_s x y z' (4 values) or 't_s q1..q7' (8), got %u",
                 key, (unsigned)n);
        return -1;
    }
    host_config_waypoint *w = &c->wp[i];
    memset(w, 0, sizeof *w);
    w->t_s = v[0];
    w->nv = n - 1u;
    for (uint32_t k = 1; k < n; k++) w->v[k - 1] = v[k];
    if (i + 1u > c->n_wp) c->n_wp = i + 1u;
    return 0;
}

int host_config_set_key(host_config *c, const char *section, const char *key, const char *value,
                        char *why, size_t why_len)
{
    const ini_keys_def *table;
    if (!strcmp(section, "impedance"))
        table = KEYS_IMPEDANCE;
    else if (!strcmp(section, "controller"))
        table = KEYS_CONTROLLER;
    else if (!strcmp(section, "trajectory"))
        table = KEYS_TRAJECTORY;
    else
        return HOST_CONFIG_NOT_MINE;

    const int wp = ini_keys_prefixed_index(key, "wp", HOST_CONFIG_WP_MAX);
    if (table == KEYS_TRAJECTORY && wp >= 0)
        return set_waypoint(c, (uint32_t)wp, key, value, why, why_len);
    const ini_keys_def *k = ini_keys_find(table, key);
    if (!k) {
        snprintf(why, why_len, "unknown key '%s' in [%s]", key, section);
        return -1;
    }
    uint32_t n_given;
    return ini_keys_set(c, k, value, &n_given, why, why_len);
}

int host_config_validate(const host_config *c, char *why, size_t why_len)
{
    const uint32_t nv = c->space == HOST_CONFIG_SPACE_JOINT ? KIN_NJ : 3u;
    if (c->body_region < 1 || c->body_region > (int32_t)BODY_REGION_COUNT) {
        snprintf(why, why_len,
                 "[controller] body_region: PFL needs a body region (hand, lower_arm, ...), "
                 "not none");
        return -1;
    }
    if (c->n_wp == 0) {
        snprintf(why, why_len, "[trajectory] has no waypoints (wp0 = t_s ...)");
        return -1;
    }
    for (uint32_t i = 0; i < c->n_wp; i++) {
        const host_config_waypoint *w = &c->wp[i];
        if (w->nv == 0) {
            snprintf(why, why_len, "[trajectory] wp%u is missing (waypoints must be wp0..wpN)",
                     (unsigned)i);
            return -1;
        }
        if (w->nv != nv) {
            snprintf(why, why_len, "[trajectory] wp%u has %u values after t_s, space '%s' needs %u",
                     (unsigned)i, (unsigned)w->nv, SPACE_NAMES[c->space], (unsigned)nv);
            return -1;
        }
        if (i > 0 && !(w->t_s > c->wp[i - 1].t_s)) {
            snprintf(why, why_len, "[trajectory] wp%u: time %g s not after wp%u's", (unsigned)i,
                     w->t_s, (unsigned)(i - 1));
            return -1;
        }
    }
    if (c->k_min_nm_rad > c->k_max_nm_rad || c->d_near_m >= c->d_far_m) {
        snprintf(why, why_len,
                 "[controller] needs k_min_nm_rad <= k_max_nm_rad and d_near_m < d_far_m");
        return -1;
    }
    return 0;
}
