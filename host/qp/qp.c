/* Goldfarb-Idnani dual active-set method for dense strictly convex QPs.
 *
 * D. Goldfarb, A. Idnani, "A numerically stable dual method for solving strictly convex
 * quadratic programs", Math. Programming 27 (1983). Internally every constraint is written
 * as c'x >= e (A x <= b becomes -a'x >= -b). H = Lu D Lu' = L L' is factored once per solve;
 * the active normals N are kept in one of two forms of the same method:
 *   range-space (first):   Y = L^-1 N,  Y Y' = G G'        (as daqp keeps its working set)
 *   null-space (fallback): J = L^-T Q,  J' N = [R; 0]      (as Powell's / QuadProg++)
 * The first costs O(k n) per add/drop and forms no n x n factor; the second, with J
 * orthogonal in the metric of H, takes over when a candidate lies too near the span of the
 * active rows for Y Y' (RS_TOL). docs/qp.md derives both and the warm start.
 */
#include "host/qp/qp.h"

#include <assert.h>
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

/* Every step of the method is written once as an inline function of the size n; the public
 * entry points call it with n as a compile-time constant for the arm's 7 joints (and 8, the
 * slack QP), so those copies get fixed-length, unrolled and vectorised loops, and with the
 * run-time n for every other size. Same code and, as nothing is reassociated, the same
 * floating-point operations in the same order. */
#if defined(__GNUC__)
#define QP_INLINE static inline __attribute__((always_inline))
#else
#define QP_INLINE static inline
#endif

void qp_settings_default(qp_settings *s)
{
    s->max_iter = 200;
    s->tol_feas = 1e-10;
    s->tol_dep = 1e-11;
    s->tol_pd = 1e-13;
    s->warm_start = true;
    s->clock.now_ns = NULL;
    s->clock.ctx = NULL;
}

void qp_workspace_init(qp_workspace *w)
{
    memset(w, 0, sizeof(*w));
}

QP_INLINE bool slot_valid(const qp_problem *p, int32_t n, int32_t k)
{
    int32_t m = p->m;
    if (k < 0 || k >= m + 2 * n) return false;
    if (k < m) return true;
    if (k < m + n) return isfinite(p->ub[k - m]) != 0;
    return isfinite(p->lb[k - m - n]) != 0;
}

void qp_workspace_set_warm(qp_workspace *w, int32_t n, int32_t m, const int32_t *slots,
                           int32_t n_slots)
{
    w->warm_n = n;
    w->warm_m = m;
    w->n_warm = 0;
    for (int32_t i = 0; i < n_slots && w->n_warm < QP_N_MAX && w->n_warm < n; ++i) {
        int32_t k = slots[i];
        if (k < 0 || k >= m + 2 * n) continue;
        bool dup = false;
        for (int32_t j = 0; j < w->n_warm; ++j) dup = dup || (w->warm[j] == k);
        if (!dup) w->warm[w->n_warm++] = k;
    }
}

const char *qp_status_name(qp_status st)
{
    switch (st) {
    case QP_OPTIMAL: return "optimal";
    case QP_INFEASIBLE: return "infeasible";
    case QP_MAX_ITER: return "max_iter";
    case QP_NOT_CONVEX: return "not_convex";
    case QP_INVALID: return "invalid";
    }
    return "unknown";
}

/* c_k'v for slot k (internal >= form). */
QP_INLINE double slot_dot(const qp_problem *p, int32_t n, int32_t k, const double *v)
{
    int32_t m = p->m;
    if (k < m) {
        double s = 0.0;
        for (int32_t j = 0; j < n; ++j) s -= p->A[k][j] * v[j];
        return s;
    }
    if (k < m + n) return -v[k - m];
    return v[k - m - n];
}

/* e_k for slot k. */
QP_INLINE double slot_rhs(const qp_problem *p, int32_t n, int32_t k)
{
    int32_t m = p->m;
    if (k < m) return -p->b[k];
    if (k < m + n) return -p->ub[k - m];
    return p->lb[k - m - n];
}

/* c_k itself (n), the normal of slot k in the internal >= form. */
QP_INLINE void slot_normal(const qp_problem *p, int32_t n, int32_t k, double *c)
{
    int32_t m = p->m;
    for (int32_t j = 0; j < n; ++j) c[j] = 0.0;
    if (k < m) {
        for (int32_t j = 0; j < n; ++j) c[j] = -p->A[k][j];
    } else if (k < m + n) {
        c[k - m] = -1.0;
    } else {
        c[k - m - n] = 1.0;
    }
}

/* d = J' c_k */
QP_INLINE void slot_jtc(const qp_problem *p, int32_t n, qp_workspace *w, int32_t k)
{
    int32_t m = p->m;
    if (k < m) {
        /* row by row through J: contiguous, and the compiler vectorises the inner loop */
        for (int32_t i = 0; i < n; ++i) w->d[i] = 0.0;
        for (int32_t j = 0; j < n; ++j) {
            double a = p->A[k][j];
            for (int32_t i = 0; i < n; ++i) w->d[i] -= a * w->J[j][i];
        }
    } else if (k < m + n) {
        for (int32_t i = 0; i < n; ++i) w->d[i] = -w->J[k - m][i];
    } else {
        for (int32_t i = 0; i < n; ++i) w->d[i] = w->J[k - m - n][i];
    }
}

/* Givens rotation (c, s) with c*a + s*b = h >= 0, -s*a + c*b = 0. */
QP_INLINE double givens(double a, double b, double *c, double *s)
{
    /* sqrt, not hypot: the entries are products of J (~H^-1/2) and constraint normals, far
     * from overflow, and glibc's careful hypot costs a third of a rotation */
    double h = sqrt(a * a + b * b);
    if (h == 0.0) {
        *c = 1.0;
        *s = 0.0;
        return 0.0;
    }
    *c = a / h;
    *s = b / h;
    return h;
}

QP_INLINE void rotate_j_cols(qp_workspace *w, int32_t n, int32_t j0, double c, double s)
{
    for (int32_t k = 0; k < n; ++k) {
        double a = w->J[k][j0], b = w->J[k][j0 + 1];
        w->J[k][j0] = c * a + s * b;
        w->J[k][j0 + 1] = -s * a + c * b;
    }
}

/* Appends the constraint whose d = J'c is in w->d to the factors (caller checked that it is
 * independent of the active ones). One Householder reflection of the null-space columns
 * J2 = J[:, iq..n) maps d2 = J2'c to (|d2|, 0, ..., 0): one sqrt instead of n - iq - 1
 * Givens rotations, each with its own sqrt and divisions. */
QP_INLINE void add_to_factors(qp_workspace *w, int32_t n)
{
    int32_t iq = w->n_active;
    double tail = 0.0; /* |d[iq+1 .. n)|^2 */
    for (int32_t i = iq + 1; i < n; ++i) tail += w->d[i] * w->d[i];
    if (tail > 0.0) {
        double a0 = w->d[iq];
        double nrm = sqrt(a0 * a0 + tail);
        /* v = d2 - nrm e1, with v0 formed without cancellation (Golub & Van Loan 5.1.1) */
        double v0 = (a0 <= 0.0) ? a0 - nrm : -tail / (a0 + nrm);
        double beta = 2.0 / (v0 * v0 + tail);
        w->d[iq] = v0; /* d[iq..n) now holds v */
        for (int32_t k = 0; k < n; ++k) {
            double sdot = 0.0;
            for (int32_t i = iq; i < n; ++i) sdot += w->J[k][i] * w->d[i];
            sdot *= beta;
            for (int32_t i = iq; i < n; ++i) w->J[k][i] -= sdot * w->d[i];
        }
        w->d[iq] = nrm;
        for (int32_t i = iq + 1; i < n; ++i) w->d[i] = 0.0;
    }
    for (int32_t i = 0; i <= iq; ++i) w->R[i][iq] = w->d[i];
    for (int32_t i = iq + 1; i < n; ++i) w->R[i][iq] = 0.0;
}

/* Removes the active row at position pos; u[pos+1 .. n_active] (the candidate's multiplier
 * sits at u[n_active]) moves down with it. */
QP_INLINE void delete_from_factors(qp_workspace *w, int32_t n, int32_t pos)
{
    int32_t iq = w->n_active;
    assert(pos >= 0 && pos < iq);
    w->is_active[w->active[pos]] = false;
    for (int32_t i = pos; i < iq - 1; ++i) {
        w->active[i] = w->active[i + 1];
        for (int32_t r = 0; r < n; ++r) w->R[r][i] = w->R[r][i + 1];
    }
    for (int32_t i = pos; i < iq; ++i) w->u[i] = w->u[i + 1];
    w->u[iq] = 0.0;
    for (int32_t r = 0; r < n; ++r) w->R[r][iq - 1] = 0.0;
    iq -= 1;
    w->n_active = iq;
    /* R is upper Hessenberg from column pos on: rotate rows j, j+1 to restore it. */
    for (int32_t j = pos; j < iq; ++j) {
        double c, s;
        double h = givens(w->R[j][j], w->R[j + 1][j], &c, &s);
        if (h == 0.0) continue;
        w->R[j][j] = h;
        w->R[j + 1][j] = 0.0;
        for (int32_t k = j + 1; k < iq; ++k) {
            double a = w->R[j][k], b = w->R[j + 1][k];
            w->R[j][k] = c * a + s * b;
            w->R[j + 1][k] = -s * a + c * b;
        }
        rotate_j_cols(w, n, j, c, s);
    }
}

/* True when the slot's normal (already in w->d = J'c) is numerically dependent on the
 * active normals; stores |d2|^2 (the H^-1 norm of the part outside their span). */
QP_INLINE bool dependent(const qp_workspace *w, int32_t n, double tol_dep, double *d2sq)
{
    double all = 0.0, tail = 0.0;
    for (int32_t i = 0; i < n; ++i) {
        double v = w->d[i] * w->d[i];
        all += v;
        if (i >= w->n_active) tail += v;
    }
    *d2sq = tail;
    return all == 0.0 || tail <= tol_dep * tol_dep * all;
}

/* r = R^-1 d[0 .. n_active) */
QP_INLINE void dual_step(qp_workspace *w)
{
    for (int32_t i = w->n_active - 1; i >= 0; --i) {
        double s = w->d[i];
        for (int32_t k = i + 1; k < w->n_active; ++k) s -= w->R[i][k] * w->r[k];
        w->r[i] = s / w->R[i][i];
    }
}

/* The active row (of k) with the most negative multiplier, -1 if none is negative. */
QP_INLINE int32_t most_negative(const double *u, int32_t k)
{
    int32_t worst = -1;
    double umin = 0.0;
    for (int32_t i = 0; i < k; ++i)
        if (u[i] < umin) {
            umin = u[i];
            worst = i;
        }
    return worst;
}

/* The dual step length at which the first multiplier of the k active rows reaches zero
 * along -r (min u_i / r_i over r_i > 0), that row in *l; INFINITY and -1 if none does. */
QP_INLINE double dual_ratio(const qp_workspace *w, int32_t k, int32_t *l)
{
    double t1 = INFINITY;
    *l = -1;
    for (int32_t i = 0; i < k; ++i) {
        if (w->r[i] > 0.0) {
            const double ti = w->u[i] / w->r[i];
            if (ti < t1) {
                t1 = ti;
                *l = i;
            }
        }
    }
    return t1;
}

/* Every entry that must be finite is; lb/ub may be infinite on their open side only. This
 * runs on every solve, so without a branch per entry: 0 * v is +-0 for a finite v and NaN
 * for +-inf or NaN, and column-wise sums of those (no reassociation, so the loops vectorise
 * across the row) end as 0 only if every entry was finite. */
QP_INLINE bool problem_valid(const qp_problem *p, int32_t n)
{
    double col[QP_N_MAX];
    for (int32_t j = 0; j < n; ++j) col[j] = p->f[j] * 0.0;
    for (int32_t i = 0; i < p->m; ++i)
        for (int32_t j = 0; j < n; ++j) col[j] += p->A[i][j] * 0.0;
    double acc = 0.0;
    for (int32_t i = 0; i < n; ++i)
        for (int32_t j = 0; j <= i; ++j) acc += p->H[i][j] * 0.0;
    for (int32_t i = 0; i < p->m; ++i) acc += p->b[i] * 0.0;
    int bad = acc != 0.0; /* NaN != 0 */
    for (int32_t j = 0; j < n; ++j) {
        bad |= col[j] != 0.0;
        bad |= (p->lb[j] != p->lb[j]) | (p->ub[j] != p->ub[j]); /* NaN */
        bad |= (p->lb[j] == INFINITY) | (p->ub[j] == -INFINITY);
    }
    return !bad;
}

/* H = Lu D Lu' (Lu unit lower triangular, D^-1/2 in isd; the Cholesky factor is
 * L = Lu D^1/2) and, in the same column sweep, ye_r = L^-1 e_r for the ne extra rows e (-f
 * for the unconstrained optimum, the warm set's normals), by forward substitution. The LDL'
 * form keeps square roots off the sweep's critical path (a column waits for one division of
 * the one before, not a square root and a division) and makes every later triangular solve
 * unit-diagonal. False if H is not positive definite (a pivot D_j <= tol_pd max diag H). */
QP_INLINE bool factor_h(const qp_problem *p, int32_t n, const qp_settings *s, qp_workspace *w,
                        int32_t ne, double (*e)[QP_N_MAX], double (*ye)[QP_N_MAX])
{
    double dmax = 0.0;
    for (int32_t i = 0; i < n; ++i) {
        const double hii = fabs(p->H[i][i]); /* finite: checked before */
        dmax = hii > dmax ? hii : dmax;
    }
    if (!(dmax > 0.0)) return false;
    double wd[QP_N_MAX][QP_N_MAX]; /* Lu_ij D_j (i > j) */
    for (int32_t j = 0; j < n; ++j) {
        double dj = p->H[j][j];
        for (int32_t k = 0; k < j; ++k) dj -= w->Lu[j][k] * wd[j][k];
        if (!(dj > s->tol_pd * dmax)) return false;
        const double inv = 1.0 / dj;
        w->isd[j] = sqrt(inv);
        for (int32_t i = j + 1; i < n; ++i) {
            double v = p->H[i][j];
            for (int32_t k = 0; k < j; ++k) v -= w->Lu[i][k] * wd[j][k];
            wd[i][j] = v;
            w->Lu[i][j] = v * inv;
        }
        for (int32_t r = 0; r < ne; ++r) { /* Lu t = e_r, entry j */
            double t = e[r][j];
            for (int32_t k = 0; k < j; ++k) t -= w->Lu[j][k] * ye[r][k];
            ye[r][j] = t;
        }
    }
    for (int32_t r = 0; r < ne; ++r) /* L^-1 = D^-1/2 Lu^-1 */
        for (int32_t j = 0; j < n; ++j) ye[r][j] *= w->isd[j];
    return true;
}

/* J = (L^-1)', the start of the null-space form's factors (formed only when a solve hands
 * over to that form). */
QP_INLINE void make_j(qp_workspace *w, int32_t n)
{
    /* column c of L^-1 = D^-1/2 Lu^-1 by forward substitution, stored as row c of J */
    for (int32_t c = 0; c < n; ++c) {
        for (int32_t i = 0; i < n; ++i) w->J[c][i] = 0.0;
        w->J[c][c] = 1.0;
        for (int32_t i = c + 1; i < n; ++i) {
            double v = 0.0;
            for (int32_t k = c; k < i; ++k) v -= w->Lu[i][k] * w->J[c][k];
            w->J[c][i] = v;
        }
        for (int32_t i = c; i < n; ++i) w->J[c][i] *= w->isd[i];
    }
}

/* 1/|a_k| of row k, computed when step 1 first meets the row violated (most rows of a
 * controller's QP never are, so their square roots are never taken); 0 = not yet known. */
QP_INLINE double row_inv_norm(const qp_problem *p, int32_t n, qp_workspace *w, int32_t k)
{
    if (w->inv_norm[k] == 0.0) {
        double nn = 0.0;
        for (int32_t j = 0; j < n; ++j) nn += p->A[k][j] * p->A[k][j];
        w->inv_norm[k] = nn > 0.0 ? 1.0 / sqrt(nn) : 1.0;
    }
    return w->inv_norm[k];
}

QP_INLINE void finish(const qp_problem *p, int32_t n, qp_workspace *w, qp_result *res,
                      const double *x, qp_status st, int32_t iter)
{
    res->status = st;
    res->warm_kept = false;
    res->fallback = false;
    for (int32_t i = n; i < QP_N_MAX; ++i) res->x[i] = 0.0;
    res->iterations = iter;
    for (int32_t i = 0; i < n; ++i) res->x[i] = x[i];
    /* 1/2 x'Hx + f'x from the lower triangle: sum_i x_i (f_i + H_ii x_i / 2 + sum_j<i H_ij x_j) */
    double obj = 0.0;
    for (int32_t i = 0; i < n; ++i) {
        double hx = 0.5 * p->H[i][i] * x[i];
        for (int32_t j = 0; j < i; ++j) hx += p->H[i][j] * x[j];
        obj += x[i] * (hx + p->f[i]);
    }
    res->obj = obj;
    for (int32_t k = 0; k < p->m + 2 * n; ++k) res->lambda[k] = 0.0; /* the problem's slots */
    res->n_active = w->n_active;
    for (int32_t i = 0; i < w->n_active; ++i) {
        res->active[i] = w->active[i];
        res->lambda[w->active[i]] = fmax(w->u[i], 0.0);
    }
    /* Remember the active set for the next warm start (only a converged one is a good guess,
     * but a partial one is still better than none). It has no repeats: copy it as it is. */
    w->warm_n = p->n;
    w->warm_m = p->m;
    w->n_warm = w->n_active;
    for (int32_t i = 0; i < w->n_active; ++i) w->warm[i] = w->active[i];
}

/* Builds the S-pair of the remembered active set: adds its independent rows, then drops
 * rows with negative multipliers until the equality-constrained optimum is dual feasible.
 * Leaves x = x_unc + J1 R^-T (e_A - N'x_unc) (the null-space form's own warm start). */
QP_INLINE void warm_start(const qp_problem *p, int32_t n, const qp_settings *s, qp_workspace *w,
                          double *x)
{
    for (int32_t i = 0; i < w->n_warm && w->n_active < n; ++i) {
        int32_t k = w->warm[i];
        if (!slot_valid(p, n, k) || w->is_active[k]) continue;
        double d2sq;
        slot_jtc(p, n, w, k);
        if (dependent(w, n, s->tol_dep, &d2sq)) continue;
        add_to_factors(w, n);
        w->active[w->n_active] = k;
        w->is_active[k] = true;
        w->n_active += 1;
    }
    double v[QP_N_MAX];
    for (int32_t pass = 0; pass <= n; ++pass) {
        int32_t iq = w->n_active;
        /* R' v = e_A - N' x_unc, then R u = v */
        for (int32_t i = 0; i < iq; ++i) {
            double t = slot_rhs(p, n, w->active[i]) - slot_dot(p, n, w->active[i], w->x_unc);
            for (int32_t k = 0; k < i; ++k) t -= w->R[k][i] * v[k];
            v[i] = t / w->R[i][i];
        }
        for (int32_t i = iq - 1; i >= 0; --i) {
            double t = v[i];
            for (int32_t k = i + 1; k < iq; ++k) t -= w->R[i][k] * w->u[k];
            w->u[i] = t / w->R[i][i];
        }
        const int32_t worst = most_negative(w->u, iq);
        if (worst < 0) break;
        w->u[iq] = 0.0;
        delete_from_factors(w, n, worst);
    }
    for (int32_t i = 0; i < n; ++i) {
        double t = w->x_unc[i];
        for (int32_t k = 0; k < w->n_active; ++k) t += w->J[i][k] * v[k];
        x[i] = t;
    }
}

/* ---- range-space form: Y = L^-1 C_W, Y Y' = G G' ----------------------------------------
 * The method's first form, as in daqp: with y_p = L^-1 c_p the candidate's normal in the
 * metric of H, its dual step is r = (Y Y')^-1 Y y_p and its primal step z = L^-T q with
 * q = y_p - Y' r, the part of y_p outside the span of the active rows; c_p' z = |q|^2. An add
 * appends one row to G, a drop restores G with Givens rotations: O(k n) per step for k active
 * rows, and no J = L^-T to form. Forming Y Y' squares the conditioning of the active normals,
 * so a candidate nearer than RS_TOL (sine of the angle) to the span of the active rows is
 * not taken here: the null-space form below, whose J is orthogonal in that metric, takes
 * the solve over from the current active set. */
#define RS_TOL 1e-5

/* y = L^-1 c_k for slot k (a bound's normal is +-e_j: y starts at entry j) */
QP_INLINE void solve_l_slot(const qp_problem *p, int32_t n, const qp_workspace *w, int32_t k,
                            double *y)
{
    const int32_t m = p->m;
    const int32_t j0 = k < m ? 0 : (k < m + n ? k - m : k - m - n);
    slot_normal(p, n, k, y);
    for (int32_t r = j0 + 1; r < n; ++r) { /* Lu t = c, then y = D^-1/2 t */
        double t = y[r];
        for (int32_t q = j0; q < r; ++q) t -= w->Lu[r][q] * y[q];
        y[r] = t;
    }
    for (int32_t r = j0; r < n; ++r) y[r] *= w->isd[r];
}

/* v := L^-T v = Lu^-T D^-1/2 v (column by column, so each pass is a contiguous row of Lu) */
QP_INLINE void solve_lt(int32_t n, const qp_workspace *w, double *v)
{
    for (int32_t r = 0; r < n; ++r) v[r] *= w->isd[r];
    for (int32_t r = n - 1; r > 0; --r) {
        const double vr = v[r];
        for (int32_t q = 0; q < r; ++q) v[q] -= w->Lu[r][q] * vr;
    }
}

/* g = G^-1 a over the k active rows (forward substitution) */
QP_INLINE void g_forward(const qp_workspace *w, int32_t k, const double *a, double *g)
{
    for (int32_t i = 0; i < k; ++i) {
        double t = a[i];
        for (int32_t j = 0; j < i; ++j) t -= w->G[i][j] * g[j];
        g[i] = t * w->inv_gii[i];
    }
}

/* v = G^-T g over the k active rows (back substitution) */
QP_INLINE void g_backward(const qp_workspace *w, int32_t k, const double *g, double *v)
{
    for (int32_t i = k - 1; i >= 0; --i) {
        double t = g[i];
        for (int32_t j = i + 1; j < k; ++j) t -= w->G[j][i] * v[j];
        v[i] = t * w->inv_gii[i];
    }
}

/* For the candidate y (n): g = G^-1 Y y, r = G^-T g (into w->r), q = y - Y' r. Returns |q|^2. */
QP_INLINE double rs_directions(qp_workspace *w, int32_t n, const double *y, double *g, double *q)
{
    const int32_t k = w->n_active;
    double a[QP_N_MAX];
    for (int32_t i = 0; i < k; ++i) {
        double t = 0.0;
        for (int32_t j = 0; j < n; ++j) t += w->Y[i][j] * y[j];
        a[i] = t;
    }
    g_forward(w, k, a, g);
    g_backward(w, k, g, w->r);
    for (int32_t j = 0; j < n; ++j) q[j] = y[j];
    for (int32_t i = 0; i < k; ++i) {
        const double ri = w->r[i];
        for (int32_t j = 0; j < n; ++j) q[j] -= ri * w->Y[i][j];
    }
    double qq = 0.0;
    for (int32_t j = 0; j < n; ++j) qq += q[j] * q[j];
    return qq;
}

/* Appends slot to the active rows: y its L^-1 c, g and qq = |q|^2 from rs_directions. */
QP_INLINE void rs_append(qp_workspace *w, int32_t n, int32_t slot, const double *y, const double *g,
                         double qq)
{
    const int32_t k = w->n_active;
    assert(k < n);
    for (int32_t j = 0; j < n; ++j) w->Y[k][j] = y[j];
    for (int32_t j = 0; j < k; ++j) w->G[k][j] = g[j];
    const double gkk = sqrt(qq);
    w->G[k][k] = gkk;
    w->inv_gii[k] = 1.0 / gkk;
    w->active[k] = slot;
    w->is_active[slot] = true;
    w->n_active = k + 1;
}

/* Removes active row l; u[l+1 .. n_active] (the candidate's multiplier sits at u[n_active])
 * moves down with it. Row l out of G leaves rows l.. with one entry right of the diagonal:
 * a rotation of columns (j, j+1) per row takes it out, and G G' stays Y Y'. */
QP_INLINE void rs_delete(qp_workspace *w, int32_t n, int32_t l)
{
    int32_t k = w->n_active;
    assert(l >= 0 && l < k);
    w->is_active[w->active[l]] = false;
    for (int32_t i = l; i < k - 1; ++i) {
        w->active[i] = w->active[i + 1];
        w->e_w[i] = w->e_w[i + 1];
        for (int32_t j = 0; j < n; ++j) w->Y[i][j] = w->Y[i + 1][j];
        for (int32_t j = 0; j <= i + 1; ++j) w->G[i][j] = w->G[i + 1][j];
    }
    for (int32_t i = l; i < k; ++i) w->u[i] = w->u[i + 1];
    w->u[k] = 0.0;
    k -= 1;
    w->n_active = k;
    for (int32_t j = l; j < k; ++j) {
        double c, s;
        const double h = givens(w->G[j][j], w->G[j][j + 1], &c, &s);
        w->G[j][j] = h;
        w->G[j][j + 1] = 0.0;
        for (int32_t i = j + 1; i < k; ++i) {
            const double a = w->G[i][j], b = w->G[i][j + 1];
            w->G[i][j] = c * a + s * b;
            w->G[i][j + 1] = -s * a + c * b;
        }
        w->inv_gii[j] = 1.0 / h;
    }
}

/* Warm slot (its y = L^-1 c from the factor sweep) into the range-space factors, as daqp's
 * setup activates its warm working set; left out when it lies within RS_TOL of the span of
 * the rows before it (a repeat, or dependent: the set is only a guess). */
QP_INLINE void rs_take_warm(const qp_problem *p, int32_t n, qp_workspace *w, int32_t slot,
                            const double *y)
{
    double yy = 0.0;
    for (int32_t j = 0; j < n; ++j) yy += y[j] * y[j];
    double g[QP_N_MAX], q[QP_N_MAX];
    const double qq = rs_directions(w, n, y, g, q);
    if (!(qq > RS_TOL * RS_TOL * yy)) return;
    /* e - c'x_unc with c'x_unc = c'H^-1(-f) = y'yf: no wait for x_unc's backward solve */
    double cx = 0.0;
    for (int32_t j = 0; j < n; ++j) cx += y[j] * w->yf[j];
    w->e_w[w->n_active] = slot_rhs(p, n, slot) - cx;
    rs_append(w, n, slot, y, g, qq);
}

QP_INLINE qp_status setup_n(const qp_problem *p, int32_t n, const qp_settings *s, qp_workspace *w)
{
    if (!problem_valid(p, n)) return QP_INVALID;
    int32_t m = p->m;
    int bad_bounds = 0;
    for (int32_t j = 0; j < n; ++j) bad_bounds |= p->lb[j] > p->ub[j];
    if (bad_bounds) {
        w->n_warm = 0;
        return QP_INFEASIBLE;
    }
    /* the factor sweep's extra rows: -f, then the normals of the warm set's valid slots */
    double e[QP_N_MAX + 1][QP_N_MAX], ye[QP_N_MAX + 1][QP_N_MAX];
    int32_t slots[QP_N_MAX], n_slots = 0;
    for (int32_t j = 0; j < n; ++j) e[0][j] = -p->f[j];
    if (s->warm_start && w->n_warm > 0 && w->warm_n == n && w->warm_m == m) {
        for (int32_t i = 0; i < w->n_warm && i < n; ++i) {
            const int32_t slot = w->warm[i];
            if (!slot_valid(p, n, slot)) continue;
            slot_normal(p, n, slot, e[1 + n_slots]);
            slots[n_slots++] = slot;
        }
    }
    if (!factor_h(p, n, s, w, 1 + n_slots, e, ye)) return QP_NOT_CONVEX;
    for (int32_t k = 0; k < m; ++k) w->inv_norm[k] = 0.0; /* row norms: on demand */
    for (int32_t j = 0; j < n; ++j) {
        w->valid[m + j] = isfinite(p->ub[j]) != 0;
        w->valid[m + n + j] = isfinite(p->lb[j]) != 0;
    }
    /* yf = L^-1 (-f); the unconstrained optimum is x_unc = L^-T yf, formed where needed */
    for (int32_t j = 0; j < n; ++j) w->yf[j] = ye[0][j];
    w->n_active = 0;
    memset(w->is_active, 0, (size_t)(m + 2 * n) * sizeof(w->is_active[0]));
    for (int32_t i = 0; i < n_slots; ++i) rs_take_warm(p, n, w, slots[i], ye[1 + i]);
    w->ready_for = p;
    return QP_OPTIMAL;
}

/* Step 1 of the method: the inactive slot violated most at x (violation scaled by the
 * normal's length; only a row with b - a'x < 0 can be violated, so only those need their
 * norm), or -1 when x is feasible to tol_feas. */
QP_INLINE int32_t most_violated(const qp_problem *p, int32_t n, const qp_settings *s,
                                qp_workspace *w, const double *x)
{
    const int32_t m = p->m;
    int32_t ip = -1;
    double worst = -s->tol_feas;
    for (int32_t k = 0; k < m; ++k) { /* rows: slack b - a'x */
        if (w->is_active[k]) continue;
        double ax = 0.0;
        for (int32_t j = 0; j < n; ++j) ax += p->A[k][j] * x[j];
        double sk = p->b[k] - ax;
        if (sk < 0.0) {
            sk *= row_inv_norm(p, n, w, k);
            if (sk < worst) {
                worst = sk;
                ip = k;
            }
        }
    }
    for (int32_t j = 0; j < n; ++j) { /* bounds: ub - x, x - lb */
        int32_t ku = m + j, kl = m + n + j;
        double su = p->ub[j] - x[j], sl = x[j] - p->lb[j];
        if (w->valid[ku] && !w->is_active[ku] && su < worst) {
            worst = su;
            ip = ku;
        }
        if (w->valid[kl] && !w->is_active[kl] && sl < worst) {
            worst = sl;
            ip = kl;
        }
    }
    return ip;
}

/* True when x satisfies every active row to RS_RES_TOL relative to the row's terms
 * (|e| + sum |c_j x_j|), or to tol_feas per unit of the normal (the 1-norm, which bounds the
 * 2-norm step 1 scales by, without a square root) where those terms are tiny (a bound at 0,
 * say). Step 1 checks only inactive rows; the range-space form moves x by increments from
 * the Gram factor G, and near-dependent active rows make those inaccurate, so before it
 * answers it checks what it assumed (the null-space form then recomputes x from the active
 * set with its orthogonal factors). */
#define RS_RES_TOL 1e-10
QP_INLINE bool rs_active_hold(const qp_problem *p, int32_t n, const qp_settings *s,
                              const qp_workspace *w, const double *x)
{
    const int32_t m = p->m;
    int bad = 0;
    for (int32_t i = 0; i < w->n_active; ++i) {
        const int32_t k = w->active[i];
        double res, mag, norm1 = 1.0;
        if (k < m) {
            double ax = 0.0, axa = 0.0, a1 = 0.0;
            for (int32_t j = 0; j < n; ++j) {
                const double t = p->A[k][j] * x[j];
                ax += t;
                axa += fabs(t);
                a1 += fabs(p->A[k][j]);
            }
            res = ax - p->b[k];
            mag = axa + fabs(p->b[k]);
            norm1 = a1;
        } else {
            const int32_t j = k < m + n ? k - m : k - m - n;
            const double bound = k < m + n ? p->ub[j] : p->lb[j];
            res = x[j] - bound;
            mag = fabs(x[j]) + fabs(bound);
        }
        bad |= fabs(res) > RS_RES_TOL * mag + s->tol_feas * norm1;
    }
    return !bad;
}

/* The range-space form, from the active set qp_setup() factored (the warm set, or none):
 * first its S-pair (the set's multipliers; the most negative row dropped until none is),
 * then Goldfarb-Idnani steps. Returns true when the solve has ended (res filled), false
 * when a candidate lies too near the span of the active rows for this form (RS_TOL), with
 * *iter_io the steps taken so far: the null-space form then goes on from the active set. */
QP_INLINE bool rs_method(const qp_problem *p, int32_t n, const qp_settings *s, qp_workspace *w,
                         qp_result *res, double *x, int32_t *iter_io)
{
    for (int32_t pass = 0; pass <= n && w->n_active > 0; ++pass) {
        const int32_t k = w->n_active;
        double v[QP_N_MAX]; /* G G' u = e_W - C_W' x_unc */
        g_forward(w, k, w->e_w, v);
        g_backward(w, k, v, w->u);
        const int32_t worst = most_negative(w->u, k);
        if (worst < 0) break;
        w->u[k] = 0.0;
        rs_delete(w, n, worst);
    }
    /* x = x_unc + L^-T Y' u = L^-T (yf + Y' u): one backward solve */
    for (int32_t j = 0; j < n; ++j) x[j] = w->yf[j];
    for (int32_t i = 0; i < w->n_active; ++i) {
        const double ui = w->u[i];
        for (int32_t j = 0; j < n; ++j) x[j] += ui * w->Y[i][j];
    }
    solve_lt(n, w, x);

    int32_t iter = 0;
    for (;;) {
        /* Step 1: the most violated inactive row. */
        const int32_t ip = most_violated(p, n, s, w, x);
        if (ip < 0) {
            if (!rs_active_hold(p, n, s, w, x)) { /* drifted off its active rows: redo them */
                *iter_io = iter;
                return false;
            }
            /* the remembered set as it stood: all of it factored (nothing left out in
             * qp_setup, nothing dropped since) and no step taken */
            const bool kept = iter == 0 && w->n_active > 0 && w->n_active == w->n_warm;
            finish(p, n, w, res, x, QP_OPTIMAL, iter); /* (overwrites n_warm) */
            res->warm_kept = kept;
            return true;
        }
        double y[QP_N_MAX];
        solve_l_slot(p, n, w, ip, y);
        double yy = 0.0;
        for (int32_t j = 0; j < n; ++j) yy += y[j] * y[j];
        w->u[w->n_active] = 0.0;
        /* Step 2: move until ip is satisfied, dropping rows whose multiplier hits zero. */
        for (;;) {
            if (iter >= s->max_iter) {
                finish(p, n, w, res, x, QP_MAX_ITER, iter);
                return true;
            }
            const int32_t k = w->n_active;
            double g[QP_N_MAX], q[QP_N_MAX];
            const double qq = rs_directions(w, n, y, g, q);
            /* k = n rows span everything: whatever |q| rounding leaves, y is dependent */
            if (k >= n || !(qq > RS_TOL * RS_TOL * yy)) {
                *iter_io = iter;
                return false;
            }
            iter += 1;
            const double sp = slot_dot(p, n, ip, x) - slot_rhs(p, n, ip);
            int32_t l;
            const double t1 = dual_ratio(w, k, &l);
            const double t2 = fmax(0.0, -sp / qq);
            const double step = fmin(t1, t2);
            for (int32_t i = 0; i < k; ++i) w->u[i] -= step * w->r[i];
            w->u[k] += step;
            solve_lt(n, w, q); /* z = L^-T q */
            for (int32_t j = 0; j < n; ++j) x[j] += step * q[j];
            if (t2 <= t1) { /* full step: ip becomes active */
                rs_append(w, n, ip, y, g, qq);
                break;
            }
            rs_delete(w, n, l); /* partial step */
        }
    }
}

/* The null-space form (Goldfarb-Idnani's own factors, J orthogonal in the metric of H) from
 * the active set the range-space form leaves, after iter steps: its rows re-added to J, R as
 * a warm start, then the method to the end. It decides dependent candidates (a dual step
 * only) and infeasibility. */
QP_INLINE qp_status ns_method(const qp_problem *p, int32_t n, const qp_settings *s, qp_workspace *w,
                              qp_result *res, double *x, int32_t iter)
{
    int32_t m = p->m, nc = m + 2 * n;
    w->n_warm = w->n_active;
    for (int32_t i = 0; i < w->n_active; ++i) w->warm[i] = w->active[i];
    w->n_active = 0;
    memset(w->is_active, 0, (size_t)nc * sizeof(w->is_active[0]));
    for (int32_t j = 0; j < n; ++j) w->x_unc[j] = w->yf[j];
    solve_lt(n, w, w->x_unc);
    make_j(w, n);
    warm_start(p, n, s, w, x);
    for (;;) {
        /* Step 1: the most violated inactive row. */
        const int32_t ip = most_violated(p, n, s, w, x);
        if (ip < 0) {
            finish(p, n, w, res, x, QP_OPTIMAL, iter);
            return QP_OPTIMAL;
        }
        w->u[w->n_active] = 0.0;
        /* Step 2: move until ip is satisfied, dropping rows whose multiplier hits zero. */
        for (;;) {
            if (iter >= s->max_iter) {
                finish(p, n, w, res, x, QP_MAX_ITER, iter);
                return QP_MAX_ITER;
            }
            iter += 1;
            int32_t iq = w->n_active;
            double sp = slot_dot(p, n, ip, x) - slot_rhs(p, n, ip);
            double d2sq;
            slot_jtc(p, n, w, ip);
            bool dep = dependent(w, n, s->tol_dep, &d2sq);
            dual_step(w);
            int32_t l;
            const double t1 = dual_ratio(w, iq, &l);
            double t2 = dep ? INFINITY : fmax(0.0, -sp / d2sq);
            double step = fmin(t1, t2);
            if (step == INFINITY) {
                /* ip is a non-negative combination of active rows yet violated: no x exists */
                finish(p, n, w, res, x, QP_INFEASIBLE, iter);
                w->n_warm = 0;
                return QP_INFEASIBLE;
            }
            for (int32_t k = 0; k < iq; ++k) w->u[k] -= step * w->r[k];
            w->u[iq] += step;
            if (t2 == INFINITY) { /* dual step only */
                delete_from_factors(w, n, l);
                continue;
            }
            /* primal step z = J2 d2 */
            for (int32_t i = 0; i < n; ++i) {
                double z = 0.0;
                for (int32_t k = iq; k < n; ++k) z += w->J[i][k] * w->d[k];
                x[i] += step * z;
            }
            if (t2 <= t1) { /* full step: ip becomes active */
                add_to_factors(w, n);
                w->active[iq] = ip;
                w->is_active[ip] = true;
                w->n_active = iq + 1;
                break;
            }
            delete_from_factors(w, n, l); /* partial step */
        }
    }
}

QP_INLINE qp_status active_set_n(const qp_problem *p, int32_t n, const qp_settings *s,
                                 qp_workspace *w, qp_result *res)
{
    double x[QP_N_MAX];
    int32_t iter = 0;
    if (rs_method(p, n, s, w, res, x, &iter)) return res->status;
    const qp_status st = ns_method(p, n, s, w, res, x, iter);
    res->fallback = true;
    return st;
}

qp_status qp_setup(const qp_problem *p, const qp_settings *s, qp_workspace *w)
{
    assert(p != NULL && s != NULL && w != NULL);
    w->ready_for = NULL;
    if (p->n < 1 || p->n > QP_N_MAX || p->m < 0 || p->m > QP_M_MAX) return QP_INVALID;
    switch (p->n) {
    case 7: return setup_n(p, 7, s, w); /* the arm's joint velocities */
    case 8: return setup_n(p, 8, s, w); /* the same with the slack */
    default: return setup_n(p, p->n, s, w);
    }
}

qp_status qp_solve(const qp_problem *p, const qp_settings *s, qp_workspace *w, qp_result *res)
{
    assert(p != NULL && s != NULL && w != NULL && res != NULL);
    const qp_clock *clk = &s->clock;
    const uint64_t t0 = clk->now_ns ? clk->now_ns(clk->ctx) : 0u;
    qp_status st = qp_setup(p, s, w);
    if (st != QP_OPTIMAL) {
        memset(res, 0, sizeof(*res));
        res->status = st;
    } else {
        st = qp_solve_setup(p, s, w, res);
    }
    if (clk->now_ns) {
        const uint64_t t1 = clk->now_ns(clk->ctx);
        res->solve_ns = t1 > t0 ? t1 - t0 : 0u; /* a clock that went back counts 0, not 2^64 */
    }
    return st;
}

qp_status qp_solve_setup(const qp_problem *p, const qp_settings *s, qp_workspace *w, qp_result *res)
{
    assert(p != NULL && s != NULL && w != NULL && res != NULL);
    assert(w->ready_for == p); /* qp_setup(p) must come first, once per solve */
    w->ready_for = NULL;       /* the active-set phase rotates J: the factors are used up */
    res->solve_ns = 0u;        /* qp_solve() times the whole solve; this phase alone is not */
    switch (p->n) {
    case 7: return active_set_n(p, 7, s, w, res);
    case 8: return active_set_n(p, 8, s, w, res);
    default: return active_set_n(p, p->n, s, w, res);
    }
}
