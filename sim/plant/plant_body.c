/* The body-region surrogate of an obstacle slot: sim/plant/plant_body.h. */
#include "sim/plant/plant_body.h"

#include <math.h>
#include <stdio.h>

static int id_of(const mjModel *m, int type, const char *name, char *err, size_t err_len)
{
    const int id = mj_name2id(m, type, name);
    if (id < 0)
        snprintf(err, err_len,
                 "model has no %s '%s' (the body-region model, gen_model.py --body-regions)",
                 type == mjOBJ_BODY    ? "body"
                 : type == mjOBJ_JOINT ? "joint"
                                       : "geom",
                 name);
    return id;
}

int plant_body_bind(const mjModel *m, uint32_t k, plant_body_slot *s, char *err, size_t err_len)
{
    char n[32];
    snprintf(n, sizeof n, "obs%u_body", (unsigned)k);
    if ((s->anchor_body = id_of(m, mjOBJ_BODY, n, err, err_len)) < 0) return -1;
    s->anchor_mocap = m->body_mocapid[s->anchor_body];
    if (s->anchor_mocap < 0) {
        snprintf(err, err_len, "body '%s' is not a mocap body", n);
        return -1;
    }
    snprintf(n, sizeof n, "obs%u_mh", (unsigned)k);
    if ((s->mh_body = id_of(m, mjOBJ_BODY, n, err, err_len)) < 0) return -1;
    snprintf(n, sizeof n, "obs%u_skin", (unsigned)k);
    if ((s->skin_body = id_of(m, mjOBJ_BODY, n, err, err_len)) < 0) return -1;
    if ((s->skin_geom = id_of(m, mjOBJ_GEOM, n, err, err_len)) < 0) return -1;
    snprintf(n, sizeof n, "obs%u_recoil", (unsigned)k);
    if ((s->recoil_jnt = id_of(m, mjOBJ_JOINT, n, err, err_len)) < 0) return -1;
    snprintf(n, sizeof n, "obs%u_spring", (unsigned)k);
    if ((s->spring_jnt = id_of(m, mjOBJ_JOINT, n, err, err_len)) < 0) return -1;
    if (m->jnt_type[s->recoil_jnt] != mjJNT_SLIDE || m->jnt_type[s->spring_jnt] != mjJNT_SLIDE) {
        snprintf(err, err_len, "obs%u_recoil / obs%u_spring must be slide joints", (unsigned)k,
                 (unsigned)k);
        return -1;
    }
    s->recoil_qadr = m->jnt_qposadr[s->recoil_jnt];
    s->spring_qadr = m->jnt_qposadr[s->spring_jnt];
    s->recoil_dof = m->jnt_dofadr[s->recoil_jnt];
    s->spring_dof = m->jnt_dofadr[s->spring_jnt];
    return 0;
}

double plant_body_skin_mass(const body_region *r, double dt_s)
{
    return r->k_n_m * (dt_s / PLANT_BODY_SKIN_OMEGA_DT) * (dt_s / PLANT_BODY_SKIN_OMEGA_DT);
}

static void set_mass(mjModel *m, int body, double mass_kg)
{
    m->body_mass[body] = mass_kg;
    /* a small sphere's inertia: the bodies only slide, rotation never enters */
    for (int i = 0; i < 3; i++) m->body_inertia[3 * body + i] = 0.4 * mass_kg * 0.05 * 0.05;
}

void plant_body_configure(mjModel *m, const plant_body_slot *s, const body_region *r, int clamped,
                          const double dir_local[3])
{
    const double dt = m->opt.timestep;
    const double ms = plant_body_skin_mass(r, dt);
    set_mass(m, s->mh_body, r->m_h_kg);
    set_mass(m, s->skin_body, ms);
    for (int i = 0; i < 3; i++) {
        m->jnt_axis[3 * s->recoil_jnt + i] = dir_local[i];
        m->jnt_axis[3 * s->spring_jnt + i] = dir_local[i];
    }
    /* the region's spring: force k * x, x the skin's travel toward m_H */
    m->jnt_stiffness[s->spring_jnt] = r->k_n_m;
    m->qpos_spring[s->spring_qadr] = 0.0;
    m->dof_damping[s->spring_dof] = 2.0 * PLANT_BODY_SKIN_ZETA * sqrt(r->k_n_m * ms);
    m->dof_armature[s->spring_dof] = 0.0;
    /* the weak return of the recoiling mass (the rest of the body, the arm's own tone) */
    const double w = 2.0 * 3.141592653589793 * PLANT_BODY_RETURN_HZ;
    const double mt = r->m_h_kg + ms;
    m->jnt_stiffness[s->recoil_jnt] = mt * w * w;
    m->qpos_spring[s->recoil_qadr] = 0.0;
    m->dof_damping[s->recoil_dof] = 2.0 * PLANT_BODY_RETURN_ZETA * mt * w;
    m->dof_armature[s->recoil_dof] = clamped ? PLANT_BODY_CLAMP_KG : 0.0;
    /* the skin's contact: stiff; the timestep's bound applies (getsolparam, 2 dt) */
    const int g = s->skin_geom;
    m->geom_solref[mjNREF * g] = 2.0 * dt;
    m->geom_solref[mjNREF * g + 1] = PLANT_BODY_CONTACT_DAMPRATIO;
    m->geom_solmix[g] = 1e6; /* the skin alone sets the contact's softness */
    m->geom_contype[g] = 0;
    m->geom_conaffinity[g] = 1;
    m->geom_group[g] = 1;
}

void plant_body_disable(mjModel *m, const plant_body_slot *s)
{
    m->geom_contype[s->skin_geom] = 0;
    m->geom_conaffinity[s->skin_geom] = 0;
    m->geom_group[s->skin_geom] = 5;
}

void plant_body_hold_gravity(const mjModel *m, mjData *d, const plant_body_slot *s)
{
    const int b[2] = {s->mh_body, s->skin_body};
    for (int i = 0; i < 2; i++)
        for (int k = 0; k < 3; k++)
            d->xfrc_applied[6 * b[i] + k] = -m->body_mass[b[i]] * m->opt.gravity[k];
}

double plant_body_spring_force(const mjModel *m, const mjData *d, const plant_body_slot *s)
{
    return m->jnt_stiffness[s->spring_jnt] *
           (d->qpos[s->spring_qadr] - m->qpos_spring[s->spring_qadr]);
}
