/* Forward kinematics and geometric Jacobians of the serial chain of kin_model. */
#include "host/kin/kin.h"

#include <assert.h>
#include <string.h>

#include "host/kin/kin_vec.h"

/* Rotation by angle q about unit axis a (Rodrigues). The model's axes are unit by construction. */
static void kin_axis_rot(const double a[3], double q, double R[3][3])
{
    const double c = cos(q), s = sin(q), v = 1.0 - c;
    R[0][0] = a[0] * a[0] * v + c;
    R[0][1] = a[0] * a[1] * v - a[2] * s;
    R[0][2] = a[0] * a[2] * v + a[1] * s;
    R[1][0] = a[1] * a[0] * v + a[2] * s;
    R[1][1] = a[1] * a[1] * v + c;
    R[1][2] = a[1] * a[2] * v - a[0] * s;
    R[2][0] = a[2] * a[0] * v - a[1] * s;
    R[2][1] = a[2] * a[1] * v + a[0] * s;
    R[2][2] = a[2] * a[2] * v + c;
}

static void kin_mat_mul(const double A[3][3], const double B[3][3], double C[3][3])
{
    for (uint32_t r = 0; r < 3u; ++r) {
        for (uint32_t c = 0; c < 3u; ++c) {
            C[r][c] = A[r][0] * B[0][c] + A[r][1] * B[1][c] + A[r][2] * B[2][c];
        }
    }
}

void kin_forward(const kin_model *m, const double q_rad[KIN_NJ], kin_data *d)
{
    assert(m != NULL && q_rad != NULL && d != NULL);
    memset(d->pos_m[0], 0, sizeof d->pos_m[0]);
    memset(d->rot[0], 0, sizeof d->rot[0]);
    d->rot[0][0][0] = d->rot[0][1][1] = d->rot[0][2][2] = 1.0;

    for (uint32_t j = 0; j < KIN_NJ; ++j) {
        double off[3], Rq[3][3];
        d->q_rad[j] = q_rad[j];
        kv_mat_vec(d->rot[j], m->origin_m[j], off);
        kv_add(d->pos_m[j], off, d->pos_m[j + 1u]);
        kin_axis_rot(m->axis[j], q_rad[j], Rq);
        kin_mat_mul(d->rot[j], Rq, d->rot[j + 1u]);
        /* A rotation leaves its own axis fixed, so parent or child orientation gives the same. */
        kv_mat_vec(d->rot[j + 1u], m->axis[j], d->axis_w[j]);
    }

    double off[3];
    kv_mat_vec(d->rot[KIN_NJ], m->origin_m[KIN_NJ], off);
    kv_add(d->pos_m[KIN_NJ], off, d->pos_m[KIN_FLANGE]);
    memcpy(d->rot[KIN_FLANGE], d->rot[KIN_NJ], sizeof d->rot[KIN_FLANGE]);

    for (uint32_t l = 0; l < KIN_NLINK; ++l) {
        kin_frame_point(d, l, m->link[l].com_m, d->com_m[l]);
    }
}

void kin_frame_point(const kin_data *d, uint32_t frame, const double p_local[3], double p_w[3])
{
    assert(frame < KIN_NFRAME);
    double off[3];
    kv_mat_vec(d->rot[frame], p_local, off);
    kv_add(d->pos_m[frame], off, p_w);
}

void kin_jac_point(const kin_data *d, uint32_t link, const double p_w[3], double jac[6][KIN_NJ])
{
    assert(d != NULL && link <= KIN_NJ);
    for (uint32_t j = 0; j < KIN_NJ; ++j) {
        double col[3] = {0.0, 0.0, 0.0}, w[3] = {0.0, 0.0, 0.0};
        if (j < link) {
            double r[3];
            kv_sub(p_w, d->pos_m[j + 1u], r); /* joint A(j+1) lies at link j+1's origin */
            kv_cross(d->axis_w[j], r, col);
            memcpy(w, d->axis_w[j], sizeof w);
        }
        for (uint32_t k = 0; k < 3u; ++k) {
            jac[k][j] = col[k];
            jac[3u + k][j] = w[k];
        }
    }
}

void kin_jacp_point(const kin_data *d, uint32_t link, const double p_w[3], double jacp[3][KIN_NJ])
{
    assert(d != NULL && link <= KIN_NJ);
    for (uint32_t j = 0; j < KIN_NJ; ++j) {
        double col[3] = {0.0, 0.0, 0.0};
        if (j < link) {
            double r[3];
            kv_sub(p_w, d->pos_m[j + 1u], r);
            kv_cross(d->axis_w[j], r, col);
        }
        for (uint32_t k = 0; k < 3u; ++k) {
            jacp[k][j] = col[k];
        }
    }
}

void kin_jac_flange(const kin_data *d, double jac[6][KIN_NJ])
{
    kin_jac_point(d, KIN_NJ, d->pos_m[KIN_FLANGE], jac);
}
