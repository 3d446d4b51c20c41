/* traj: the task the robot is asked to do, as a time-parameterised flange pose.
 *
 * Waypoints are either flange positions (Cartesian, base frame; orientation held at the start
 * orientation) or joint configurations (the pose is their forward kinematics). Between two
 * waypoints the motion follows a minimum-jerk profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, so
 * velocity and acceleration are continuous and start and end at rest; after the last waypoint
 * the pose is held. The first segment starts from the robot's pose at t = 0.
 *
 * The reactive QP wants a task twist: traj_twist() returns the feed-forward velocity plus a
 * proportional correction of the error between the reference and the *commanded* (kinematic)
 * configuration q_des, so the reference and the command cannot drift apart, while the
 * impedance's deflection (q - q_des) is left to the impedance controller.
 */
#ifndef HOST_CTRL_TRAJ_H
#define HOST_CTRL_TRAJ_H
#include <stdint.h>
#include "host/kin/kin.h"

#define TRAJ_WP_MAX 17u /* start pose + 16 waypoints */

typedef enum { TRAJ_CART = 0, TRAJ_JOINT = 1 } traj_space;

typedef struct {
    double k_pos_1_s; /* position error gain (1/s) */
    double k_rot_1_s; /* orientation error gain (1/s) */
} traj_settings;

typedef struct {
    traj_space space;
    uint32_t n; /* points, including the start */
    double t_s[TRAJ_WP_MAX];
    double p_m[TRAJ_WP_MAX][3];        /* Cartesian: flange positions */
    double q_rad[TRAJ_WP_MAX][KIN_NJ]; /* joint space: configurations */
    double rot0[3][3];                 /* flange orientation held in Cartesian mode */
} traj_plan;

typedef struct {
    double p_m[3];     /* reference flange position */
    double rot[3][3];  /* reference flange orientation */
    double v_m_s[3];   /* reference linear velocity */
    double w_rad_s[3]; /* reference angular velocity (joint space; 0 in Cartesian mode) */
} traj_ref;

void traj_settings_default(traj_settings *s);

/* Start a plan at the robot's start configuration q0 (its flange pose is point 0). */
void traj_begin(traj_plan *tp, traj_space space, const kin_model *km, const double q0_rad[KIN_NJ]);
/* Append a waypoint at t_s (> the previous one): 3 values (Cartesian) or 7 (joint, rad).
 * Returns 0, or -1 if the plan is full or t_s does not increase. */
int traj_add(traj_plan *tp, double t_s, const double *v);

/* Reference at time t_s. */
void traj_eval(const traj_plan *tp, const kin_model *km, double t_s, traj_ref *ref);

/* Task twist (6: v, w) for the reactive QP: feed-forward plus correction of the commanded
 * configuration's flange pose d_des (kin_forward at q_des) towards the reference. */
void traj_twist(const traj_settings *s, const traj_ref *ref, const kin_data *d_des, double xd[6]);

#endif
