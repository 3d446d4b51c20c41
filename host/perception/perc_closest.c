/* Closest points between the obstacle point cloud and the link capsules (section III-B).
 *
 * For a point p and a capsule (segment a..b, radius r) the closest axis point is
 * x = a + t (b - a), t = clamp(((p - a).(b - a)) / |b - a|^2, 0, 1); then
 * s = p - x, |s| = |p - x| - r (clamped to 0 inside), s_hat = (p - x) / |p - x|, c = x + r s_hat.
 * With the obstacle static, d|s|/dq = -s_hat^T J_c (the envelope theorem: moving along the axis
 * or round the surface does not change |s| to first order), which gives J_a. */
#include "host/perception/perc.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#include "host/kin/kin_vec.h"

/* Below this |p - x| the direction is numerically meaningless: treat the point as on the axis. */
#define PERC_AXIS_EPS_M 1e-9

typedef struct {
    double a_w[3], b_w[3]; /* capsule segment in the base frame */
    double radius_m;
} perc_wcap;

typedef struct {
    double sdist_m; /* signed: negative inside */
    double s_hat[3];
    double c_w[3];
    uint8_t on_axis;
} perc_hit;

static void perc_world_caps(const perc_model *pm, const kin_data *d, perc_wcap wc[KIN_NJ])
{
    for (uint32_t i = 0; i < KIN_NJ; ++i) {
        kin_frame_point(d, i + 1u, pm->capsule[i].a_m, wc[i].a_w);
        kin_frame_point(d, i + 1u, pm->capsule[i].b_m, wc[i].b_w);
        wc[i].radius_m = pm->capsule[i].radius_m;
    }
}

/* Direction for a point on the capsule axis: the sensor's viewing direction made perpendicular
 * to the axis (the obstacle lies in front of the sensor that saw it); without one, or when it is
 * along the axis, a fixed perpendicular so the result stays deterministic. */
static void perc_axis_fallback(const double u[3], const double view[3], double out[3])
{
    double v[3];
    kv_axpy(view, -kv_dot(view, u), u, v);
    double n = kv_norm(v);
    if (n < 1e-6) {
        const double ex[3] = {1.0, 0.0, 0.0}, ey[3] = {0.0, 1.0, 0.0};
        kv_cross(u, ex, v);
        n = kv_norm(v);
        if (n < 0.1) {
            kv_cross(u, ey, v);
            n = kv_norm(v);
        }
    }
    out[0] = v[0] / n;
    out[1] = v[1] / n;
    out[2] = v[2] / n;
}

static void perc_eval(const perc_wcap *wc, const double p[3], const double view[3], perc_hit *h)
{
    double ab[3], ap[3], x[3], r[3];
    kv_sub(wc->b_w, wc->a_w, ab);
    kv_sub(p, wc->a_w, ap);
    const double L2 = kv_dot(ab, ab);
    double t = L2 > 0.0 ? kv_dot(ap, ab) / L2 : 0.0;
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    kv_axpy(wc->a_w, t, ab, x);
    kv_sub(p, x, r);
    const double n = kv_norm(r);
    if (n > PERC_AXIS_EPS_M) {
        h->on_axis = 0;
        h->s_hat[0] = r[0] / n;
        h->s_hat[1] = r[1] / n;
        h->s_hat[2] = r[2] / n;
    } else {
        double u[3] = {0.0, 0.0, 1.0};
        if (L2 > 0.0) {
            const double L = sqrt(L2);
            u[0] = ab[0] / L;
            u[1] = ab[1] / L;
            u[2] = ab[2] / L;
        }
        h->on_axis = 1;
        perc_axis_fallback(u, view, h->s_hat);
    }
    h->sdist_m = n - wc->radius_m;
    kv_axpy(x, wc->radius_m, h->s_hat, h->c_w);
}

/* row = s_hat^T J_c for c fixed on `link`, without forming J_c */
static void perc_shat_jc(const kin_data *d, uint32_t link, const double c[3], const double s_hat[3],
                         double row[KIN_NJ])
{
    for (uint32_t j = 0; j < KIN_NJ; ++j) {
        row[j] = 0.0;
        if (j < link) {
            double rr[3], col[3];
            kv_sub(c, d->pos_m[j + 1u], rr);
            kv_cross(d->axis_w[j], rr, col);
            row[j] = kv_dot(s_hat, col);
        }
    }
}

static void perc_fill(const kin_data *d, uint32_t link, const perc_hit *h, uint32_t pt,
                      perc_link_closest *out)
{
    out->valid = 1;
    out->inside = h->sdist_m < 0.0;
    out->on_axis = h->on_axis;
    out->pt = (uint8_t)pt;
    out->dist_m = h->sdist_m < 0.0 ? 0.0 : h->sdist_m;
    memcpy(out->s_hat, h->s_hat, sizeof out->s_hat);
    memcpy(out->c_w, h->c_w, sizeof out->c_w);
    kin_jacp_point(d, link, h->c_w, out->jc);
}

void perc_point_to_link(const perc_model *pm, const kin_data *d, uint32_t link, const double p_w[3],
                        const double view_dir_w[3], perc_link_closest *out)
{
    assert(link >= 1u && link <= KIN_NJ);
    const double none[3] = {0.0, 0.0, 0.0};
    perc_wcap wc;
    kin_frame_point(d, link, pm->capsule[link - 1u].a_m, wc.a_w);
    kin_frame_point(d, link, pm->capsule[link - 1u].b_m, wc.b_w);
    wc.radius_m = pm->capsule[link - 1u].radius_m;
    perc_hit h;
    perc_eval(&wc, p_w, view_dir_w != NULL ? view_dir_w : none, &h);
    perc_fill(d, link, &h, 0u, out);
}

void perc_closest(const perc_settings *s, const perc_model *pm, const kin_data *d,
                  const perc_cloud *pc, perc_result *res)
{
    assert(s != NULL && pm != NULL && d != NULL && pc != NULL && res != NULL);
    assert(pc->n_pts <= PERC_NPTS);
    perc_wcap wc[KIN_NJ];
    perc_world_caps(pm, d, wc);

    perc_hit best[KIN_NJ];
    uint32_t best_pt[KIN_NJ];
    for (uint32_t i = 0; i < KIN_NJ; ++i) {
        best[i].sdist_m = INFINITY;
        best_pt[i] = PERC_NPTS;
    }
    memset(res, 0, sizeof *res);
    res->min_dist_m = INFINITY;

    for (uint32_t k = 0; k < pc->n_pts; ++k) {
        perc_hit nearest = {.sdist_m = INFINITY};
        uint32_t nearest_link = 0;
        for (uint32_t i = 0; i < KIN_NJ; ++i) {
            perc_hit h;
            perc_eval(&wc[i], pc->pt_w[k], pc->pt_dir_w[k], &h);
            /* signed distances: of two points inside, the deeper one is the more urgent */
            if (h.sdist_m < best[i].sdist_m) {
                best[i] = h;
                best_pt[i] = k;
            }
            if (h.sdist_m < nearest.sdist_m) {
                nearest = h;
                nearest_link = i + 1u;
            }
        }
        /* J_a term of this point, weight frozen at its current distance */
        const double dist = nearest.sdist_m < 0.0 ? 0.0 : nearest.sdist_m;
        if (nearest.sdist_m < 0.0) {
            ++res->n_inside;
        }
        if (dist < s->influence_m) {
            const double w = 1.0 - dist / s->influence_m;
            double row[KIN_NJ];
            perc_shat_jc(d, nearest_link, nearest.c_w, nearest.s_hat, row);
            res->wsum_m += w * dist;
            for (uint32_t j = 0; j < KIN_NJ; ++j) {
                res->ja[j] -= w * row[j];
            }
        }
    }

    double best_sd = INFINITY;
    for (uint32_t i = 0; i < KIN_NJ; ++i) {
        if (best_pt[i] < PERC_NPTS) {
            perc_fill(d, i + 1u, &best[i], best_pt[i], &res->link[i]);
            if (best[i].sdist_m < best_sd) {
                best_sd = best[i].sdist_m;
                res->min_dist_m = res->link[i].dist_m;
                res->nearest_link = i + 1u;
            }
        }
    }
}

uint32_t perc_cycle(const perc_settings *s, const kin_model *km, const perc_model *pm,
                    const double q_rad[KIN_NJ], const perc_reading rd[PERC_NMOD], kin_data *d,
                    perc_cloud *pc, perc_result *res)
{
    kin_forward(km, q_rad, d);
    perc_cloud_begin(pm, d, pc);
    const uint32_t bad = perc_cloud_add_readings(s, rd, pc);
    perc_closest(s, pm, d, pc, res);
    return bad;
}
