/* world: the one interface through which robot-host reaches the robot and its surroundings.
 *
 * A driver contract in the style of TinyUSB's or CANopenNode's: the host's code is written
 * against this header only; each world implements it in its own folder. The MuJoCo plant of
 * the simulated rig (sim/rig/rig_world.c) is one; a driver for a real iiwa (FRI: joint state
 * in, torques out, one tick per ms) would be another, and needs nothing from sim/.
 *
 * Per control cycle the host calls get_state, computes, then apply_torque and step. What a
 * real robot reports is world_state; world_truth is what only a simulator knows (the contact
 * itself): telemetry and tests read it, the controller never does.
 *
 * Conventions: joints A1..A7 in the signs of docs/CONVENTIONS.md; SI units; torques in Nm.
 */
#ifndef HOST_WORLD_WORLD_H
#define HOST_WORLD_WORLD_H

#include <stdint.h>

#define WORLD_NJ           7u
#define WORLD_DT_US        1000u /* control period: one step */
#define WORLD_WARNING_TEXT 160u  /* room for a simulator warning's text in world_stats */

/* world_truth.world values besides an obstacle slot 0.. */
#define WORLD_CONTACT_NONE  (-1)
#define WORLD_CONTACT_FLOOR (-2)

typedef enum {
    WORLD_OK = 0,
    WORLD_ERROR = 1 /* the call did its work, but something around it failed
                                         (e.g. the rig's stimulus write); counted by the caller */
} world_status;

typedef struct {
    double t_s; /* time since reset */
    double q_rad[WORLD_NJ];
    double qd_rad_s[WORLD_NJ];
    double tau_msr_nm[WORLD_NJ]; /* joint torque sensors: link-side torque, with noise */
    double tau_ext_nm[WORLD_NJ]; /* external joint torque: a real iiwa's estimate (FRI), the
                                         simulator's truth (J^T of the contact forces); for
                                         telemetry, the controller does not use it */
} world_state;

typedef struct {
    uint32_t n_points;   /* robot-world contact points in the last step */
    double force_n;      /* sum of their force magnitudes (last step) */
    double peak_force_n; /* largest force_n since reset */
    double impulse_ns;   /* integral of force_n dt since reset */
    double point_m[3];   /* point of the strongest contact (world frame), last step */
    int32_t link;        /* its robot link 0..7, 8 = payload; -1 none */
    int32_t world;       /* its obstacle slot, WORLD_CONTACT_FLOOR or _NONE */
} world_truth;

typedef struct {
    uint64_t steps;                 /* control steps since reset */
    uint64_t saturations[WORLD_NJ]; /* commands clipped at the torque limit, per joint */
    uint64_t bad_commands;          /* non-finite torque commands (replaced by 0 Nm) */
    uint64_t physics_warnings;      /* simulator warnings (a real robot: 0): the run is not valid */
    double first_warning_t_s;       /* plant time of the first */
    char first_warning[WORLD_WARNING_TEXT]; /* its text, "" none */
    uint64_t collision_skips; /* simulator: collision passes skipped (a real robot: 0) */
} world_stats;

typedef struct world {
    void *ctx;
    /* The state now. WORLD_ERROR: read, but something around it failed (e.g. the rig's
     * stimulus write for the nodes); counted by the caller. */
    world_status (*get_state)(void *ctx, world_state *st);
    /* Torques for the next step; clipped at the torque limits (counted in world_stats). */
    void (*apply_torque)(void *ctx, const double tau_nm[WORLD_NJ]);
    /* Let one control period (WORLD_DT_US) pass. */
    world_status (*step)(void *ctx);
    /* Ground truth of the last step, for telemetry; a real robot fills what it knows. */
    void (*get_truth)(void *ctx, world_truth *t);
    void (*get_stats)(void *ctx, world_stats *s);
    void (*close)(void *ctx);
} world;

#endif
