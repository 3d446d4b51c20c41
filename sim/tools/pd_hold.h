/* pd_hold: a stand-in controller for plant-run, so scenarios can be exercised before the host
 * exists. Follows the scenario's trajectory (sf->ctrl's [trajectory]: linear interpolation from
 * the start pose at t = 0, sf->world's q0, through the waypoints, held after the last) with
 *   joint space:     tau = Kq (q_ref - q) - Dq qd + qfrc_bias
 *   Cartesian space: tau = Jp^T (Kx (x_ref - x) - Dx xd) + Kn (q0 - q) - Dq qd + qfrc_bias
 * qfrc_bias is MuJoCo's own gravity + Coriolis, payload included: this is a check tool, not the
 * product controller (which has its own model and does not know the payload). */
#ifndef SIM_TOOLS_PD_HOLD_H
#define SIM_TOOLS_PD_HOLD_H

#include "sim/plant/plant_mujoco.h"
#include "sim/scenario/scen_file.h"

typedef struct {
    double kq_nm_rad, dq_nm_s_rad; /* joint PD */
    double kx_n_m, dx_n_s_m;       /* Cartesian PD on the flange position */
    double kn_nm_rad;              /* joint-space hold in Cartesian mode (null space, loosely) */
} pd_settings;

typedef struct {
    double start[PLANT_NJ]; /* start pose: q0 (rad) or flange position (m) */
    double err_max;         /* largest tracking error so far: rad (joint) or m (flange) */
} pd_data;

void pd_default_settings(pd_settings *s);
/* Call after plant_reset. */
void pd_reset(pd_data *pd, const plant *p, const scen_file *sf);
/* Reference at t: q (rad) or flange position (m). */
void pd_reference(const pd_data *pd, const scen_file *sf, double t_s, double ref[PLANT_NJ]);
void pd_torque(pd_data *pd, const pd_settings *s, const plant *p, const scen_file *sf,
               double tau_nm[PLANT_NJ]);

#endif
