#include "host/ctrl/traj.h"

#include <string.h>

void traj_settings_default(traj_settings *s)
{
    s->k_pos_1_s = 5.0;
    s->k_rot_1_s = 5.0;
}

void traj_begin(traj_plan *tp, traj_space space, const kin_model *km, const double q0_rad[KIN_NJ])
{
    kin_data d;
    memset(tp, 0, sizeof *tp);
    tp->space = space;
    kin_forward(km, q0_rad, &d);
    tp->n = 1;
    tp->t_s[0] = 0.0;
    memcpy(tp->p_m[0], d.pos_m[KIN_FLANGE], sizeof tp->p_m[0]);
    memcpy(tp->q_rad[0], q0_rad, sizeof tp->q_rad[0]);
    memcpy(tp->rot0, d.rot[KIN_FLANGE], sizeof tp->rot0);
}

int traj_add(traj_plan *tp, double t_s, const double *v)
{
    if (tp->n >= TRAJ_WP_MAX || !(t_s > tp->t_s[tp->n - 1])) return -1;
    const uint32_t k = tp->n++;
    tp->t_s[k] = t_s;
    if (tp->space == TRAJ_CART)
        memcpy(tp->p_m[k], v, 3 * sizeof(double));
    else
        memcpy(tp->q_rad[k], v, KIN_NJ * sizeof(double));
    return 0;
}

/* Minimum-jerk blend: s and ds/dtau at tau in [0, 1]. */
static void min_jerk(double tau, double *s, double *ds)
{
    const double t2 = tau * tau, t3 = t2 * tau;
    *s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
    *ds = 30.0 * t2 * (1.0 - 2.0 * tau + t2);
}

/* Segment containing t and its blend; k is the segment's end point. */
static void locate(const traj_plan *tp, double t_s, uint32_t *k, double *s, double *sdot)
{
    *s = 1.0;
    *sdot = 0.0;
    *k = tp->n - 1;
    for (uint32_t i = 1; i < tp->n; i++) {
        if (t_s < tp->t_s[i]) {
            const double T = tp->t_s[i] - tp->t_s[i - 1];
            double tau = (t_s - tp->t_s[i - 1]) / T, ds;
            if (tau < 0.0) tau = 0.0;
            min_jerk(tau, s, &ds);
            *sdot = ds / T;
            *k = i;
            return;
        }
    }
}

void traj_eval(const traj_plan *tp, const kin_model *km, double t_s, traj_ref *ref)
{
    uint32_t k;
    double s, sdot;
    locate(tp, t_s, &k, &s, &sdot);
    const uint32_t a = k > 0 ? k - 1 : 0;
    memset(ref, 0, sizeof *ref);
    if (tp->space == TRAJ_CART) {
        for (int i = 0; i < 3; i++) {
            const double dp = tp->p_m[k][i] - tp->p_m[a][i];
            ref->p_m[i] = tp->p_m[a][i] + s * dp;
            ref->v_m_s[i] = sdot * dp;
        }
        memcpy(ref->rot, tp->rot0, sizeof ref->rot);
        return;
    }
    double q[KIN_NJ], qd[KIN_NJ], jac[6][KIN_NJ];
    for (uint32_t j = 0; j < KIN_NJ; j++) {
        const double dq = tp->q_rad[k][j] - tp->q_rad[a][j];
        q[j] = tp->q_rad[a][j] + s * dq;
        qd[j] = sdot * dq;
    }
    kin_data d;
    kin_forward(km, q, &d);
    kin_jac_flange(&d, jac);
    memcpy(ref->p_m, d.pos_m[KIN_FLANGE], sizeof ref->p_m);
    memcpy(ref->rot, d.rot[KIN_FLANGE], sizeof ref->rot);
    for (int r = 0; r < 3; r++) {
        for (uint32_t j = 0; j < KIN_NJ; j++) {
            ref->v_m_s[r] += jac[r][j] * qd[j];
            ref->w_rad_s[r] += jac[3 + r][j] * qd[j];
        }
    }
}

void traj_twist(const traj_settings *s, const traj_ref *ref, const kin_data *d_des, double xd[6])
{
    const double(*R)[3] = d_des->rot[KIN_FLANGE];
    for (int i = 0; i < 3; i++)
        xd[i] = ref->v_m_s[i] + s->k_pos_1_s * (ref->p_m[i] - d_des->pos_m[KIN_FLANGE][i]);
    /* Orientation error e = 1/2 sum_c (R e_c) x (R_ref e_c): small-angle rotation vector from the
     * commanded to the reference orientation. */
    double e[3] = {0.0, 0.0, 0.0};
    for (int c = 0; c < 3; c++) {
        const double a[3] = {R[0][c], R[1][c], R[2][c]};
        const double b[3] = {ref->rot[0][c], ref->rot[1][c], ref->rot[2][c]};
        e[0] += 0.5 * (a[1] * b[2] - a[2] * b[1]);
        e[1] += 0.5 * (a[2] * b[0] - a[0] * b[2]);
        e[2] += 0.5 * (a[0] * b[1] - a[1] * b[0]);
    }
    for (int i = 0; i < 3; i++) xd[3 + i] = ref->w_rad_s[i] + s->k_rot_1_s * e[i];
}
