/* bc_replay: a kinematic replay of a scenario, recorded as the controller's inputs.
 *
 * The controller runs in closed loop with an ideal robot: each cycle's measured state is the
 * previous cycle's command (q = q_des, qd = qd_des of the cycle before: perfect tracking, one
 * cycle late), and the 32 readings come from the analytic sensor model of bc_scene at that
 * measured configuration. So the robot moves along the scenario's trajectory (for the approach
 * scenario: the line toward the box, to 0.1 m of it, a pause, and back), the readings follow
 * it, and every ctrl_in is one the real controller would meet on that run, apart from the
 * plant's dynamics and the payload-induced deflection.
 *
 * What is recorded: the ctrl_in of every cycle, and the torque and q_des the controller gave,
 * so a replay can check that it computed the very same cycles.
 */
#ifndef HOST_BENCH_BC_REPLAY_H
#define HOST_BENCH_BC_REPLAY_H
#include <stddef.h>
#include <stdint.h>

#include "host/ctrl/ctrl.h"
#include "host/app/compose_config.h"

#define BC_CYCLE_US 1000u  /* the controller's period (1 kHz) */
#define BC_REC_MAX  60000u /* cycles a recording can hold (60 s of scenario) */

typedef struct {
    uint32_t n; /* cycles recorded */
    ctrl_in in[BC_REC_MAX];
    double tau_nm[BC_REC_MAX][KIN_NJ]; /* what the controller answered */
    double q_des_rad[BC_REC_MAX][KIN_NJ];
    /* profile of the inputs, for the benchmark's header */
    double min_dist_m;             /* smallest obstacle distance the controller saw */
    double min_tof_range_m;        /* smallest noise-free ToF range (INFINITY: none) */
    uint64_t n_points;             /* cloud points summed over all cycles */
    uint32_t n_cycles_near;        /* cycles with some link inside the influence zone */
    uint32_t n_cycles_qp_rows;     /* cycles whose QP had obstacle rows */
    uint64_t n_qp_rows;            /* obstacle rows summed over all cycles */
    uint32_t n_slack, n_stop;      /* cycles in the conflict QP / the stop fallback */
    double k_min_nm_rad;           /* lowest stiffness commanded */
    uint64_t n_tof_hits, n_cap_on; /* module samples with a ToF target / electrode on */
    uint64_t n_ray_checked;        /* ToF hits found on an obstacle surface (checked) */
} bc_recording;

/* The plan of the scenario's [trajectory] (as robot-host builds it), then ctrl_init at the
 * scenario's q0 with cfg->ctrl. 0, or -1 with the reason in err. */
int bc_ctrl_start(const ctrl_model *cm, const app_config *cfg, ctrl_data *cd, char *err,
                  size_t err_len);

/* Run the replay for n_cycles (1 .. BC_REC_MAX) and record it. 0, or -1 with the reason in err. */
int bc_record(const ctrl_model *cm, const app_config *cfg, uint32_t n_cycles, bc_recording *rec,
              char *err, size_t err_len);

#endif
