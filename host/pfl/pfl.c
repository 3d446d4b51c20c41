/* Power and force limiting by the two-body model (see pfl.h). */
#include "host/pfl/pfl.h"

#include <assert.h>
#include <math.h>

void pfl_settings_default(pfl_settings *s)
{
    *s = (pfl_settings){.enabled = false,
                        .region = {.f_transient_n = 280.0, .m_h_kg = 0.6, .k_n_m = 75e3},
                        .margin = 0.8,
                        .d_m = 0.6};
}

double pfl_reduced_mass(double m_r_kg, double m_h_kg)
{
    assert(m_h_kg > 0.0);
    if (!(m_r_kg > 0.0) || isinf(m_r_kg)) return m_h_kg;
    return 1.0 / (1.0 / m_h_kg + 1.0 / m_r_kg);
}

double pfl_peak_force(double v_m_s, double mu_kg, double k_n_m)
{
    return v_m_s * sqrt(mu_kg * k_n_m);
}

double pfl_speed_limit(const pfl_settings *s, double m_r_kg)
{
    if (!s->enabled) return INFINITY;
    assert(s->margin > 0.0 && s->margin <= 1.0 && s->region.k_n_m > 0.0);
    const double mu = pfl_reduced_mass(isfinite(m_r_kg) ? m_r_kg : INFINITY, s->region.m_h_kg);
    return s->margin * s->region.f_transient_n / sqrt(mu * s->region.k_n_m);
}

double pfl_command_limit(double v_max_m_s, double v_meas_m_s)
{
    const double excess = v_meas_m_s - v_max_m_s;
    return excess > 0.0 ? v_max_m_s - excess : v_max_m_s;
}
