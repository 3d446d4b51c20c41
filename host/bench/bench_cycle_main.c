/* bench-cycle: compute time of the whole control cycle (host/ctrl ctrl_step) and of its parts,
 * native build, over the inputs of a kinematic replay of a scenario (host/bench/bc_replay.h).
 *
 * usage: bench-cycle [--scenario FILE] [--set section.key=value]... [--cycles N] [--warmup N]
 *                    [--cpu C] [--fifo PRIO]
 *
 * The replay (default sim/scenarios/approach.ini, its whole duration at 1 kHz) is recorded
 * once; then the controller is restarted and fed the recorded inputs again and again until N
 * cycles (default 20000) have been timed, after W untimed warm-up cycles (default 2000).
 * Pass 1 times ctrl_step alone, one clock_gettime(CLOCK_MONOTONIC) pair per call. Pass 2 runs
 * ctrl_step untimed and times its parts on the same inputs: perc_cycle before the step (fresh
 * inputs, as in the step), then sc_from_perception, kin_gravity + kin_mass_matrix, rx_process
 * and imp_process on what the step built (their own workspaces, fed the same sequence, so warm
 * starts and the tank follow the step's). Both passes check that they computed what the
 * recording computed, bit for bit: a benchmark of some other computation would be worthless.
 * Pinned to one CPU (--cpu, default the highest allowed) so migrations do not show as cycles.
 * On a shared machine other tasks still preempt the loop; the involuntary context switches of
 * each pass are counted and printed, and --fifo PRIO runs the two timed passes (a few seconds)
 * under SCHED_FIFO, as a real-time controller thread would run, to show the compute alone.
 */
#define _GNU_SOURCE /* getopt_long */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "host/app/compose_config.h"
#include "host/app/rt_pace.h"
#include "host/bench/bc_replay.h"
#include "host/bench/bc_timing.h"

#define BENCH_CYCLES_MIN    1000u
#define BENCH_CYCLES_MAX    200000u
#define BENCH_TARGET_P99_US 50.0

enum { P_FULL, P_PERC, P_SC, P_DYN, P_RX, P_IMP, P_COUNT };
static const char *const PART_NAME[P_COUNT] = {
    "ctrl_step (full cycle)",          "  perc_cycle", "  sc_from_perception",
    "  kin_gravity + kin_mass_matrix", "  rx_process", "  imp_process",
};
static const char *const PART_WHAT[P_COUNT] = {
    "everything below + reference, bookkeeping",
    "FK, 32 module poses, cloud, closest point per link, J_a",
    "m_c and J_mc at the anticipated contact",
    "g(q) and M(q) for the impedance law",
    "reactive QP (1)-(4) build + solve",
    "stiffness map, slew, tank, damping, torque",
};

static double g_samples_us[P_COUNT][BENCH_CYCLES_MAX];
static bc_recording g_rec;

typedef struct {
    const char *scenario;
    const char *sets[APP_SETS_MAX];
    uint32_t n_sets;
    uint32_t cycles, warmup;
    int cpu;
    uint32_t fifo_prio; /* 0: normal scheduling */
} options;

static void usage(FILE *f)
{
    fprintf(f,
            "usage: bench-cycle [--scenario FILE] [--set section.key=value]... [--cycles N] "
            "[--warmup N] [--cpu C]\n"
            "  --scenario FILE  scenario to replay (default sim/scenarios/approach.ini)\n"
            "  --set S          override a scenario key, as robot-host --set (repeatable)\n"
            "  --cycles N       timed cycles per pass, %u .. %u (default 20000)\n"
            "  --warmup N       untimed cycles before each pass, 0 .. %u (default 2000)\n"
            "  --cpu C          CPU to pin to (default: the highest this process may use)\n"
            "  --fifo PRIO      time under SCHED_FIFO at priority 1 .. 99 (needs CAP_SYS_NICE; "
            "default: off)\n",
            BENCH_CYCLES_MIN, BENCH_CYCLES_MAX, BENCH_CYCLES_MAX);
}

static int parse_u32(const char *opt, const char *s, uint32_t lo, uint32_t hi, uint32_t *v)
{
    char *end;
    errno = 0;
    const unsigned long x = strtoul(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0' || s[0] == '-' || x < lo || x > hi) {
        fprintf(stderr, "bench-cycle: %s wants a whole number in %u .. %u, not '%s'\n", opt, lo, hi,
                s);
        return -1;
    }
    *v = (uint32_t)x;
    return 0;
}

static int parse_args(int argc, char **argv, options *o)
{
    static const struct option longopts[] = {
        {"scenario", required_argument, NULL, 's'}, {"set", required_argument, NULL, 'S'},
        {"cycles", required_argument, NULL, 'n'},   {"warmup", required_argument, NULL, 'w'},
        {"cpu", required_argument, NULL, 'c'},      {"fifo", required_argument, NULL, 'f'},
        {"help", no_argument, NULL, 'h'},           {NULL, 0, NULL, 0},
    };
    memset(o, 0, sizeof *o);
    o->scenario = "sim/scenarios/approach.ini";
    o->cycles = 20000u;
    o->warmup = 2000u;
    o->cpu = -1;
    int c;
    uint32_t v;
    while ((c = getopt_long(argc, argv, "s:n:w:c:f:h", longopts, NULL)) != -1) {
        switch (c) {
        case 's': o->scenario = optarg; break;
        case 'S':
            if (o->n_sets >= APP_SETS_MAX) {
                fprintf(stderr, "bench-cycle: more than %u --set options\n", APP_SETS_MAX);
                return 2;
            }
            o->sets[o->n_sets++] = optarg;
            break;
        case 'n':
            if (parse_u32("--cycles", optarg, BENCH_CYCLES_MIN, BENCH_CYCLES_MAX, &o->cycles))
                return 2;
            break;
        case 'w':
            if (parse_u32("--warmup", optarg, 0u, BENCH_CYCLES_MAX, &o->warmup)) return 2;
            break;
        case 'c':
            if (parse_u32("--cpu", optarg, 0u, 4095u, &v)) return 2;
            o->cpu = (int)v;
            break;
        case 'f':
            if (parse_u32("--fifo", optarg, 1u, 99u, &o->fifo_prio)) return 2;
            break;
        case 'h': usage(stdout); exit(0);
        default: usage(stderr); return 2;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "bench-cycle: unexpected argument '%s'\n", argv[optind]);
        usage(stderr);
        return 2;
    }
    return 0;
}

/* The controller and the parts' own workspaces, restarted at the start of every replay. */
typedef struct {
    ctrl_data cd;
    rx_workspace rxw;
    rx_result rxr;
    imp_ws imp;
    imp_out impout;
    kin_data d;
    perc_cloud cloud;
    perc_result closest;
    sc_result sc;
    double g_nm[KIN_NJ];
    double mass[KIN_NJ][KIN_NJ];
} bench_state;

static int restart(const ctrl_model *cm, const app_config *cfg, bench_state *b)
{
    char err[512];
    if (bc_ctrl_start(cm, cfg, &b->cd, err, sizeof err) != 0) {
        fprintf(stderr, "bench-cycle: %s\n", err);
        return -1;
    }
    rx_workspace_init(&b->rxw);
    (void)imp_init(&b->imp, &cfg->ctrl.imp, NULL, 0); /* same settings ctrl_init accepted */
    return 0;
}

/* Pass 1: ctrl_step alone. Returns the number of cycles whose command differed from the
 * recording's, or -1 on a restart failure. */
static int64_t pass_full(const ctrl_model *cm, const app_config *cfg, bench_state *b,
                         uint32_t warmup, uint32_t cycles)
{
    int64_t n_diff = 0;
    ctrl_out out;
    for (uint32_t i = 0; i < warmup + cycles; i++) {
        const uint32_t k = i % g_rec.n;
        if (k == 0u && restart(cm, cfg, b) != 0) return -1;
        const ctrl_in *in = &g_rec.in[k];
        const uint64_t t0 = bc_now_ns();
        ctrl_step(cm, &cfg->ctrl, &b->cd, in, &out, BC_CYCLE_US);
        const uint64_t t1 = bc_now_ns();
        if (i >= warmup) g_samples_us[P_FULL][i - warmup] = bc_elapsed_us(t0, t1);
        n_diff += memcmp(out.tau_nm, g_rec.tau_nm[k], sizeof out.tau_nm) != 0 ||
                  memcmp(out.q_des_rad, g_rec.q_des_rad[k], sizeof out.q_des_rad) != 0;
    }
    return n_diff;
}

/* Pass 2: the parts, each on the inputs ctrl_step had (or built) in the same cycle. Returns the
 * number of part results that differed from ctrl_step's, or -1 on a restart failure. */
static int64_t pass_parts(const ctrl_model *cm, const app_config *cfg, bench_state *b,
                          uint32_t warmup, uint32_t cycles)
{
    const ctrl_settings *cs = &cfg->ctrl;
    sc_settings sc_on = cs->sc;
    sc_on.enabled = 1; /* ctrl_step computes m_c whether the term is on or not */
    int64_t n_diff = 0;
    ctrl_out out;
    for (uint32_t i = 0; i < warmup + cycles; i++) {
        const uint32_t k = i % g_rec.n;
        if (k == 0u && restart(cm, cfg, b) != 0) return -1;
        const ctrl_in *in = &g_rec.in[k];
        double t[P_COUNT] = {0};
        uint64_t t0 = bc_now_ns();
        (void)perc_cycle(&cs->perc, cm->km, &cm->pm, in->q_rad, in->rd, &b->d, &b->cloud,
                         &b->closest);
        uint64_t t1 = bc_now_ns();
        t[P_PERC] = bc_elapsed_us(t0, t1);

        ctrl_step(cm, cs, &b->cd, in, &out, BC_CYCLE_US);
        ctrl_data *cd = &b->cd;

        t0 = bc_now_ns();
        sc_from_perception(&sc_on, &cd->d, &cd->closest, &b->sc);
        t1 = bc_now_ns();
        t[P_SC] = bc_elapsed_us(t0, t1);

        t0 = bc_now_ns();
        kin_gravity(cm->km, &cd->d, b->g_nm);
        kin_mass_matrix(cm->km, &cd->d, b->mass);
        t1 = bc_now_ns();
        t[P_DYN] = bc_elapsed_us(t0, t1);

        t0 = bc_now_ns();
        rx_process(&cm->rxm, &cs->rx, &cd->rxin, &b->rxw, &b->rxr, BC_CYCLE_US);
        t1 = bc_now_ns();
        t[P_RX] = bc_elapsed_us(t0, t1);

        t0 = bc_now_ns();
        (void)imp_process(&b->imp, &cd->impin, &b->impout, BC_CYCLE_US);
        t1 = bc_now_ns();
        t[P_IMP] = bc_elapsed_us(t0, t1);

        if (i >= warmup) {
            for (int p = P_PERC; p < P_COUNT; p++) g_samples_us[p][i - warmup] = t[p];
        }
        n_diff += b->closest.min_dist_m != cd->closest.min_dist_m &&
                  !(isinf(b->closest.min_dist_m) && isinf(cd->closest.min_dist_m));
        n_diff += memcmp(b->closest.ja, cd->closest.ja, sizeof b->closest.ja) != 0;
        n_diff += memcmp(b->sc.m_c, cd->sc.m_c, sizeof b->sc.m_c) != 0;
        n_diff += memcmp(b->g_nm, cd->impin.g_nm, sizeof b->g_nm) != 0;
        n_diff += memcmp(b->mass, cd->impin.m_kgm2, sizeof b->mass) != 0;
        n_diff += memcmp(b->rxr.qd_rad_s, cd->rxr.qd_rad_s, sizeof b->rxr.qd_rad_s) != 0;
        n_diff += memcmp(b->impout.tau_nm, cd->impout.tau_nm, sizeof b->impout.tau_nm) != 0;
        n_diff += memcmp(out.tau_nm, g_rec.tau_nm[k], sizeof out.tau_nm) != 0;
    }
    return n_diff;
}

static void print_header(const options *o, const app_config *cfg, int cpu, const char *pin_err,
                         uint32_t cycles, const uint64_t preempt[2])
{
    char machine[512];
    bc_machine(machine, sizeof machine);
    double load[3] = {0.0, 0.0, 0.0};
    FILE *f = fopen("/proc/loadavg", "r");
    if (f) {
        if (fscanf(f, "%lf %lf %lf", &load[0], &load[1], &load[2]) != 3)
            load[0] = load[1] = load[2] = NAN;
        fclose(f);
    }
    const bc_recording *r = &g_rec;
    printf("\n== Control cycle (ctrl_step: perception of 32 modules -> kinematics -> reactive QP "
           "-> impedance + tank) ==\n");
    printf("machine:   %s; ", machine);
    if (cpu >= 0)
        printf("pinned to CPU %d; ", cpu);
    else
        printf("NOT pinned (%s); ", pin_err);
    printf("%s; load average %.2f %.2f %.2f\n", o->fifo_prio ? "SCHED_FIFO" : "normal scheduling",
           load[0], load[1], load[2]);
    printf("           preempted (involuntary context switches) %llu times in the full-cycle pass, "
           "%llu in the parts pass\n",
           (unsigned long long)preempt[0], (unsigned long long)preempt[1]);
    printf("inputs:    kinematic replay of '%s' (%s", cfg->sf.world.name, o->scenario);
    for (uint32_t i = 0; i < o->n_sets; i++) printf(" --set %s", o->sets[i]);
    printf("): %u cycles at 1 kHz, replayed %.1f times per pass\n", r->n,
           (double)cycles / (double)r->n);
    printf("           collision avoidance %s, safe configuration %s, impedance %s\n",
           cfg->ctrl.rx.collision_avoidance ? "on" : "off", cfg->ctrl.sc.enabled ? "on" : "off",
           imp_mode_name(cfg->ctrl.imp.mode));
    printf("           points/cycle %.1f; cycles with an obstacle < %.2f m: %.1f %%; QP obstacle "
           "rows/cycle %.2f;\n",
           (double)r->n_points / (double)r->n, cfg->ctrl.rx.d_influence_m,
           100.0 * r->n_cycles_near / (double)r->n, (double)r->n_qp_rows / (double)r->n);
    printf("           closest obstacle %.3f m; lowest K %.1f Nm/rad; slack-QP cycles %u, stop "
           "cycles %u\n",
           r->min_dist_m, r->k_min_nm_rad, r->n_slack, r->n_stop);
    printf("           sensor samples: %llu ToF targets (each hit checked on the obstacle "
           "surface), %llu capacitive on\n",
           (unsigned long long)r->n_tof_hits, (unsigned long long)r->n_cap_on);
}

int main(int argc, char **argv)
{
    options o;
    const int prc = parse_args(argc, argv, &o);
    if (prc) return prc;

    static app_config cfg;
    char err[512];
    if (app_config_load(&cfg, o.scenario, o.sets, o.n_sets, err, sizeof err) != 0) {
        fprintf(stderr, "bench-cycle: %s\n", err);
        return 2;
    }
    const double n_rec_d = floor(cfg.sf.world.duration_s * 1e6 / BC_CYCLE_US);
    if (!(n_rec_d >= 1.0) || n_rec_d > BC_REC_MAX) {
        fprintf(stderr,
                "bench-cycle: %s: duration_s %g gives %.0f cycles; the replay holds 1 .. %u\n",
                o.scenario, cfg.sf.world.duration_s, n_rec_d, BC_REC_MAX);
        return 2;
    }
    static ctrl_model cm;
    ctrl_model_init(&cm);
    if (bc_record(&cm, &cfg, (uint32_t)n_rec_d, &g_rec, err, sizeof err) != 0) {
        fprintf(stderr, "bench-cycle: %s: %s\n", o.scenario, err);
        return 2;
    }

    char pin_err[256] = "";
    const int cpu = rt_pin_cpu(o.cpu, pin_err, sizeof pin_err);
    if (cpu < 0 && o.cpu >= 0) {
        fprintf(stderr, "bench-cycle: --cpu %d: %s\n", o.cpu, pin_err);
        return 2;
    }

    if (o.fifo_prio && bc_set_fifo((int)o.fifo_prio, err, sizeof err) != 0) {
        fprintf(stderr, "bench-cycle: --fifo %u: %s\n", o.fifo_prio, err);
        return 2;
    }
    static bench_state b;
    uint64_t preempt[2];
    uint64_t c0 = bc_preemptions();
    const int64_t diff_full = pass_full(&cm, &cfg, &b, o.warmup, o.cycles);
    preempt[0] = bc_preemptions() - c0;
    c0 = bc_preemptions();
    const int64_t diff_parts = diff_full < 0 ? -1 : pass_parts(&cm, &cfg, &b, o.warmup, o.cycles);
    preempt[1] = bc_preemptions() - c0;
    if (o.fifo_prio && bc_set_fifo(0, err, sizeof err) != 0)
        fprintf(stderr, "bench-cycle: %s\n", err);
    if (diff_full < 0 || diff_parts < 0) return 1;

    /* What one clock_gettime pair costs, so the smallest rows can be read against it. */
    double timer_us[1000];
    for (uint32_t i = 0; i < 1000u; i++) {
        const uint64_t t0 = bc_now_ns();
        const uint64_t t1 = bc_now_ns();
        timer_us[i] = bc_elapsed_us(t0, t1);
    }
    const bc_stats timer = bc_summarise(timer_us, 1000u);

    print_header(&o, &cfg, cpu, pin_err, o.cycles, preempt);
    printf("%-32s %10s %10s %10s  (n = %u per row, clock_gettime(CLOCK_MONOTONIC) per call)\n",
           "part", "median us", "p99 us", "max us", o.cycles);
    bc_stats full = {0};
    for (int p = 0; p < P_COUNT; p++) {
        const bc_stats s = bc_summarise(g_samples_us[p], o.cycles);
        if (p == P_FULL) full = s;
        printf("%-32s %10.3f %10.3f %10.3f  %s\n", PART_NAME[p], s.median, s.p99, s.max,
               PART_WHAT[p]);
    }
    if (o.cycles < 20000u)
        printf("(fewer than 20000 cycles per row: the p99 rests on few samples)\n");
    printf("(an empty clock_gettime pair takes %.3f us median: included in every row)\n",
           timer.median);
    printf("target: full cycle p99 <= %.0f us (5 %% of the 1 kHz budget): %s (%.3f us)\n",
           BENCH_TARGET_P99_US, full.p99 <= BENCH_TARGET_P99_US ? "met" : "MISSED", full.p99);
    if (diff_full != 0 || diff_parts != 0) {
        fprintf(
            stderr,
            "bench-cycle: the timed runs did not compute what the recording did: %lld full-cycle "
            "commands and %lld part results differ\n",
            (long long)diff_full, (long long)diff_parts);
        return 1;
    }
    printf("check: both passes reproduced the recorded commands and ctrl_step's own part results "
           "bit for bit\n");
    return 0;
}
