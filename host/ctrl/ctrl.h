/* ctrl: one cycle of the proximity-aware controller, the paper's Fig. 2 in code.
 *
 *   readings (32 modules) --perception--> points, closest point per link, J_a
 *   trajectory reference  --reactive QP (1)-(4) [+ safe configuration (12)]--> qd_des;
 *                                                                              q_des += qd_des dt
 *   (m_c of (10) at the anticipated contact is computed every cycle, for telemetry, whether
 *   the safe-configuration term is on or not)
 *   distances per link    --variable impedance (5) + energy tank (7)-(9)-->
 *                                                      tau = g(q) + K q~ + D qd~
 *
 * Perception and the stiffness map use the measured configuration q (obstacles are near the
 * real robot); the task Jacobian and the joint limits use the commanded configuration q_des.
 * Fail-safe input: a link flagged in `link_forced_near` is treated as having an obstacle at
 * `forced_dist_m` (the supervisor's reaction to a cuff whose data cannot be trusted).
 *
 * Style: model (const), settings, data (all state and workspaces); ctrl_step(..., dt_us) does
 * no I/O and no allocation, and every loop is bounded by the fixed sizes.
 *
 * Timing: the module reads no clock. The app lends the QP solver one in cs->rx.qp.clock
 * (host/qp qp_clock; ctrl_settings_default leaves it NULL: not timed); each cycle's
 * qp_solve() wall time is then in cd->rxr.solve_ns (exact QP plus the slack QP when it ran).
 */
#ifndef HOST_CTRL_CTRL_H
#define HOST_CTRL_CTRL_H
#include <stdbool.h>
#include <stdint.h>

#include "host/ctrl/traj.h"
#include "host/impedance/imp.h"
#include "host/kin/kin.h"
#include "host/perception/perc.h"
#include "host/pfl/pfl.h"
#include "host/reactive/reactive.h"
#include "host/safecfg/sc.h"

typedef struct {
    const kin_model *km;
    perc_model pm;
    rx_model rxm;
} ctrl_model;

typedef struct {
    perc_settings perc;
    rx_settings rx;
    imp_settings imp;
    traj_settings traj;
    sc_settings sc;       /* safe configuration term (12); sc.enabled switches it */
    pfl_settings pfl;     /* power and force limiting: a speed limit per closest point */
    double forced_dist_m; /* distance a fail-safe link is treated as having (0.0 m) */
} ctrl_settings;

typedef struct {
    uint64_t t_us;
    double q_rad[KIN_NJ];
    double qd_rad_s[KIN_NJ];
    perc_reading rd[PERC_NMOD];    /* this cycle's newest reading per module */
    bool link_forced_near[KIN_NJ]; /* links 1..7 at 0..6 */
    double speed;                  /* task speed factor 0..1 (supervisor: slow down, stop) */
} ctrl_in;

typedef struct {
    double tau_nm[KIN_NJ];
    double q_des_rad[KIN_NJ];
    double qd_des_rad_s[KIN_NJ];
    double e_sum_rad;           /* sum |q_des - q| */
    double dist_link_m[KIN_NJ]; /* what drove the stiffness (INFINITY: nothing near) */
    double min_dist_m;
} ctrl_out;

typedef struct {
    traj_plan plan;
    double traj_t_s; /* task time: advances at speed x plant time */
    double q_des_rad[KIN_NJ];
    kin_data d;     /* at the measured q */
    kin_data d_des; /* at q_des */
    perc_cloud cloud;
    perc_result closest;
    rx_input rxin;
    rx_workspace rxw;
    rx_result rxr;
    imp_in impin;
    imp_ws imp;
    imp_out impout;
    imp_ttc_ws ttc;     /* the time-to-contact schedule's rate windows (imp.schedule = ttc) */
    imp_ttc_out ttcout; /* closing speed and time to contact per link */
    traj_ref ref;
    sc_result sc;        /* m_c at the anticipated contact (computed even when off) */
    double m_c_sum;      /* sum of m_c: the scalar of Fig. 7 */
    double f_sc[KIN_NJ]; /* the safe-configuration term applied (gated, rate-limited) */
    /* effective mass m_u (kg) at the closest point of the nearest obstacle along s_hat
     * (kin_effective_mass: the controller's own model, links and drives, no payload); NAN when
     * nothing is sensed, INFINITY where the robot cannot push toward it */
    double m_u_kg;
    /* the nearest obstacle's closest point: its PFL speed limit (m/s; INFINITY with PFL off,
     * NAN when nothing is sensed) and the speed the command moves it toward the obstacle,
     * s_hat^T J_c qd_des (m/s; NAN when nothing is sensed) */
    double v_pfl_m_s;
    double approach_speed_m_s;
    double xd[6];
    uint64_t n_cycles;
    uint64_t n_perc_soft_errors;
} ctrl_data;

void ctrl_model_init(ctrl_model *cm);
void ctrl_settings_default(ctrl_settings *cs);
/* Start at q0 with the plan in cd->plan already built (traj_begin/traj_add). Returns IMP_OK or
 * the impedance settings error (message in err). */
int ctrl_init(const ctrl_model *cm, const ctrl_settings *cs, ctrl_data *cd,
              const double q0_rad[KIN_NJ], char *err, size_t err_len);
void ctrl_step(const ctrl_model *cm, const ctrl_settings *cs, ctrl_data *cd, const ctrl_in *in,
               ctrl_out *out, uint32_t dt_us);

#endif
