/* robot-host: the running system. The MuJoCo plant, the cuff nodes' stimulus, the cuff bus
 * (SIL in-process or HIL on SocketCAN), the 1 kHz controller and LCM telemetry.
 *
 * One control cycle (every PLANT_DT_US of plant time):
 *   1. read the plant (q, qdot); hand the sensor samples the plant took to the nodes;
 *   2. every SYNC period: send SYNC on the cuff bus; (lockstep) wait, bounded, for the frames
 *      it asks for; check and decode whatever arrived (host/canrx);
 *   3. supervisor: a cuff whose data cannot be trusted makes its link count as touching;
 *   4. controller (host/ctrl): perception -> reactive QP -> variable impedance + tank;
 *   5. apply the torques, step the plant; publish telemetry.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include "cuff_desc.h"
#include "host/app/app_config.h"
#include "host/app/bringup.h"
#include "host/app/cuffbus.h"
#include "host/app/hil_bus.h"
#include "host/app/mono_clock.h"
#include "host/app/nmt_master.h"
#include "host/canrx/cantx.h"
#include "host/app/publish.h"
#include "host/app/rt_pace.h"
#include "host/app/rx_drain.h"
#include "host/app/sil_bus.h"
#include "host/app/supervisor.h"
#include "host/app/stats.h"
#include "host/app/telem.h"
#include "host/canrx/canrx.h"
#include "host/ctrl/ctrl.h"
#include "host/safecfg/sc.h"
#include "sim/plant/plant.h"
#include "sim/plant/plant_mujoco.h"

#define SYNC_PERIOD_US 10000u            /* proto/cuff.dbc: 100 Hz sensor cycle */
#define STARTUP_TIMEOUT_US 10000000u     /* HIL: nodes must answer within 10 s of wall time */
#define SIL_STARTUP_TIMEOUT_US 2000000u  /* SIL: 2 s of SIL time (they need a few ms) */

static volatile sig_atomic_t g_stop;
static void on_signal(int sig) { (void)sig; g_stop = 1; }

static void usage(FILE *out)
{
    fprintf(out,
            "usage: robot-host --scenario FILE [--sil | --bus IF --stim IF] [--lockstep | --realtime]\n"
            "                  [--rt-priority P] [--spin-us US] [--rt-cpu C] [--duration S] [--lcm URL]\n"
            "                  [--set section.key=value ...]\n"
            "                  [--model MJCF] [--lockstep-timeout-ms MS] [--quiet]\n"
            "\n"
            "  --scenario FILE   scenario file (sim/scenarios/*.ini; keys in docs/plant.md)\n"
            "  --sil             run the three cuff nodes' firmware in this process (default)\n"
            "  --bus IF          HIL: cuff bus SocketCAN interface (e.g. vcan0), nodes are cuff-node processes\n"
            "  --stim IF         HIL: stimulus bus interface (e.g. vcan1)\n"
            "  --lockstep        each SYNC waits (bounded) for the frames it asks for (default)\n"
            "  --realtime        pace at 1 kHz on an absolute clock_nanosleep schedule; late frames count as late\n"
            "  --rt-priority P   with --realtime: run under SCHED_FIFO priority P (1..99) with memory locked\n"
            "                    (needs root or CAP_SYS_NICE), as a real-time controller would\n"
            "  --spin-us US      with --realtime: sleep until US microseconds before each cycle's start, then\n"
            "                    spin on the clock until it (0..999; 0 = sleep only; default 0, %u with\n"
            "                    --rt-priority): trades up to US/1000 of a CPU for wake-up jitter\n"
            "  --rt-cpu C        with --realtime: pin the control loop to CPU C and keep telemetry's writer\n"
            "                    thread off it (default: no pinning; the highest CPU with --rt-priority\n"
            "                    when there are two or more; -1 = no pinning)\n"
            "  --duration S      plant seconds to run (default: the scenario's duration_s)\n"
            "  --lcm URL         LCM URL (default LCM's: udpm://239.255.76.67:7667?ttl=0);\n"
            "                    file:///path/run.lcmlog?mode=w writes a log directly\n"
            "  --set K=V         override a scenario key, e.g. --set impedance.mode=constant_high\n"
            "  --model MJCF      MuJoCo model (default %s)\n"
            "  --lockstep-timeout-ms MS  wall-time bound of one lockstep wait (default 1000)\n"
            "  --quiet           no progress line\n"
            "\n"
            "HIL: start one cuff-node per cuff (before or after robot-host); robot-host brings them to\n"
            "OPERATIONAL. --realtime takes nodes on their own clocks (cuff-node's default, as real nodes);\n"
            "--lockstep needs them on the plant's (cuff-node --clock plant, as tools/hil-run starts them).\n"
            "\n"
            "Exit status: 0 at the end of the run, 1 on a runtime failure (bus lost, plant error, cuff nodes\n"
            "not operational within 10 s), 2 on a bad command line or scenario, or --lockstep with nodes\n"
            "on their own clocks.\n",
            RT_PACE_SPIN_US_DEFAULT, ROBOT_HOST_MODEL_DEFAULT);
}

#define RT_CPU_NONE (-1)
#define RT_CPU_AUTO (-2)

typedef struct {
    const char *scenario;
    const char *model;
    const char *lcm_url;
    const char *bus_if, *stim_if;
    int sil, realtime, quiet, rt_priority, spin_set;
    int rt_cpu, rt_cpu_set;          /* a CPU, RT_CPU_NONE or RT_CPU_AUTO (the highest allowed) */
    uint32_t spin_us;
    double duration_s;
    uint32_t lockstep_timeout_ms;
    const char *sets[APP_SETS_MAX];
    uint32_t n_sets;
} options;

static int parse_args(int argc, char **argv, options *o)
{
    static const struct option longopts[] = {
        {"scenario", required_argument, NULL, 's'}, {"sil", no_argument, NULL, 'S'},
        {"bus", required_argument, NULL, 'b'},      {"stim", required_argument, NULL, 't'},
        {"lockstep", no_argument, NULL, 'L'},       {"realtime", no_argument, NULL, 'R'},
        {"duration", required_argument, NULL, 'd'}, {"lcm", required_argument, NULL, 'l'},
        {"set", required_argument, NULL, 'k'},      {"model", required_argument, NULL, 'm'},
        {"lockstep-timeout-ms", required_argument, NULL, 'T'},
        {"quiet", no_argument, NULL, 'q'},          {"help", no_argument, NULL, 'h'},
        {"rt-priority", required_argument, NULL, 'P'}, {"spin-us", required_argument, NULL, 'p'},
        {"rt-cpu", required_argument, NULL, 'C'},
        {NULL, 0, NULL, 0}};
    memset(o, 0, sizeof *o);
    o->model = ROBOT_HOST_MODEL_DEFAULT;
    o->duration_s = -1.0;
    o->lockstep_timeout_ms = 1000;
    int lockstep = 0, c;
    opterr = 0;
    while ((c = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
        char *end = NULL;
        switch (c) {
        case 's': o->scenario = optarg; break;
        case 'S': o->sil = 1; break;
        case 'b': o->bus_if = optarg; break;
        case 't': o->stim_if = optarg; break;
        case 'L': lockstep = 1; break;
        case 'R': o->realtime = 1; break;
        case 'l': o->lcm_url = optarg; break;
        case 'm': o->model = optarg; break;
        case 'q': o->quiet = 1; break;
        case 'd':
            errno = 0;
            o->duration_s = strtod(optarg, &end);
            if (errno || end == optarg || *end || !(o->duration_s > 0.0) || o->duration_s > 86400.0) {
                fprintf(stderr, "robot-host: --duration wants seconds in (0, 86400], got '%s'\n", optarg);
                return 2;
            }
            break;
        case 'T': {
            errno = 0;
            unsigned long v = strtoul(optarg, &end, 10);
            if (errno || end == optarg || *end || v == 0 || v > 600000) {
                fprintf(stderr, "robot-host: --lockstep-timeout-ms wants 1..600000, got '%s'\n", optarg);
                return 2;
            }
            o->lockstep_timeout_ms = (uint32_t)v;
            break;
        }
        case 'P': {
            errno = 0;
            long v = strtol(optarg, &end, 10);
            if (errno || end == optarg || *end || v < 1 || v > 99) {
                fprintf(stderr, "robot-host: --rt-priority wants 1..99, got '%s'\n", optarg);
                return 2;
            }
            o->rt_priority = (int)v;
            break;
        }
        case 'p': {
            errno = 0;
            const long v = strtol(optarg, &end, 10);
            if (errno || end == optarg || *end || v < 0 || v >= (long)PLANT_DT_US) {
                fprintf(stderr, "robot-host: --spin-us wants 0..%u (less than the %u us period), got '%s'\n",
                        PLANT_DT_US - 1u, PLANT_DT_US, optarg);
                return 2;
            }
            o->spin_us = (uint32_t)v;
            o->spin_set = 1;
            break;
        }
        case 'C': {
            errno = 0;
            const long v = strtol(optarg, &end, 10);
            if (errno || end == optarg || *end || (v != RT_CPU_NONE && !rt_cpu_usable((int)v))) {
                fprintf(stderr, "robot-host: --rt-cpu wants -1 (no pinning) or a CPU this process may run on, "
                                "with another left for the rest, got '%s'\n", optarg);
                return 2;
            }
            o->rt_cpu = (int)v;
            o->rt_cpu_set = 1;
            break;
        }
        case 'k':
            if (o->n_sets >= APP_SETS_MAX) {
                fprintf(stderr, "robot-host: more than %u --set options\n", APP_SETS_MAX);
                return 2;
            }
            o->sets[o->n_sets++] = optarg;
            break;
        case 'h': usage(stdout); exit(0);
        default:
            fprintf(stderr, "robot-host: unknown or incomplete option '%s'\n\n", argv[optind - 1]);
            usage(stderr);
            return 2;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "robot-host: unexpected argument '%s'\n\n", argv[optind]);
        usage(stderr);
        return 2;
    }
    if (!o->scenario) {
        fprintf(stderr, "robot-host: --scenario FILE is required\n\n");
        usage(stderr);
        return 2;
    }
    if (lockstep && o->realtime) {
        fprintf(stderr, "robot-host: --lockstep and --realtime exclude each other\n");
        return 2;
    }
    if (o->sil && (o->bus_if || o->stim_if)) {
        fprintf(stderr, "robot-host: --sil runs the nodes in-process; it takes no --bus/--stim\n");
        return 2;
    }
    if (o->rt_priority && !o->realtime) {
        fprintf(stderr, "robot-host: --rt-priority needs --realtime\n");
        return 2;
    }
    if (o->spin_set && !o->realtime) {
        fprintf(stderr, "robot-host: --spin-us needs --realtime\n");
        return 2;
    }
    if (!o->spin_set && o->rt_priority) o->spin_us = RT_PACE_SPIN_US_DEFAULT;
    if (o->rt_cpu_set && !o->realtime) {
        fprintf(stderr, "robot-host: --rt-cpu needs --realtime\n");
        return 2;
    }
    if (!o->rt_cpu_set) o->rt_cpu = o->rt_priority && rt_cpus_allowed() >= 2 ? RT_CPU_AUTO : RT_CPU_NONE;
    if (!o->sil && !o->bus_if && !o->stim_if) o->sil = 1;
    if (!o->sil && (!o->bus_if || !o->stim_if)) {
        fprintf(stderr, "robot-host: HIL mode needs both --bus IF and --stim IF (e.g. --bus vcan0 --stim vcan1)\n");
        return 2;
    }
    return 0;
}

/* The newest module readings of the cuff bus as perception wants them. */
static void readings_from_canrx(const canrx_state *st, perc_reading rd[PERC_NMOD])
{
    uint32_t k = 0;
    for (uint32_t c = 0; c < CUFF_COUNT; c++) {
        for (uint32_t m = 0; m < CUFF_DESC[c].module_count && k < PERC_NMOD; m++, k++) {
            const canrx_module *cm = &st->node[c].module[m];
            rd[k].tof_valid = (uint8_t)(cm->seen && cm->tof_status == 0);
            rd[k].tof_range_m = 1e-3 * (double)cm->range_mm;
            rd[k].cap_active = (uint8_t)(cm->seen && cm->cap);
        }
    }
}

static int all_complete(const canrx_config *rxc, const canrx_state *rx, const supervisor *sv, uint64_t now_us)
{
    for (uint32_t i = 0; i < rxc->node_count; i++) {
        if (rx->node[i].expected && sup_awaited(sv, rx, i, now_us) && !canrx_cycle_complete(rxc, rx, i)) return 0;
    }
    return 1;
}

int main(int argc, char **argv)
{
    options o;
    int rc = parse_args(argc, argv, &o);
    if (rc) return rc;

    static app_config cfg;  /* static: large, and one per process */
    char err[512];
    if (app_config_load(&cfg, o.scenario, o.sets, o.n_sets, err, sizeof err) != 0) {
        fprintf(stderr, "robot-host: %s\n", err);
        return 2;
    }
    if (o.duration_s > 0.0) cfg.sc.duration_s = o.duration_s;
    /* the QP times its solves on the host clock (qp_t.solve_us) */
    cfg.ctrl.rx.qp.clock = (qp_clock_t){.now_ns = rt_clock_monotonic.now_ns, .ctx = rt_clock_monotonic.ctx};

    plant *p = plant_open(o.model, err, sizeof err);
    if (!p) {
        fprintf(stderr, "robot-host: cannot open the plant model %s: %s\n", o.model, err);
        return 1;
    }
    if (plant_reset(p, &cfg.sc, err, sizeof err) != 0) {
        fprintf(stderr, "robot-host: scenario %s: %s\n", o.scenario, err);
        plant_close(p);
        return 2;
    }

    static ctrl_model cm;
    static ctrl_data cd;
    ctrl_model_init(&cm);
    app_config_plan(&cfg, cm.km, &cd.plan);
    if (ctrl_init(&cm, &cfg.ctrl, &cd, cfg.sc.q0_rad, err, sizeof err) != 0) {
        fprintf(stderr, "robot-host: controller settings: %s\n", err);
        plant_close(p);
        return 2;
    }

    cuffbus bus;
    if (o.sil) {
        sil_bus_open(&bus);
    } else if (hil_bus_open(&bus, o.bus_if, o.stim_if, err, sizeof err) != 0) {
        fprintf(stderr, "robot-host: %s\n", err);
        plant_close(p);
        return 1;
    }

    telem *tm = telem_open(o.lcm_url, !o.realtime, err, sizeof err);
    if (!tm) {
        fprintf(stderr, "robot-host: %s\n", err);
        bus.close(bus.ctx);
        plant_close(p);
        return 1;
    }

    if (o.rt_priority) {
        const struct sched_param sp = {.sched_priority = o.rt_priority};
        if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0 || mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
            fprintf(stderr, "robot-host: --rt-priority %d: %s (needs root or CAP_SYS_NICE and CAP_IPC_LOCK)\n",
                    o.rt_priority, strerror(errno));
            rc = 1;
            goto out;
        }
    }
    /* A normal thread's sleeps may end up to 50 us late by default (timer slack), which a
     * 1 kHz schedule should not give away; SCHED_FIFO threads have none anyway. */
    if (o.realtime && prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) != 0)
        fprintf(stderr, "robot-host: warning: cannot set the timer slack: %s\n", strerror(errno));
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);

    static canrx_config rxc;
    static canrx_state rx;
    canrx_config_init(&rxc);
    canrx_reset(&rxc, &rx);
    cantx_state tx;
    cantx_reset(&tx);
    static supervisor sup;
    sup_settings sups;
    sup_settings_default(&sups);
    sup_init(&sup, &sups);
    static app_stats stats;
    app_stats_init(&stats);

    const char *mode_name = o.sil ? (o.realtime ? "sil realtime" : "sil lockstep")
                                  : (o.realtime ? "hil realtime" : "hil lockstep");
    publish_run(tm, &cfg, mode_name, 0, 0);
    telem_event(tm, 0, "run_start", 0, -1.0, mode_name);

    /* Bring the nodes up (NMT master: START / CLEAR_FAULT / RESET until all are OPERATIONAL). */
    static nmt_master nmt;
    {
        const bringup_settings bs = {.sil = o.sil, .lockstep = !o.realtime, .need_plant_clock = !o.sil && !o.realtime,
                                     .timeout_us = o.sil ? SIL_STARTUP_TIMEOUT_US : STARTUP_TIMEOUT_US};
        const uint64_t bringup_t0 = app_mono_us();
        const bringup_status b = bringup_run(&bs, &bus, &rxc, &rx, &tx, &nmt, &g_stop, err, sizeof err);
        if (b == BRINGUP_STOPPED) goto out;
        if (b != BRINGUP_OK) {
            fprintf(stderr, "robot-host: %s\n", err);
            rc = b == BRINGUP_WRONG_CLOCK ? 2 : 1;
            goto out;
        }
        if (!o.quiet) {
            uint32_t n_cmds = 0;
            for (uint32_t i = 0; i < CUFF_COUNT; i++) n_cmds += nmt.node[i].cmds;
            fprintf(stderr, "robot-host: cuff nodes operational after %.0f ms (%u node commands)\n",
                    1e-3 * (double)(app_mono_us() - bringup_t0), (unsigned)n_cmds);
        }
        nmt_master_init(&nmt);   /* the run's clock starts: retry periods from here */
    }

    const uint64_t n_cycles = (uint64_t)llround(cfg.sc.duration_s * 1e6 / PLANT_DT_US);
    const int progress = !o.quiet && isatty(STDERR_FILENO);
    uint32_t sync_cycle = 0;
    uint64_t newest_prox_us = 0;
    rt_pace_settings pace_set;
    rt_pace_settings_default(&pace_set, 1000u * (uint64_t)PLANT_DT_US, 1000u * (uint64_t)o.spin_us);
    stats.spin_us = o.spin_us;
    stats.rt_cpu = -1;
    if (o.rt_cpu != RT_CPU_NONE) {   /* the control thread pinned, the writer off its CPU (rt_pace.h) */
        const int cpu = rt_pin_cpu(o.rt_cpu == RT_CPU_AUTO ? -1 : o.rt_cpu, err, sizeof err);
        const int e = cpu < 0 ? 0 : telem_writer_avoid_cpu(tm, cpu);
        if (cpu < 0 || e) {
            fprintf(stderr, "robot-host: --rt-cpu: %s\n", cpu < 0 ? err : strerror(e));
            rc = 1;
            goto out;
        }
        stats.rt_cpu = cpu;
    }
    rt_pace pace;
    rt_pace_init(&pace, rt_clock_monotonic.now_ns(rt_clock_monotonic.ctx));
    const uint64_t wall0 = app_mono_us();
    uint64_t last_start = 0;
    plant_state ps;
    plant_contact pc;
    ctrl_in in;
    ctrl_out out;
    memset(&in, 0, sizeof in);

    for (uint64_t k = 0; k < n_cycles && !g_stop; k++) {
        const uint64_t t_us = k * PLANT_DT_US;
        uint64_t start = app_mono_us(), sched_us = 0;
        float jitter_us = 0.0f;
        if (o.realtime) {
            /* Sleep (then spin, with a margin) to the slot's start; missed slots re-anchor (rt_pace.h). */
            const rt_wake w = rt_pace_wait(&pace, &pace_set, &rt_clock_monotonic);
            start = w.wake_ns / 1000u;
            sched_us = w.sched_ns / 1000u;
            jitter_us = (float)w.jitter_us;
            stats.missed_slots += w.missed_slots;
        }
        const float cycle_us = last_start ? (float)(start - last_start) : 0.0f;
        last_start = start;

        plant_get_state(p, &ps);
        if (bus.stimulate(bus.ctx, plant_sensors(p), plant_sensor_model(p), t_us) != CUFFBUS_OK)
            sup_bus_error(&sup, tm, t_us, "stimulus write failed");

        int sync_sent = 0;
        if (t_us % SYNC_PERIOD_US == 0) {
            canrx_frame f;
            cantx_sync(&rxc, &tx, sync_cycle, &f);
            canrx_sync(&rxc, &rx, sync_cycle, o.realtime ? app_mono_us() : t_us);
            if (bus.send(bus.ctx, &f) != CUFFBUS_OK) sup_bus_error(&sup, tm, t_us, "SYNC write failed");
            else sync_sent = 1;
            sync_cycle++;
        }
        bus.advance(bus.ctx, PLANT_DT_US);
        /* SIL real-time: the in-process bus stamps plant time, so take the host clock here. */
        const uint64_t stamp = !o.realtime ? t_us : o.sil ? app_mono_us() : RX_DRAIN_BUS_TIME;
        rx_drain(&bus, &rxc, &rx, stamp, &newest_prox_us);
        /* No wait when the SYNC did not go out (bus down): no frame will answer it. */
        if (!o.realtime && !o.sil && sync_sent) {
            const uint64_t until = app_mono_us() + 1000u * (uint64_t)o.lockstep_timeout_ms;
            while (!all_complete(&rxc, &rx, &sup, t_us) && !g_stop) {
                const uint64_t now = app_mono_us();
                if (now >= until) break;
                bus.wait(bus.ctx, (uint32_t)(until - now));
                rx_drain(&bus, &rxc, &rx, stamp, &newest_prox_us);
            }
        }

        in.t_us = t_us;
        memcpy(in.q_rad, ps.q_rad, sizeof in.q_rad);
        memcpy(in.qd_rad_s, ps.qd_rad_s, sizeof in.qd_rad_s);
        readings_from_canrx(&rx, in.rd);
        memset(in.link_forced_near, 0, sizeof in.link_forced_near);
        sup_step(&sup, &rxc, &rx, bus.dropped(bus.ctx), t_us, o.realtime ? app_mono_us() : t_us, tm, in.link_forced_near);
        in.speed = sup.speed;
        {
            /* A node that rebooted or fell to FAULT during the run is brought back; retry
             * periods on the clock the heartbeats are stamped with. */
            nmt_cmd cmds[CUFF_COUNT];
            const uint32_t n_cmd = nmt_master_step(&nmt, &rxc, &rx, o.realtime ? app_mono_us() : t_us, cmds);
            for (uint32_t c = 0; c < n_cmd; c++) {
                canrx_frame f;
                if (cantx_cmd(&rxc, &tx, cmds[c].node_id, cmds[c].cmd, &f) != CANTX_OK || bus.send(bus.ctx, &f) != CUFFBUS_OK)
                    sup_bus_error(&sup, tm, t_us, "node command write failed");
            }
        }

        const uint64_t c0 = app_mono_us();
        ctrl_step(&cm, &cfg.ctrl, &cd, &in, &out, PLANT_DT_US);
        const uint64_t c1 = app_mono_us();

        plant_apply_torque(p, out.tau_nm);
        const uint64_t applied = app_mono_us();
        plant_step(p);
        plant_get_contact(p, &pc);

        cuffsafe_cycle_t cy = {.utime = (int64_t)t_us, .mono_us = (int64_t)start, .cycle_us = cycle_us, .compute_us = (float)(c1 - c0),
                               .jitter_us = jitter_us,
                               .sensor_to_torque_us = newest_prox_us && !o.sil ? (float)(applied - newest_prox_us) : 0.0f,
                               /* overrun: this cycle's work ran past the next cycle's scheduled start */
                               .overrun = o.realtime && app_mono_us() > sched_us + PLANT_DT_US};
        app_stats_cycle(&stats, &cy, o.realtime);
        publish_cycle(tm, &cfg.ctrl, &cd, &ps, &pc, &out, &rx, &sup, &cy, t_us, k);
        if (progress && k % 1000 == 0) {
            const double wall = 1e-6 * (double)(app_mono_us() - wall0);
            fprintf(stderr, "\rrobot-host: %s %.1f / %.1f s plant time, %.1fx real time ", cfg.sc.name,
                    1e-6 * (double)t_us, cfg.sc.duration_s, wall > 0 ? 1e-6 * (double)t_us / wall : 0.0);
        }
    }
    if (progress) fprintf(stderr, "\n");
    {
        plant_stats pst;
        plant_get_stats(p, &pst);
        publish_run(tm, &cfg, mode_name, (int64_t)(n_cycles * PLANT_DT_US), 1);
        telem_event(tm, (int64_t)(n_cycles * PLANT_DT_US), g_stop ? "run_stopped" : "run_end", 0, -1.0, mode_name);
        telem_flush(tm);   /* the run's wall time includes getting its telemetry out */
        const double wall_s = 1e-6 * (double)(app_mono_us() - wall0);
        if (!o.quiet)
            app_stats_print(&stats, stderr, cfg.sc.name, mode_name, cfg.sc.duration_s, wall_s, &pst, telem_failures(tm),
                            &rx, o.realtime);
    }
    rc = 0;
out:
    telem_close(tm);
    bus.close(bus.ctx);
    plant_close(p);
    return rc;
}
