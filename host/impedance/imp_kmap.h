/* Stiffness map K(|s|) (paper Fig. 4) and the choice of which obstacle distance drives which joint.
 *
 * K(d) = k_low + (k_high - k_low) * S(u),  u = clamp((d - d_near) / (d_far - d_near), 0, 1),
 * S(u) = u^2 (3 - 2u)  (smoothstep: C1, S(0) = 0, S(1) = 1, S'(0) = S'(1) = 0),
 * so K = k_high for d >= d_far, K = k_low for d <= d_near and the map has no kinks that the slew
 * limiter would have to absorb.
 */
#ifndef HOST_IMPEDANCE_IMP_KMAP_H
#define HOST_IMPEDANCE_IMP_KMAP_H

#include "host/impedance/imp_defs.h"

typedef struct {
    double k_high_nm_rad; /* stiffness while nothing is near (default 1000 Nm/rad) */
    double k_low_nm_rad;  /* stiffness just before an impact (default 25 Nm/rad) */
    double d_far_m;       /* distance at and beyond which K = k_high (default 0.30 m) */
    double d_near_m;      /* distance at and below which K = k_low (default 0.15 m) */
} imp_kmap;

/* K(dist_m) in Nm/rad. A NaN distance must be filtered by the caller (imp_kmap_joint_dist). */
double imp_kmap_eval(const imp_kmap *map, double dist_m);

/* Distance that drives each joint: joint i (0-based) moves links i..6, so its stiffness follows
 * min_{j >= i} dist_link_m[j] (link j+1 in the robot's numbering). +INFINITY means "no obstacle".
 * A NaN distance is malformed sensor-derived data: it is counted in *n_bad and treated as 0 m
 * (the softest setting), because softening is the safe side of the trade-off.
 * dist_link_m (7), dist_joint_m (7). */
void imp_kmap_joint_dist(const double dist_link_m[IMP_NJ], double dist_joint_m[IMP_NJ],
                         uint64_t *n_bad);

#endif
