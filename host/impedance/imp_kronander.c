/* Kronander & Billard's rise-rate bound, per joint (see imp_kronander.h). */
#include "host/impedance/imp_kronander.h"

#include <assert.h>
#include <math.h>

double imp_kronander_alpha(double zeta, double k_low_nm_rad, double m_kgm2)
{
    assert(zeta > 0.0 && k_low_nm_rad > 0.0 && m_kgm2 > 0.0);
    return 2.0 * zeta * sqrt(k_low_nm_rad / m_kgm2);
}

double imp_kronander_rate(double zeta, double k_low_nm_rad, double m_kgm2, double k_nm_rad)
{
    const double a = imp_kronander_alpha(zeta, k_low_nm_rad, m_kgm2);
    const double k = k_nm_rad > k_low_nm_rad ? k_nm_rad : k_low_nm_rad;
    return 2.0 * a * k / (1.0 + a * zeta * sqrt(m_kgm2 / k));
}
