/* reactive: the reactive-motion QP (1)-(4) of Ding & Thomas (ICRA 2021), built each cycle
 * from plain arrays and solved with host/qp.
 *
 *   min_qd 1/2 qd'H qd + f'qd    H = J'J + diag(w1),  f = -J'xd + f_extra          (1), (2)
 *   s.t.   s_i' J_c,i qd <= xd_a(d_i)   per obstacle i with d_i < d_influence        (3)
 *          -J_a qd <= 0                 (weighted summed distance must not decrease)  (3)
 *          b_l <= qd <= b_u             joint position limits as velocity bounds     (4)
 *
 * f_extra is the optional linear term of (12) (f_2 = f_1 - w2' J_mc: pass -J_mc' w2).
 *
 * Speed limit per obstacle (power and force limiting, host/pfl): with has_v_limit, each
 * obstacle i also gets s_i' J_c,i qd <= v_limit_i, collision avoidance on or off; with both
 * the row's bound is the smaller. The task slows toward the obstacle; it is not stopped.
 *
 * Approach-velocity limit (a velocity damper, Faverjon & Tournassoud 1987):
 *     xd_a(d) = xi * (d - d_s) / (d_i - d_s)           for d < d_i (no row for d >= d_i)
 * i.e. approach at up to xi at the edge of the influence zone, not at all at d_s, and a
 * commanded retreat (xd_a < 0) inside d_s.
 *
 * Joint bounds (4): b_u = 0 if q >= q_ub else qd_ub, and b_l likewise; in addition, with
 * dt_us > 0, b_u <= (q_ub - q)/dt and b_l >= (q_lb - q)/dt, so one cycle cannot step over a
 * limit. 0 always lies in [b_l, b_u].
 *
 * Conflicting constraints (e.g. obstacles on opposite sides both inside d_s): the exact QP
 * is solved first. If it is infeasible (or hits its iteration bound) a second QP with one
 * slack sigma >= 0 on all obstacle rows (s'J_c qd - sigma <= xd_a, -J_a qd - sigma <= 0) and
 * cost 1/2 w_s sigma^2 is solved: it is always feasible (qd = 0, sigma = max(0, -min xd_a))
 * and violates the approach limits as little as it can. If that also fails, or the input is
 * not finite, the command is a stop (qd = 0). The robot is never left without a command.
 *
 * Timing: with a clock in s->qp.clock, each qp_solve() times itself and the result carries
 * the sum over this cycle's solves (building the problems is not included).
 */
#ifndef HOST_REACTIVE_REACTIVE_H
#define HOST_REACTIVE_REACTIVE_H

#include <stdbool.h>
#include <stdint.h>

#include "host/qp/qp.h"

#define RX_N       7  /* joints */
#define RX_OBS_MAX 16 /* obstacle rows (closest points) per cycle */

typedef enum {
    RX_MODE_QP = 0, /* exact solution of (1)-(4) */
    RX_MODE_SLACK,  /* constraints conflicted: least-violation slack QP */
    RX_MODE_STOP    /* no QP answer (or bad input): qd = 0 */
} rx_mode;

/* Constant robot data (the model). */
typedef struct {
    double q_lb_rad[RX_N], q_ub_rad[RX_N];       /* position limits */
    double qd_lb_rad_s[RX_N], qd_ub_rad_s[RX_N]; /* velocity limits, qd_lb <= 0 <= qd_ub */
} rx_model;

typedef struct {
    double w1[RX_N];          /* diag regularisation of H (2), > 0 */
    double xi_m_s;            /* approach speed allowed at d_influence, > 0 */
    double d_influence_m;     /* obstacles nearer than this constrain the motion */
    double d_safe_m;          /* approach speed limit 0 here, retreat nearer; < d_influence */
    bool collision_avoidance; /* false: no rows (3) at all, as in the paper's experiments */
    double slack_weight;      /* w_s of the conflict QP, > 0 */
    qp_settings qp;
} rx_settings;

/* One cycle's input, plain arrays in the base frame. */
typedef struct {
    double J[6][RX_N];              /* flange Jacobian (6 x 7): rows v (m/s), w (rad/s) */
    double xd[6];                   /* commanded task twist (6): m/s, rad/s */
    double q_rad[RX_N];             /* joint positions (7) */
    int32_t n_obs;                  /* closest points, 0 .. RX_OBS_MAX */
    double dist_m[RX_OBS_MAX];      /* |s_i| */
    double s_hat[RX_OBS_MAX][3];    /* unit direction robot point -> obstacle (3) */
    double Jc[RX_OBS_MAX][3][RX_N]; /* translational Jacobian of the robot point (3 x 7) */
    bool has_ja;
    double Ja[RX_N]; /* (1 x 7) Jacobian of the weighted summed distance */
    bool has_f_extra;
    double f_extra[RX_N]; /* extra linear term, e.g. -J_mc' w2 of (12) */
    bool has_v_limit;
    double v_limit_m_s[RX_OBS_MAX]; /* approach speed limit per obstacle (> 0; INFINITY: none) */
} rx_input;

typedef struct {
    qp_problem qp;       /* n = 7: the exact QP */
    qp_problem qp_slack; /* n = 8: the conflict QP */
    qp_workspace w, w_slack;
    qp_result res;
    int32_t row_key[QP_M_MAX]; /* where each row of qp came from (see reactive.c) */
    int32_t row_key_slack[QP_M_MAX];
    int32_t warm_key[QP_N_MAX + 1]; /* active keys of the last exact solve */
    int32_t n_warm_key;
    int32_t warm_key_slack[QP_N_MAX + 1];
    int32_t n_warm_key_slack;
    uint32_t n_bad_input; /* soft errors: non-finite input */
    uint32_t n_conflicts; /* cycles that needed the slack QP */
    uint32_t n_stops;     /* cycles that fell back to a stop */
} rx_workspace;

typedef struct {
    double qd_rad_s[RX_N]; /* the joint velocity command (7) */
    rx_mode mode;
    int32_t n_solved;            /* QPs solved in this cycle: 0 (non-finite input: stop
                                       without a QP), 1 (the exact QP), 2 (and the slack QP) */
    qp_status qp_status;         /* status of the exact QP (QP_INVALID when n_solved = 0) */
    qp_status slack_status;      /* status of the slack QP (QP_INVALID when n_solved < 2) */
    double slack_m_s;            /* sigma of the conflict QP (0 in RX_MODE_QP) */
    int32_t n_rows;              /* rows of (3) in this cycle */
    int32_t iterations;          /* QP steps in this cycle (both QPs) */
    uint64_t solve_ns;           /* qp_solve() wall time of this cycle's QPs, summed
                                       (s->qp.clock; 0 without a clock or without a QP) */
    double xd_a_m_s[RX_OBS_MAX]; /* approach limit per obstacle row, the damper's or the speed
                                     limit's, the smaller (NAN: no row) */
    bool obs_active[RX_OBS_MAX]; /* obstacle row active at the solution */
} rx_result;

void rx_settings_default(rx_settings *s);
/* Limits of the iiwa 7 R800 (docs/CONVENTIONS.md). */
void rx_model_iiwa7(rx_model *m);
void rx_workspace_init(rx_workspace *w);
/* The velocity damper xd_a(d) (m/s) of the settings; only meaningful for d < d_influence. */
double rx_approach_limit(const rx_settings *s, double d_m);
/* One control cycle: builds and solves the QP, writes the command. dt_us = cycle period
 * (0: bounds exactly as (4)). Returns the mode. */
rx_mode rx_process(const rx_model *m, const rx_settings *s, const rx_input *in, rx_workspace *w,
                   rx_result *res, uint32_t dt_us);

#endif
