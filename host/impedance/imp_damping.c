/* Damping from damping ratio and mass matrix (see imp_damping.h). */
#include "host/impedance/imp_damping.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#define N IMP_NJ
#define AT(m, i, j) ((m)[(i) * N + (j)])

static void damp_diag(double zeta, const double k[N], const double m[N * N], double d[N * N])
{
    memset(d, 0, sizeof(double) * N * N);
    for (int i = 0; i < N; ++i) AT(d, i, i) = 2.0 * zeta * sqrt(k[i] * AT(m, i, i));
}

/* Cholesky M = L L^T; false when M is not (numerically) positive definite. */
static int chol(const double m[N * N], double l[N * N])
{
    memset(l, 0, sizeof(double) * N * N);
    for (int j = 0; j < N; ++j) {
        double s = AT(m, j, j);
        for (int p = 0; p < j; ++p) s -= AT(l, j, p) * AT(l, j, p);
        if (!(s > 1e-12 * AT(m, j, j)) || !(s > 0.0)) return 0;
        double ljj = sqrt(s);
        AT(l, j, j) = ljj;
        for (int i = j + 1; i < N; ++i) {
            double t = AT(m, i, j);
            for (int p = 0; p < j; ++p) t -= AT(l, i, p) * AT(l, j, p);
            AT(l, i, j) = t / ljj;
        }
    }
    return 1;
}

/* a <- L^-1 diag(k) L^-T, by forward substitution on the columns of diag(sqrt k). */
static void congruence(const double l[N * N], const double k[N], double a[N * N])
{
    double b[N * N]; /* B = L^-1 diag(sqrt k): then A = B B^T */
    for (int c = 0; c < N; ++c) {
        for (int i = 0; i < N; ++i) {
            double t = (i == c) ? sqrt(k[c]) : 0.0;
            for (int p = 0; p < i; ++p) t -= AT(l, i, p) * AT(b, p, c);
            AT(b, i, c) = t / AT(l, i, i);
        }
    }
    for (int i = 0; i < N; ++i) {
        for (int j = 0; j <= i; ++j) {
            double t = 0.0;
            for (int p = 0; p < N; ++p) t += AT(b, i, p) * AT(b, j, p);
            AT(a, i, j) = t;
            AT(a, j, i) = t;
        }
    }
}

/* Cyclic Jacobi: a -> diag(lambda), v holds the eigenvectors as columns. Bounded sweeps. */
static uint32_t jacobi(double a[N * N], double v[N * N])
{
    memset(v, 0, sizeof(double) * N * N);
    for (int i = 0; i < N; ++i) AT(v, i, i) = 1.0;
    double scale = 0.0;
    for (int i = 0; i < N * N; ++i) scale += a[i] * a[i];
    uint32_t sweep = 0;
    for (; sweep < IMP_DAMP_MAX_SWEEPS; ++sweep) {
        double off = 0.0;
        for (int p = 0; p < N; ++p)
            for (int q = p + 1; q < N; ++q) off += AT(a, p, q) * AT(a, p, q);
        if (off <= 1e-30 * scale || off == 0.0) break;
        for (int p = 0; p < N; ++p) {
            for (int q = p + 1; q < N; ++q) {
                double apq = AT(a, p, q);
                if (apq == 0.0) continue;
                /* Rotation angle that zeroes a_pq (Golub & Van Loan, sym.schur2). */
                double tau = (AT(a, q, q) - AT(a, p, p)) / (2.0 * apq);
                double t = (tau >= 0.0 ? 1.0 : -1.0) / (fabs(tau) + sqrt(1.0 + tau * tau));
                double c = 1.0 / sqrt(1.0 + t * t), s = t * c;
                for (int r = 0; r < N; ++r) { /* A <- A J */
                    double arp = AT(a, r, p), arq = AT(a, r, q);
                    AT(a, r, p) = c * arp - s * arq;
                    AT(a, r, q) = s * arp + c * arq;
                }
                for (int r = 0; r < N; ++r) { /* A <- J^T A */
                    double apr = AT(a, p, r), aqr = AT(a, q, r);
                    AT(a, p, r) = c * apr - s * aqr;
                    AT(a, q, r) = s * apr + c * aqr;
                }
                for (int r = 0; r < N; ++r) { /* V <- V J */
                    double vrp = AT(v, r, p), vrq = AT(v, r, q);
                    AT(v, r, p) = c * vrp - s * vrq;
                    AT(v, r, q) = s * vrp + c * vrq;
                }
            }
        }
    }
    return sweep;
}

imp_damp_status_t imp_damping(imp_damp_method_t method, double zeta, const double k_nm_rad[N],
                              const double m_kgm2[N * N], double d_nms_rad[N * N],
                              imp_damp_ws_t *ws)
{
    assert(zeta >= 0.0);
    for (int i = 0; i < N; ++i) assert(k_nm_rad[i] >= 0.0 && AT(m_kgm2, i, i) > 0.0);
    if (method == IMP_DAMP_DIAG) {
        damp_diag(zeta, k_nm_rad, m_kgm2, d_nms_rad);
        return IMP_DAMP_OK;
    }
    assert(method == IMP_DAMP_MODAL);
    if (!chol(m_kgm2, ws->l)) {
        damp_diag(zeta, k_nm_rad, m_kgm2, d_nms_rad);
        return IMP_DAMP_FELL_BACK;
    }
    congruence(ws->l, k_nm_rad, ws->a);
    ws->sweeps = jacobi(ws->a, ws->v);
    /* W = L V diag(lambda^(1/4)); D = 2 zeta W W^T is then symmetric PSD by construction. */
    for (int i = 0; i < N; ++i) {
        for (int c = 0; c < N; ++c) {
            double t = 0.0;
            for (int p = 0; p <= i; ++p) t += AT(ws->l, i, p) * AT(ws->v, p, c);
            double lam = AT(ws->a, c, c);
            AT(ws->w, i, c) = t * sqrt(sqrt(lam > 0.0 ? lam : 0.0));
        }
    }
    for (int i = 0; i < N; ++i) {
        for (int j = 0; j <= i; ++j) {
            double t = 0.0;
            for (int c = 0; c < N; ++c) t += AT(ws->w, i, c) * AT(ws->w, j, c);
            AT(d_nms_rad, i, j) = 2.0 * zeta * t;
            AT(d_nms_rad, j, i) = 2.0 * zeta * t;
        }
    }
    return IMP_DAMP_OK;
}
