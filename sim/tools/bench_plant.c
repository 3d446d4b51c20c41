/* bench-plant: native timing of the plant.
 *
 *  1. one control step (PLANT_SUBSTEPS physics steps) plus all module ray casts and the capacitive
 *     model forced every step: median and p99 per step, in microseconds;
 *  2. the plant alone as the host uses it (sensors at their own rates): real-time factor;
 *  3. bare MuJoCo: mj_step of a copy of the same model, PLANT_SUBSTEPS per control step, from
 *     the same start, replaying run 2's torques and obstacle (mocap) positions open loop, with
 *     no sensor model, no contact cull, no contact or torque measurement: the floor under 2.
 * The arm follows the scenario under the PD stand-in (its cost is not timed), for the scenario's
 * duration (as robot-host runs it, so that the two time the same phases of the scenario: its
 * approach, contact and retreat) or --steps control steps. With --replay LOG, runs 2 and 3
 * replay instead the torques a robot-host run of the same scenario commanded (its LCM log,
 * sim/tools/torque_log.h): the plant alone then runs the very motion, contacts and collision
 * passes robot-host's plant ran, checked step by step against the state the log measured.
 *
 * usage: bench-plant [--model XML] [--scenario FILE] [--steps N | --replay LOG] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common/pctl.h"
#include "sim/tools/pd_hold.h"
#include "sim/tools/torque_log.h"

#define STEPS_MAX 200000u
#define MOCAP_MAX 32u
#define CTRL_MAX  16u

static double clock_us(clockid_t id)
{
    struct timespec t;
    clock_gettime(id, &t);
    return (double)t.tv_sec * 1e6 + (double)t.tv_nsec * 1e-3;
}

static double now_us(void)
{
    return clock_us(CLOCK_MONOTONIC);
}
/* CPU time of this thread: what the step costs, without the time other processes on a
 * shared machine take the core away (which the wall-clock p99 does include). */
static double cpu_us(void)
{
    return clock_us(CLOCK_THREAD_CPUTIME_ID);
}

/* One timed run's line (tools/bench-sil reads it): wall and CPU time per control step and the
 * real-time factors they give. */
static void print_rate(const char *what, unsigned long steps, double wall_us, double cpu_us)
{
    printf("%s: %.2f us/step wall, real-time factor %.0f (CPU %.2f us/step, factor %.0f)\n", what,
           wall_us / (double)steps, (double)steps * PLANT_DT_US / wall_us, cpu_us / (double)steps,
           (double)steps * PLANT_DT_US / cpu_us);
}

_Static_assert(TORQUE_LOG_MAX == STEPS_MAX, "a replay is at most as long as a run");

static double sample_us[STEPS_MAX];
static torque_log g_replay;
static double ctrl_log[STEPS_MAX][CTRL_MAX];       /* run 2's actuator inputs, for run 3 */
static double mocap_log[STEPS_MAX][3 * MOCAP_MAX]; /* run 2's obstacle positions, for run 3 */

int main(int argc, char **argv)
{
    const char *model = "build/gen/sim/iiwa7_cuffs.xml",
               *scen_path = "sim/scenarios/moving_obstacle.ini", *replay = NULL;
    unsigned long steps = 0; /* 0: the scenario's duration */
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--model"))
            model = argv[i + 1];
        else if (!strcmp(argv[i], "--scenario"))
            scen_path = argv[i + 1];
        else if (!strcmp(argv[i], "--replay"))
            replay = argv[i + 1];
        else if (!strcmp(argv[i], "--steps")) {
            char *end;
            steps = strtoul(argv[i + 1], &end, 10);
            if (*end != '\0' || steps < 100 || steps > STEPS_MAX) {
                fprintf(stderr, "bench-plant: --steps %s: want a whole number 100..%u\n",
                        argv[i + 1], STEPS_MAX);
                return 2;
            }
        } else {
            fprintf(stderr, "bench-plant: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    if (argc % 2 == 0) {
        fprintf(stderr,
                "usage: bench-plant [--model XML] [--scenario FILE] [--steps 100..%u | --replay "
                "LOG]\n"
                "  (default: the scenario's duration in %u us control steps under a PD stand-in;\n"
                "   --replay: the torques of robot-host's LCM log LOG of the same scenario)\n",
                STEPS_MAX, (unsigned)PLANT_DT_US);
        return 2;
    }
    if (replay && steps) {
        fprintf(stderr, "bench-plant: --replay runs the log's cycles; it takes no --steps\n");
        return 2;
    }
    static scen_file sf;
    char err[512];
    if (scen_file_load(&sf, scen_path, NULL, 0, err, sizeof err)) {
        fprintf(stderr, "bench-plant: %s\n", err);
        return 1;
    }
    if (replay) {
        if (torque_log_read(replay, &g_replay, err, sizeof err)) {
            fprintf(stderr, "bench-plant: --replay %s\n", err);
            return 1;
        }
        steps = g_replay.n;
    }
    if (replay && strcmp(g_replay.scenario, sf.world.name) != 0) {
        fprintf(stderr, "bench-plant: --replay %s is a run of scenario '%s', not of %s ('%s')\n",
                replay, g_replay.scenario, scen_path, sf.world.name);
        return 1;
    }
    if (steps == 0) {
        const double n = sf.world.duration_s / (PLANT_DT_US * 1e-6);
        if (!(n >= 100.0 && n <= (double)STEPS_MAX)) {
            fprintf(stderr,
                    "bench-plant: %s: duration_s %g gives %.0f steps, want 100..%u (--steps)\n",
                    scen_path, sf.world.duration_s, n, STEPS_MAX);
            return 1;
        }
        steps = (unsigned long)(n + 0.5);
    }
    plant *p = plant_open(model, err, sizeof err);
    if (!p || plant_reset(p, &sf.world, err, sizeof err)) {
        fprintf(stderr, "bench-plant: %s\n", err);
        return 1;
    }
    pd_settings pds;
    pd_data pd;
    pd_default_settings(&pds);
    pd_reset(&pd, p, &sf);
    static sens_data sd;
    sens_reset(&sd, sf.world.seed);
    const sens_model *sm = plant_sensor_model(p);

    double cpu_full_us = 0.0;
    for (unsigned long k = 0; k < steps; k++) {
        double tau[PLANT_NJ];
        pd_torque(&pd, &pds, p, &sf, tau);
        plant_apply_torque(p, tau);
        const double c0 = cpu_us(), t0 = now_us();
        plant_step(p);
        sens_sample_all(&sd, sm, &sf.world.sens, plant_mj_model(p), plant_mj_data(p));
        sample_us[k] = now_us() - t0;
        cpu_full_us += cpu_us() - c0;
    }
    pctl_sort_f64(sample_us, steps);
    const double med = sample_us[pctl_index(steps, PCTL_MEDIAN)],
                 p99 = sample_us[pctl_index(steps, PCTL_P99)];

    if (plant_reset(p, &sf.world, err, sizeof err)) {
        fprintf(stderr, "bench-plant: %s\n", err);
        return 1;
    }
    pd_reset(&pd, p, &sf);
    const mjModel *pm = plant_mj_model(p);
    if ((unsigned)pm->nmocap > MOCAP_MAX || (unsigned)pm->nu > CTRL_MAX) {
        fprintf(stderr, "bench-plant: %d mocap bodies and %d actuators, at most %u and %u\n",
                pm->nmocap, pm->nu, MOCAP_MAX, CTRL_MAX);
        return 1;
    }
    /* run 3's model and start: copies of the plant's own after the reset */
    mjModel *bm = mj_copyModel(NULL, pm);
    mjData *bd = bm ? mj_copyData(NULL, bm, plant_mj_data(p)) : NULL;
    if (!bd) {
        fprintf(stderr, "bench-plant: could not copy the model for the bare run\n");
        return 1;
    }
    bm->opt.disableflags &= ~mjDSBL_CONTACT; /* the plant's cull may have left it set */
    double plant_us = 0.0, plant_cpu_us = 0.0;
    for (unsigned long k = 0; k < steps; k++) {
        double tau[PLANT_NJ];
        if (replay) {
            plant_state st;
            plant_get_state(p, &st);
            if (memcmp(st.q_rad, g_replay.q_rad[k], sizeof st.q_rad) != 0) {
                fprintf(stderr,
                        "bench-plant: --replay %s: at cycle %lu the plant's joint positions "
                        "differ from the logged ones: not %s's run as it stands (the plant's --set "
                        "options, or the build, differ)\n",
                        replay, k, scen_path);
                return 1;
            }
            memcpy(tau, g_replay.tau_nm[k], sizeof tau);
        } else {
            pd_torque(&pd, &pds, p, &sf, tau);
        }
        plant_apply_torque(p, tau);
        memcpy(ctrl_log[k], plant_mj_data(p)->ctrl, sizeof(double) * (size_t)pm->nu);
        const double c0 = cpu_us(), t0 = now_us();
        plant_step(p);
        plant_us += now_us() - t0;
        plant_cpu_us += cpu_us() - c0;
        memcpy(mocap_log[k], plant_mj_data(p)->mocap_pos, sizeof(double) * 3u * (size_t)pm->nmocap);
    }
    double bare_us = 0.0, bare_cpu_us = 0.0;
    for (unsigned long k = 0; k < steps; k++) {
        memcpy(bd->ctrl, ctrl_log[k], sizeof(double) * (size_t)bm->nu);
        if (k) memcpy(bd->mocap_pos, mocap_log[k - 1], sizeof(double) * 3u * (size_t)bm->nmocap);
        const double c0 = cpu_us(), t0 = now_us();
        for (uint32_t s = 0; s < PLANT_SUBSTEPS; s++) mj_step(bm, bd);
        bare_us += now_us() - t0;
        bare_cpu_us += cpu_us() - c0;
    }
    mj_deleteData(bd);
    mj_deleteModel(bm);
    printf("bench-plant: %lu control steps of %u us (%u physics substeps), scenario %s, %u "
           "modules; %s\n",
           steps, (unsigned)PLANT_DT_US, (unsigned)PLANT_SUBSTEPS, sf.world.name,
           (unsigned)sm->n_modules,
           replay ? "runs 2 and 3 replay robot-host's torques (--replay)" : "the PD stand-in");
    printf(
        "step + %u rays + capacitive model: median %.2f us, p99 %.2f us (wall); mean %.2f us CPU\n",
        (unsigned)sm->n_modules, med, p99, cpu_full_us / (double)steps);
    print_rate("plant alone (sensors at their rates)", steps, plant_us, plant_cpu_us);
    char bare[64];
    snprintf(bare, sizeof bare, "bare mj_step x %u (no sensors, no cull)",
             (unsigned)PLANT_SUBSTEPS);
    print_rate(bare, steps, bare_us, bare_cpu_us);
    plant_close(p);
    return 0;
}
