#include "host/app/stats.h"

#include <string.h>

#include "cuff_desc.h"

void app_stats_init(app_stats *s)
{
    memset(s, 0, sizeof *s);
}

void stats_hist_add(stats_hist *h, double v)
{
    if (!(v >= 0.0)) v = 0.0;
    uint64_t b = (uint64_t)(v / STATS_BIN_US);
    if (b >= STATS_BINS) b = STATS_BINS - 1;
    h->bins[b]++;
    h->n++;
    if (v > h->max) h->max = v;
}

double stats_hist_quantile(const stats_hist *h, double p)
{
    if (h->n == 0) return 0.0;
    const uint64_t want = (uint64_t)(p * (double)h->n);
    uint64_t acc = 0;
    for (uint32_t b = 0; b < STATS_BINS; b++) {
        acc += h->bins[b];
        if (acc > want) return (b + 0.5) * STATS_BIN_US;
    }
    return h->max;
}

void app_stats_cycle(app_stats *s, const cuffsafe_cycle_t *c, bool realtime)
{
    stats_hist_add(&s->compute_us, c->compute_us);
    if (realtime) {
        if (c->cycle_us > 0.0f) stats_hist_add(&s->cycle_us, c->cycle_us);
        stats_hist_add(&s->jitter_us, c->jitter_us);
        if (c->sensor_to_torque_us > 0.0f) stats_hist_add(&s->s2t_us, c->sensor_to_torque_us);
        if (c->overrun) s->overruns++;
    }
}

void app_stats_phases(app_stats *s, const uint64_t t_ns[APP_PHASES + 1])
{
    for (uint32_t i = 0; i < APP_PHASES; i++) s->phase_ns[i] += t_ns[i + 1] - t_ns[i];
    s->cycles++;
}

static void line(FILE *out, const char *name, const stats_hist *h)
{
    fprintf(out, "  %-22s median %8.2f  p99 %8.2f  max %8.2f us  (%llu samples)\n", name,
            stats_hist_quantile(h, 0.5), stats_hist_quantile(h, 0.99), h->max,
            (unsigned long long)h->n);
}

void app_stats_print(const app_stats *s, FILE *out, const char *scenario, const char *mode,
                     double plant_s, double wall_s, const world_stats *ws, uint64_t telem_failures,
                     const canrx_state *rx, bool realtime)
{
    fprintf(out, "robot-host: %s (%s): %.3f s plant time in %.3f s wall time, %.1fx real time\n",
            scenario, mode, plant_s, wall_s, wall_s > 0 ? plant_s / wall_s : 0.0);
    line(out, "controller compute", &s->compute_us);
    if (s->cycles) {
        static const char *const name[APP_PHASES] = {"nodes and bus", "controller", "plant",
                                                     "telemetry"};
        double all_us = 0.0;
        for (uint32_t i = 0; i < APP_PHASES; i++) all_us += 1e-3 * (double)s->phase_ns[i];
        fprintf(out, "  cycle work             %.2f us per cycle:", all_us / (double)s->cycles);
        for (uint32_t i = 0; i < APP_PHASES; i++) {
            const double us = 1e-3 * (double)s->phase_ns[i];
            fprintf(out, "%s %s %.2f us (%.0f %%)", i ? "," : "", name[i], us / (double)s->cycles,
                    all_us > 0.0 ? 100.0 * us / all_us : 0.0);
        }
        fprintf(out, "\n");
        if (s->plant_thread)
            fprintf(out, "                         (the plant on a thread of its own: 'plant' is "
                         "the control thread's wait for its state,\n"
                         "                         'nodes and bus' includes the wait for its "
                         "sensors)\n");
    }
    if (realtime) {
        line(out, "cycle period", &s->cycle_us);
        if (s->spin_us)
            fprintf(out,
                    "  pacing                 clock_nanosleep to %u us before each slot, then spin",
                    (unsigned)s->spin_us);
        else
            fprintf(out, "  pacing                 clock_nanosleep to each slot (no spin)");
        if (s->rt_cpu >= 0)
            fprintf(out, "; control loop on CPU %d, telemetry writer off it\n", (int)s->rt_cpu);
        else
            fprintf(out, "; not pinned\n");
        line(out, "wake-up jitter", &s->jitter_us);
        line(out, "sensor-to-torque", &s->s2t_us);
        fprintf(out, "  overruns               %llu (work past the next slot), missed slots %llu\n",
                (unsigned long long)s->overruns, (unsigned long long)s->missed_slots);
    }
    unsigned long long sat = 0;
    for (uint32_t j = 0; j < WORLD_NJ; j++) sat += ws->saturations[j];
    fprintf(
        out,
        "  plant: %llu steps, %llu torque saturations, %llu bad commands, %llu physics warnings, "
        "%llu collision passes skipped (no contact possible)\n",
        (unsigned long long)ws->steps, sat, (unsigned long long)ws->bad_commands,
        (unsigned long long)ws->physics_warnings, (unsigned long long)ws->collision_skips);
    if (ws->physics_warnings)
        fprintf(out, "  plant: first physics warning at t = %.3f s: %s\n", ws->first_warning_t_s,
                ws->first_warning);
    for (uint32_t i = 0; i < CUFF_COUNT; i++) {
        const canrx_counters *c = &rx->node[i].cnt;
        fprintf(out,
                "  cuff %u: %u ok, %u late, %u missing, %u lost, %u repeated, %u wrong seq, %u bad "
                "crc, "
                "%u bad dlc, %u unknown id, %u flood\n",
                (unsigned)CUFF_DESC[i].cuff, c->frames_ok, c->late, c->missing, c->lost,
                c->repeated, c->wrong_seq, c->bad_crc, c->bad_dlc, c->unknown_id, c->flood);
    }
    fprintf(out,
            "  bus: %u frames, %u unknown id, %u host ids from others, %u flood; telemetry "
            "failures %llu\n",
            rx->frames_total, rx->unknown_id, rx->host_id, rx->flood,
            (unsigned long long)telem_failures);
}
