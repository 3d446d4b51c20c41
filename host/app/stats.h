/* stats: robot-host's end-of-run summary (cycle timing percentiles, counters), kept in a fixed
 * histogram so the loop never allocates. */
#ifndef HOST_APP_STATS_H
#define HOST_APP_STATS_H
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "cuffsafe_cycle_t.h"
#include "host/canrx/canrx.h"
#include "host/world/world.h"

#define STATS_BIN_US 0.25
#define STATS_BINS   80000u /* 0 .. 20 ms */

typedef struct {
    uint32_t bins[STATS_BINS];
    uint64_t n;
    double max;
} stats_hist;

/* Where a cycle's work goes, summed over the run (pacing's sleep and spin excluded): the cuff
 * nodes and their bus (in SIL the three firmwares run inside the bus's time step) with the
 * supervisor, the controller, the plant (torque in, physics and sensor models, truth out) and
 * telemetry (encoding into the writer's ring). tools/bench-sil names these shares. */
typedef enum {
    APP_PHASE_BUS = 0,
    APP_PHASE_CTRL,
    APP_PHASE_PLANT,
    APP_PHASE_TELEM,
    APP_PHASES
} app_phase;

typedef struct {
    stats_hist compute_us, cycle_us, jitter_us, s2t_us;
    uint64_t phase_ns[APP_PHASES];
    uint64_t cycles;
    uint64_t overruns;
    uint64_t missed_slots; /* real-time: 1 ms slots skipped after waking too late */
    uint32_t spin_us;      /* real-time: the pacing's spin margin (0: sleep only) */
    int32_t rt_cpu;        /* real-time: the control thread's own CPU, -1: not pinned */
    int plant_thread;      /* the plant stepped on a thread of its own (--threads 2) */
} app_stats;

void app_stats_init(app_stats *s);
void stats_hist_add(stats_hist *h, double v);
/* Value below which a fraction p (0..1) of the samples lie: the centre of the STATS_BIN_US bin
 * that holds the sample of 1-based rank floor(p n) + 1 (h->max for p = 1; 0 without samples).
 * Not common/pctl's sort of the samples: this summary keeps no samples, so that the control
 * loop never allocates. The rank is pctl's nearest rank ceil(p n) except where p n is a whole
 * number (one rank higher), and the value is good to half a bin. */
double stats_hist_quantile(const stats_hist *h, double p);
void app_stats_cycle(app_stats *s, const cuffsafe_cycle_t *c, bool realtime);
/* One cycle's phases: t_ns[0] its work's start, t_ns[p + 1] the end of phase p (app_phase). */
void app_stats_phases(app_stats *s, const uint64_t t_ns[APP_PHASES + 1]);
void app_stats_print(const app_stats *s, FILE *out, const char *scenario, const char *mode,
                     double plant_s, double wall_s, const world_stats *ws, uint64_t telem_failures,
                     const canrx_state *rx, bool realtime);

#endif
