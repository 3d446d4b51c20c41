/* Safe joint configuration (paper section V, Appendix I): the directional manipulability m_c of
 * (10) at the anticipated contact point, its Jacobian J_mc in closed form (13)-(19), the second
 * half of the chain with the end effector as root (J''), and the linear term of (12).
 *
 * For a contact at point c on link i with direction s_hat (from c towards the obstacle):
 *   joints k = 1..i   (base as root):  m'_k  = 1/2 (s_hat . (z_k x (c - p_k)))^2
 *   joints k = i+1..n (flange as root): m''_k = 1/2 (s_hat . (z_k x (c - p_k)))^2
 * where z_k, p_k are joint k's axis and a point on it. The two halves differ in how they move with
 * q: with the base as root, joint l moves what lies beyond it (links >= l); with the flange held
 * still, joint l moves what lies before it (links < l), turning it by -q_l. s_hat is held fixed
 * (the obstacle does not move with the robot), as in (15).
 * Rows of J_mc: element k of m_c; columns: q_1..q_n. J' only has columns 1..i and J'' only
 * i+1..n, so J_mc is block diagonal.
 *
 * The QP (12) adds f_sc = -J_mc^T w2 to its linear term; w2 favours the joints next to the
 * contact link (joints i and i+1 get w2_gain, each joint further away w2_decay times less). */
#ifndef HOST_SAFECFG_SC_H
#define HOST_SAFECFG_SC_H

#include <stdint.h>

#include "host/kin/kin.h"
#include "host/perception/perc.h"

/* What the proactive motion pursues at the anticipated contact:
 *   SC_OBJ_MANIPULABILITY  raise the directional manipulability m_c (the paper's (10)-(12));
 *   SC_OBJ_EFFECTIVE_MASS  lower the effective mass m_u along s_hat (the paper's future work,
 *                          section VI): f_lin = mu_gain x d ln(m_u)/dq, from the analytic gradient
 *                          (host/kin kin_effective_mass_grad), ln so the weight does not depend on
 *                          the robot's or the payload's mass scale. */
typedef enum { SC_OBJ_MANIPULABILITY = 0, SC_OBJ_EFFECTIVE_MASS = 1 } sc_objective;

/* "manipulability" / "effective_mass" (telemetry and config spelling) */
const char *sc_objective_name(uint8_t objective);

typedef struct {
    uint8_t enabled;   /* off: sc_* return zero terms (the paper compares on/off, Fig. 7) */
    uint8_t objective; /* sc_objective */
    double w2_gain;    /* weight of the two joints next to the contact link (kept low, section V) */
    double w2_decay;   /* factor per joint further from the contact link, 0..1 */
    double mu_gain;    /* SC_OBJ_EFFECTIVE_MASS: weight of d ln(m_u)/dq (1/rad) in f of (12) */
    /* Pre-impact gating (sc_gate): the term scaled from 0 beyond d_far_m to 1 below d_near_m
     * (smoothstep between), and its change bounded so that it changes q̇_des by at most
     * qdd_max_rad_s2 x dt per element and cycle, whatever the objective and its gain: the QP's
     * Hessian is at least w1_min I, so a change df of the linear term moves q̇_des by at most
     * |df| / w1_min; each element of f moves by at most qdd_max_rad_s2 x w1_min x dt a cycle.
     * This also blends the term when the nearest link changes. */
    double d_far_m, d_near_m;
    double qdd_max_rad_s2; /* q̇_des change per second the term may cause */
    double w1_min;         /* smallest w1 of the reactive QP (2) (host/ctrl sets it) */
} sc_settings;

/* enabled, manipulability, gain 0.05, decay 0.5, mu_gain 0.1; gated from 0.3 m to 0.15 m (the
 * stiffness map's d_far and d_near); q̇_des changed by the term at most 0.5 rad/s^2 (5e-4 rad/s
 * a cycle), with w1_min 0.01 (host/reactive's default): the term (about 1e-3 near an obstacle
 * at the default gain) ramps in over a fifth of a second */
void sc_settings_default(sc_settings *s);

typedef struct {
    uint32_t link;               /* contact link 1..7, 0 = none (all terms zero) */
    double m_c[KIN_NJ];          /* [m'_c (1..i); m''_c (i+1..n)] */
    double j_mc[KIN_NJ][KIN_NJ]; /* d m_c / d q (7 x 7), J' and J'' stacked */
    double w2[KIN_NJ];
    double f_lin[KIN_NJ]; /* the objective's term to add to f of (12): -J_mc^T w2, or
                           * mu_gain d ln(m_u)/dq (sc_mass_from_perception) */
    double m_u_kg;        /* SC_OBJ_EFFECTIVE_MASS: m_u at the contact (NAN otherwise or none) */
    double dm_u_kg_rad[KIN_NJ]; /* and its gradient d m_u / d q (7 x 1) */
} sc_result;

/* m_c and J_mc for contact point c_w on link `link` (1..7) with unit direction s_hat. */
void sc_manipulability(const kin_data *d, uint32_t link, const double c_w[3], const double s_hat[3],
                       double m_c[KIN_NJ], double j_mc[KIN_NJ][KIN_NJ]);

/* w2 for a contact on `link` (zeros when link == 0). */
void sc_weights(const sc_settings *s, uint32_t link, double w2[KIN_NJ]);

/* Everything for one cycle at the anticipated contact: res->f_lin is the term for (12). With
 * settings disabled or link == 0 the result is all zeros (link stays as given). */
void sc_compute(const sc_settings *s, const kin_data *d, uint32_t link, const double c_w[3],
                const double s_hat[3], sc_result *res);

/* The distance schedule of the gating: 0 at and beyond d_far_m, 1 at and below d_near_m,
 * smoothstep between (C1: no step in the term as an obstacle crosses either distance);
 * INFINITY (nothing sensed) gives 0. */
double sc_gate(const sc_settings *s, double dist_m);

/* One cycle of the gated term: f_applied (7 x 1, the caller's state, zeros at start) moves
 * toward sc_gate(dist) x f_lin by at most qdd_max_rad_s2 x w1_min x dt_s per element. */
void sc_gate_step(const sc_settings *s, double dist_m, const double f_lin[KIN_NJ], double dt_s,
                  double f_applied[KIN_NJ]);

/* sc_compute at the nearest link of a perception result (no contact when the cloud was empty). */
void sc_from_perception(const sc_settings *s, const kin_data *d, const perc_result *pr,
                        sc_result *res);

/* SC_OBJ_EFFECTIVE_MASS, after sc_from_perception on the same res (which keeps m_c for
 * telemetry): m_u and its analytic gradient at the nearest link's closest point along its s_hat
 * (c fixed on the link, s_hat held fixed, as for J_mc), and res->f_lin replaced by
 * mu_gain x (d m_u/dq) / m_u, so the QP's minimisation lowers m_u. f: the cycle's factor of
 * M + diag(armature) (kin_mass_factorize). No contact, settings disabled, or m_u infinite (the
 * robot cannot push toward the obstacle): a zero term. */
void sc_mass_from_perception(const sc_settings *s, const kin_model *km, const kin_data *d,
                             const kin_mass_factor *f, const perc_result *pr, sc_result *res);

#endif
