/* Closed-form manipulability Jacobian of Appendix I, (15)-(19), for both roots of the chain. */
#include "host/safecfg/sc.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#include "host/kin/kin_vec.h"

const char *sc_objective_name(uint8_t objective)
{
    return objective == SC_OBJ_EFFECTIVE_MASS ? "effective_mass" : "manipulability";
}

void sc_settings_default(sc_settings *s)
{
    s->enabled = 1;
    s->objective = SC_OBJ_MANIPULABILITY;
    s->mu_gain = 0.1;
    s->w2_gain = 0.05;
    s->w2_decay = 0.5;
    s->d_far_m = 0.30;
    s->d_near_m = 0.15;
    s->qdd_max_rad_s2 = 0.5;
    s->w1_min = 1e-2;
}

double sc_gate(const sc_settings *s, double dist_m)
{
    assert(s->d_far_m > s->d_near_m);
    if (!(dist_m < s->d_far_m)) return 0.0; /* also NaN and INFINITY */
    if (dist_m <= s->d_near_m) return 1.0;
    const double x = (s->d_far_m - dist_m) / (s->d_far_m - s->d_near_m);
    return x * x * (3.0 - 2.0 * x);
}

void sc_gate_step(const sc_settings *s, double dist_m, const double f_lin[KIN_NJ], double dt_s,
                  double f_applied[KIN_NJ])
{
    assert(s->w1_min > 0.0 && s->qdd_max_rad_s2 >= 0.0);
    const double g = sc_gate(s, dist_m), step = s->qdd_max_rad_s2 * s->w1_min * dt_s;
    for (uint32_t j = 0; j < KIN_NJ; j++) {
        const double d = g * f_lin[j] - f_applied[j];
        f_applied[j] += d > step ? step : (d < -step ? -step : d);
    }
}

/* Joint A(k+1) axis z_k and point p_k (index k = 0..6). */
#define SC_Z(d, k) ((d)->axis_w[(k)])
#define SC_P(d, k) ((d)->pos_m[(k) + 1u])

void sc_manipulability(const kin_data *d, uint32_t link, const double c_w[3], const double s_hat[3],
                       double m_c[KIN_NJ], double j_mc[KIN_NJ][KIN_NJ])
{
    assert(d != NULL && link >= 1u && link <= KIN_NJ);
    assert(fabs(kv_dot(s_hat, s_hat) - 1.0) < 1e-9);
    memset(j_mc, 0, sizeof(double) * KIN_NJ * KIN_NJ);

    for (uint32_t k = 0; k < KIN_NJ; ++k) {
        const double *zk = SC_Z(d, k), *pk = SC_P(d, k);
        /* (16): j_k = z_k x (c - p_k); (13): m_k = 1/2 (s^T j_k)^2 */
        double rck[3], jk[3];
        kv_sub(c_w, pk, rck);
        kv_cross(zk, rck, jk);
        const double a = kv_dot(s_hat, jk);
        m_c[k] = 0.5 * a * a;

        /* joints 1..i (k < link) with the base as root; joints i+1..n with the flange as root */
        const int fwd = k < link;
        const double sgn = fwd ? 1.0 : -1.0;
        for (uint32_t l = 0; l < KIN_NJ; ++l) {
            /* which of z_k, p_k and c does joint l move?  (19) and the reversed chain */
            const int moves_axis = fwd ? (l < k) : (l > k);
            const int moves_c = fwd ? (l < link) : (l >= link);
            if (!moves_axis && !moves_c) {
                continue;
            }
            const double *zl = SC_Z(d, l), *pl = SC_P(d, l);
            double dz[3] = {0, 0, 0}, dp[3] = {0, 0, 0}, dc[3] = {0, 0, 0}, t[3];
            if (moves_axis) {
                double rkl[3];
                kv_cross(zl, zk, dz); /* dz_k/dq_l = z_l x z_k */
                kv_sub(pk, pl, rkl);
                kv_cross(zl, rkl, dp); /* dp_k/dq_l = z_l x (p_k - p_l) */
            }
            if (moves_c) {
                double rcl[3];
                kv_sub(c_w, pl, rcl);
                kv_cross(zl, rcl, dc); /* dc/dq_l = z_l x (c - p_l) */
            }
            /* (18): dj_k/dq_l = dz x (c - p_k) + z_k x (dc - dp); the flange-rooted chain turns
             * the moving part by -q_l, hence sgn */
            double djk[3], diff[3];
            kv_cross(dz, rck, djk);
            kv_sub(dc, dp, diff);
            kv_cross(zk, diff, t);
            kv_add(djk, t, djk);
            /* (15): dm_k/dq_l = (j_k^T s)(s^T dj_k/dq_l) */
            j_mc[k][l] = sgn * a * kv_dot(s_hat, djk);
        }
    }
}

void sc_weights(const sc_settings *s, uint32_t link, double w2[KIN_NJ])
{
    assert(link <= KIN_NJ);
    for (uint32_t k = 0; k < KIN_NJ; ++k) {
        w2[k] = 0.0;
        if (link == 0u) {
            continue;
        }
        /* joints link and link+1 (1-based) bound the contact link; index k is joint k+1 */
        const uint32_t jn = k + 1u;
        const uint32_t hops = jn <= link ? link - jn : jn - link - 1u;
        w2[k] = s->w2_gain * pow(s->w2_decay, (double)hops);
    }
}

void sc_compute(const sc_settings *s, const kin_data *d, uint32_t link, const double c_w[3],
                const double s_hat[3], sc_result *res)
{
    assert(s != NULL && d != NULL && res != NULL && link <= KIN_NJ);
    memset(res, 0, sizeof *res);
    res->link = link;
    res->m_u_kg = NAN;
    if (!s->enabled || link == 0u) {
        return;
    }
    sc_manipulability(d, link, c_w, s_hat, res->m_c, res->j_mc);
    sc_weights(s, link, res->w2);
    for (uint32_t l = 0; l < KIN_NJ; ++l) {
        double acc = 0.0;
        for (uint32_t k = 0; k < KIN_NJ; ++k) {
            acc += res->j_mc[k][l] * res->w2[k];
        }
        res->f_lin[l] = -acc;
    }
}

void sc_from_perception(const sc_settings *s, const kin_data *d, const perc_result *pr,
                        sc_result *res)
{
    assert(pr != NULL);
    const uint32_t link = pr->nearest_link;
    if (link == 0u) {
        const double zero[3] = {0.0, 0.0, 1.0};
        sc_compute(s, d, 0u, zero, zero, res);
        return;
    }
    const perc_link_closest *lc = &pr->link[link - 1u];
    sc_compute(s, d, link, lc->c_w, lc->s_hat, res);
}

void sc_mass_from_perception(const sc_settings *s, const kin_model *km, const kin_data *d,
                             const kin_mass_factor *f, const perc_result *pr, sc_result *res)
{
    assert(s != NULL && km != NULL && d != NULL && f != NULL && pr != NULL && res != NULL);
    memset(res->f_lin, 0, sizeof res->f_lin);
    memset(res->dm_u_kg_rad, 0, sizeof res->dm_u_kg_rad);
    res->m_u_kg = NAN;
    const uint32_t link = pr->nearest_link;
    if (!s->enabled || link == 0u) return;
    const perc_link_closest *lc = &pr->link[link - 1u];
    res->m_u_kg = kin_effective_mass_grad(km, d, f, link, lc->c_w, lc->s_hat, res->dm_u_kg_rad);
    if (!isfinite(res->m_u_kg)) return; /* nothing pushes toward it: nothing to lower */
    for (uint32_t j = 0; j < KIN_NJ; j++)
        res->f_lin[j] = s->mu_gain * res->dm_u_kg_rad[j] / res->m_u_kg;
}
