/* Damping from damping ratio and mass matrix (see imp_damping.h). */
#include "host/impedance/imp_damping.h"

#include "common/chol.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#define N           IMP_NJ
#define AT(m, i, j) ((m)[(i)*N + (j)])

static void damp_diag(double zeta, const double k[N], const double m[N * N], double d[N * N])
{
    memset(d, 0, sizeof(double) * N * N);
    for (int i = 0; i < N; ++i) AT(d, i, i) = 2.0 * zeta * sqrt(k[i] * AT(m, i, i));
}

/* a <- L^-1 diag(k) L^-T, by forward substitution on the columns of diag(sqrt k).
 * B = L^-1 diag(sqrt k) is lower triangular like L: its entries above the diagonal are exact
 * zeros, so the substitution starts each column at its diagonal and the product A = B B^T
 * sums over p <= min(i, j) only; the terms left out are +0 products, which change no sum:
 * the same A to the bit, in about a third of the operations. */
static void congruence(const double l[N * N], const double k[N], double a[N * N])
{
    double b[N * N]; /* B = L^-1 diag(sqrt k): then A = B B^T (upper part unused) */
    for (int c = 0; c < N; ++c) {
        AT(b, c, c) = sqrt(k[c]) / AT(l, c, c);
        for (int i = c + 1; i < N; ++i) {
            double t = 0.0;
            for (int p = c; p < i; ++p) t -= AT(l, i, p) * AT(b, p, c);
            AT(b, i, c) = t / AT(l, i, i);
        }
    }
    for (int i = 0; i < N; ++i) {
        for (int j = 0; j <= i; ++j) {
            double t = 0.0;
            for (int p = 0; p <= j; ++p) t += AT(b, i, p) * AT(b, j, p);
            AT(a, i, j) = t;
            AT(a, j, i) = t;
        }
    }
}

/* Modified Gram-Schmidt on the columns of v: the warm start's eigenvectors pick up rounding
 * from the rotations of every call; re-orthonormalising every IMP_DAMP_REORTHO_EVERY calls
 * keeps that drift to the rounding of a few dozen calls instead of letting it grow. */
static void orthonormalise(double v[N * N])
{
    for (int j = 0; j < N; ++j) {
        for (int i = 0; i < j; ++i) {
            double t = 0.0;
            for (int r = 0; r < N; ++r) t += AT(v, r, i) * AT(v, r, j);
            for (int r = 0; r < N; ++r) AT(v, r, j) -= t * AT(v, r, i);
        }
        double nn = 0.0;
        for (int r = 0; r < N; ++r) nn += AT(v, r, j) * AT(v, r, j);
        const double inv = 1.0 / sqrt(nn);
        for (int r = 0; r < N; ++r) AT(v, r, j) *= inv;
    }
}

/* a <- V' a V (a symmetric; the result is stored symmetric). */
static void rotate_into(double a[N * N], const double v[N * N])
{
    double t[N * N]; /* a V */
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) {
            double x = 0.0;
            for (int k = 0; k < N; ++k) x += AT(a, i, k) * AT(v, k, j);
            AT(t, i, j) = x;
        }
    for (int i = 0; i < N; ++i)
        for (int j = 0; j <= i; ++j) {
            double x = 0.0;
            for (int k = 0; k < N; ++k) x += AT(v, k, i) * AT(t, k, j);
            AT(a, i, j) = x;
            AT(a, j, i) = x;
        }
}

/* Cyclic Jacobi on symmetric a: a -> diag(lambda), and v (which comes in holding the start
 * rotation, identity when cold) is multiplied by every rotation, so a_in = v diag(lambda) v'
 * for the a_in = v_start a v_start' that came in. Each rotation updates rows and columns p, q
 * of a keeping it exactly symmetric (Golub & Van Loan 8.5, sym.schur2). Bounded sweeps. */
static uint32_t jacobi(double a[N * N], double v[N * N])
{
    double scale = 0.0;
    for (int i = 0; i < N * N; ++i) scale += a[i] * a[i];
    const double norm = sqrt(scale); /* Frobenius norm of A */
    uint32_t sweep = 0;
    for (; sweep < IMP_DAMP_MAX_SWEEPS; ++sweep) {
        double off = 0.0;
        for (int p = 0; p < N; ++p)
            for (int q = p + 1; q < N; ++q) off += AT(a, p, q) * AT(a, p, q);
        /* converged: off-diagonal norm <= 1e-12 |A|, so D is exact to about 1e-12 relative */
        if (off <= 1e-24 * scale || off == 0.0) break;
        for (int p = 0; p < N; ++p) {
            for (int q = p + 1; q < N; ++q) {
                const double apq = AT(a, p, q);
                /* At rounding level, far below the convergence bound: dropping it changes D
                 * by rounding only and saves the rotation. */
                if (fabs(apq) <= 1e-16 * norm) {
                    AT(a, p, q) = 0.0;
                    AT(a, q, p) = 0.0;
                    continue;
                }
                /* Rotation angle that zeroes a_pq. */
                const double tau = (AT(a, q, q) - AT(a, p, p)) / (2.0 * apq);
                const double t = (tau >= 0.0 ? 1.0 : -1.0) / (fabs(tau) + sqrt(1.0 + tau * tau));
                const double c = 1.0 / sqrt(1.0 + t * t), s = t * c;
                AT(a, p, p) -= t * apq;
                AT(a, q, q) += t * apq;
                AT(a, p, q) = 0.0;
                AT(a, q, p) = 0.0;
                for (int r = 0; r < N; ++r) { /* A <- J' A J off the (p, q) block */
                    if (r == p || r == q) continue;
                    const double arp = AT(a, r, p), arq = AT(a, r, q);
                    const double np = c * arp - s * arq, nq = s * arp + c * arq;
                    AT(a, r, p) = np;
                    AT(a, p, r) = np;
                    AT(a, r, q) = nq;
                    AT(a, q, r) = nq;
                }
                for (int r = 0; r < N; ++r) { /* V <- V J */
                    const double vrp = AT(v, r, p), vrq = AT(v, r, q);
                    AT(v, r, p) = c * vrp - s * vrq;
                    AT(v, r, q) = s * vrp + c * vrq;
                }
            }
        }
    }
    return sweep;
}

void imp_damp_ws_init(imp_damp_ws *ws)
{
    memset(ws, 0, sizeof *ws);
}

imp_damp_status imp_damping(imp_damp_method method, double zeta, const double k_nm_rad[N],
                            const double m_kgm2[N * N], double d_nms_rad[N * N], imp_damp_ws *ws)
{
    assert(zeta >= 0.0);
    for (int i = 0; i < N; ++i) assert(k_nm_rad[i] >= 0.0 && AT(m_kgm2, i, i) > 0.0);
    if (method == IMP_DAMP_DIAG) {
        damp_diag(zeta, k_nm_rad, m_kgm2, d_nms_rad);
        return IMP_DAMP_OK;
    }
    assert(method == IMP_DAMP_MODAL);
    if (!chol_factor(N, m_kgm2, ws->l)) {
        ws->have_v = 0;
        damp_diag(zeta, k_nm_rad, m_kgm2, d_nms_rad);
        return IMP_DAMP_FELL_BACK;
    }
    congruence(ws->l, k_nm_rad, ws->a);
    /* M(q) and K change little from one 1 kHz cycle to the next, so the last call's
     * eigenvectors nearly diagonalise this A: starting from them, Jacobi needs two or three
     * sweeps instead of five or six. Cold (first call, or after a fallback): identity. */
    if (ws->have_v) {
        if (++ws->warm_calls % IMP_DAMP_REORTHO_EVERY == 0) orthonormalise(ws->v);
        rotate_into(ws->a, ws->v);
    } else {
        memset(ws->v, 0, sizeof ws->v);
        for (int i = 0; i < N; ++i) AT(ws->v, i, i) = 1.0;
    }
    ws->sweeps = jacobi(ws->a, ws->v);
    ws->have_v = ws->sweeps < IMP_DAMP_MAX_SWEEPS; /* a converged V is worth starting from */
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
