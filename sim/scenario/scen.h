/* scen: scenario files (INI, read with inih) for the plant and the controller.
 *
 * One scenario = the world (robot start, payload, obstacles and their paths, sensor physics)
 * plus the controller settings the host reads (impedance mode, collision avoidance, safe
 * configuration, trajectory). Sections and keys: docs/plant.md. Every key can be overridden
 * with scen_set("section.key=value") after loading.
 *
 * Errors: scen_load/scen_set return non-zero and write "FILE:LINE: reason" (or "--set: ...")
 * into err. Unknown sections/keys, malformed numbers, wrong value counts and out-of-range values
 * are all errors: a scenario that does not say what it means must not run. */
#ifndef SIM_SCEN_H
#define SIM_SCEN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "sim/sensors/sens.h"

#define SCEN_NJ 7u
#define SCEN_WP_MAX 16u      /* trajectory waypoints */
#define SCEN_OBST_MAX SENS_OBST_MAX
#define SCEN_PATH_MAX 16u    /* waypoints of one obstacle's path */
#define SCEN_NAME_MAX 48u

typedef enum { SCEN_SPACE_JOINT = 0, SCEN_SPACE_CART = 1 } scen_space;
/* [impedance] mode: the paper's variable stiffness, or one of the two constant baselines. */
typedef enum { SCEN_IMP_VARIABLE = 0, SCEN_IMP_CONSTANT_HIGH = 1, SCEN_IMP_CONSTANT_LOW = 2 } scen_impedance;
/* Values are MuJoCo's mjtGeom numbers, so the plant can use them directly. */
typedef enum {
    SCEN_SHAPE_NONE = -1, SCEN_SHAPE_SPHERE = 2, SCEN_SHAPE_CAPSULE = 3,
    SCEN_SHAPE_CYLINDER = 5, SCEN_SHAPE_BOX = 6
} scen_shape;

typedef struct {
    double t_s;
    uint32_t nv;         /* values after t_s: 7 (joint space) or 3 (Cartesian); 0 = not given */
    double v[SCEN_NJ];   /* as in the file: joint space q1..q7 in deg; Cartesian: flange
                            position x y z in m, base frame (v[3..6] unused) */
} scen_waypoint;

typedef struct {
    double t_s;
    double pos_m[3];
} scen_path_point;

typedef struct {
    int32_t shape;            /* scen_shape; NONE = slot unused */
    uint32_t n_size;          /* values given in size_m */
    double size_m[3];         /* MuJoCo geom size: sphere r; capsule/cylinder r, half-length; box half-extents */
    double pos_m[3];          /* world position (of a static obstacle, or before its path starts) */
    double euler_deg[3];      /* orientation, intrinsic x-y-z */
    double material;          /* capacitive material factor: 1 = human skin, ~0.3 plastic */
    double solref[2];         /* contact softness: MuJoCo solref (time constant s, damping ratio);
                                 MuJoCo's default 0.02 1 is a hard object, ~0.05 1 a forearm */
    uint32_t n_path;          /* 0: static; else piecewise-linear path, held after the last point */
    uint32_t path_set_mask;   /* bit k: wp<k> given */
    scen_path_point path[SCEN_PATH_MAX];
} scen_obstacle;

typedef struct {
    char name[SCEN_NAME_MAX];
    double duration_s;
    uint64_t seed;

    /* [impedance] and [controller]: read by the host, the plant ignores them */
    int32_t impedance_mode;       /* scen_impedance */
    bool collision_avoidance;
    bool safecfg;
    double safecfg_gain;                   /* w2 of (12) at the joints next to the contact link */
    double k_max_nm_rad, k_min_nm_rad;     /* Fig. 4 stiffness range */
    double d_far_m, d_near_m;              /* Fig. 4 distances: k_max beyond d_far, k_min below d_near */
    uint32_t qp_max_iter;                  /* step bound of each reactive QP (host/reactive) */

    /* [trajectory] */
    int32_t space;                /* scen_space */
    uint32_t n_wp;
    scen_waypoint wp[SCEN_WP_MAX];

    /* [robot] */
    double q0_rad[SCEN_NJ];
    double payload_mass_kg;
    double payload_com_m[3];      /* in the flange frame */
    double tau_noise_nm;          /* measured joint torque noise (1 sigma) */

    /* [sensors], and [sensor_faultN] in sens.fault[N] (sens.n_faults: 1 + highest N used) */
    sens_settings sens;
    uint32_t fault_given[SENS_FAULTS_MAX];   /* [sensor_faultN]: bit per key given (scen.c) */

    uint32_t n_obst;              /* 1 + highest obstacle slot used */
    scen_obstacle obst[SCEN_OBST_MAX];
} scen_scenario;

void scen_defaults(scen_scenario *sc);
/* Defaults, then the file. */
int scen_load(scen_scenario *sc, const char *path, char *err, size_t err_len);
/* One override "section.key=value". */
int scen_set(scen_scenario *sc, const char *assignment, char *err, size_t err_len);
/* Cross-key checks (waypoint times increasing, obstacles complete); scen_load calls it, call it
 * again after scen_set. */
int scen_validate(const scen_scenario *sc, char *err, size_t err_len);

#endif
