/* Contact cull: tells, before a physics step's collision pass, whether any geom pair can be in
 * contact at the state that pass will see. Where none can, plant_step skips MuJoCo's pass
 * (mjDSBL_CONTACT for that step): MuJoCo would have found no contact there, so the physics is
 * the same to the bit, and that pass is about a sixth of a SIL cycle while the arm is clear.
 *
 * The test, per pair MuJoCo's filter admits (contype/conaffinity, the weld and parent rules,
 * explicit <pair>s): the bounding sphere (geom_rbound) of the geom that moves with the arm,
 * grown by a motion bound, both margins and PC_GUARD_M, must stay clear of the other geom's
 * own shape (sphere, capsule, cylinder, box, plane; any other shape by its bounding sphere),
 * or of its bounding sphere when both move with the arm. Arm geoms are where the last
 * mj_step1 put them; the joints have since turned by dq, and a point r from a joint axis
 * moves at most r |dq_j| along its arc, so sum_j |dq_j| * PC_REACH_M bounds the shift. Mocap
 * obstacles are taken where their path has just put them (mocap_pos), exactly.
 *
 * Fixed-size state, no allocation; the model must not change between build and use (plant
 * reset calls plant_cull_build after it configures the obstacle geoms). */
#ifndef SIM_PLANT_PLANT_CULL_H
#define SIM_PLANT_PLANT_CULL_H

#include <stdbool.h>
#include <stdint.h>

#include <mujoco/mujoco.h>

#define PC_PAIRS_MAX 256u /* the model has 12 arm geoms x (floor + used obstacles) */
#define PC_GEOMS_MAX 64u
#define PC_NJ        7u
/* Bound on the distance of any arm geom centre from any joint axis (m): the iiwa 7 with its
 * flange and payload stays within 1.3 m of its base; 2 m leaves room for longer tools. */
#define PC_REACH_M 2.0
#define PC_GUARD_M 1e-3 /* clearance the cull demands beyond the margins, for rounding */

typedef struct {
    uint8_t s1, s2; /* slots in the pose cache; s1 moves with the arm if either does */
} pc_pair;

typedef struct {
    pc_pair pair[PC_PAIRS_MAX];
    uint32_t n_pair;
    int overflow;                 /* more pairs or geoms than fit: never cull */
    int geom[PC_GEOMS_MAX];       /* MuJoCo geom of each cache slot */
    uint8_t on_arm[PC_GEOMS_MAX]; /* moves with the joints */
    uint32_t n_geom;
    int qadr[PC_NJ];      /* qpos address of each arm joint */
    double q_last[PC_NJ]; /* joints at the last mj_step1 (geom_xpos's state) */
    /* pose cache of one test: centre, rotation (row-major, geom frame to world) */
    double c[PC_GEOMS_MAX][3];
    double r[PC_GEOMS_MAX][9];
} plant_cull;

/* Lists the pairs of m as configured now; qadr: the arm joints' qpos addresses. */
void plant_cull_build(plant_cull *pc, const mjModel *m, const int qadr[PC_NJ]);
/* Call after every mj_step1 / mj_forward: records the state geom_xpos now holds. */
void plant_cull_mark(plant_cull *pc, const mjData *d);
/* False only when no listed pair can be in contact at d's current qpos and mocap poses. */
bool plant_cull_contact_possible(plant_cull *pc, const mjModel *m, const mjData *d);

#endif
