#include "sim/rig/rig_world.h"

#include <string.h>

#include "sim/plant/plant_mujoco.h"
#include "sim/rig/plant_thread.h"

_Static_assert(WORLD_NJ == PLANT_NJ, "the world's joints are the plant's");
_Static_assert(WORLD_DT_US == PLANT_DT_US, "one world step is one plant step");
_Static_assert(WORLD_CONTACT_NONE == PLANT_WORLD_NONE && WORLD_CONTACT_FLOOR == PLANT_WORLD_FLOOR,
               "contact codes");

typedef struct {
    plant *p;
    stim_sink sink;
    int has_sink;
    int pending; /* a step's samples not yet handed to the sink (none: nothing to hand) */
    int threaded;
    plant_thread pt;         /* threaded: the thread that steps p */
    double tau_nm[WORLD_NJ]; /* threaded: the command for the next step */
} rig_world_ctx;

/* Threaded: wait until the step in flight has done the part whose results the caller reads. */
static void wait_for(rig_world_ctx *r, plant_thread_part part)
{
    if (r->threaded) plant_thread_wait(&r->pt, part);
}

static rig_world_ctx g_rig;

/* The plant's state, and, first thing in the cycle as before the world boundary existed, what
 * the sensors sampled in the step that ended to the nodes, stamped with that plant time: the
 * stimulus bus then carries plant time t while the host's cycle t runs (tools/hil-faults
 * places its steps by it). Threaded, a step that sampled nothing (most: the sensors sample at
 * 50 and 200 Hz) is not waited for past its dynamics. */
static world_status get_state(void *ctx, world_state *st)
{
    rig_world_ctx *r = ctx;
    wait_for(r, PT_DYNAMICS);
    plant_state ps;
    plant_get_state(r->p, &ps);
    st->t_s = ps.t_s;
    memcpy(st->q_rad, ps.q_rad, sizeof st->q_rad);
    memcpy(st->qd_rad_s, ps.qd_rad_s, sizeof st->qd_rad_s);
    memcpy(st->tau_msr_nm, ps.tau_msr_nm, sizeof st->tau_msr_nm);
    memcpy(st->tau_ext_nm, ps.tau_ext_nm, sizeof st->tau_ext_nm);
    if (!r->has_sink || !r->pending) return WORLD_OK;
    r->pending = 0;
    wait_for(r, PT_SENSED);
    /* the sensor models' clock: the plant time of the step that ended (plant_stats would wait
     * for the whole step) */
    const uint64_t t_us = plant_sensors(r->p)->t_us;
    return r->sink.put(r->sink.ctx, plant_sensors(r->p), plant_sensor_model(r->p), t_us) == 0
               ? WORLD_OK
               : WORLD_ERROR;
}

static void apply_torque(void *ctx, const double tau_nm[WORLD_NJ])
{
    rig_world_ctx *r = ctx;
    if (r->threaded)
        memcpy(r->tau_nm, tau_nm, sizeof r->tau_nm); /* applied on the plant thread */
    else
        plant_apply_torque(r->p, tau_nm);
}

static world_status step(void *ctx)
{
    rig_world_ctx *r = ctx;
    wait_for(r, PT_DONE); /* the plant's data is its own again: its sensor schedule */
    r->pending = plant_next_step_samples(r->p); /* its samples go out with the next get_state */
    if (r->threaded)
        plant_thread_step(&r->pt, r->tau_nm);
    else
        plant_step(r->p);
    return WORLD_OK;
}

static void get_truth(void *ctx, world_truth *t)
{
    rig_world_ctx *r = ctx;
    wait_for(r, PT_DYNAMICS);
    plant_contact pc;
    plant_get_contact(r->p, &pc);
    t->n_points = pc.n_points;
    t->force_n = pc.force_n;
    t->peak_force_n = pc.peak_force_n;
    t->impulse_ns = pc.impulse_ns;
    memcpy(t->point_m, pc.point_m, sizeof t->point_m);
    t->link = pc.link;
    t->world = pc.world;
}

static void get_stats(void *ctx, world_stats *s)
{
    rig_world_ctx *r = ctx;
    wait_for(r, PT_DONE);
    plant_stats ps;
    plant_get_stats(r->p, &ps);
    s->steps = ps.steps;
    memcpy(s->saturations, ps.saturations, sizeof s->saturations);
    s->bad_commands = ps.bad_commands;
    s->physics_warnings = ps.physics_warnings;
    s->first_warning_t_s = ps.first_warning_t_s;
    _Static_assert(sizeof s->first_warning == sizeof ps.first_warning, "warning text room");
    memcpy(s->first_warning, ps.first_warning, sizeof s->first_warning);
    s->collision_skips = ps.collision_skips;
}

static void close_world(void *ctx)
{
    rig_world_ctx *r = ctx;
    if (r->threaded) plant_thread_stop(&r->pt);
    r->threaded = 0;
}

int rig_world_open(world *w, plant *p, const stim_sink *sink, int own_thread)
{
    memset(&g_rig, 0, sizeof g_rig);
    g_rig.p = p;
    if (sink) {
        g_rig.sink = *sink;
        g_rig.has_sink = 1;
    }
    if (own_thread) {
        const int rc = plant_thread_start(&g_rig.pt, p);
        if (rc) return rc;
        g_rig.threaded = 1;
    }
    *w = (world){.ctx = &g_rig,
                 .get_state = get_state,
                 .apply_torque = apply_torque,
                 .step = step,
                 .get_truth = get_truth,
                 .get_stats = get_stats,
                 .close = close_world};
    return 0;
}
