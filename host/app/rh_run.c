/* rh_run.c: see rh_run.h. */
#include "host/app/rh_run.h"

#include <stdio.h>
#include <string.h>

#include "cuff.h"
#include "cuff_desc.h"
#include "host/app/mono_clock.h"
#include "host/app/rx_drain.h"

_Static_assert(RH_SYNC_PERIOD_US % WORLD_DT_US == 0, "SYNC on a cycle boundary");

void rh_run_init(rh_run *r, const rh_run_settings *s, const ctrl_settings *cs, world *w,
                 const cuffbus *bus, telem *tm, volatile sig_atomic_t *stop)
{
    r->set = *s;
    r->cs = cs;
    r->w = w;
    r->bus = bus;
    r->tm = tm;
    r->stop = stop;
    canrx_config_init(&r->rxc);
    canrx_reset(&r->rxc, &r->rx);
    cantx_reset(&r->tx);
    sup_settings sups;
    sup_settings_default(&sups);
    sup_init(&r->sup, &sups);
    nmt_master_init(&r->nmt);
    app_stats_init(&r->stats);
    r->stats.spin_us = s->spin_us;
    r->stats.rt_cpu = -1;
    memset(&r->in, 0, sizeof r->in);
    r->sync_cycle = 0;
    r->newest_prox_us = 0;
    r->world_failed = 0;
}

void rh_run_start(rh_run *r)
{
    nmt_master_init(&r->nmt); /* the run's clock starts: retry periods from here */
    rt_pace_settings_default(&r->pace_set, 1000u * (uint64_t)WORLD_DT_US,
                             1000u * (uint64_t)r->set.spin_us);
    rt_pace_init(&r->pace, rt_clock_monotonic.now_ns(rt_clock_monotonic.ctx));
    r->wall0_us = app_mono_us();
    r->last_start_us = 0;
}

/* A bus write or the world failed: the supervisor's bus_error, published at once. */
static void bus_error(rh_run *r, uint64_t t_us, const char *what)
{
    sup_bus_error(&r->sup, t_us, what);
    publish_sup_events(r->tm, &r->sup);
}

static int all_answered(const rh_run *r, uint64_t now_us)
{
    for (uint32_t i = 0; i < r->rxc.node_count; i++) {
        if (r->rx.node[i].expected && sup_awaited(&r->sup, &r->rx, i, now_us) &&
            !canrx_cycle_complete(&r->rxc, &r->rx, i))
            return 0;
    }
    return 1;
}

/* HIL lockstep: after a SYNC, wait (bounded, wall time) until every node that is awaited has
 * answered; frames carry the cycle's plant time whenever they come. */
static void lockstep_wait(rh_run *r, uint64_t t_us)
{
    const uint64_t until = app_mono_us() + 1000u * (uint64_t)r->set.lockstep_timeout_ms;
    while (!all_answered(r, t_us) && !*r->stop) {
        const uint64_t now = app_mono_us();
        if (now >= until) break;
        r->bus->wait(r->bus->ctx, (uint32_t)(until - now));
        rx_drain(r->bus, &r->rxc, &r->rx, r->set.clock, t_us, &r->newest_prox_us);
    }
}

/* Step 2: SYNC when due, the bus's time passes, its frames are taken. */
static void cuff_bus_cycle(rh_run *r, uint64_t t_us)
{
    int sync_sent = 0;
    if (t_us % RH_SYNC_PERIOD_US == 0) {
        canrx_frame f;
        cantx_sync(&r->rxc, &r->tx, r->sync_cycle, &f);
        canrx_sync(&r->rxc, &r->rx, r->sync_cycle, rx_clock_now(r->set.clock, t_us));
        if (r->bus->send(r->bus->ctx, &f) != CUFFBUS_OK)
            bus_error(r, t_us, "SYNC write failed");
        else
            sync_sent = 1;
        r->sync_cycle++;
    }
    r->bus->advance(r->bus->ctx, WORLD_DT_US);
    rx_drain(r->bus, &r->rxc, &r->rx, r->set.clock, t_us, &r->newest_prox_us);
    /* No wait when the SYNC did not go out (bus down): no frame will answer it. */
    if (r->set.lockstep_wait && sync_sent) lockstep_wait(r, t_us);
}

/* The newest module readings of the cuff bus as perception wants them. */
static void readings_from_canrx(const canrx_state *st, perc_reading rd[PERC_NMOD])
{
    uint32_t k = 0;
    for (uint32_t c = 0; c < CUFF_COUNT; c++) {
        for (uint32_t m = 0; m < CUFF_DESC[c].module_count && k < PERC_NMOD; m++, k++) {
            const canrx_module *cm = &st->node[c].module[m];
            rd[k].tof_valid = (uint8_t)(cm->seen &&
                                        cm->tof_status == CUFF_PROX_N1_P0_M0_STATUS_VALID_CHOICE);
            rd[k].tof_range_m = 1e-3 * (double)cm->range_mm;
            rd[k].cap_active = (uint8_t)(cm->seen && cm->cap);
        }
    }
}

/* Step 3: what the supervisor makes of the bus, and the nodes brought back when they fell. */
static void supervise(rh_run *r, uint64_t t_us)
{
    const uint64_t now = rx_clock_now(r->set.clock, t_us);
    memcpy(r->in.q_rad, r->ws.q_rad, sizeof r->in.q_rad);
    memcpy(r->in.qd_rad_s, r->ws.qd_rad_s, sizeof r->in.qd_rad_s);
    r->in.t_us = t_us;
    readings_from_canrx(&r->rx, r->in.rd);
    memset(r->in.link_forced_near, 0, sizeof r->in.link_forced_near);
    sup_step(&r->sup, &r->rxc, &r->rx, r->bus->dropped(r->bus->ctx), t_us, now,
             r->in.link_forced_near);
    publish_sup_events(r->tm, &r->sup);
    r->in.speed = r->sup.speed;
    /* A node that rebooted or fell to FAULT during the run is brought back; retry periods on
     * the clock the heartbeats are stamped with. */
    nmt_cmd cmds[CUFF_COUNT];
    const uint32_t n_cmd = nmt_master_step(&r->nmt, &r->rxc, &r->rx, now, cmds);
    for (uint32_t c = 0; c < n_cmd; c++) {
        canrx_frame f;
        if (cantx_cmd(&r->rxc, &r->tx, cmds[c].node_id, cmds[c].cmd, &f) != CANTX_OK ||
            r->bus->send(r->bus->ctx, &f) != CUFFBUS_OK)
            bus_error(r, t_us, "node command write failed");
    }
}

void rh_run_cycle(rh_run *r, uint64_t k)
{
    const uint64_t t_us = k * WORLD_DT_US;
    /* 1. pacing: sleep (then spin, with a margin) to the slot's start; missed slots re-anchor.
     * t_ns: the phase boundaries (stats.h), on the clock every other stamp here reads
     * (mono_clock.h: app_mono_us is app_mono_ns / 1000), so each instant is read once. */
    uint64_t t_ns[APP_PHASES + 1];
    uint64_t start, sched_us = 0;
    float jitter_us = 0.0f;
    if (r->set.realtime) {
        const rt_wake wk = rt_pace_wait(&r->pace, &r->pace_set, &rt_clock_monotonic);
        start = wk.wake_ns / 1000u;
        sched_us = wk.sched_ns / 1000u;
        jitter_us = (float)wk.jitter_us;
        r->stats.missed_slots += wk.missed_slots;
        t_ns[0] = app_mono_ns();
    } else {
        t_ns[0] = app_mono_ns();
        start = t_ns[0] / 1000u;
    }
    const float cycle_us = r->last_start_us ? (float)(start - r->last_start_us) : 0.0f;
    r->last_start_us = start;
    if (r->w->get_state(r->w->ctx, &r->ws) != WORLD_OK || r->world_failed)
        bus_error(r, t_us, "stimulus write failed"); /* the sim rig's, for the nodes */

    /* 2., 3. */
    cuff_bus_cycle(r, t_us);
    supervise(r, t_us);
    t_ns[APP_PHASE_BUS + 1] = app_mono_ns();

    /* 4. the controller */
    ctrl_step(&r->cm, r->cs, &r->cd, &r->in, &r->out, WORLD_DT_US);
    t_ns[APP_PHASE_CTRL + 1] = app_mono_ns();

    /* 5. the world, telemetry */
    r->w->apply_torque(r->w->ctx, r->out.tau_nm);
    const uint64_t applied = app_mono_us();
    r->world_failed = r->w->step(r->w->ctx) != WORLD_OK;
    r->w->get_truth(r->w->ctx, &r->wt);
    t_ns[APP_PHASE_PLANT + 1] = app_mono_ns();

    cuffsafe_cycle_t cy = {
        .utime = (int64_t)t_us,
        .mono_us = (int64_t)start,
        .cycle_us = cycle_us,
        /* whole microseconds, as cycle_t has always counted them */
        .compute_us = (float)(t_ns[APP_PHASE_CTRL + 1] / 1000u - t_ns[APP_PHASE_BUS + 1] / 1000u),
        .jitter_us = jitter_us,
        .sensor_to_torque_us = r->newest_prox_us && r->set.measure_s2t
                                   ? (float)(applied - r->newest_prox_us)
                                   : 0.0f,
        /* overrun: this cycle's work ran past the next cycle's scheduled start */
        .overrun = r->set.realtime && app_mono_us() > sched_us + WORLD_DT_US};
    app_stats_cycle(&r->stats, &cy, r->set.realtime);
    publish_cycle(r->tm, r->cs, &r->cd, &r->ws, &r->wt, &r->out, &r->rx, &r->sup, &cy, t_us, k);
    t_ns[APP_PHASE_TELEM + 1] = app_mono_ns();
    app_stats_phases(&r->stats, t_ns);
    if (r->set.progress && k % 1000 == 0) {
        const double wall = 1e-6 * (double)(app_mono_us() - r->wall0_us);
        fprintf(stderr, "\rrobot-host: %s %.1f / %.1f s plant time, %.1fx real time ", r->set.name,
                1e-6 * (double)t_us, r->set.duration_s,
                wall > 0 ? 1e-6 * (double)t_us / wall : 0.0);
    }
}
