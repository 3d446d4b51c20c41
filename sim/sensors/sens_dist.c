#include "sim/sensors/sens_dist.h"

#include <assert.h>
#include <math.h>

double sens_dist_geom(const mjtNum p_m[3], const mjtNum pos_m[3], const mjtNum mat[9],
                      const mjtNum size[3], int type)
{
    /* The point in the geom frame: l = R^T (p - pos). */
    const double w[3] = {p_m[0] - pos_m[0], p_m[1] - pos_m[1], p_m[2] - pos_m[2]};
    double l[3];
    for (int i = 0; i < 3; i++) l[i] = mat[i] * w[0] + mat[3 + i] * w[1] + mat[6 + i] * w[2];

    switch (type) {
    case mjGEOM_SPHERE: return sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]) - size[0];
    case mjGEOM_CAPSULE: {
        const double zc = fmin(fmax(l[2], -size[1]), size[1]);
        const double dz = l[2] - zc;
        return sqrt(l[0] * l[0] + l[1] * l[1] + dz * dz) - size[0];
    }
    case mjGEOM_CYLINDER: {
        const double dr = sqrt(l[0] * l[0] + l[1] * l[1]) - size[0];
        const double dz = fabs(l[2]) - size[1];
        if (dr <= 0.0 && dz <= 0.0) return fmax(dr, dz);
        const double a = fmax(dr, 0.0), b = fmax(dz, 0.0);
        return sqrt(a * a + b * b);
    }
    case mjGEOM_BOX: {
        double q[3], out2 = 0.0, inmax = -INFINITY;
        for (int i = 0; i < 3; i++) {
            q[i] = fabs(l[i]) - size[i];
            out2 += q[i] > 0.0 ? q[i] * q[i] : 0.0;
            inmax = fmax(inmax, q[i]);
        }
        return out2 > 0.0 ? sqrt(out2) : inmax;
    }
    default: assert(0 && "sens_dist_geom: unsupported geom type"); return INFINITY;
    }
}
