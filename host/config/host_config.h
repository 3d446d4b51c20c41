/* host_config: the controller's sections of a scenario file, [impedance], [controller] and
 * [trajectory] (keys: docs/plant.md), and what the host makes of them: host/ctrl settings and
 * the task plan.
 *
 * One scenario file has two owners: this module (the controller's choices) and
 * sim/scenario/scen.h (the world). The file reader (sim/scenario/scen_file.h) offers every key
 * to host_config_set_key first and to the world's scen_set_key when this one says
 * HOST_CONFIG_NOT_MINE. Nothing here knows the simulation: host/, common/ and the C library
 * only.
 *
 * host_config.c reads and checks the keys (it needs only common/ini_keys.c);
 * host_config_ctrl.c maps them to ctrl_settings and a traj_plan (it needs host/ctrl). */
#ifndef HOST_CONFIG_HOST_CONFIG_H
#define HOST_CONFIG_HOST_CONFIG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "host/ctrl/ctrl.h"

#define HOST_CONFIG_WP_MAX   16u /* trajectory waypoints */
#define HOST_CONFIG_NOT_MINE 1   /* host_config_set_key: a section this module does not own */
/* The sections this module owns, for messages that list them. */
#define HOST_CONFIG_SECTIONS "impedance, controller, trajectory"

typedef enum { HOST_CONFIG_SPACE_JOINT = 0, HOST_CONFIG_SPACE_CART = 1 } host_config_space;
/* [impedance] mode: the paper's variable stiffness, or one of the two constant baselines. */
typedef enum {
    HOST_CONFIG_IMP_VARIABLE = 0,
    HOST_CONFIG_IMP_CONSTANT_HIGH = 1,
    HOST_CONFIG_IMP_CONSTANT_LOW = 2
} host_config_impedance;

typedef struct {
    double t_s;
    uint32_t nv;      /* values after t_s: 7 (joint space) or 3 (Cartesian); 0 = not given */
    double v[KIN_NJ]; /* as in the file: joint space q1..q7 in deg; Cartesian: flange
                            position x y z in m, base frame (v[3..6] unused) */
} host_config_waypoint;

typedef struct {
    /* [impedance] and [controller] */
    int32_t impedance_mode;      /* host_config_impedance */
    int32_t impedance_stability; /* host/impedance imp_stability: tank (0) or kronander (1) */
    int32_t impedance_schedule;  /* host/impedance imp_schedule: distance (0) or ttc (1) */
    bool collision_avoidance;
    bool safecfg;
    double safecfg_gain;               /* w2 of (12) at the joints next to the contact link */
    int32_t safecfg_objective;         /* host/safecfg sc_objective: manipulability (0), or
                                          effective_mass (1) */
    double safecfg_mass_gain;          /* effective_mass: weight of d ln(m_u)/dq (1/rad) */
    double safecfg_qdd_max_rad_s2;     /* how fast the term may change q̇_des */
    double k_max_nm_rad, k_min_nm_rad; /* Fig. 4 stiffness range */
    double d_far_m, d_near_m; /* Fig. 4 distances: k_max beyond d_far, k_min below d_near */
    uint32_t qp_max_iter;     /* step bound of each reactive QP (host/reactive) */
    bool pfl;                 /* power and force limiting: approach speed limits (host/pfl) */
    double pfl_margin;        /* fraction of the body region's transient force limit */
    double pfl_distance_m;    /* PFL limits closest points nearer than this */
    int32_t body_region;      /* the region PFL sizes speeds for: index of BODY_REGION_NAMES
                                 (proto/body_regions.json; 0 "none" is refused) */

    /* [trajectory] */
    int32_t space; /* host_config_space */
    uint32_t n_wp;
    host_config_waypoint wp[HOST_CONFIG_WP_MAX];
} host_config;

void host_config_defaults(host_config *c);
/* One key of one section. 0; -1 with the reason in why (unknown key, malformed or out-of-range
 * value); HOST_CONFIG_NOT_MINE if the section is not one of HOST_CONFIG_SECTIONS (why
 * untouched). */
int host_config_set_key(host_config *c, const char *section, const char *key, const char *value,
                        char *why, size_t why_len);
/* Cross-key checks: waypoints present, wp0..wpN without gaps, as many values as the space
 * needs, times increasing; k_min <= k_max, d_near < d_far. 0, or -1 with the reason in why. */
int host_config_validate(const host_config *c, char *why, size_t why_len);

/* host_config_ctrl.c */
/* ctrl_settings_default, then the file's choices (impedance mode, collision avoidance, safe
 * configuration, Fig. 4 map), checked as imp_init will check them. 0, or -1 with
 * "controller settings: reason" in why. */
int host_config_ctrl_settings(const host_config *c, ctrl_settings *cs, char *why, size_t why_len);
/* The task plan of [trajectory], starting at q0 (the world's start configuration). Call after
 * host_config_validate has accepted c. */
void host_config_plan(const host_config *c, const kin_model *km, const double q0_rad[KIN_NJ],
                      traj_plan *plan);

#endif
