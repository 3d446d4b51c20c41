/* scen: the world's sections of a scenario file: [scenario], [robot], [sensors],
 * [obstacleN], [sensor_faultN] (robot start, payload, obstacles and their paths, sensor
 * physics). Sections and keys: docs/plant.md.
 *
 * The file also holds the controller's sections, which host/config/host_config.h owns;
 * sim/scenario/scen_file.h reads the file and gives each key to its owner. Unknown keys,
 * malformed numbers, wrong value counts and out-of-range values are all errors: a scenario that
 * does not say what it means must not run. */
#ifndef SIM_SCENARIO_SCEN_H
#define SIM_SCENARIO_SCEN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "sim/sensors/sens.h"

#define SCEN_NJ       7u
#define SCEN_OBST_MAX SENS_OBST_MAX
#define SCEN_PATH_MAX 16u /* waypoints of one obstacle's path */
#define SCEN_NAME_MAX 48u
#define SCEN_NOT_MINE 1 /* scen_set_key: a section the world does not own */

/* Values are MuJoCo's mjtGeom numbers, so the plant can use them directly. */
typedef enum {
    SCEN_SHAPE_NONE = -1,
    SCEN_SHAPE_SPHERE = 2,
    SCEN_SHAPE_CAPSULE = 3,
    SCEN_SHAPE_CYLINDER = 5,
    SCEN_SHAPE_BOX = 6
} scen_shape;

/* [obstacleN] contact: how a body-region obstacle is backed (docs/plant.md). */
typedef enum {
    SCEN_CONTACT_TRANSIENT = 0, /* the body part (m_H) recoils along recoil_dir */
    SCEN_CONTACT_CLAMPED = 1    /* the same spring backed rigidly: no recoil */
} scen_contact;

typedef struct {
    double t_s;
    double pos_m[3];
} scen_path_point;

typedef struct {
    int32_t shape;   /* scen_shape; NONE = slot unused */
    uint32_t n_size; /* values given in size_m */
    /* MuJoCo geom size: sphere r; capsule/cylinder r, half-length; box half-extents */
    double size_m[3];
    double pos_m[3];     /* world position (of a static obstacle, or before its path starts) */
    double euler_deg[3]; /* orientation, intrinsic x-y-z */
    double material;     /* capacitive material factor: 1 = human skin, ~0.3 plastic */
    double solref[2];    /* contact softness: MuJoCo solref (time constant s, damping ratio);
                                 MuJoCo's default 0.02 1 is a hard object, ~0.05 1 a forearm */
    /* ISO/TS 15066 body region (build/gen/body_regions.h): 0 none (a plain rigid obstacle),
     * else BODY_REGIONS[body_region - 1]; its contact mode and recoil direction */
    int32_t body_region;
    int32_t contact;        /* scen_contact */
    double recoil_dir[3];   /* world direction the body part recoils in (the contact normal
                               into the body, away from the robot); normalised by the plant */
    uint32_t body_given;    /* bit 0 contact, bit 1 recoil_dir given (scen.c) */
    uint32_t n_path;        /* 0: static; else piecewise-linear path, held after the last point */
    uint32_t path_set_mask; /* bit k: wp<k> given */
    scen_path_point path[SCEN_PATH_MAX];
} scen_obstacle;

typedef struct {
    char name[SCEN_NAME_MAX];
    double duration_s;
    uint64_t seed;

    /* [robot] */
    double q0_rad[SCEN_NJ];
    double payload_mass_kg;
    double payload_com_m[3]; /* in the flange frame */
    double tau_noise_nm;     /* measured joint torque noise (1 sigma) */

    /* [sensors], and [sensor_faultN] in sens.fault[N] (sens.n_faults: 1 + highest N used) */
    sens_settings sens;
    uint32_t fault_given[SENS_FAULTS_MAX]; /* [sensor_faultN]: bit per key given (scen.c) */

    uint32_t n_obst; /* 1 + highest obstacle slot used */
    scen_obstacle obst[SCEN_OBST_MAX];
} scen_scenario;

void scen_defaults(scen_scenario *sc);
/* One key of one section. 0; -1 with the reason in why (unknown key, malformed or out-of-range
 * value, a section number beyond the slots); SCEN_NOT_MINE if the section is not one of the
 * world's (why untouched). */
int scen_set_key(scen_scenario *sc, const char *section, const char *key, const char *value,
                 char *why, size_t why_len);
/* Cross-key checks of the world (ToF range, sensor faults complete, obstacles complete). 0, or
 * -1 with "[section] reason" in why. */
int scen_validate(const scen_scenario *sc, char *why, size_t why_len);
/* The world's sections, for messages that list them: "scenario, robot, sensors,
 * obstacle0..obstacle7, sensor_fault0..sensor_fault3". */
void scen_sections(char *buf, size_t len);

#endif
