/* Test plant (see imp_testsim.h). */
#include "imp_testsim.h"

#include <math.h>
#include <string.h>

void ts_random_mass(xrng *r, double diag_lo, double diag_hi, double coupling, double m[TS_N * TS_N])
{
    /* M = S C S with C a correlation-like matrix (unit diagonal, off-diagonal from a random
     * Gram matrix scaled by `coupling`) and S = diag(sqrt(m_ii)). */
    double b[TS_N * TS_N];
    for (int i = 0; i < TS_N * TS_N; ++i) b[i] = xrng_range(r, -1.0, 1.0);
    double g[TS_N * TS_N];
    for (int i = 0; i < TS_N; ++i)
        for (int j = 0; j < TS_N; ++j) {
            double t = 0.0;
            for (int k = 0; k < TS_N; ++k) t += b[i * TS_N + k] * b[j * TS_N + k];
            g[i * TS_N + j] = t;
        }
    double sd[TS_N];
    for (int i = 0; i < TS_N; ++i) sd[i] = sqrt(xrng_range(r, diag_lo, diag_hi));
    for (int i = 0; i < TS_N; ++i)
        for (int j = 0; j < TS_N; ++j) {
            double c = (i == j)
                           ? 1.0
                           : coupling * g[i * TS_N + j] / sqrt(g[i * TS_N + i] * g[j * TS_N + j]);
            m[i * TS_N + j] = sd[i] * c * sd[j];
        }
    /* C = (1 - coupling) I + coupling * (normalised Gram, PSD): positive definite for
     * coupling < 1. */
}

int ts_plant_init(ts_plant *p, const double m[TS_N * TS_N], const double q0[TS_N],
                  const double v0[TS_N])
{
    memcpy(p->m, m, sizeof p->m);
    memcpy(p->q, q0, sizeof p->q);
    memcpy(p->v, v0, sizeof p->v);
    memset(p->l, 0, sizeof p->l);
    for (int j = 0; j < TS_N; ++j) {
        double s = m[j * TS_N + j];
        for (int k = 0; k < j; ++k) s -= p->l[j * TS_N + k] * p->l[j * TS_N + k];
        if (!(s > 0.0)) return 0;
        p->l[j * TS_N + j] = sqrt(s);
        for (int i = j + 1; i < TS_N; ++i) {
            double t = m[i * TS_N + j];
            for (int k = 0; k < j; ++k) t -= p->l[i * TS_N + k] * p->l[j * TS_N + k];
            p->l[i * TS_N + j] = t / p->l[j * TS_N + j];
        }
    }
    return 1;
}

void ts_plant_step(ts_plant *p, const double f[TS_N], double dt_s, double dq[TS_N])
{
    double y[TS_N], a[TS_N];
    for (int i = 0; i < TS_N; ++i) { /* L y = f */
        double t = f[i];
        for (int k = 0; k < i; ++k) t -= p->l[i * TS_N + k] * y[k];
        y[i] = t / p->l[i * TS_N + i];
    }
    for (int i = TS_N - 1; i >= 0; --i) { /* L^T a = y */
        double t = y[i];
        for (int k = i + 1; k < TS_N; ++k) t -= p->l[k * TS_N + i] * a[k];
        a[i] = t / p->l[i * TS_N + i];
    }
    for (int i = 0; i < TS_N; ++i) {
        dq[i] = dt_s * p->v[i] + 0.5 * dt_s * dt_s * a[i];
        p->q[i] += dq[i];
        p->v[i] += dt_s * a[i];
    }
}

double ts_kinetic(const ts_plant *p)
{
    double e = 0.0;
    for (int i = 0; i < TS_N; ++i)
        for (int j = 0; j < TS_N; ++j) e += 0.5 * p->v[i] * p->m[i * TS_N + j] * p->v[j];
    return e;
}
