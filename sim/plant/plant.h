/* plant: the world the controller drives, and the only way the host touches it.
 *
 * A 7-joint torque-controlled arm stepped at the control rate (1 kHz). The MuJoCo 2.2
 * implementation (sim/plant/plant_mujoco.c) simulates the iiwa 7 with cuffs, payload and the
 * scenario's obstacles; a real-robot driver (FRI) could implement the same header.
 *
 * Conventions: joints A1..A7 in the signs of docs/CONVENTIONS.md; SI units; torques in Nm.
 * Call order per control cycle: plant_apply_torque, plant_step, then the getters. */
#ifndef SIM_PLANT_PLANT_H
#define SIM_PLANT_PLANT_H

#include <stddef.h>
#include <stdint.h>

#include "sim/scenario/scen.h"

#define PLANT_NJ    7u
#define PLANT_DT_US 1000u /* control period */

/* contact.world values besides an obstacle slot 0..SCEN_OBST_MAX-1 */
#define PLANT_WORLD_NONE  (-1)
#define PLANT_WORLD_FLOOR (-2)

typedef struct plant plant; /* opaque: the implementation's model and data */

typedef struct {
    double t_s; /* simulated time since reset */
    double q_rad[PLANT_NJ];
    double qd_rad_s[PLANT_NJ];
    double tau_msr_nm[PLANT_NJ]; /* joint torque sensors: link-side torque (motor torque
                                         minus joint friction and damping), with noise */
    double tau_ext_nm[PLANT_NJ]; /* true external joint torque, J^T of the contact forces */
} plant_state;

typedef struct {
    uint32_t n_points;        /* robot-world contact points in the last physics step */
    double force_n;           /* sum of their force magnitudes (last physics step); a body-region
                            obstacle's contribution is the force in its spring (load cell) */
    double peak_force_n;      /* largest force_n since reset */
    double impulse_ns;        /* integral of force_n dt since reset */
    double point_m[3];        /* point of the strongest contact (world), last step */
    int32_t link;             /* its robot link 0..7, 8 = payload; -1 none */
    int32_t world;            /* its obstacle slot, PLANT_WORLD_FLOOR, or PLANT_WORLD_NONE */
    double body_force_n;      /* force in the body-region springs (sum over such obstacles),
                                 last step; 0 without body-region obstacles */
    double body_peak_force_n; /* largest body_force_n since reset */
} plant_contact;

/* Room for MuJoCo's text of a warning in plant_stats. */
#define PLANT_WARNING_TEXT 160u

typedef struct {
    uint64_t steps;                         /* control steps since reset */
    uint64_t saturations[PLANT_NJ];         /* commands clipped at the torque limit, per joint */
    uint64_t bad_commands;                  /* non-finite torque commands (replaced by 0 Nm) */
    uint64_t physics_warnings;              /* MuJoCo warnings (instability, contact overflow) */
    double first_warning_t_s;               /* plant time of the first of them */
    char first_warning[PLANT_WARNING_TEXT]; /* MuJoCo's text of the first ("" none) */
    uint64_t collision_skips; /* steps whose collision pass was skipped: no contact was
                                         possible (plant_set_contact_cull) */
} plant_stats;

/* Load the model (heap use: here, and in plant_reset, which makes the mjData of the model its
 * scenario runs on the first time it is needed). NULL on failure with the reason in err. */
plant *plant_open(const char *model_path, char *err, size_t err_len);
void plant_close(plant *p);
/* The file the model in use was loaded from: model_path (or its _body variant), or the .mjb
 * beside it that `make` compiles from it, when that is at least as new. */
const char *plant_model_file(const plant *p);

/* Reset to a scenario: robot at q0 at rest, payload, obstacles and their paths, sensor seeds.
 * Returns 0, or -1 with the reason in err (e.g. q0 outside the joint range). */
int plant_reset(plant *p, const scen_scenario *sc, char *err, size_t err_len);

/* Command joint torques for the next step; clipped at the torque limits (counted). */
void plant_apply_torque(plant *p, const double tau_cmd_nm[PLANT_NJ]);
/* Advance by one control period (PLANT_DT_US), physics substeps inside: the three parts
 * below, in their order. */
void plant_step(plant *p);
/* plant_step in its three parts, for a world that steps the plant on a thread of its own and
 * reads each part's results as soon as that part is done (sim/rig/plant_thread.h). Each part
 * needs the one before; between them the plant's own data is not touched.
 *   dynamics: the held command applied, integration to t + dt, the contact and joint torque
 *     measurements, the obstacles moved: plant_get_state and plant_get_contact are t + dt's;
 *   sense:    kinematics at t + dt and the cuff sensor models: plant_sensors is t + dt's;
 *   finish:   the rest of the position and velocity stage at t + dt (inertia, collision,
 *     constraints, velocity terms: the first half of the next step), the simulator's
 *     warnings counted: plant_get_stats is then the step's. */
void plant_step_dynamics(plant *p);
void plant_step_sense(plant *p);
void plant_step_finish(plant *p);

void plant_get_state(const plant *p, plant_state *st);
void plant_get_contact(const plant *p, plant_contact *c);
void plant_get_stats(const plant *p, plant_stats *s);
/* Contact cull (default on): a step's collision pass runs only when some geom pair may be
 * in contact by then (bounding spheres and a motion bound); skipping it where none can be
 * leaves the physics identical to the bit. Off: every step runs MuJoCo's full pass. */
void plant_set_contact_cull(plant *p, int on);
/* Published torque limits (Nm), as the model has them. */
void plant_torque_limits(const plant *p, double tau_max_nm[PLANT_NJ]);

#endif
