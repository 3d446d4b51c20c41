/* The plant on MuJoCo 2.2.2: see sim/plant/plant.h for the interface, docs/plant.md for the
 * model. */
#include "sim/plant/plant_mujoco.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "common/xrng.h"
#include "sim/plant/plant_body.h"
#include "sim/plant/plant_cull.h"

#define PLANT_LINKS    9u  /* link0..link7 and the payload */
#define PLANT_NV_MAX   64u /* dofs of the largest model: 7 + 2 per body-region surrogate */
#define RNG_STREAM_TAU 3u  /* sens uses 1 and 2 */

struct plant {
    mjModel *m; /* the model in use: m_plain, or m_body for a scenario with a body region */
    mjData *d;
    mjModel *m_plain, *m_body; /* m_body: loaded at the first reset that needs it */
    mjData *d_plain, *d_body;
    char body_path[512]; /* the model with body-region surrogates: <model>_body.xml */
    char plain_file[512], body_file[512]; /* the files they were loaded from (.xml or .mjb) */
    plant_body_slot bslot[SCEN_OBST_MAX];
    uint32_t body_mask; /* obstacle slots that are body regions in this scenario */
    int qadr[PLANT_NJ], dofadr[PLANT_NJ], act[PLANT_NJ];
    int body[PLANT_LINKS]; /* MuJoCo body of link 0..7, [8] payload */
    int flange_site;
    int obs_body[SCEN_OBST_MAX], obs_geom[SCEN_OBST_MAX], obs_mocap[SCEN_OBST_MAX];
    double payload_mass0, payload_inertia0[3];
    double tau_max[PLANT_NJ];

    scen_scenario sc; /* the scenario of the last reset */
    sens_model sm;
    sens_data sd;
    stim_enc enc;
    xrng rng_tau;

    plant_state st;
    plant_contact ct;
    plant_stats stats;
    uint64_t mj_warnings_seen; /* MuJoCo's warning counts' total after the last step */

    plant_cull cull; /* sim/plant/plant_cull.h */
    int cull_on;     /* plant_set_contact_cull */
};

static int find_id(const mjModel *m, int type, const char *name, char *err, size_t err_len)
{
    const int id = mj_name2id(m, type, name);
    if (id < 0)
        snprintf(err, err_len, "model has no %s '%s'",
                 type == mjOBJ_BODY   ? "body"
                 : type == mjOBJ_SITE ? "site"
                 : type == mjOBJ_GEOM ? "geom"
                                      : "element",
                 name);
    return id;
}

/* Every id the plant uses, from model m (the plain model or its body-region variant, whose
 * extra bodies come after all others, so the ids are the same). 0, or -1 with err. */
static int bind(plant *p, const mjModel *m, const char *model_path, char *err, size_t err_len)
{
    if (m->nu != (int)PLANT_NJ) {
        snprintf(err, err_len, "%s: expected 7 motors, got %d", model_path, m->nu);
        return -1;
    }
    char name[32];
    for (uint32_t j = 0; j < PLANT_NJ; j++) {
        snprintf(name, sizeof name, "A%u", (unsigned)j + 1u);
        const int jid = mj_name2id(m, mjOBJ_JOINT, name);
        const int aid = mj_name2id(m, mjOBJ_ACTUATOR, name);
        if (jid < 0 || aid < 0 || m->actuator_trnid[2 * aid] != jid) {
            snprintf(err, err_len, "%s: joint and motor '%s' missing or not paired", model_path,
                     name);
            return -1;
        }
        p->qadr[j] = m->jnt_qposadr[jid];
        p->dofadr[j] = m->jnt_dofadr[jid];
        p->act[j] = aid;
        p->tau_max[j] = m->actuator_ctrlrange[2 * aid + 1];
    }
    for (uint32_t l = 0; l < PLANT_LINKS; l++) {
        if (l < 8u)
            snprintf(name, sizeof name, "link%u", (unsigned)l);
        else
            snprintf(name, sizeof name, "payload");
        if ((p->body[l] = find_id(m, mjOBJ_BODY, name, err, err_len)) < 0) return -1;
    }
    if ((p->flange_site = find_id(m, mjOBJ_SITE, "flange", err, err_len)) < 0) return -1;
    for (uint32_t k = 0; k < SCEN_OBST_MAX; k++) {
        snprintf(name, sizeof name, "obs%u", (unsigned)k);
        if ((p->obs_body[k] = find_id(m, mjOBJ_BODY, name, err, err_len)) < 0 ||
            (p->obs_geom[k] = find_id(m, mjOBJ_GEOM, name, err, err_len)) < 0)
            return -1;
        p->obs_mocap[k] = m->body_mocapid[p->obs_body[k]];
        if (p->obs_mocap[k] < 0) {
            snprintf(err, err_len, "%s: obstacle body '%s' is not a mocap body", model_path, name);
            return -1;
        }
    }
    return sens_model_init(&p->sm, m, err, (uint32_t)err_len) ? -1 : 0;
}

/* The length of path without its ".xml", or of all of it when it has none. */
static int xml_stem_len(const char *path)
{
    const size_t n = strlen(path);
    return n > 4 && !strcmp(path + n - 4, ".xml") ? (int)(n - 4) : (int)n;
}

/* The model of an MJCF file X.xml: from X.mjb (model-compile's, built beside it by `make`) when
 * that is at least as new as the XML and loads, else from the XML. Loading the binary takes
 * 0.02 ms where parsing and compiling the XML takes 1-5 ms, about 1 % of a campaign sample's
 * run. The file it came from goes to from[from_len]. */
static mjModel *load_model(const char *xml_path, char *from, size_t from_len, char *merr,
                           size_t merr_len)
{
    const int stem = xml_stem_len(xml_path);
    struct stat sx, sb;
    if (xml_path[stem] != '\0' /* an .xml */ && strlen(xml_path) < from_len) {
        snprintf(from, from_len, "%.*s.mjb", stem, xml_path);
        const int fresh = !stat(xml_path, &sx) && !stat(from, &sb) &&
                          (sb.st_mtim.tv_sec > sx.st_mtim.tv_sec ||
                           (sb.st_mtim.tv_sec == sx.st_mtim.tv_sec &&
                            sb.st_mtim.tv_nsec >= sx.st_mtim.tv_nsec));
        mjModel *m = fresh ? mj_loadModel(from, NULL) : NULL;
        if (m) return m;
    }
    snprintf(from, from_len, "%s", xml_path);
    return mj_loadXML(xml_path, NULL, merr, (int)merr_len);
}

const char *plant_model_file(const plant *p)
{
    return p->m == p->m_body ? p->body_file : p->plain_file;
}

/* MuJoCo's warnings (loading a model; in a step: contact or constraint buffer full, a bad
 * number in qpos, qvel or qacc, after which MuJoCo resets the data) arrive through its
 * process-wide hook, which has no context: the text of the first since the last reset waits
 * here for the plant that steps (one thread steps plants), which keeps it and its time in
 * plant_stats; robot-host reports it. The hook, installed unless the program has its own,
 * prints that first one to stderr and the rest not (MuJoCo warns every step while a buffer is
 * full), instead of MuJoCo's default: each to stdout and appended to a MUJOCO_LOG.TXT in the
 * working directory. */
static char g_mj_warning[PLANT_WARNING_TEXT];

static void on_mj_warning(const char *msg)
{
    if (g_mj_warning[0]) return;
    snprintf(g_mj_warning, sizeof g_mj_warning, "%s", msg);
    fprintf(stderr, "MuJoCo warning: %s\n", msg);
}

/* Adds this step's new MuJoCo warnings to the count, and keeps the first one's text and time.
 * MuJoCo counts them per kind in d->warning, and clears the counts when it resets the data
 * itself (a bad qacc), then counts the warning that made it: a total below the last is new. */
static void note_warnings(plant *p, const mjData *d)
{
    uint64_t w = 0;
    for (int i = 0; i < mjNWARNING; i++) w += (uint64_t)d->warning[i].number;
    if (w == p->mj_warnings_seen) return;
    if (p->stats.physics_warnings == 0) {
        p->stats.first_warning_t_s = p->st.t_s;
        snprintf(p->stats.first_warning, sizeof p->stats.first_warning, "%s",
                 g_mj_warning[0] ? g_mj_warning : "MuJoCo warning (no text)");
    }
    p->stats.physics_warnings += w > p->mj_warnings_seen ? w - p->mj_warnings_seen : w;
    p->mj_warnings_seen = w;
}

plant *plant_open(const char *model_path, char *err, size_t err_len)
{
    g_mj_warning[0] = '\0';
    if (!mju_user_warning) mju_user_warning = on_mj_warning;
    char merr[512] = "", from[512];
    mjModel *m = load_model(model_path, from, sizeof from, merr, sizeof merr);
    if (!m) {
        snprintf(err, err_len, "%s: %s", model_path, merr);
        return NULL;
    }
    plant *p = calloc(1, sizeof *p);
    if (!p) {
        mj_deleteModel(m);
        snprintf(err, err_len, "out of memory");
        return NULL;
    }
    p->m = p->m_plain = m;
    snprintf(p->plain_file, sizeof p->plain_file, "%s", from);
    if (m->nq != (int)PLANT_NJ || m->nv != (int)PLANT_NJ || m->nu != (int)PLANT_NJ) {
        snprintf(err, err_len, "%s: expected 7 hinge joints and 7 motors, got nq %d nv %d nu %d",
                 model_path, m->nq, m->nv, m->nu);
        goto fail;
    }
    if (bind(p, m, model_path, err, err_len)) goto fail;
    const int pb = p->body[8];
    p->payload_mass0 = m->body_mass[pb];
    for (int i = 0; i < 3; i++) p->payload_inertia0[i] = m->body_inertia[3 * pb + i];
    /* No mjData yet: plant_reset makes one for the model its scenario runs on (a body-region
     * scenario never touches the plain model's, 3.3 MB mostly for the njmax-sized constraint
     * arrays, whose first-touch page faults were a millisecond of every such run's start). */
    scen_defaults(&p->sc);
    p->cull_on = 1;
    snprintf(p->body_path, sizeof p->body_path, "%.*s_body.xml", xml_stem_len(model_path),
             model_path);
    return p;
fail:
    mj_deleteData(p->d_plain);
    mj_deleteModel(m);
    free(p);
    return NULL;
}

void plant_close(plant *p)
{
    if (!p) return;
    mj_deleteData(p->d_plain);
    mj_deleteModel(p->m_plain);
    mj_deleteData(p->d_body);
    mj_deleteModel(p->m_body);
    free(p);
}

/* The model a scenario runs on: the plain one unless an obstacle is a body region (then the
 * variant with the surrogates, loaded on first use). Ids rebound when the model changes. */
static int select_model(plant *p, const scen_scenario *sc, char *err, size_t err_len)
{
    uint32_t mask = 0;
    for (uint32_t k = 0; k < sc->n_obst && k < SCEN_OBST_MAX; k++)
        if (sc->obst[k].shape != SCEN_SHAPE_NONE && sc->obst[k].body_region > 0) mask |= 1u << k;
    mjModel *want = p->m_plain;
    if (mask) {
        if (!p->m_body) {
            char merr[512] = "";
            mjModel *mb = load_model(p->body_path, p->body_file, sizeof p->body_file, merr,
                                     sizeof merr);
            if (!mb) {
                snprintf(err, err_len, "%s (body-region model): %s", p->body_path, merr);
                return -1;
            }
            mjData *db = mj_makeData(mb);
            if (!db) {
                mj_deleteModel(mb);
                snprintf(err, err_len, "mj_makeData failed");
                return -1;
            }
            p->m_body = mb;
            p->d_body = db;
            for (uint32_t k = 0; k < SCEN_OBST_MAX; k++)
                if (plant_body_bind(mb, k, &p->bslot[k], err, err_len)) return -1;
        }
        want = p->m_body;
    }
    if (want == p->m_plain && !p->d_plain) {
        p->d_plain = mj_makeData(p->m_plain);
        if (!p->d_plain) {
            snprintf(err, err_len, "mj_makeData failed");
            return -1;
        }
    }
    if (want != p->m) {
        if (bind(p, want, want == p->m_body ? p->body_path : "model", err, err_len)) return -1;
        p->m = want;
    }
    p->d = want == p->m_body ? p->d_body : p->d_plain;
    p->body_mask = mask;
    return 0;
}

/* World direction r in the frame of a body at orientation q (unit quaternion): R(q)^T r. */
static void to_local(const double q[4], const double r[3], double out[3])
{
    double qc[4] = {q[0], -q[1], -q[2], -q[3]};
    mju_rotVecQuat(out, r, qc);
}

/* Bounding radius of a primitive, as MuJoCo's compiler computes geom_rbound. */
static double geom_rbound(int type, const double size[3])
{
    switch (type) {
    case mjGEOM_SPHERE: return size[0];
    case mjGEOM_CAPSULE: return size[0] + size[1];
    case mjGEOM_CYLINDER: return sqrt(size[0] * size[0] + size[1] * size[1]);
    case mjGEOM_BOX: return sqrt(size[0] * size[0] + size[1] * size[1] + size[2] * size[2]);
    default: assert(0 && "geom_rbound: shape the scenario loader does not admit"); return 0.0;
    }
}

/* Intrinsic x-y-z Euler angles (deg) to a quaternion: q = qx * qy * qz. */
static void euler_xyz_to_quat(const double e_deg[3], double q[4])
{
    double acc[4] = {1, 0, 0, 0};
    for (int i = 0; i < 3; i++) {
        const double h = 0.5 * e_deg[i] * 0.017453292519943295;
        double qi[4] = {cos(h), 0, 0, 0}, r[4];
        qi[1 + i] = sin(h);
        mju_mulQuat(r, acc, qi);
        mju_copy4(acc, r);
    }
    mju_copy4(q, acc);
}

/* Position of obstacle k at time t: piecewise-linear path, held before the first and after the
 * last point; static obstacles stay at pos_m. */
static void obstacle_pos(const scen_obstacle *o, double t_s, double pos[3])
{
    if (o->n_path == 0u) {
        mju_copy3(pos, o->pos_m);
        return;
    }
    const scen_path_point *a = &o->path[0];
    if (t_s <= a->t_s || o->n_path == 1u) {
        mju_copy3(pos, a->pos_m);
        return;
    }
    for (uint32_t i = 1; i < o->n_path; i++) {
        const scen_path_point *b = &o->path[i];
        if (t_s < b->t_s) {
            const double s = (t_s - a->t_s) / (b->t_s - a->t_s);
            for (int k = 0; k < 3; k++) pos[k] = a->pos_m[k] + s * (b->pos_m[k] - a->pos_m[k]);
            return;
        }
        a = b;
    }
    mju_copy3(pos, a->pos_m);
}

static void move_obstacles(plant *p, double t_s)
{
    for (uint32_t k = 0; k < p->sc.n_obst; k++)
        if (p->sc.obst[k].shape != SCEN_SHAPE_NONE)
            obstacle_pos(&p->sc.obst[k], t_s, p->d->mocap_pos + 3 * p->obs_mocap[k]);
}

int plant_reset(plant *p, const scen_scenario *sc, char *err, size_t err_len)
{
    mjModel *m = p->m;
    for (uint32_t j = 0; j < PLANT_NJ; j++) {
        const int jid = m->actuator_trnid[2 * p->act[j]];
        const double lo = m->jnt_range[2 * jid], hi = m->jnt_range[2 * jid + 1];
        if (!(sc->q0_rad[j] >= lo && sc->q0_rad[j] <= hi)) {
            snprintf(err, err_len, "[robot] q0_deg: A%u = %g deg outside the joint range [%g, %g]",
                     (unsigned)j + 1u, sc->q0_rad[j] * 57.29577951308232, lo * 57.29577951308232,
                     hi * 57.29577951308232);
            return -1;
        }
    }
    if (select_model(p, sc, err, err_len)) return -1;
    m = p->m;
    p->sc = *sc;

    /* The payload the controller does not know about. */
    const int pb = p->body[8];
    m->body_mass[pb] = sc->payload_mass_kg;
    for (int i = 0; i < 3; i++) {
        m->body_ipos[3 * pb + i] = sc->payload_com_m[i];
        m->body_inertia[3 * pb + i] = p->payload_mass0 > 0.0
                                          ? p->payload_inertia0[i] * sc->payload_mass_kg /
                                                p->payload_mass0
                                          : 0.0;
    }

    /* Obstacle slots: used ones get shape, size and collision; the rest are switched off. */
    int32_t geoms[SCEN_OBST_MAX];
    double mats[SCEN_OBST_MAX];
    uint32_t n_active = 0;
    for (uint32_t k = 0; k < SCEN_OBST_MAX; k++) {
        const int g = p->obs_geom[k];
        const scen_obstacle *o = &sc->obst[k];
        const bool body = (p->body_mask >> k) & 1u;
        const bool used = k < sc->n_obst && o->shape != SCEN_SHAPE_NONE && !body;
        if (p->m == p->m_body && !body) plant_body_disable(m, &p->bslot[k]);
        if (body) { /* the surrogate's skin takes the obstacle's shape; obs<k> stays off */
            const plant_body_slot *bs = &p->bslot[k];
            double q[4], dir[3], loc[3];
            euler_xyz_to_quat(o->euler_deg, q);
            mju_copy3(dir, o->recoil_dir);
            mju_normalize3(dir);
            to_local(q, dir, loc);
            plant_body_configure(m, bs, &BODY_REGIONS[o->body_region - 1],
                                 o->contact == SCEN_CONTACT_CLAMPED, loc);
            const int sg = bs->skin_geom;
            m->geom_type[sg] = o->shape;
            for (int i = 0; i < 3; i++) m->geom_size[3 * sg + i] = o->size_m[i];
            m->geom_rbound[sg] = geom_rbound(o->shape, o->size_m);
            geoms[n_active] = sg;
            mats[n_active] = o->material;
            n_active++;
        }
        m->geom_contype[g] = 0;
        m->geom_conaffinity[g] = used ? 1 : 0;
        m->geom_group[g] = used ? 1 : 5;
        if (used) {
            m->geom_type[g] = o->shape;
            for (int i = 0; i < 3; i++) m->geom_size[3 * g + i] = o->size_m[i];
            m->geom_rbound[g] = geom_rbound(o->shape, o->size_m);
            /* the obstacle alone sets the contact's softness: MuJoCo mixes the two geoms'
             * solref by solmix weight, and the robot's geoms weigh 1 */
            m->geom_solref[mjNREF * g] = o->solref[0];
            m->geom_solref[mjNREF * g + 1] = o->solref[1];
            m->geom_solmix[g] = 1e6;
            geoms[n_active] = g;
            mats[n_active] = o->material;
            n_active++;
        }
    }
    sens_set_obstacles(&p->sm, n_active, geoms, mats);
    plant_cull_build(&p->cull, m, p->qadr);

    mjData *d = p->d;
    g_mj_warning[0] = '\0'; /* a warning from here on is this scenario's */
    mj_setConst(m, d); /* derived model constants after the payload change (uses d as scratch) */
    mj_resetData(m, d);
    for (uint32_t k = 0; k < SCEN_OBST_MAX; k++) {
        const bool body = (p->body_mask >> k) & 1u;
        const bool used = k < sc->n_obst && sc->obst[k].shape != SCEN_SHAPE_NONE && !body;
        if (p->m == p->m_body) {
            const plant_body_slot *bs = &p->bslot[k];
            double *ap = d->mocap_pos + 3 * bs->anchor_mocap;
            if (body) {
                mju_copy3(ap, sc->obst[k].pos_m);
                euler_xyz_to_quat(sc->obst[k].euler_deg, d->mocap_quat + 4 * bs->anchor_mocap);
                plant_body_hold_gravity(m, d, bs);
            } else {
                ap[0] = 0.0, ap[1] = 0.0, ap[2] = -10.0;
            }
        }
        double *mp = d->mocap_pos + 3 * p->obs_mocap[k];
        if (used) {
            obstacle_pos(&sc->obst[k], 0.0, mp);
            euler_xyz_to_quat(sc->obst[k].euler_deg, d->mocap_quat + 4 * p->obs_mocap[k]);
        } else {
            mp[0] = 0.0, mp[1] = 0.0, mp[2] = -10.0; /* parked below the floor, out of reach */
        }
    }
    for (uint32_t j = 0; j < PLANT_NJ; j++) d->qpos[p->qadr[j]] = sc->q0_rad[j];
    m->opt.disableflags &= ~mjDSBL_CONTACT;
    mj_forward(m, d);
    plant_cull_mark(&p->cull, d);

    xrng_seed(&p->rng_tau, sc->seed, RNG_STREAM_TAU);
    sens_reset(&p->sd, sc->seed);
    stim_enc_reset(&p->enc);
    memset(&p->st, 0, sizeof p->st);
    memset(&p->ct, 0, sizeof p->ct);
    memset(&p->stats, 0, sizeof p->stats);
    /* mj_resetData cleared MuJoCo's counts: the reset's own warnings are counted next step */
    p->mj_warnings_seen = 0;
    p->ct.link = -1;
    p->ct.world = PLANT_WORLD_NONE;
    for (uint32_t j = 0; j < PLANT_NJ; j++) {
        p->st.q_rad[j] = d->qpos[p->qadr[j]];
        /* at rest the torque sensors read what holds the arm against gravity */
        p->st.tau_msr_nm[j] = d->qfrc_bias[p->dofadr[j]];
    }
    return 0;
}

void plant_apply_torque(plant *p, const double tau_cmd_nm[PLANT_NJ])
{
    for (uint32_t j = 0; j < PLANT_NJ; j++) {
        double t = tau_cmd_nm[j];
        if (!isfinite(t)) {
            p->stats.bad_commands++;
            t = 0.0;
        } else if (fabs(t) > p->tau_max[j]) {
            p->stats.saturations[j]++;
            t = copysign(p->tau_max[j], t);
        }
        p->d->ctrl[p->act[j]] = t;
    }
}

/* Link index 0..8 of a robot body, -1 for anything else. */
static int32_t robot_link(const plant *p, int body)
{
    for (uint32_t l = 0; l < PLANT_LINKS; l++)
        if (p->body[l] == body) return (int32_t)l;
    return -1;
}

static int32_t world_of(const plant *p, int geom)
{
    for (uint32_t k = 0; k < SCEN_OBST_MAX; k++)
        if (p->obs_geom[k] == geom || (((p->body_mask >> k) & 1u) && p->bslot[k].skin_geom == geom))
            return (int32_t)k;
    return PLANT_WORLD_FLOOR; /* the only other world geom */
}

/* After one physics step: contact summary and external torques, from the contacts and
 * constraint forces that step computed (consistent with the pre-integration kinematics). */
static void measure_contacts(plant *p, double dt_s)
{
    const mjModel *m = p->m;
    mjData *d = p->d;
    /* nv: the arm's 7, and the surrogates' after them in the body-region model */
    mjtNum qfrc_ext[PLANT_NV_MAX] = {0};
    assert(m->nv <= (int)PLANT_NV_MAX);
    double fmax = 0.0, fsum = 0.0;
    uint32_t n = 0;
    for (int i = 0; i < d->ncon; i++) {
        const mjContact *c = &d->contact[i];
        const int b1 = m->geom_bodyid[c->geom1], b2 = m->geom_bodyid[c->geom2];
        const int32_t l1 = robot_link(p, b1), l2 = robot_link(p, b2);
        if ((l1 >= 0) == (l2 >= 0))
            continue; /* world-world (never, by contype) or robot-robot (never) */
        mjtNum f6[6], fw[3];
        mj_contactForce(m, d, i, f6);
        /* contact frame rows: normal, tangent 1, tangent 2; f6 acts on geom2, from geom1 */
        mju_mulMatTVec(fw, c->frame, f6, 3, 3);
        if (l1 >= 0) mju_scl3(fw, fw, -1.0); /* the robot is geom1: it feels the opposite force */
        const int rbody = l1 >= 0 ? b1 : b2;
        const mjtNum zero3[3] = {0, 0, 0};
        mjtNum pos[3];
        mju_copy3(pos, c->pos);
        mj_applyFT(m, d, fw, zero3, pos, rbody, qfrc_ext);
        const double f = mju_norm3(fw);
        const int32_t w = world_of(p, l1 >= 0 ? c->geom2 : c->geom1);
        /* a body region's force is its spring's, added once below (the load cell) */
        if (w < 0 || !((p->body_mask >> w) & 1u)) fsum += f;
        n++;
        if (f >= fmax) {
            fmax = f;
            mju_copy3(p->ct.point_m, c->pos);
            p->ct.link = l1 >= 0 ? l1 : l2;
            p->ct.world = w;
        }
    }
    double fbody = 0.0;
    for (uint32_t k = 0; k < SCEN_OBST_MAX; k++)
        if ((p->body_mask >> k) & 1u) fbody += fabs(plant_body_spring_force(m, d, &p->bslot[k]));
    fsum += fbody;
    p->ct.body_force_n = fbody;
    if (fbody > p->ct.body_peak_force_n) p->ct.body_peak_force_n = fbody;
    if (n == 0u) {
        p->ct.link = -1;
        p->ct.world = PLANT_WORLD_NONE;
    }
    p->ct.n_points = n;
    p->ct.force_n = fsum;
    p->ct.impulse_ns += fsum * dt_s;
    if (fsum > p->ct.peak_force_n) p->ct.peak_force_n = fsum;
    for (uint32_t j = 0; j < PLANT_NJ; j++) p->st.tau_ext_nm[j] = qfrc_ext[p->dofadr[j]];
}

/* Joint torque sensors sit between gearbox and link: they read the motor torque less what
 * the drive loses to friction and damping and what accelerates the rotor (armature). */
static void measure_torques(plant *p)
{
    const mjModel *m = p->m;
    const mjData *d = p->d;
    mjtNum fric[PLANT_NJ] = {0};
    for (int i = 0; i < d->nefc; i++)
        if (d->efc_type[i] == mjCNSTR_FRICTION_DOF) fric[d->efc_id[i]] += d->efc_force[i];
    for (uint32_t j = 0; j < PLANT_NJ; j++) {
        const int v = p->dofadr[j];
        p->st.tau_msr_nm[j] = d->qfrc_actuator[v] + d->qfrc_passive[v] + fric[v] -
                              m->dof_armature[v] * d->qacc[v] +
                              p->sc.tau_noise_nm * xrng_gauss(&p->rng_tau);
    }
}

/* Collision detection only where a contact is possible (sim/plant/plant_cull.h); no cull while
 * a body region is in the scene: its skin moves on its own joints, which the cull's motion bound
 * (the arm's) does not cover. Decided before the position stage, which reads the flag. */
static void choose_collision(plant *p, mjModel *m, const mjData *d)
{
    if (!p->cull_on || p->body_mask || plant_cull_contact_possible(&p->cull, m, d)) {
        m->opt.disableflags &= ~mjDSBL_CONTACT;
    } else {
        m->opt.disableflags |= mjDSBL_CONTACT;
        p->stats.collision_skips++;
    }
}

/* MuJoCo 2.2's mj_step1 is mj_checkPos, mj_checkVel, mj_fwdPosition (mj_kinematics, mj_comPos,
 * mj_camlight, mj_tendon, mj_crb, mj_factorM, mj_collision, mj_makeConstraint,
 * mj_transmission, mj_projectConstraint), mj_sensorPos, mj_energyPos, mj_fwdVelocity,
 * mj_sensorVel, mj_energyVel, mjcb_control. position_head and position_tail are that, in the
 * same order, cut after mj_kinematics: the sensor models need only the kinematics (site and
 * geom frames), which nothing after it writes. Only MuJoCo's stage timers (mjcb_time) miss
 * these stages. */
static void position_head(const mjModel *m, mjData *d)
{
    mj_checkPos(m, d);
    mj_checkVel(m, d);
    mj_kinematics(m, d);
}

static void position_tail(const mjModel *m, mjData *d)
{
    mj_comPos(m, d);
    mj_camlight(m, d);
    mj_tendon(m, d);
    mj_crb(m, d);
    mj_factorM(m, d);
    mj_collision(m, d);
    mj_makeConstraint(m, d);
    mj_transmission(m, d);
    mj_projectConstraint(m, d);
    mj_sensorPos(m, d);
    mj_energyPos(m, d);
    mj_fwdVelocity(m, d);
    mj_sensorVel(m, d);
    mj_energyVel(m, d);
    if (mjcb_control) mjcb_control(m, d);
}

/* mj_step split in two (Euler): mj_step1 (positions, velocities, collisions) already ran at this
 * state, at the end of the previous step or at reset; mj_step2 applies the held torque command
 * and integrates; mj_step1 at the new state then gives what the sensors see and what the
 * getters report, and is the first half of the next step. Same physics as mj_step, without a
 * second kinematics pass for the sensors. */
void plant_step_dynamics(plant *p)
{
    mjModel *m = p->m;
    mjData *d = p->d;
    for (uint32_t s = 0; s < PLANT_SUBSTEPS; s++) {
        mj_step2(m, d);
        measure_contacts(p, m->opt.timestep);
        if (s + 1 == PLANT_SUBSTEPS) measure_torques(p);
        move_obstacles(p, d->time);
        choose_collision(p, m, d);
        if (s + 1 == PLANT_SUBSTEPS) break; /* the last substep's mj_step1: sense and finish */
        mj_step1(m, d);
        plant_cull_mark(&p->cull, d);
    }
    p->stats.steps++;
    p->st.t_s = (double)p->stats.steps * (PLANT_DT_US * 1e-6);
    for (uint32_t j = 0; j < PLANT_NJ; j++) {
        p->st.q_rad[j] = d->qpos[p->qadr[j]];
        p->st.qd_rad_s[j] = d->qvel[p->dofadr[j]];
    }
}

void plant_step_sense(plant *p)
{
    position_head(p->m, p->d);
    sens_process(&p->sd, &p->sm, &p->sc.sens, p->m, p->d, PLANT_DT_US);
}

void plant_step_finish(plant *p)
{
    position_tail(p->m, p->d);
    plant_cull_mark(&p->cull, p->d);
    note_warnings(p, p->d);
}

void plant_step(plant *p)
{
    plant_step_dynamics(p);
    plant_step_sense(p);
    plant_step_finish(p);
}

void plant_set_contact_cull(plant *p, int on)
{
    p->cull_on = on != 0;
}
void plant_get_state(const plant *p, plant_state *st)
{
    *st = p->st;
}
void plant_get_contact(const plant *p, plant_contact *c)
{
    *c = p->ct;
}
void plant_get_stats(const plant *p, plant_stats *s)
{
    *s = p->stats;
}

void plant_torque_limits(const plant *p, double tau_max_nm[PLANT_NJ])
{
    for (uint32_t j = 0; j < PLANT_NJ; j++) tau_max_nm[j] = p->tau_max[j];
}

const mjModel *plant_mj_model(const plant *p)
{
    return p->m;
}
const mjData *plant_mj_data(const plant *p)
{
    return p->d;
}
const sens_data *plant_sensors(const plant *p)
{
    return &p->sd;
}
bool plant_next_step_samples(const plant *p)
{
    return sens_will_sample(&p->sd, &p->sc.sens, PLANT_DT_US);
}
const sens_model *plant_sensor_model(const plant *p)
{
    return &p->sm;
}

uint32_t plant_stimulus(plant *p, stim_frame out[STIM_FRAMES_MAX])
{
    return stim_enc_frames(&p->enc, &p->sd, &p->sm, p->sd.t_us, out);
}

int plant_mj_link_body(const plant *p, uint32_t link)
{
    assert(link < PLANT_LINKS);
    return p->body[link];
}

int plant_mj_flange_site(const plant *p)
{
    return p->flange_site;
}

int plant_mj_obstacle_geom(const plant *p, uint32_t slot)
{
    assert(slot < SCEN_OBST_MAX);
    return p->obs_geom[slot];
}
