/* Time-to-contact stiffness schedule (see imp_ttc.h). */
#include "host/impedance/imp_ttc.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

void imp_ttc_settings_default(imp_ttc_settings *s)
{
    *s = (imp_ttc_settings){.tau_far_s = 0.4,
                            .tau_near_s = 0.15,
                            .v_min_m_s = 0.1,
                            .near_field_m = 0.05,
                            .min_valid = 50,
                            .hold_s = 0.3};
}

int imp_ttc_settings_check(const imp_ttc_settings *s, char *why, uint32_t why_len)
{
    const char *bad = NULL;
    if (!(s->tau_near_s > 0.0 && isfinite(s->tau_near_s)))
        bad = "ttc tau_near_s must be finite and > 0";
    else if (!(s->tau_far_s > s->tau_near_s && isfinite(s->tau_far_s)))
        bad = "ttc tau_far_s must be finite and > tau_near_s";
    else if (!(s->v_min_m_s > 0.0 && isfinite(s->v_min_m_s)))
        bad = "ttc v_min_m_s must be finite and > 0";
    else if (!(s->near_field_m >= 0.0 && isfinite(s->near_field_m)))
        bad = "ttc near_field_m must be finite and >= 0";
    else if (!(s->min_valid >= 2u && s->min_valid <= IMP_TTC_WIN))
        bad = "ttc min_valid must lie in [2, IMP_TTC_WIN]";
    else if (!(s->hold_s >= 0.0 && isfinite(s->hold_s)))
        bad = "ttc hold_s must be finite and >= 0";
    if (bad && why && why_len) snprintf(why, why_len, "%s", bad);
    return bad ? -1 : 0;
}

void imp_ttc_init(imp_ttc_ws *ws)
{
    memset(ws, 0, sizeof *ws);
    for (uint32_t l = 0; l < IMP_NJ; l++) ws->last_age_s[l] = INFINITY;
}

/* Least-squares slope (m per cycle) of link l's valid window samples; n valid returned. */
static uint32_t window_slope(const imp_ttc_ws *ws, uint32_t l, double *slope)
{
    double st = 0.0, sd = 0.0;
    uint32_t n = 0;
    for (uint32_t k = 0; k < ws->filled; k++) { /* k = age order is irrelevant: t = slot age */
        const uint32_t i = (ws->head + IMP_TTC_WIN - 1u - k) % IMP_TTC_WIN;
        if (!ws->ok[l][i]) continue;
        st += -(double)k;
        sd += ws->d_m[l][i];
        n++;
    }
    if (n < 2u) return n;
    const double tm = st / n, dm = sd / n;
    double sxy = 0.0, sxx = 0.0;
    for (uint32_t k = 0; k < ws->filled; k++) {
        const uint32_t i = (ws->head + IMP_TTC_WIN - 1u - k) % IMP_TTC_WIN;
        if (!ws->ok[l][i]) continue;
        const double t = -(double)k - tm;
        sxy += t * (ws->d_m[l][i] - dm);
        sxx += t * t;
    }
    *slope = sxx > 0.0 ? sxy / sxx : 0.0;
    return n;
}

void imp_ttc_process(const imp_ttc_settings *s, const imp_kmap *map, imp_ttc_ws *ws,
                     const double dist_link_m[IMP_NJ], imp_ttc_out *out, uint32_t dt_us)
{
    assert(dt_us > 0u);
    const double dt_s = 1e-6 * (double)dt_us;
    for (uint32_t l = 0; l < IMP_NJ; l++) {
        const double d = dist_link_m[l];
        ws->ok[l][ws->head] = isfinite(d) ? 1u : 0u;
        ws->d_m[l][ws->head] = isfinite(d) ? d : 0.0;
    }
    ws->head = (ws->head + 1u) % IMP_TTC_WIN;
    if (ws->filled < IMP_TTC_WIN) ws->filled++;

    for (uint32_t l = 0; l < IMP_NJ; l++) {
        const double d = dist_link_m[l];
        double slope = 0.0;
        const uint32_t n = window_slope(ws, l, &slope);
        if (n >= s->min_valid) {
            ws->last_v_m_s[l] = -slope / dt_s;
            ws->last_age_s[l] = 0.0;
        } else {
            ws->last_age_s[l] += dt_s;
        }
        const int known = ws->last_age_s[l] <= s->hold_s && isfinite(d);
        out->closing_m_s[l] = known ? ws->last_v_m_s[l] : NAN;
        out->ttc_s[l] = NAN;
        if (!known || !(d > s->near_field_m)) { /* the map is the floor (d may be NaN/INF) */
            out->dist_eff_m[l] = d;
            continue;
        }
        const double v = out->closing_m_s[l];
        if (!(v > s->v_min_m_s)) { /* receding, tangential, still: nothing is coming */
            out->ttc_s[l] = INFINITY;
            out->dist_eff_m[l] = map->d_far_m;
            continue;
        }
        const double tau = d / v;
        out->ttc_s[l] = tau;
        double u = (tau - s->tau_near_s) / (s->tau_far_s - s->tau_near_s);
        u = u < 0.0 ? 0.0 : (u > 1.0 ? 1.0 : u);
        out->dist_eff_m[l] = map->d_near_m + u * (map->d_far_m - map->d_near_m);
    }
}
