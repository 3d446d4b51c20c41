/* plant_body: the ISO/TS 15066 body-region surrogate of one obstacle slot (docs/plant.md,
 * "Body-region obstacles"), on the bodies sim/models/gen_model.py --body-regions adds:
 *
 *   anchor obs<K>_body (mocap) --slide obs<K>_recoil, weak return--> m_H obs<K>_mh
 *        --slide obs<K>_spring, stiffness k--> skin obs<K>_skin (the geom the robot touches)
 *
 * Both slides run along the recoil direction. The force in the obs<K>_spring joint's spring
 * is the load cell's reading. Transient: m_H is free to recoil. Clamped: m_H is held by an
 * armature so large that it cannot (the spring is backed rigidly).
 *
 * MuJoCo's contact softness (solref, also its "direct" negative form) is an acceleration-level
 * spring in constraint space (engine_core_constraint.c: mj_makeImpedance, efc_aref), so its
 * force would depend on the robot's configuration; the region's k is therefore a joint spring,
 * a force spring. Shared by the plant and the plain-mass test (tests/unit/sim/). */
#ifndef SIM_PLANT_PLANT_BODY_H
#define SIM_PLANT_PLANT_BODY_H

#include <stddef.h>
#include <stdint.h>

#include <mujoco/mujoco.h>

#include "body_regions.h"

/* Skin (contact face) mass: its own mode on the spring k, sqrt(k / m_s) * dt, at this value. */
#define PLANT_BODY_SKIN_OMEGA_DT 0.55
#define PLANT_BODY_SKIN_ZETA     0.1
#define PLANT_BODY_RETURN_HZ     1.0 /* the recoiling mass's weak return spring */
#define PLANT_BODY_RETURN_ZETA   1.0 /* ... critically damped */
#define PLANT_BODY_CLAMP_KG      1e9 /* armature that holds m_H in place when clamped */
/* The skin's contact: as stiff as MuJoCo's integrator safety admits (time constant 2 dt). */
#define PLANT_BODY_CONTACT_DAMPRATIO 1.0

typedef struct {
    int anchor_body, anchor_mocap; /* obs<K>_body */
    int mh_body, skin_body;        /* obs<K>_mh, obs<K>_skin */
    int recoil_jnt, spring_jnt;    /* obs<K>_recoil, obs<K>_spring */
    int recoil_qadr, spring_qadr, recoil_dof, spring_dof;
    int skin_geom; /* obs<K>_skin */
} plant_body_slot;

/* The ids of slot k's bodies in m. 0, or -1 with the missing name in err. */
int plant_body_bind(const mjModel *m, uint32_t k, plant_body_slot *s, char *err, size_t err_len);
/* Set slot s up as region r: masses (m_H; skin m_s from PLANT_BODY_SKIN_OMEGA_DT), the spring
 * k, the return spring, damping, clamped or free, and both slide axes along dir_local (unit,
 * in the anchor's frame). Call before mj_setConst / mj_resetData. */
void plant_body_configure(mjModel *m, const plant_body_slot *s, const body_region *r, int clamped,
                          const double dir_local[3]);
/* Switch slot s off: the skin neither collides nor is seen (group 5). */
void plant_body_disable(mjModel *m, const plant_body_slot *s);
/* After mj_resetData: hold both bodies against gravity (xfrc_applied), so the slides feel
 * only the contact, the springs and the return. */
void plant_body_hold_gravity(const mjModel *m, mjData *d, const plant_body_slot *s);
/* Force in the region's spring (N, compression positive): what a load cell reads. */
double plant_body_spring_force(const mjModel *m, const mjData *d, const plant_body_slot *s);
/* Skin mass the configuration gives region r at timestep dt_s. */
double plant_body_skin_mass(const body_region *r, double dt_s);

#endif
