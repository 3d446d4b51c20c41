/* pfl: power and force limiting by the two-body model of ISO/TS 15066 Annex A.3.
 *
 * A robot of effective mass m_R moving at v into a body region of effective mass m_H and spring
 * constant k (Table A.3) presses the region's spring until the relative motion stops: the
 * kinetic energy of the relative motion, 1/2 mu v^2 with the reduced mass
 *     mu = (1/m_H + 1/m_R)^-1,
 * is stored in the spring, 1/2 F^2 / k, so the peak force is
 *     F = v sqrt(mu k),
 * and the largest speed that keeps it within a force limit F_max is
 *     v_max = F_max / sqrt(mu k).
 * The transient limit of a region is twice its quasi-static one (Annex A.3.2); pfl applies it
 * times a margin < 1 for what the model leaves out (the robot's own spring, sensing delay).
 * m_R = INFINITY (the robot cannot move that way) gives mu = m_H.
 *
 * Pure arithmetic, no state: the controller calls pfl_speed_limit per closest point each cycle
 * with the live effective mass (host/kin kin_effective_mass). */
#ifndef HOST_PFL_PFL_H
#define HOST_PFL_PFL_H

#include <stdbool.h>

/* One body region as the two-body model needs it. */
typedef struct {
    double f_transient_n; /* transient contact force limit (2 x the quasi-static one) */
    double m_h_kg;        /* effective mass of the body region */
    double k_n_m;         /* effective spring constant, N/m (Table A.3 gives N/mm) */
} pfl_region;

typedef struct {
    bool enabled;      /* off: no speed limit (INFINITY) */
    pfl_region region; /* the body region the robot may meet */
    double margin;     /* fraction of the transient limit the speed is sized for, (0, 1] */
    double d_m;        /* the limit applies to closest points nearer than this; beyond the
                          impedance map's d_far, so that the robot slows while it is still
                          stiff enough to be slowed (a softened robot coasts) */
} pfl_settings;

/* Off; the hand of ISO/TS 15066 Table A.2 / A.3 (280 N transient, 0.6 kg, 75 N/mm); margin 0.8;
 * within 0.6 m. */
void pfl_settings_default(pfl_settings *s);

/* mu = (1/m_h + 1/m_r)^-1 (kg); m_r = INFINITY gives m_h. */
double pfl_reduced_mass(double m_r_kg, double m_h_kg);

/* The peak force of an impact at v (m/s, >= 0) of reduced mass mu into spring k: v sqrt(mu k). */
double pfl_peak_force(double v_m_s, double mu_kg, double k_n_m);

/* v_max = margin F_transient / sqrt(mu k) for a robot of effective mass m_r_kg at the contact;
 * INFINITY when s is off. A non-finite or non-positive m_r_kg is taken as INFINITY (the
 * heaviest robot: the lowest speed). */
double pfl_speed_limit(const pfl_settings *s, double m_r_kg);

/* The bound for the commanded approach speed, given the limit v_max and the point's measured
 * approach speed v_meas: v_max while the point is not faster than that; when it is (a compliant
 * robot lags its command, and carries the momentum it had), v_max - (v_meas - v_max), so the
 * impedance's damper brakes it back toward v_max. Never above v_max. */
double pfl_command_limit(double v_max_m_s, double v_meas_m_s);

#endif
