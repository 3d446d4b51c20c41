/* Kronander & Billard's state-independent stability condition for variable impedance, used
 * instead of the energy tank (imp_settings.stability = IMP_STAB_KRONANDER).
 *
 * K. Kronander and A. Billard, "Stability Considerations for Variable Impedance Control",
 * IEEE Transactions on Robotics 32(5), 2016. For M xdd + D(t) xd + K(t) x = 0 with constant
 * M = M^T > 0, the function
 *     W(x, xd, t) = 1/2 (xd + a x)^T M (xd + a x) + 1/2 x^T (K + a D - a^2 M) x,   a > 0 constant,
 * has  dW/dt = -xd^T (D - a M) xd - a x^T K x + 1/2 x^T (Kdot + a Ddot - 2 a K) x,  so
 *     (1) D(t) - a M >= 0   and   (2) Kdot(t) + a Ddot(t) - 2 a K(t) <= 0   for all t
 * make W a Lyapunov function (with (1), K + aD - a^2 M >= K > 0): the stiffness may change as
 * fast as (2) allows, with no tank and no state dependence.
 *
 * Applied per joint (the decoupled model of joint i): m_i = M_ii + armature_i, the damping the
 * impedance law gives it d_i = 2 zeta sqrt(k_i m_i) (imp_damping.h's diagonal design; the modal
 * design equals it where M is diagonal), and k_i never below k_low. The largest constant a that
 * satisfies (1) for every k_i >= k_low is a_i = 2 zeta sqrt(k_low / m_i); with
 * d_i-dot = zeta sqrt(m_i / k_i) k_i-dot, (2) becomes the rise-rate bound
 *     k_i-dot <= 2 a_i k_i / (1 + a_i zeta sqrt(m_i / k_i))
 *            =  4 zeta sqrt(k_low / m_i) k_i / (1 + 2 zeta^2 sqrt(k_low / k_i)).
 * Decreases always satisfy (2). Assumptions: constant M (the joint's inertia changes slowly
 * against the bound's time scale; m_i is read each cycle), the coupling of M neglected, zeta > 0.
 * In discrete time the bound is taken at the cycle's old stiffness (it grows with k, so this is
 * the conservative side). */
#ifndef HOST_IMPEDANCE_IMP_KRONANDER_H
#define HOST_IMPEDANCE_IMP_KRONANDER_H

/* a_i of the condition (1/s): 2 zeta sqrt(k_low / m). */
double imp_kronander_alpha(double zeta, double k_low_nm_rad, double m_kgm2);

/* The largest stiffness rate (2) allows at stiffness k (Nm/rad/s), for inertia m (kg m^2). */
double imp_kronander_rate(double zeta, double k_low_nm_rad, double m_kgm2, double k_nm_rad);

#endif
