/* Reactive-motion QP builder and its conflict handling; see reactive.h for the maths. */
#include "host/reactive/reactive.h"

#include <assert.h>
#include <math.h>
#include <string.h>

/* Row/bound keys: they name a constraint independently of its slot number in this cycle's
 * QP, so the active set of the last cycle can warm-start this one even when obstacle rows
 * came or went. */
enum {
    KEY_JA = RX_OBS_MAX, /* obstacle rows use key = obstacle index */
    KEY_UB = 100,        /* + variable index */
    KEY_LB = 200
};

void rx_settings_default(rx_settings *s)
{
    for (int32_t j = 0; j < RX_N; ++j) s->w1[j] = 1e-2;
    s->xi_m_s = 0.25;
    s->d_influence_m = 0.30; /* where the stiffness map of Fig. 4 starts to soften */
    s->d_safe_m = 0.05;
    s->collision_avoidance = true;
    s->slack_weight = 1e4;
    qp_settings_default(&s->qp);
    /* A bound on the cycle's worst case: the controller's QPs take 0-5 steps (mean 0.15 warm,
     * see docs/qp.md), each under 0.3 us; 50 steps cap one solve near 15 us, and a QP that
     * needs more goes to the slack QP and then to a stop rather than overrun the cycle. */
    s->qp.max_iter = 50;
}

void rx_model_iiwa7(rx_model *m)
{
    static const double q_deg[RX_N] = {170, 120, 170, 120, 170, 120, 175};
    static const double qd_degps[RX_N] = {98, 98, 100, 130, 140, 180, 180};
    const double k = 3.14159265358979323846 / 180.0;
    for (int32_t j = 0; j < RX_N; ++j) {
        m->q_ub_rad[j] = q_deg[j] * k;
        m->q_lb_rad[j] = -q_deg[j] * k;
        m->qd_ub_rad_s[j] = qd_degps[j] * k;
        m->qd_lb_rad_s[j] = -qd_degps[j] * k;
    }
}

void rx_workspace_init(rx_workspace *w)
{
    memset(w, 0, sizeof(*w));
    qp_workspace_init(&w->w);
    qp_workspace_init(&w->w_slack);
}

double rx_approach_limit(const rx_settings *s, double d_m)
{
    return s->xi_m_s * (d_m - s->d_safe_m) / (s->d_influence_m - s->d_safe_m);
}

static bool finite_n(const double *v, int32_t n)
{
    for (int32_t i = 0; i < n; ++i)
        if (!isfinite(v[i])) return false;
    return true;
}

static bool input_finite(const rx_input *in)
{
    if (!finite_n(&in->J[0][0], 6 * RX_N) || !finite_n(in->xd, 6) || !finite_n(in->q_rad, RX_N))
        return false;
    for (int32_t i = 0; i < in->n_obs; ++i)
        if (!isfinite(in->dist_m[i]) || !finite_n(in->s_hat[i], 3) ||
            !finite_n(&in->Jc[i][0][0], 3 * RX_N))
            return false;
    if (in->has_ja && !finite_n(in->Ja, RX_N)) return false;
    if (in->has_f_extra && !finite_n(in->f_extra, RX_N)) return false;
    if (in->has_v_limit)
        for (int32_t i = 0; i < in->n_obs; ++i)
            if (!(in->v_limit_m_s[i] > 0.0)) return false; /* NaN or not positive */
    return true;
}

/* Translates remembered keys into this cycle's slots (n variables, m rows). */
static void warm_from_keys(qp_workspace *qw, int32_t n, int32_t m, const int32_t *row_key,
                           const int32_t *keys, int32_t n_keys)
{
    int32_t slots[QP_N_MAX + 1];
    int32_t k = 0;
    for (int32_t i = 0; i < n_keys && k < QP_N_MAX; ++i) {
        int32_t key = keys[i];
        if (key >= KEY_LB) {
            if (key - KEY_LB < n) slots[k++] = m + n + (key - KEY_LB);
        } else if (key >= KEY_UB) {
            if (key - KEY_UB < n) slots[k++] = m + (key - KEY_UB);
        } else {
            for (int32_t r = 0; r < m; ++r)
                if (row_key[r] == key) {
                    slots[k++] = r;
                    break;
                }
        }
    }
    qp_workspace_set_warm(qw, n, m, slots, k);
}

static int32_t keys_from_result(const qp_result *r, int32_t n, int32_t m, const int32_t *row_key,
                                int32_t *keys)
{
    for (int32_t i = 0; i < r->n_active; ++i) {
        int32_t sl = r->active[i];
        keys[i] = sl < m ? row_key[sl] : (sl < m + n ? KEY_UB + (sl - m) : KEY_LB + (sl - m - n));
    }
    return r->n_active;
}

static void stop(rx_result *res)
{
    for (int32_t j = 0; j < RX_N; ++j) res->qd_rad_s[j] = 0.0;
    res->mode = RX_MODE_STOP;
}

rx_mode rx_process(const rx_model *m, const rx_settings *s, const rx_input *in, rx_workspace *w,
                   rx_result *res, uint32_t dt_us)
{
    assert(in->n_obs >= 0 && in->n_obs <= RX_OBS_MAX);
    assert(s->d_influence_m > s->d_safe_m && s->xi_m_s > 0.0 && s->slack_weight > 0.0);
    memset(res, 0, sizeof(*res));
    for (int32_t i = 0; i < RX_OBS_MAX; ++i) res->xd_a_m_s[i] = NAN;
    res->qp_status = QP_INVALID;
    res->slack_status = QP_INVALID;
    if (!input_finite(in)) {
        w->n_bad_input += 1;
        w->n_stops += 1;
        stop(res);
        return RX_MODE_STOP;
    }

    /* (2): H = J'J + diag(w1), f = -J'xd (+ f_extra) */
    qp_problem *p = &w->qp;
    p->n = RX_N;
    for (int32_t i = 0; i < RX_N; ++i) {
        for (int32_t j = 0; j <= i; ++j) {
            double h = 0.0;
            for (int32_t k = 0; k < 6; ++k) h += in->J[k][i] * in->J[k][j];
            p->H[i][j] = h;
            p->H[j][i] = h;
        }
        p->H[i][i] += s->w1[i];
        double g = 0.0;
        for (int32_t k = 0; k < 6; ++k) g -= in->J[k][i] * in->xd[k];
        p->f[i] = g + (in->has_f_extra ? in->f_extra[i] : 0.0);
    }
    /* (4) with the one-cycle clip */
    double dt_s = (double)dt_us * 1e-6;
    for (int32_t j = 0; j < RX_N; ++j) {
        double q = in->q_rad[j];
        double bu = (q >= m->q_ub_rad[j]) ? 0.0 : m->qd_ub_rad_s[j];
        double bl = (q <= m->q_lb_rad[j]) ? 0.0 : m->qd_lb_rad_s[j];
        if (dt_s > 0.0) {
            bu = fmax(0.0, fmin(bu, (m->q_ub_rad[j] - q) / dt_s));
            bl = fmin(0.0, fmax(bl, (m->q_lb_rad[j] - q) / dt_s));
        }
        p->ub[j] = bu;
        p->lb[j] = bl;
    }
    /* (3) */
    int32_t rows = 0;
    for (int32_t i = 0; i < in->n_obs; ++i) {
        const bool damper = s->collision_avoidance && in->dist_m[i] < s->d_influence_m;
        const bool limit = in->has_v_limit && isfinite(in->v_limit_m_s[i]);
        if (!damper && !limit) continue;
        for (int32_t j = 0; j < RX_N; ++j) {
            double a = 0.0;
            for (int32_t k = 0; k < 3; ++k) a += in->s_hat[i][k] * in->Jc[i][k][j];
            p->A[rows][j] = a;
        }
        double b = damper ? rx_approach_limit(s, in->dist_m[i]) : INFINITY;
        if (limit && in->v_limit_m_s[i] < b) b = in->v_limit_m_s[i];
        p->b[rows] = b;
        res->xd_a_m_s[i] = b;
        w->row_key[rows] = i;
        rows += 1;
    }
    if (s->collision_avoidance) {
        if (in->has_ja) {
            for (int32_t j = 0; j < RX_N; ++j) p->A[rows][j] = -in->Ja[j];
            p->b[rows] = 0.0;
            w->row_key[rows] = KEY_JA;
            rows += 1;
        }
    }
    p->m = rows;
    res->n_rows = rows;

    warm_from_keys(&w->w, RX_N, rows, w->row_key, w->warm_key, w->n_warm_key);
    qp_status st = qp_solve(p, &s->qp, &w->w, &w->res);
    res->qp_status = st;
    res->n_solved = 1;
    res->iterations = w->res.iterations;
    res->solve_ns = w->res.solve_ns;
    if (st == QP_OPTIMAL) {
        w->n_warm_key = keys_from_result(&w->res, RX_N, rows, w->row_key, w->warm_key);
        for (int32_t j = 0; j < RX_N; ++j) res->qd_rad_s[j] = w->res.x[j];
        for (int32_t r = 0; r < rows; ++r)
            if (w->row_key[r] < RX_OBS_MAX && w->res.lambda[r] > 0.0)
                res->obs_active[w->row_key[r]] = true;
        res->mode = RX_MODE_QP;
        return RX_MODE_QP;
    }
    /* H is J'J + diag(w1 > 0) and the data are finite: only infeasible/max_iter remain */
    assert(st == QP_INFEASIBLE || st == QP_MAX_ITER);

    /* The conflict QP: x = (qd, sigma). */
    qp_problem *ps = &w->qp_slack;
    const int32_t n = RX_N + 1;
    ps->n = n;
    ps->m = rows;
    for (int32_t i = 0; i < RX_N; ++i) {
        for (int32_t j = 0; j < RX_N; ++j) ps->H[i][j] = p->H[i][j];
        ps->H[i][RX_N] = 0.0;
        ps->H[RX_N][i] = 0.0;
        ps->f[i] = p->f[i];
        ps->lb[i] = p->lb[i];
        ps->ub[i] = p->ub[i];
    }
    ps->H[RX_N][RX_N] = s->slack_weight;
    ps->f[RX_N] = 0.0;
    ps->lb[RX_N] = 0.0;
    ps->ub[RX_N] = INFINITY;
    for (int32_t r = 0; r < rows; ++r) {
        for (int32_t j = 0; j < RX_N; ++j) ps->A[r][j] = p->A[r][j];
        ps->A[r][RX_N] = -1.0;
        ps->b[r] = p->b[r];
        w->row_key_slack[r] = w->row_key[r];
    }
    warm_from_keys(&w->w_slack, n, rows, w->row_key_slack, w->warm_key_slack, w->n_warm_key_slack);
    qp_status st2 = qp_solve(ps, &s->qp, &w->w_slack, &w->res);
    res->slack_status = st2;
    res->n_solved = 2;
    res->iterations += w->res.iterations;
    res->solve_ns += w->res.solve_ns;
    w->n_conflicts += 1;
    if (st2 == QP_OPTIMAL) {
        w->n_warm_key_slack = keys_from_result(&w->res, n, rows, w->row_key_slack,
                                               w->warm_key_slack);
        for (int32_t j = 0; j < RX_N; ++j) res->qd_rad_s[j] = w->res.x[j];
        res->slack_m_s = w->res.x[RX_N];
        for (int32_t r = 0; r < rows; ++r)
            if (w->row_key[r] < RX_OBS_MAX && w->res.lambda[r] > 0.0)
                res->obs_active[w->row_key[r]] = true;
        res->mode = RX_MODE_SLACK;
        return RX_MODE_SLACK;
    }
    w->n_stops += 1;
    stop(res);
    return RX_MODE_STOP;
}
