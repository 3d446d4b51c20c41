/* Energy tank (paper (7)-(9), after Ferraguti, Secchi & Fantuzzi, ICRA 2013), discrete time.
 *
 * State: the tank energy T = 1/2 x_t^2 (J); x_t = sqrt(2 T) is reported for telemetry only, T is
 * what is integrated because it is what every exchange is measured in.
 *
 * Exchanges, all in J per control cycle:
 *   fill    the damper's dissipation dt * qdot~^T D qdot~ flows in while T <= T_max (sigma of (8));
 *           what would take T above T_max is not stored: it stays dissipated (heat).
 *   pay     a stiffness increase K_old -> K_new at deflection q~ raises the spring's stored
 *           energy by 1/2 q~^T (K_new - K_old) q~; it is taken from the tank, or refused when
 *           T - cost < T_min (epsilon). The refused change is held (K stays at K_old) and counted.
 *   release a decrease frees 1/2 q~^T (K_old - K_new) q~ from the spring; it is always allowed.
 *           With `refund` set it goes back to the tank up to T_max (the rest is heat), otherwise it
 *           is all heat.
 * So T never leaves [T_min, T_max] once it starts there, and every joule is accounted for:
 *   T = T_init + sum(filled) + sum(refunded) - sum(paid).
 */
#ifndef HOST_IMPEDANCE_IMP_TANK_H
#define HOST_IMPEDANCE_IMP_TANK_H

#include <stdbool.h>
#include <stdint.h>

typedef struct {
    double t_max_j;  /* T bar: the tank holds no more than this (default 0.2 J) */
    double t_min_j;  /* epsilon: paying never takes T below this (default 0.002 J) */
    double t_init_j; /* T at start, in [t_min_j, t_max_j] (default 0.2 J: full) */
    bool refund;     /* energy released by stiffness decreases returns to the tank (default true) */
} imp_tank_settings;

typedef struct {
    double t_j; /* tank energy T (J) */
    /* Cumulative ledgers since init (J), for telemetry and the energy-balance tests. */
    double filled_j;    /* damper dissipation stored */
    double paid_j;      /* spent on accepted stiffness increases */
    double refunded_j;  /* released by stiffness decreases and stored */
    double heat_j;      /* dissipation and released energy not stored (tank full / no refund) */
    uint64_t n_refused; /* stiffness increases refused for lack of energy */
} imp_tank;

void imp_tank_init(imp_tank *tank, const imp_tank_settings *set);

/* Store up to e_j (>= 0) of damper dissipation; returns the part that stays heat. */
double imp_tank_fill(imp_tank *tank, const imp_tank_settings *set, double e_j);

/* Pay cost_j (>= 0) for a stiffness increase: true and T -= cost_j when T - cost_j >= t_min_j;
 * otherwise false, T unchanged and n_refused counted. */
bool imp_tank_pay(imp_tank *tank, const imp_tank_settings *set, double cost_j);

/* Take back e_j (>= 0) released by a stiffness decrease; returns the part that stays heat. */
double imp_tank_release(imp_tank *tank, const imp_tank_settings *set, double e_j);

/* x_t of (7): T = 1/2 x_t^2. */
double imp_tank_x(const imp_tank *tank);

#endif
