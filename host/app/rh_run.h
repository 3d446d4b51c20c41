/* rh_run: robot-host's run, in named steps, against its two interfaces only: the world
 * (host/world/world.h: joint state in, torques out) and the cuff bus (host/app/cuffbus.h).
 * It sees no simulator and no scenario file; robot_host_main.c composes what it runs on.
 *
 * One control cycle (rh_run_cycle, every WORLD_DT_US of plant time):
 *   1. pacing (real time: sleep, then spin, to the slot; rt_pace.h) and the world's state;
 *   2. every SYNC period: SYNC on the cuff bus, the nodes' answers taken off it (host/canrx),
 *      and in HIL lockstep the bounded wait for the frames the SYNC asked for;
 *   3. the supervisor: a cuff whose data cannot be trusted makes its link count as touching;
 *      its events and the NMT master's commands go out;
 *   4. the controller (host/ctrl): perception -> reactive QP -> variable impedance + tank;
 *   5. the torques to the world, one world step; telemetry.
 * Nothing here allocates; every loop is bounded.
 */
#ifndef HOST_APP_RH_RUN_H
#define HOST_APP_RH_RUN_H

#include <signal.h>
#include <stdint.h>

#include "host/app/cuffbus.h"
#include "host/app/nmt_master.h"
#include "host/app/publish.h"
#include "host/app/rt_pace.h"
#include "host/app/rx_clock.h"
#include "host/app/stats.h"
#include "host/app/telem.h"
#include "host/canrx/canrx.h"
#include "host/canrx/cantx.h"
#include "host/ctrl/ctrl.h"
#include "host/supervisor/supervisor.h"
#include "host/world/world.h"

#define RH_SYNC_PERIOD_US 10000u /* proto/cuff.dbc: 100 Hz sensor cycle */

typedef struct {
    int realtime;                 /* pace at 1 kHz on the wall clock */
    int lockstep_wait;            /* HIL lockstep: each SYNC waits for its answers */
    uint32_t lockstep_timeout_ms; /* wall-time bound of one such wait */
    uint32_t spin_us;             /* real time: spin margin before each slot (0: sleep only) */
    rx_clock clock;               /* the receive side's clock (rx_clock.h) */
    int measure_s2t;              /* sensor-to-torque latency is meaningful (HIL) */
    int progress;                 /* a progress line on stderr */
    const char *name;             /* for the progress line */
    double duration_s;
} rh_run_settings;

typedef struct {
    rh_run_settings set;
    const ctrl_settings *cs;
    world *w;
    const cuffbus *bus;
    telem *tm;
    volatile sig_atomic_t *stop;

    ctrl_model cm;
    ctrl_data cd;
    ctrl_in in;
    ctrl_out out;
    canrx_config rxc;
    canrx_state rx;
    cantx_state tx;
    supervisor sup;
    nmt_master nmt;
    app_stats stats;
    rt_pace_settings pace_set;
    rt_pace pace;

    world_state ws;
    world_truth wt;
    uint32_t sync_cycle;
    uint64_t newest_prox_us;
    uint64_t wall0_us, last_start_us;
    int world_failed; /* the last world step reported a failure */
} rh_run;

/* Everything the run needs before bring-up: receive side, supervisor, NMT master, stats. The
 * controller (r->cm, r->cd) is initialised by the caller (it needs the task plan). */
void rh_run_init(rh_run *r, const rh_run_settings *s, const ctrl_settings *cs, world *w,
                 const cuffbus *bus, telem *tm, volatile sig_atomic_t *stop);
/* From the first cycle on: the pacing's clock starts and retry periods count from here. */
void rh_run_start(rh_run *r);
/* One control cycle k (plant time k * WORLD_DT_US). */
void rh_run_cycle(rh_run *r, uint64_t k);

#endif
