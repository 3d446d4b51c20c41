/* Stiffness map K(|s|) and per-joint distance selection (see imp_kmap.h). */
#include "host/impedance/imp_kmap.h"

#include <assert.h>
#include <math.h>

double imp_kmap_eval(const imp_kmap *map, double dist_m)
{
    assert(map->d_far_m > map->d_near_m);
    double u = (dist_m - map->d_near_m) / (map->d_far_m - map->d_near_m);
    if (!(u > 0.0)) u = 0.0; /* also catches -inf */
    if (u > 1.0) u = 1.0;
    double s = u * u * (3.0 - 2.0 * u);
    return map->k_low_nm_rad + (map->k_high_nm_rad - map->k_low_nm_rad) * s;
}

void imp_kmap_joint_dist(const double dist_link_m[IMP_NJ], double dist_joint_m[IMP_NJ],
                         uint64_t *n_bad)
{
    /* Sweep from the flange down: the running minimum over links j >= i. */
    double run = INFINITY;
    for (int i = IMP_NJ - 1; i >= 0; --i) {
        double d = dist_link_m[i];
        if (isnan(d)) {
            ++*n_bad;
            d = 0.0;
        }
        if (d < run) run = d;
        dist_joint_m[i] = run;
    }
}
