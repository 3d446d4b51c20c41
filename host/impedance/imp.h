/* Proximity-driven variable joint impedance with an energy tank (paper section IV, (5)-(9)).
 *
 * Commanded torque, every cycle (joint space, 7 x 1):
 *
 *     tau = g(q) + K (q_des - q) + D (qdot_des - qdot)
 *     q~ = q_des - q, qdot~ = qdot_des - qdot
 *
 * g(q) is the controller's own gravity model (it does not know the payload). Nothing else is fed
 * forward: no M(q) qdd_des, no Coriolis term, and no inertia shaping -- the M_d of (5) is the
 * robot's own M(q), which is why no external torque measurement is needed. K is diagonal (one
 * torsional spring per joint, Fig. 4); D (7 x 7) comes from a damping ratio and M(q)
 * (imp_damping.h).
 *
 * One cycle (imp_process):
 *   1. target K per joint from the mode: `variable` maps the distance that drives the joint
 *      (imp_kmap.h: smallest distance among links j >= i) through K(|s|); `constant_high` and
 *      `constant_low` use k_high / k_low for every joint;
 *   2. slew limit: K moves towards the target by at most k_fall * dt down and k_rise * dt up
 *      (Fig. 5: falling fast, rising slowly);
 *   2b. with stability = kronander: each increase also bounded by imp_kronander_rate at the
 *      old stiffness and the joint's inertia M_ii + armature_i (the tank is then not used:
 *      step 3 passes every change, step 5 does not fill it);
 *   3. energy tank: decreases first (their released energy 1/2 q~_i^2 (K_old - K_new) goes back to
 *      the tank up to T_max when tank.refund is set), then increases joint 1..7, each paid
 *      1/2 q~_i^2 (K_new - K_old) from the tank or refused (that joint's K held at its old value,
 *      counted) when paying would take T below epsilon. With tank_on false every change passes
 *      (for showing what the tank prevents);
 *   4. D from zeta, the accepted K and M(q) + diag(armature);
 *   5. the tank fills with dt * qdot~^T D qdot~ (clipped at T_max);
 *   6. tau as above.
 *
 * Style: settings (copied in at init), workspace (all state, fixed size, no heap), input and
 * output structs; process(..., dt_us) has no I/O and bounded loops.
 */
#ifndef HOST_IMPEDANCE_IMP_H
#define HOST_IMPEDANCE_IMP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "host/impedance/imp_damping.h"
#include "host/impedance/imp_defs.h"
#include "host/impedance/imp_kmap.h"
#include "host/impedance/imp_kronander.h"
#include "host/impedance/imp_ttc.h"
#include "host/impedance/imp_tank.h"

typedef enum {
    IMP_MODE_VARIABLE = 0,      /* K from obstacle distance (Fig. 4) */
    IMP_MODE_CONSTANT_HIGH = 1, /* K = k_high on every joint (stiff baseline) */
    IMP_MODE_CONSTANT_LOW = 2,  /* K = k_low on every joint (soft baseline) */
} imp_mode;

/* What keeps stiffness changes stable (docs/impedance.md): */
typedef enum {
    IMP_STAB_TANK = 0,      /* the paper's energy tank (7)-(9): increases paid from the tank */
    IMP_STAB_KRONANDER = 1, /* Kronander & Billard 2016: increases bounded in rate by (2) of
                               imp_kronander.h, no tank */
} imp_stability;

/* What the stiffness map is fed with (docs/impedance.md): */
typedef enum {
    IMP_SCHED_DISTANCE = 0, /* the obstacle distance (Fig. 4) */
    IMP_SCHED_TTC = 1,      /* the predicted time to contact (imp_ttc.h), the distance as floor;
                               the caller runs imp_ttc_process on the distances it passes in */
} imp_schedule;

typedef struct {
    imp_mode mode;                /* default IMP_MODE_VARIABLE */
    imp_stability stability;      /* default IMP_STAB_TANK */
    imp_schedule schedule;        /* default IMP_SCHED_DISTANCE */
    imp_ttc_settings ttc;         /* imp_ttc_settings_default */
    imp_kmap kmap;                /* default 1000 -> 25 Nm/rad between 0.30 and 0.15 m */
    double k_rise_nm_rad_s;       /* max rate of stiffness increase (default 1000 Nm/rad/s: ~1 s
                                    for the full range, a slow, predictable recovery) */
    double k_fall_nm_rad_s;       /* max rate of decrease (default 200000 Nm/rad/s: the full range
                                    in 5 ms, i.e. practically immediate) */
    double zeta;                  /* damping ratio (default 0.7) */
    double armature_kgm2[IMP_NJ]; /* reflected rotor inertia of each drive, added to diag M(q) for
                                    the damping only: the damper acts on links + rotor, while
                                    kin's M(q) holds the links alone. Default 0.1 (A1..A4) and
                                    0.05 (A5..A7) kg m^2, the values of sim/models/iiwa7.xml;
                                    0 to use M(q) as given */
    imp_damp_method damping;      /* default IMP_DAMP_MODAL */
    bool tank_on;                 /* default true */
    imp_tank_settings tank;       /* default T_max 0.2 J, epsilon 0.002 J, T_init 0.2 J, refund
                                    (sizing: docs/impedance.md) */
} imp_settings;

typedef struct {
    double q_rad[IMP_NJ];           /* measured joint positions */
    double qd_rad_s[IMP_NJ];        /* measured joint velocities */
    double q_des_rad[IMP_NJ];       /* desired positions (from the reactive-motion QP) */
    double qd_des_rad_s[IMP_NJ];    /* desired velocities */
    double g_nm[IMP_NJ];            /* gravity torque g(q) of the controller's model */
    double m_kgm2[IMP_NJ * IMP_NJ]; /* joint-space mass matrix M(q), row-major (7 x 7) */
    double dist_link_m[IMP_NJ];     /* closest obstacle distance |s| of links 1..7 (+INF: none) */
} imp_in;

typedef struct {
    double tau_nm[IMP_NJ];             /* commanded joint torques */
    double k_nm_rad[IMP_NJ];           /* stiffness in force (after slew limit and tank) */
    double k_target_nm_rad[IMP_NJ];    /* stiffness asked for by mode / map */
    double d_nms_rad[IMP_NJ * IMP_NJ]; /* damping in force (7 x 7) */
    double dist_joint_m[IMP_NJ];       /* distance that drove each joint */
    uint8_t refused_mask;              /* bit i: joint i's increase refused this cycle */
    double tank_j;                     /* tank energy T after this cycle */
    double tank_x;                     /* x_t = sqrt(2 T) */
    double spring_j;                   /* 1/2 q~^T K q~ with the new K */
    double dk_work_j;                  /* sum 1/2 q~_i^2 (K_new - K_old): energy put into (>0) or
                                          taken from (<0) the spring by stiffness changes */
    double diss_j;                     /* dt qdot~^T D qdot~: the damper's dissipation this cycle */
    double heat_j;                     /* of diss_j and released energy, what was not stored */
    imp_status status;
} imp_out;

typedef struct {
    imp_settings set;           /* copy of the settings given at init */
    imp_mode mode;              /* current mode (imp_set_mode) */
    double k_nm_rad[IMP_NJ];    /* stiffness state */
    double tau_last_nm[IMP_NJ]; /* last valid command, held on bad input */
    imp_tank tank;
    imp_damp_ws dws;
    uint64_t n_cycles;
    uint64_t n_refused[IMP_NJ]; /* refused increases per joint */
    uint64_t n_bad_dist;        /* NaN obstacle distances seen (treated as 0 m) */
    uint64_t n_bad_input;       /* cycles rejected for non-finite state input */
    uint64_t n_damp_fallback;   /* cycles where M failed Cholesky and DIAG damping was used */
} imp_ws;

/* The documented defaults above. */
void imp_settings_default(imp_settings *set);

/* IMP_OK, or IMP_E_SETTINGS with a message naming the bad field written to err (err_len bytes;
 * err may be NULL). */
imp_status imp_settings_check(const imp_settings *set, char *err, size_t err_len);

/* Checks the settings (as imp_settings_check), copies them and starts with the mode's stiffness
 * (k_high for variable and constant_high, k_low for constant_low) and the tank at t_init_j. */
imp_status imp_init(imp_ws *ws, const imp_settings *set, char *err, size_t err_len);

/* Switch mode at run time; the stiffness moves to the new mode's target through the slew limiter
 * and the tank like any other change. */
void imp_set_mode(imp_ws *ws, imp_mode mode);

/* One control cycle of dt_us microseconds (> 0). On IMP_E_INPUT (a non-finite q, qdot, q_des,
 * qdot_des, g or M entry, or M_ii <= 0) nothing in the state changes, the cycle is counted in
 * n_bad_input and out->tau_nm repeats the last valid command (out->k_nm_rad and the tank fields
 * report the unchanged state, the exchange fields are 0, the rest of *out is not written); the
 * supervisor decides what to do about persistent errors. */
imp_status imp_process(imp_ws *ws, const imp_in *in, imp_out *out, uint32_t dt_us);

const char *imp_mode_name(imp_mode mode);
const char *imp_stability_name(imp_stability stability); /* "tank", "kronander" */
const char *imp_schedule_name(imp_schedule schedule);    /* "distance", "ttc" */

#endif
