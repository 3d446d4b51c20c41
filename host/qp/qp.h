/* qp: dense strictly convex QP solver (Goldfarb-Idnani dual active set).
 *
 *   minimise  1/2 x'Hx + f'x   subject to  A x <= b,  lb <= x <= ub
 *
 * H (n x n) symmetric positive definite, n <= QP_N_MAX, m <= QP_M_MAX general rows.
 * Bounds may be +-INFINITY (absent). The method keeps dual feasibility and adds the most
 * violated constraint at each step, so it finds the exact optimum in finitely many steps,
 * recognises infeasibility (a violated constraint that is a non-negative combination of
 * active ones cannot be satisfied), and warm starts from a previous active set.
 *
 * Style (OSQP-like): the problem, the settings, the workspace (all scratch memory, sized
 * up front, plus the last active set for warm starts) and the result are separate structs.
 * qp_solve() allocates nothing and its loops are bounded by n, m and settings.max_iter.
 * It reads no clock of its own: given one in settings.clock (the caller's, as OSQP reports
 * its solve_time), it reports its wall time in the result; without one it is not timed.
 *
 * Constraint numbering, used for active sets and multipliers (C = m + 2n slots):
 *   0 .. m-1        row i of A x <= b
 *   m .. m+n-1      upper bound x_j <= ub_j        (slot m + j)
 *   m+n .. m+2n-1   lower bound x_j >= lb_j        (slot m + n + j)
 */
#ifndef HOST_QP_QP_H
#define HOST_QP_QP_H

#include <stdbool.h>
#include <stdint.h>

#define QP_N_MAX 16
#define QP_M_MAX 64
#define QP_C_MAX (QP_M_MAX + 2 * QP_N_MAX)

typedef enum {
    QP_OPTIMAL = 0, /* KKT point found within tolerances */
    QP_INFEASIBLE,  /* constraints admit no x (including lb > ub) */
    QP_MAX_ITER,    /* settings.max_iter steps taken; x is the last dual-feasible iterate */
    QP_NOT_CONVEX,  /* H is not (numerically) positive definite */
    QP_INVALID      /* sizes out of range or non-finite data */
} qp_status;

typedef struct {
    int32_t n;                    /* variables, 1..QP_N_MAX */
    int32_t m;                    /* general rows, 0..QP_M_MAX */
    double H[QP_N_MAX][QP_N_MAX]; /* (n x n), symmetric; the lower triangle is read */
    double f[QP_N_MAX];           /* (n) */
    double A[QP_M_MAX][QP_N_MAX]; /* (m x n) */
    double b[QP_M_MAX];           /* (m) */
    double lb[QP_N_MAX];          /* (n), -INFINITY = no lower bound */
    double ub[QP_N_MAX];          /* (n), +INFINITY = no upper bound */
} qp_problem;

/* A clock the caller lends the solver to time qp_solve(): now_ns(ctx) in nanoseconds of any
 * monotonic clock (e.g. CLOCK_MONOTONIC; a fake one in tests). now_ns NULL: not timed. */
typedef struct {
    uint64_t (*now_ns)(void *ctx);
    void *ctx;
} qp_clock;

typedef struct {
    int32_t max_iter; /* bound on add/drop steps per solve */
    double tol_feas;  /* a row counts as violated when (a'x - b)/|a| > tol_feas */
    double tol_dep;   /* n_p counts as dependent on the active normals when the part of
                             H^(-1/2) n_p outside their span is below tol_dep of its norm */
    double tol_pd;    /* Cholesky pivot below tol_pd * max diag(H) => not positive definite */
    bool warm_start;  /* start from the workspace's last active set */
    qp_clock clock;   /* times qp_solve() into qp_result.solve_ns (default: none) */
} qp_settings;

typedef struct {
    /* H = Lu D Lu' = L L' (both forms of the method; L = Lu D^1/2 is never formed) */
    double Lu[QP_N_MAX][QP_N_MAX]; /* unit lower triangular (the diagonal is not stored) */
    double isd[QP_N_MAX];          /* D^-1/2 */
    double yf[QP_N_MAX];           /* L^-1 (-f): x_unc = -H^-1 f = L^-T yf */
    double x_unc[QP_N_MAX];        /* formed by the null-space form only */
    /* range-space form (the first form, qp.c): Y = L^-1 C_W, row i for active[i], and G,
     * the lower Cholesky factor of Y Y' (k x k) */
    double Y[QP_N_MAX][QP_N_MAX];
    double G[QP_N_MAX][QP_N_MAX];
    double inv_gii[QP_N_MAX]; /* 1 / G_ii */
    double e_w[QP_N_MAX];     /* e_i - c_i' x_unc of the active rows */
    /* null-space form (the fallback): J = L^-T Q, J' N_active = [R; 0] */
    double J[QP_N_MAX][QP_N_MAX];
    double R[QP_N_MAX][QP_N_MAX];
    double d[QP_N_MAX];
    double r[QP_N_MAX];
    /* the active set, shared by both forms */
    double u[QP_N_MAX + 1];       /* multipliers of the active rows (+1 for the candidate) */
    int32_t active[QP_N_MAX + 1]; /* slots of the active rows, in factor order */
    int32_t n_active;
    bool is_active[QP_C_MAX];
    bool valid[QP_C_MAX];      /* slot exists (rows always; bounds when finite) */
    double inv_norm[QP_M_MAX]; /* 1/|a_k| per row, scales violations; 0 = not yet computed */
    /* warm-start memory: the active set of the last solve, valid for (warm_n, warm_m) */
    int32_t warm[QP_N_MAX];
    int32_t n_warm;
    int32_t warm_n, warm_m;
    const void *ready_for; /* the problem qp_setup() factored, NULL if none */
} qp_workspace;

typedef struct {
    qp_status status;
    int32_t iterations;       /* add/drop steps taken */
    double x[QP_N_MAX];       /* (n) primal solution */
    double obj;               /* 1/2 x'Hx + f'x */
    double lambda[QP_C_MAX];  /* (m + 2n) multipliers >= 0 per slot, 0 if inactive */
    int32_t active[QP_N_MAX]; /* active slots at exit */
    int32_t n_active;
    bool warm_kept;    /* the warm-start set was optimal as it stood: no
                                           add/drop step was taken */
    bool fallback;     /* the solve ended in the null-space form: a candidate
                                           lay within RS_TOL of the active rows' span, or an
                                           active row did not hold at the end (qp.c) */
    uint64_t solve_ns; /* wall time of qp_solve() on settings.clock, from its
                                           entry to its return: checks, factoring H and the warm
                                           set, the active-set steps and the result; 0 without a
                                           clock, and from qp_solve_setup() alone */
} qp_result;

void qp_settings_default(qp_settings *s);
/* Empties the workspace (forgets any warm-start active set). */
void qp_workspace_init(qp_workspace *w);
/* Sets the active set the next warm-started solve of an (n, m) problem starts from. Slots
 * out of range or repeated are ignored. */
void qp_workspace_set_warm(qp_workspace *w, int32_t n, int32_t m, const int32_t *slots,
                           int32_t n_slots);
/* Solves p. The result's active set is remembered in w for the next warm start.
 * Same as qp_setup() followed, if that returned QP_OPTIMAL, by qp_solve_setup(). */
qp_status qp_solve(const qp_problem *p, const qp_settings *s, qp_workspace *w, qp_result *res);
/* The two phases of qp_solve(), separately (to time them, or to do the factoring early):
 * qp_setup() checks p, factors H = L L' (with L^-1 f in the same sweep) and, for a
 * warm start, factors the remembered active set (Y, G); it returns QP_OPTIMAL when p is
 * ready to solve, else the final status (invalid, not convex, or infeasible bounds).
 * qp_solve_setup() runs the active-set phase on the factors of the same p, once: it uses
 * them up. The split is daqp's: its setup_time too covers factoring H and the warm working
 * set (and transforming every row, which ours leaves to the phase), its solve_time the
 * iterations from there. */
qp_status qp_setup(const qp_problem *p, const qp_settings *s, qp_workspace *w);
qp_status qp_solve_setup(const qp_problem *p, const qp_settings *s, qp_workspace *w,
                         qp_result *res);
const char *qp_status_name(qp_status st);

#endif
