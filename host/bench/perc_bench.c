/* perc-bench: compute time of the geometry part of one control cycle, native build.
 *
 * usage: perc-bench [iterations]     (default 20000; 1000 .. 1000000)
 *
 * Times, per call, over configurations cycling through 256 random ones with all 32 ToF modules
 * seeing something and a quarter of the capacitive electrodes active (the worst realistic load:
 * 40 points): kin_forward, kin_gravity, kin_mass_matrix, perc_cycle (FK + module poses + cloud +
 * closest points per link + J_a) and sc_from_perception. Prints median and p99 in microseconds. */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/xrng.h"
#include "host/bench/bc_timing.h"
#include "host/perception/perc.h"
#include "host/safecfg/sc.h"

#define BENCH_MAX 1000000u
#define BENCH_NQ  256u

static double samples_us[BENCH_MAX];

static void report(const char *name, uint32_t n)
{
    const bc_stats s = bc_summarise(samples_us, n);
    printf("%-26s median %8.3f us   p99 %8.3f us   (n = %u)\n", name, s.median, s.p99, n);
}

int main(int argc, char **argv)
{
    uint32_t n = 20000u;
    if (argc > 2) {
        fprintf(stderr, "usage: %s [iterations]\n", argv[0]);
        return 2;
    }
    if (argc == 2) {
        char *end = NULL;
        errno = 0;
        const unsigned long v = strtoul(argv[1], &end, 10);
        if (errno != 0 || end == argv[1] || *end != '\0' || v < 1000u || v > BENCH_MAX) {
            fprintf(stderr, "%s: iterations must be an integer in 1000..%u, got '%s'\n", argv[0],
                    BENCH_MAX, argv[1]);
            return 2;
        }
        n = (uint32_t)v;
    }

    static double qs[BENCH_NQ][KIN_NJ];
    static perc_reading rd[BENCH_NQ][PERC_NMOD];
    xrng rng;
    xrng_seed(&rng, 1, 0);
    for (uint32_t c = 0; c < BENCH_NQ; ++c) {
        for (uint32_t j = 0; j < KIN_NJ; ++j)
            qs[c][j] = xrng_range(&rng, kin_iiwa7.q_min_rad[j], kin_iiwa7.q_max_rad[j]);
        for (uint32_t k = 0; k < PERC_NMOD; ++k) {
            rd[c][k].tof_valid = 1;
            rd[c][k].tof_range_m = xrng_range(&rng, 0.05, 0.95);
            rd[c][k].cap_active = xrng_uniform(&rng) < 0.25;
        }
    }

    perc_settings ps;
    perc_model pm;
    sc_settings ss;
    perc_settings_default(&ps);
    perc_model_init(&pm);
    sc_settings_default(&ss);
    static kin_data d;
    static perc_cloud pc;
    static perc_result pr;
    static sc_result sr;
    double g[KIN_NJ], M[KIN_NJ][KIN_NJ];
    volatile double sink = 0.0; /* keeps the optimiser from dropping the work */

    for (uint32_t i = 0; i < n; ++i) {
        const uint64_t t0 = bc_now_ns();
        kin_forward(&kin_iiwa7, qs[i % BENCH_NQ], &d);
        samples_us[i] = bc_elapsed_us(t0, bc_now_ns());
        sink += d.pos_m[KIN_FLANGE][2];
    }
    report("kin_forward", n);

    for (uint32_t i = 0; i < n; ++i) {
        kin_forward(&kin_iiwa7, qs[i % BENCH_NQ], &d);
        const uint64_t t0 = bc_now_ns();
        kin_gravity(&kin_iiwa7, &d, g);
        samples_us[i] = bc_elapsed_us(t0, bc_now_ns());
        sink += g[1];
    }
    report("kin_gravity", n);

    for (uint32_t i = 0; i < n; ++i) {
        kin_forward(&kin_iiwa7, qs[i % BENCH_NQ], &d);
        const uint64_t t0 = bc_now_ns();
        kin_mass_matrix(&kin_iiwa7, &d, M);
        samples_us[i] = bc_elapsed_us(t0, bc_now_ns());
        sink += M[1][1];
    }
    report("kin_mass_matrix", n);

    uint32_t pts = 0;
    for (uint32_t i = 0; i < n; ++i) {
        const uint64_t t0 = bc_now_ns();
        perc_cycle(&ps, &kin_iiwa7, &pm, qs[i % BENCH_NQ], rd[i % BENCH_NQ], &d, &pc, &pr);
        samples_us[i] = bc_elapsed_us(t0, bc_now_ns());
        sink += pr.min_dist_m;
        pts += pc.n_pts;
    }
    report("perc_cycle (FK+cloud+cp)", n);

    for (uint32_t i = 0; i < n; ++i) {
        perc_cycle(&ps, &kin_iiwa7, &pm, qs[i % BENCH_NQ], rd[i % BENCH_NQ], &d, &pc, &pr);
        const uint64_t t0 = bc_now_ns();
        sc_from_perception(&ss, &d, &pr, &sr);
        samples_us[i] = bc_elapsed_us(t0, bc_now_ns());
        sink += sr.f_lin[0];
    }
    report("sc_from_perception", n);

    printf("points per cycle: %.1f on average (32 ToF + capacitive)\n", (double)pts / n);
    return sink == 12345.678 ? 1 : 0;
}
