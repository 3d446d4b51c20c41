/* Small 3-vector / 3x3 helpers shared by host/kin, host/perception and host/safecfg.
 * static inline so each caller keeps its hot loops free of calls; row-major 3x3. */
#ifndef HOST_KIN_KIN_VEC_H
#define HOST_KIN_KIN_VEC_H

#include <math.h>

static inline double kv_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void kv_cross(const double a[3], const double b[3], double out[3])
{
    const double x = a[1] * b[2] - a[2] * b[1];
    const double y = a[2] * b[0] - a[0] * b[2];
    const double z = a[0] * b[1] - a[1] * b[0];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

static inline void kv_sub(const double a[3], const double b[3], double out[3])
{
    out[0] = a[0] - b[0];
    out[1] = a[1] - b[1];
    out[2] = a[2] - b[2];
}

static inline void kv_add(const double a[3], const double b[3], double out[3])
{
    out[0] = a[0] + b[0];
    out[1] = a[1] + b[1];
    out[2] = a[2] + b[2];
}

/* out = a + s * b */
static inline void kv_axpy(const double a[3], double s, const double b[3], double out[3])
{
    out[0] = a[0] + s * b[0];
    out[1] = a[1] + s * b[1];
    out[2] = a[2] + s * b[2];
}

static inline double kv_norm(const double a[3])
{
    return sqrt(kv_dot(a, a));
}

/* out = R v */
static inline void kv_mat_vec(const double R[3][3], const double v[3], double out[3])
{
    const double x = R[0][0] * v[0] + R[0][1] * v[1] + R[0][2] * v[2];
    const double y = R[1][0] * v[0] + R[1][1] * v[1] + R[1][2] * v[2];
    const double z = R[2][0] * v[0] + R[2][1] * v[1] + R[2][2] * v[2];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

/* out = R^T v */
static inline void kv_mat_tvec(const double R[3][3], const double v[3], double out[3])
{
    const double x = R[0][0] * v[0] + R[1][0] * v[1] + R[2][0] * v[2];
    const double y = R[0][1] * v[0] + R[1][1] * v[1] + R[2][1] * v[2];
    const double z = R[0][2] * v[0] + R[1][2] * v[1] + R[2][2] * v[2];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

#endif
