/* Contact cull (see plant_cull.h). */
#include "sim/plant/plant_cull.h"

#include <math.h>

/* Moves with the arm's joints: any body below the world that is not a mocap body. */
static bool geom_on_arm(const mjModel *m, int g)
{
    const int b = m->geom_bodyid[g];
    return b != 0 && m->body_mocapid[b] < 0;
}

/* MuJoCo 2.2's body filter (engine_collision_driver.c): bodies welded together never
 * collide, nor (unless mjDSBL_FILTERPARENT) a body with its weld parent, the world aside. */
static bool bodies_filtered(const mjModel *m, int b1, int b2)
{
    const int w1 = m->body_weldid[b1], w2 = m->body_weldid[b2];
    if (w1 == w2) return true;
    const int p1 = m->body_weldid[m->body_parentid[w1]], p2 = m->body_weldid[m->body_parentid[w2]];
    return !(m->opt.disableflags & mjDSBL_FILTERPARENT) && w1 != 0 && w2 != 0 &&
           (w1 == p2 || w2 == p1);
}

static int slot_of(plant_cull *pc, const mjModel *m, int g)
{
    for (uint32_t i = 0; i < pc->n_geom; i++)
        if (pc->geom[i] == g) return (int)i;
    if (pc->n_geom == PC_GEOMS_MAX) return -1;
    pc->geom[pc->n_geom] = g;
    pc->on_arm[pc->n_geom] = geom_on_arm(m, g);
    return (int)pc->n_geom++;
}

static void pair_add(plant_cull *pc, const mjModel *m, int a, int b)
{
    if (geom_on_arm(m, b) && !geom_on_arm(m, a)) {
        const int t = a;
        a = b;
        b = t;
    }
    const int sa = slot_of(pc, m, a), sb = slot_of(pc, m, b);
    if (sa < 0 || sb < 0 || pc->n_pair == PC_PAIRS_MAX) {
        pc->overflow = 1;
        return;
    }
    pc->pair[pc->n_pair++] = (pc_pair){(uint8_t)sa, (uint8_t)sb};
}

/* Every pair MuJoCo's collision pass may test: its explicit <pair>s and the contype /
 * conaffinity pairs its filter admits. (Pairs an <exclude> removes stay in: one pair too many
 * only makes the cull skip less.) */
void plant_cull_build(plant_cull *pc, const mjModel *m, const int qadr[PC_NJ])
{
    pc->n_pair = 0;
    pc->n_geom = 0;
    pc->overflow = 0;
    for (uint32_t j = 0; j < PC_NJ; j++) pc->qadr[j] = qadr[j];
    for (int i = 0; i < m->npair; i++) pair_add(pc, m, m->pair_geom1[i], m->pair_geom2[i]);
    for (int a = 0; a < m->ngeom; a++) {
        for (int b = a + 1; b < m->ngeom; b++) {
            const int admit = (m->geom_contype[a] & m->geom_conaffinity[b]) ||
                              (m->geom_contype[b] & m->geom_conaffinity[a]);
            if (!admit || bodies_filtered(m, m->geom_bodyid[a], m->geom_bodyid[b])) continue;
            if (m->geom_type[a] == mjGEOM_PLANE && m->geom_type[b] == mjGEOM_PLANE)
                continue; /* MuJoCo has no plane-plane collision */
            pair_add(pc, m, a, b);
        }
    }
}

void plant_cull_mark(plant_cull *pc, const mjData *d)
{
    for (uint32_t j = 0; j < PC_NJ; j++) pc->q_last[j] = d->qpos[pc->qadr[j]];
}

/* Pose of cache slot i at the coming collision pass (arm geoms: at the last mj_step1). */
static void slot_pose(plant_cull *pc, const mjModel *m, const mjData *d, uint32_t i)
{
    const int g = pc->geom[i];
    const int b = m->geom_bodyid[g];
    double *c = pc->c[i], *r = pc->r[i];
    if (b != 0 && m->body_mocapid[b] >= 0) {
        const int k = m->body_mocapid[b];
        double q[4];
        mju_rotVecQuat(c, m->geom_pos + 3 * g, d->mocap_quat + 4 * k);
        mju_addTo3(c, d->mocap_pos + 3 * k);
        mju_mulQuat(q, d->mocap_quat + 4 * k, m->geom_quat + 4 * g);
        mju_quat2Mat(r, q);
        return;
    }
    for (int k = 0; k < 3; k++) c[k] = d->geom_xpos[3 * g + k];
    if (pc->on_arm[i] && m->geom_type[g] != mjGEOM_PLANE)
        return; /* an arm geom counts by its bounding sphere: no rotation needed */
    for (int k = 0; k < 9; k++) r[k] = d->geom_xmat[9 * g + k];
}

static double pos_part(double x)
{
    return x > 0.0 ? x : 0.0;
}

/* Distance (m) from point x to the surface of geom g at pose (c, r), negative inside where
 * that is cheap to know; shapes without a closed form here count as their bounding sphere. */
static double point_geom_dist(const mjModel *m, int g, const double c[3], const double r[9],
                              const double x[3])
{
    const double *sz = m->geom_size + 3 * g;
    const double e[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
    double l[3]; /* x in the geom's frame: r' e */
    for (int k = 0; k < 3; k++) l[k] = r[k] * e[0] + r[3 + k] * e[1] + r[6 + k] * e[2];
    switch (m->geom_type[g]) {
    case mjGEOM_PLANE: return l[2];
    case mjGEOM_SPHERE: return sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]) - sz[0];
    case mjGEOM_CAPSULE: {
        const double z = pos_part(fabs(l[2]) - sz[1]);
        return sqrt(l[0] * l[0] + l[1] * l[1] + z * z) - sz[0];
    }
    case mjGEOM_CYLINDER: {
        const double dr = pos_part(sqrt(l[0] * l[0] + l[1] * l[1]) - sz[0]);
        const double dz = pos_part(fabs(l[2]) - sz[1]);
        return sqrt(dr * dr + dz * dz);
    }
    case mjGEOM_BOX: {
        double o2 = 0.0;
        for (int k = 0; k < 3; k++) {
            const double o = pos_part(fabs(l[k]) - sz[k]);
            o2 += o * o;
        }
        return sqrt(o2);
    }
    default: return sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) - m->geom_rbound[g];
    }
}

bool plant_cull_contact_possible(plant_cull *pc, const mjModel *m, const mjData *d)
{
    if (pc->overflow) return true;
    double shift = 0.0;
    for (uint32_t j = 0; j < PC_NJ; j++) shift += fabs(d->qpos[pc->qadr[j]] - pc->q_last[j]);
    shift *= PC_REACH_M;
    for (uint32_t i = 0; i < pc->n_geom; i++) slot_pose(pc, m, d, i);
    for (uint32_t i = 0; i < pc->n_pair; i++) {
        const uint32_t s1 = pc->pair[i].s1, s2 = pc->pair[i].s2;
        const int g1 = pc->geom[s1], g2 = pc->geom[s2];
        const double slack = (pc->on_arm[s1] ? shift : 0.0) + (pc->on_arm[s2] ? shift : 0.0) +
                             m->geom_margin[g1] + m->geom_margin[g2] + PC_GUARD_M;
        double gap;
        if (pc->on_arm[s2] || (!pc->on_arm[s1] && m->geom_type[g1] != mjGEOM_PLANE &&
                               m->geom_type[g2] != mjGEOM_PLANE)) {
            /* both move with the arm (or, never in this model, neither does): spheres */
            const double *a = pc->c[s1], *b = pc->c[s2];
            const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
            gap = sqrt(dx * dx + dy * dy + dz * dz) - m->geom_rbound[g1] - m->geom_rbound[g2];
        } else if (m->geom_type[g1] == mjGEOM_PLANE) {
            gap = point_geom_dist(m, g1, pc->c[s1], pc->r[s1], pc->c[s2]) - m->geom_rbound[g2];
        } else { /* g1's sphere against g2's shape; its bounding sphere first, cheaply */
            const double *a = pc->c[s1], *b = pc->c[s2];
            const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
            const double reach = slack + m->geom_rbound[g1] + m->geom_rbound[g2];
            if (dx * dx + dy * dy + dz * dz > reach * reach) continue;
            gap = point_geom_dist(m, g2, pc->c[s2], pc->r[s2], pc->c[s1]) - m->geom_rbound[g1];
        }
        if (gap <= slack) return true;
    }
    return false;
}
