/* sens_dist: distance from a point to the surface of a primitive obstacle, analytically.
 *
 * MuJoCo 2.2 has no mj_geomDistance, and the capacitive model needs the distance to the nearest
 * obstacle surface, not along one ray. Negative inside the shape. */
#ifndef SIM_SENSORS_SENS_DIST_H
#define SIM_SENSORS_SENS_DIST_H

#include <mujoco/mujoco.h>

/* p_m (3): the point in world; pos_m (3), mat (3x3 row-major, MuJoCo's geom_xmat): the geom's
 * pose; size (3): MuJoCo geom_size; type: mjGEOM_SPHERE, _CAPSULE, _CYLINDER or _BOX (anything
 * else is our own broken invariant: the scenario loader admits only these). */
double sens_dist_geom(const mjtNum p_m[3], const mjtNum pos_m[3], const mjtNum mat[9],
                      const mjtNum size[3], int type);

#endif
