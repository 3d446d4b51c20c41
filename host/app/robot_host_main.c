/* robot-host: the running system. main only composes: the options, the scenario, the world
 * and the cuff bus for the mode (compose.c), telemetry, then the run in its named steps:
 * bring-up of the cuff nodes (bringup.c), the control cycles (rh_run.c: pacing, SYNC and the
 * lockstep wait, supervision, the controller, the world step, telemetry), and the shutdown
 * with its summary. */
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
#include "host/app/compose_config.h"
#include "host/app/bringup.h"
#include "host/app/compose.h"
#include "host/app/mono_clock.h"
#include "host/app/publish.h"
#include "host/app/rh_run.h"
#include "host/app/rt_pace.h"
#include "host/app/run_verdict.h"
#include "host/app/stats.h"
#include "host/app/telem.h"
#include "host/world/world.h"

#define STARTUP_TIMEOUT_US     10000000u /* HIL: nodes must answer within 10 s of wall time */
#define SIL_STARTUP_TIMEOUT_US 2000000u  /* SIL: 2 s of SIL time (they need a few ms) */

static volatile sig_atomic_t g_stop; /* the signal that stopped the run (SIGINT, SIGTERM), 0 none */
static void on_signal(int sig)
{
    g_stop = sig;
}
static const char *stop_name(void)
{
    return g_stop == SIGINT ? "SIGINT" : g_stop == SIGTERM ? "SIGTERM" : "a signal";
}

static void usage(FILE *out)
{
    fprintf(
        out,
        "usage: robot-host --scenario FILE [--sil | --bus IF --stim IF] [--lockstep | --realtime]\n"
        "                  [--rt-priority P] [--spin-us US] [--rt-cpu C] [--duration S]\n"
        "                  [--lcm URL | --log PATH]\n"
        "                  [--set section.key=value ...]\n"
        "                  [--model MJCF] [--lockstep-timeout-ms MS] [--threads N] [--quiet]\n"
        "\n"
        "  --scenario FILE   scenario file (sim/scenarios/*.ini; keys in docs/plant.md)\n"
        "  --sil             run the three cuff nodes' firmware in this process (default)\n"
        "  --bus IF          HIL: cuff bus SocketCAN interface (e.g. vcan0), nodes are cuff-node "
        "processes\n"
        "  --stim IF         HIL: stimulus bus interface (e.g. vcan1)\n"
        "  --lockstep        each SYNC waits (bounded) for the frames it asks for (default)\n"
        "  --realtime        pace at 1 kHz on an absolute clock_nanosleep schedule; late frames "
        "count as late\n"
        "  --rt-priority P   with --realtime: run under SCHED_FIFO priority P (1..99) with memory "
        "locked\n"
        "                    (needs root or CAP_SYS_NICE), as a real-time controller would\n"
        "  --spin-us US      with --realtime: sleep until US microseconds before each cycle's "
        "start, then\n"
        "                    spin on the clock until it (0..999; 0 = sleep only; default 0, %u "
        "with\n"
        "                    --rt-priority): trades up to US/1000 of a CPU for wake-up jitter\n"
        "  --rt-cpu C        with --realtime: pin the control loop to CPU C and keep telemetry's "
        "writer\n"
        "                    thread off it (default: no pinning; the highest CPU with "
        "--rt-priority\n"
        "                    when there are two or more; -1 = no pinning)\n"
        "  --duration S      plant seconds to run (default: the scenario's duration_s)\n"
        "  --lcm URL         LCM URL (default LCM's: udpm://239.255.76.67:7667?ttl=0);\n"
        "                    file:///path/run.lcmlog?mode=w writes a log through LCM's file "
        "provider\n"
        "  --log PATH        write the telemetry to the LCM log file PATH with LCM's log writer "
        "instead\n"
        "                    of publishing it: the same log as the file:// URL, for less CPU\n"
        "  --set K=V         override a scenario key, e.g. --set impedance.mode=constant_high\n"
        "  --model MJCF      MuJoCo model (default %s)\n"
        "  --lockstep-timeout-ms MS  wall-time bound of one lockstep wait (default 1000)\n"
        "  --threads N       1 (default): the plant steps on the control thread, one CPU per "
        "run\n"
        "                    (campaigns run one run per CPU); 2, --sil --lockstep: the plant steps "
        "on a\n"
        "                    thread of its own, overlapped with the controller: the same run to "
        "the bit\n"
        "                    in less wall time, for about half a CPU more (docs/benchmarks.md)\n"
        "  --quiet           no progress line\n"
        "\n"
        "HIL: start one cuff-node per cuff (before or after robot-host); robot-host brings them "
        "to\n"
        "OPERATIONAL. --realtime takes nodes on their own clocks (cuff-node's default, as real "
        "nodes);\n"
        "--lockstep needs them on the plant's (cuff-node --clock plant, as tools/hil-run starts "
        "them).\n"
        "\n"
        "Exit status: 0 at the end of the run, 1 on a runtime failure (bus lost, plant error or a "
        "simulator\n"
        "warning, cuff nodes not operational within 10 s, a lockstep run's telemetry not all "
        "written:\n"
        "a full disk), 2 on a bad command line or scenario, or --lockstep with nodes on their own "
        "clocks;\n"
        "128 + N when signal N stopped it before the run's end (SIGINT 130, SIGTERM 143): the log "
        "ends\n"
        "where it stopped, and its last run record says finished: false.\n",
        RT_PACE_SPIN_US_DEFAULT, ROBOT_HOST_MODEL_DEFAULT);
}

#define RT_CPU_NONE (-1)
#define RT_CPU_AUTO (-2)

typedef struct {
    const char *scenario;
    const char *model;
    const char *lcm_url;
    const char *log_path;
    const char *bus_if, *stim_if;
    int sil, realtime, quiet, rt_priority, spin_set;
    int rt_cpu, rt_cpu_set; /* a CPU, RT_CPU_NONE or RT_CPU_AUTO (the highest allowed) */
    uint32_t spin_us;
    double duration_s;
    uint32_t lockstep_timeout_ms;
    int threads; /* 1, or 2: the plant on its own thread (sim/rig/plant_thread.h) */
    const char *sets[APP_SETS_MAX];
    uint32_t n_sets;
} options;

static int parse_args(int argc, char **argv, options *o)
{
    static const struct option longopts[] = {{"scenario", required_argument, NULL, 's'},
                                             {"sil", no_argument, NULL, 'S'},
                                             {"bus", required_argument, NULL, 'b'},
                                             {"stim", required_argument, NULL, 't'},
                                             {"lockstep", no_argument, NULL, 'L'},
                                             {"realtime", no_argument, NULL, 'R'},
                                             {"duration", required_argument, NULL, 'd'},
                                             {"lcm", required_argument, NULL, 'l'},
                                             {"log", required_argument, NULL, 'g'},
                                             {"set", required_argument, NULL, 'k'},
                                             {"model", required_argument, NULL, 'm'},
                                             {"lockstep-timeout-ms", required_argument, NULL, 'T'},
                                             {"quiet", no_argument, NULL, 'q'},
                                             {"help", no_argument, NULL, 'h'},
                                             {"rt-priority", required_argument, NULL, 'P'},
                                             {"spin-us", required_argument, NULL, 'p'},
                                             {"rt-cpu", required_argument, NULL, 'C'},
                                             {"threads", required_argument, NULL, 'n'},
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
        case 'g':
            if (!optarg[0]) {
                fprintf(stderr, "robot-host: --log wants a file path, got ''\n");
                return 2;
            }
            o->log_path = optarg;
            break;
        case 'm': o->model = optarg; break;
        case 'q': o->quiet = 1; break;
        case 'd':
            errno = 0;
            o->duration_s = strtod(optarg, &end);
            if (errno || end == optarg || *end || !(o->duration_s > 0.0) ||
                o->duration_s > 86400.0) {
                fprintf(stderr, "robot-host: --duration wants seconds in (0, 86400], got '%s'\n",
                        optarg);
                return 2;
            }
            break;
        case 'T': {
            errno = 0;
            unsigned long v = strtoul(optarg, &end, 10);
            if (errno || end == optarg || *end || v == 0 || v > 600000) {
                fprintf(stderr, "robot-host: --lockstep-timeout-ms wants 1..600000, got '%s'\n",
                        optarg);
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
            if (errno || end == optarg || *end || v < 0 || v >= (long)WORLD_DT_US) {
                fprintf(
                    stderr,
                    "robot-host: --spin-us wants 0..%u (less than the %u us period), got '%s'\n",
                    WORLD_DT_US - 1u, WORLD_DT_US, optarg);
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
                fprintf(
                    stderr,
                    "robot-host: --rt-cpu wants -1 (no pinning) or a CPU this process may run on, "
                    "with another left for the rest, got '%s'\n",
                    optarg);
                return 2;
            }
            o->rt_cpu = (int)v;
            o->rt_cpu_set = 1;
            break;
        }
        case 'n':
            if (strcmp(optarg, "1") != 0 && strcmp(optarg, "2") != 0) {
                fprintf(stderr,
                        "robot-host: --threads wants 1 (the plant on the control thread) or 2 "
                        "(the plant on its own), got '%s'\n",
                        optarg);
                return 2;
            }
            o->threads = optarg[0] - '0';
            break;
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
    if (o->lcm_url && o->log_path) {
        fprintf(stderr, "robot-host: --lcm and --log exclude each other (--log PATH writes the "
                        "log that --lcm file://PATH?mode=w would)\n");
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
    if (!o->rt_cpu_set)
        o->rt_cpu = o->rt_priority && rt_cpus_allowed() >= 2 ? RT_CPU_AUTO : RT_CPU_NONE;
    if (!o->sil && !o->bus_if && !o->stim_if) o->sil = 1;
    if (o->threads == 2 && (o->realtime || !o->sil)) {
        fprintf(stderr, "robot-host: --threads 2 needs --sil --lockstep (in real time, and with "
                        "nodes on a bus, the plant keeps pace on the control thread)\n");
        return 2;
    }
    if (!o->threads) o->threads = 1;
    if (!o->sil && (!o->bus_if || !o->stim_if)) {
        fprintf(stderr, "robot-host: HIL mode needs both --bus IF and --stim IF (e.g. --bus vcan0 "
                        "--stim vcan1)\n");
        return 2;
    }
    return 0;
}

/* Real-time set-up: SCHED_FIFO with memory locked, the timer slack, the control thread pinned
 * with telemetry's writer off its CPU. 0, or 1 with the reason on stderr. */
static int realtime_setup(const options *o, telem *tm, app_stats *stats)
{
    char err[256];
    if (o->rt_priority) {
        const struct sched_param sp = {.sched_priority = o->rt_priority};
        if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0 ||
            mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
            fprintf(
                stderr,
                "robot-host: --rt-priority %d: %s (needs root or CAP_SYS_NICE and CAP_IPC_LOCK)\n",
                o->rt_priority, strerror(errno));
            return 1;
        }
    }
    /* A normal thread's sleeps may end up to 50 us late by default (timer slack), which a
     * 1 kHz schedule should not give away; SCHED_FIFO threads have none anyway. */
    if (o->realtime && prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) != 0)
        fprintf(stderr, "robot-host: warning: cannot set the timer slack: %s\n", strerror(errno));
    /* --threads 2 keeps both CPUs of a 2-core machine busy, the control thread and the plant's
     * handing each step to and fro (each waits spinning); the telemetry writer then took its
     * time from one of them mid-step. In the background it writes when one of them sleeps or
     * the ring is full: 2.5-14 % off the step, measured (docs/plant.md). */
    if (o->threads == 2) {
        const int e = telem_writer_background(tm);
        if (e)
            fprintf(stderr,
                    "robot-host: warning: --threads 2: the telemetry writer stays at "
                    "normal priority: %s\n",
                    strerror(e));
    }
    if (o->rt_cpu !=
        RT_CPU_NONE) { /* the control thread pinned, the writer off its CPU (rt_pace.h) */
        const int cpu = rt_pin_cpu(o->rt_cpu == RT_CPU_AUTO ? -1 : o->rt_cpu, err, sizeof err);
        const int e = cpu < 0 ? 0 : telem_writer_avoid_cpu(tm, cpu);
        if (cpu < 0 || e) {
            fprintf(stderr, "robot-host: --rt-cpu: %s\n", cpu < 0 ? err : strerror(e));
            return 1;
        }
        stats->rt_cpu = cpu;
    }
    return 0;
}

/* Bring-up: the NMT master commands every node until all are OPERATIONAL. 0, or the exit
 * status (1: not in time, 2: lockstep with nodes on their own clock; -1: stopped by a signal). */
static int bring_up(const options *o, rh_run *r, const cuffbus *bus)
{
    char err[1024];
    const bringup_settings bs = {.sil = o->sil,
                                 .clock = r->set.clock,
                                 .need_plant_clock = !o->sil && !o->realtime,
                                 .timeout_us = o->sil ? SIL_STARTUP_TIMEOUT_US
                                                      : STARTUP_TIMEOUT_US};
    const uint64_t t0 = app_mono_us();
    const bringup_status b = bringup_run(&bs, bus, &r->rxc, &r->rx, &r->tx, &r->nmt, &g_stop, err,
                                         sizeof err);
    if (b == BRINGUP_STOPPED) return -1;
    if (b != BRINGUP_OK) {
        fprintf(stderr, "robot-host: %s\n", err);
        return b == BRINGUP_WRONG_CLOCK ? 2 : 1;
    }
    if (!o->quiet) {
        uint32_t n_cmds = 0;
        for (uint32_t i = 0; i < CUFF_COUNT; i++) n_cmds += r->nmt.node[i].cmds;
        fprintf(stderr, "robot-host: cuff nodes operational after %.0f ms (%u node commands)\n",
                1e-3 * (double)(app_mono_us() - t0), (unsigned)n_cmds);
    }
    return 0;
}

/* Shutdown: the run's last records, the telemetry out, the summary; the world's counters in
 * *wst. A simulator that warned (MuJoCo: a contact or constraint buffer full, a bad number
 * after which it reset its state) leaves an event in the log too, so that its readers see it.
 * A run a signal stopped after n_run of its n_cycles cycles ends its log there, and its last
 * run record says finished: false (a log reader must not take it for the whole run). */
static void finish(const options *o, rh_run *r, const publish_run_info *ri, const char *mode,
                   uint64_t n_run, uint64_t n_cycles, double duration_s, const char *name,
                   world_stats *wst_out)
{
    world_stats wst;
    r->w->get_stats(r->w->ctx, &wst);
    const int64_t t_end = (int64_t)(n_run * WORLD_DT_US);
    if (wst.physics_warnings) {
        char detail[WORLD_WARNING_TEXT + 96];
        run_verdict_warnings(&wst, detail, sizeof detail);
        telem_event(r->tm, t_end, "physics_warning", 0, -1.0, detail);
    }
    publish_world_stats(r->tm, &wst, t_end);
    publish_run(r->tm, ri, r->cs, mode, t_end, n_run == n_cycles);
    telem_event(r->tm, t_end, n_run < n_cycles ? "run_stopped" : "run_end", 0, -1.0, mode);
    telem_flush(r->tm); /* the run's wall time includes getting its telemetry out */
    const double wall_s = 1e-6 * (double)(app_mono_us() - r->wall0_us);
    if (!o->quiet)
        app_stats_print(&r->stats, stderr, name, mode, duration_s, wall_s, &wst,
                        telem_failures(r->tm), &r->rx, o->realtime);
    *wst_out = wst;
}

int main(int argc, char **argv)
{
    options o;
    int rc = parse_args(argc, argv, &o);
    if (rc) return rc;

    /* the scenario: the world's sections and the controller's */
    static app_config cfg; /* static: large, and one per process */
    char err[512];
    if (app_config_load(&cfg, o.scenario, o.sets, o.n_sets, err, sizeof err) != 0) {
        fprintf(stderr, "robot-host: %s\n", err);
        return 2;
    }
    if (o.duration_s > 0.0) cfg.sf.world.duration_s = o.duration_s;
    /* the QP times its solves on the host clock (qp_t.solve_us) */
    cfg.ctrl.rx.qp.clock = (qp_clock){.now_ns = rt_clock_monotonic.now_ns,
                                      .ctx = rt_clock_monotonic.ctx};

    /* the world and the cuff bus for this mode */
    world w;
    cuffbus bus;
    const compose_settings cs = {.sil = o.sil,
                                 .model = o.model,
                                 .bus_if = o.bus_if,
                                 .stim_if = o.stim_if,
                                 .plant_thread = o.threads == 2};
    const compose_status cst = compose_open(&cs, &cfg, &w, &bus, err, sizeof err);
    if (cst != COMPOSE_OK) {
        fprintf(stderr, "robot-host: %s\n", err);
        return cst == COMPOSE_SCENARIO ? 2 : 1;
    }

    /* the run: controller, receive side, supervisor */
    static rh_run run;
    const rh_run_settings rs = {.realtime = o.realtime,
                                .lockstep_wait = !o.realtime && !o.sil,
                                .lockstep_timeout_ms = o.lockstep_timeout_ms,
                                .spin_us = o.spin_us,
                                .clock = rx_clock_for(o.sil, o.realtime),
                                .measure_s2t = !o.sil,
                                .progress = !o.quiet && isatty(STDERR_FILENO),
                                .name = cfg.sf.world.name,
                                .duration_s = cfg.sf.world.duration_s};
    ctrl_model_init(&run.cm);
    app_config_plan(&cfg, run.cm.km, &run.cd.plan);
    if (ctrl_init(&run.cm, &cfg.ctrl, &run.cd, cfg.sf.world.q0_rad, err, sizeof err) != 0) {
        fprintf(stderr, "robot-host: controller settings: %s\n", err);
        compose_close(&w, &bus);
        return 2;
    }
    telem *tm = o.log_path ? telem_open_log(o.log_path, !o.realtime, err, sizeof err)
                           : telem_open(o.lcm_url, !o.realtime, err, sizeof err);
    if (!tm) {
        fprintf(stderr, "robot-host: %s\n", err);
        compose_close(&w, &bus);
        return 1;
    }
    rh_run_init(&run, &rs, &cfg.ctrl, &w, &bus, tm, &g_stop);
    run.stats.plant_thread = o.threads == 2;
    if (realtime_setup(&o, tm, &run.stats) != 0) {
        rc = 1;
        goto out;
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);

    static char settings_json[4096]; /* every key, 8 obstacles and 4 sensor faults: < 3 KiB */
    app_config_json(&cfg, settings_json, sizeof settings_json);
    const publish_run_info ri = {
        .scenario = cfg.sf.world.name, .seed = cfg.sf.world.seed, .settings_json = settings_json};
    const char *mode = o.sil ? (o.realtime ? "sil realtime" : "sil lockstep")
                             : (o.realtime ? "hil realtime" : "hil lockstep");
    publish_run(tm, &ri, &cfg.ctrl, mode, 0, 0);
    telem_event(tm, 0, "run_start", 0, -1.0, mode);

    /* bring-up, the cycles, the shutdown */
    const int b = bring_up(&o, &run, &bus);
    if (b != 0) {
        if (b < 0) { /* stopped during bring-up: not a run */
            fprintf(stderr, "robot-host: stopped by %s before the run started\n", stop_name());
            rc = 128 + (int)g_stop;
        } else {
            rc = b;
        }
        goto out;
    }
    const uint64_t n_cycles = (uint64_t)llround(cfg.sf.world.duration_s * 1e6 / WORLD_DT_US);
    rh_run_start(&run);
    uint64_t n_run = 0;
    for (; n_run < n_cycles && !g_stop; n_run++) rh_run_cycle(&run, n_run);
    if (rs.progress) fprintf(stderr, "\n");
    world_stats wst;
    finish(&o, &run, &ri, mode, n_run, n_cycles, cfg.sf.world.duration_s, cfg.sf.world.name, &wst);
    const run_verdict_telem tv = {
        .failures = telem_failures(tm),
        .log_errno = telem_log_errno(tm),
        .where = o.log_path ? o.log_path : (o.lcm_url ? o.lcm_url : "LCM's default URL"),
        .realtime = o.realtime};
    char why[1024];
    rc = run_verdict(&wst, &tv, why, sizeof why);
    for (char *line = rc ? why : NULL, *nl; line; line = nl ? nl + 1 : NULL) {
        nl = strchr(line, '\n'); /* one reason per line */
        if (nl) *nl = '\0';
        fprintf(stderr, "robot-host: %s\n", line);
    }
    if (n_run < n_cycles) { /* a signal stopped it: whatever else held, this is not the run */
        fprintf(stderr,
                "robot-host: stopped by %s at t = %.3f s of the run's %.3f s: the log ends there "
                "(its last run record says finished: false)\n",
                stop_name(), 1e-6 * (double)(n_run * WORLD_DT_US), cfg.sf.world.duration_s);
        rc = 128 + (int)g_stop;
    }
out:
    telem_close(tm);
    compose_close(&w, &bus);
    return rc;
}
