/* Forward kinematics and Jacobians of the controller's robot model (MuJoCo-style split:
 * const kin_model, kin_data filled by kin_forward). Everything is in the base frame, SI units.
 * No heap, fixed sizes, bounded loops: safe for the 1 kHz control cycle.
 *
 * Jacobians are row-major (rows x KIN_NJ). A 6-row Jacobian has the linear velocity in rows 0..2
 * and the angular velocity in rows 3..5 (geometric Jacobian, MuJoCo's jacp/jacr order). */
#ifndef HOST_KIN_KIN_H
#define HOST_KIN_KIN_H

#include "host/kin/kin_model.h"

typedef struct {
    double q_rad[KIN_NJ];         /* configuration the data was computed at */
    double pos_m[KIN_NFRAME][3];  /* frame origins: base, links 1..7, flange */
    double rot[KIN_NFRAME][3][3]; /* frame orientations (columns = frame axes in base) */
    double axis_w[KIN_NJ][3];     /* joint A(j+1) unit axis in base; passes through pos_m[j+1] */
    double com_m[KIN_NLINK][3];   /* link COMs in base: links 0..7 */
} kin_data;

/* Fill d with every frame pose, joint axis and link COM at q_rad (7 x 1). */
void kin_forward(const kin_model *m, const double q_rad[KIN_NJ], kin_data *d);

/* Geometric Jacobian (6 x 7) of a point p_w (base frame) rigidly attached to link `link`
 * (0..7; 0 = base gives zeros). Columns of joints beyond `link` are zero. */
void kin_jac_point(const kin_data *d, uint32_t link, const double p_w[3], double jac[6][KIN_NJ]);

/* Translational part only (3 x 7): J_c of a point on link `link`. */
void kin_jacp_point(const kin_data *d, uint32_t link, const double p_w[3], double jacp[3][KIN_NJ]);

/* Geometric Jacobian (6 x 7) at the flange origin. */
void kin_jac_flange(const kin_data *d, double jac[6][KIN_NJ]);

/* Position of a point given in the frame `frame` (0..8), in base coordinates. */
void kin_frame_point(const kin_data *d, uint32_t frame, const double p_local[3], double p_w[3]);

/* Gravity torque g(q) (7 x 1, Nm): the joint torque that holds the model still against
 * m->gravity_m_s2 (so tau = g(q) + ... in the impedance law). Static RNEA; uses d from
 * kin_forward. */
void kin_gravity(const kin_model *m, const kin_data *d, double g_nm[KIN_NJ]);

/* Joint-space mass matrix M(q) (7 x 7, kg m^2), symmetric positive definite, by the composite
 * rigid body algorithm in base coordinates; uses d from kin_forward. */
void kin_mass_matrix(const kin_model *m, const kin_data *d, double mass[KIN_NJ][KIN_NJ]);

/* Effective (reduced) mass of the robot at a point c along the unit direction s_hat (kg):
 * m_u = 1 / (s_hat^T J_c (M + diag(armature))^-1 J_c^T s_hat), ISO/TS 15066 Annex A's m_R for
 * an impact at c moving along s_hat. mass: kin_mass_matrix at this q; jc: translational Jacobian
 * (3 x 7) of c as a point fixed on its link. INFINITY when no joint moves c along s_hat (the
 * robot cannot push that way: nothing to limit). */
double kin_effective_mass(const kin_model *m, const double mass[KIN_NJ][KIN_NJ],
                          const double jc[3][KIN_NJ], const double s_hat[3]);

/* Cholesky factor L of A = M(q) + diag(armature) (kg m^2), A = L L^T: row-major 7 x 7, lower
 * triangular, zeros above (common/chol's layout). One per configuration: the control cycle
 * factors once and evaluates the effective mass at every closest point from it. */
typedef struct {
    double l[KIN_NJ * KIN_NJ];
} kin_mass_factor;

/* Factor mass (kin_mass_matrix at this q) plus the model's armature into f. Asserts that the
 * factorisation succeeds: M(q) of our own model is positive definite at every q, so a failure is
 * our bug. */
void kin_mass_factorize(const kin_model *m, const double mass[KIN_NJ][KIN_NJ], kin_mass_factor *f);

/* kin_effective_mass from a factor of kin_mass_factorize (same jc, s_hat, result and INFINITY
 * case; kin_effective_mass is kin_mass_factorize followed by this, bit for bit). */
double kin_effective_mass_factored(const kin_mass_factor *f, const double jc[3][KIN_NJ],
                                   const double s_hat[3]);

/* Effective mass m_u (kg, as kin_effective_mass_factored) at a point c_w (base frame, m) fixed on
 * link `link` (1..7) along the unit direction s_hat, and its gradient with respect to the
 * configuration, grad_kg_rad[l] = d m_u / d q_l (7 x 1, kg/rad). d: kin_forward at q; f:
 * kin_mass_factorize of kin_mass_matrix at the same q. What the derivative holds fixed: c_w moves
 * with link `link` as q changes (a point of the robot's surface, the same local coordinates),
 * s_hat does not turn (the obstacle's direction is the world's, not the robot's).
 * Closed form, no finite differences, O(n^2) after the factor: with u = J_c^T s_hat,
 * A = M(q) + diag(armature), x = A^-1 u and phi = u^T x = 1 / m_u,
 * d phi / d q_l = 2 x^T (d u / d q_l) - x^T (d M / d q_l) x and d m_u / d q_l = -m_u^2 dphi/dq_l;
 * x^T (dM/dq_l) x from x^T M x = sum_i m_i |v_i|^2 + w_i^T I_i w_i (v_i, w_i: link i's COM
 * velocity and angular velocity at qd = x). INFINITY and a zero gradient where no joint moves c_w
 * along s_hat (J_c^T s_hat ~ 0, the INFINITY case of kin_effective_mass). */
double kin_effective_mass_grad(const kin_model *m, const kin_data *d, const kin_mass_factor *f,
                               uint32_t link, const double c_w[3], const double s_hat[3],
                               double grad_kg_rad[KIN_NJ]);

/* Potential energy of the links in gravity (J), zero at the base origin height; for tests of
 * g = dV/dq and for the energy bookkeeping of the impedance controller. */
double kin_potential(const kin_model *m, const kin_data *d);

#endif
