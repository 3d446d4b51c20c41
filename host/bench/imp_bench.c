/* imp-bench: time of one imp_process() cycle (stiffness map, slew, tank, damping, law), native
 * build, on varying inputs with a coupled mass matrix; prints median and p99 per damping method.
 *
 *   imp-bench [CYCLES]      (default 20000 timed cycles per method, after 2000 warm-up cycles)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/xrng.h"
#include "host/bench/bc_timing.h"
#include "host/impedance/imp.h"

#define N          IMP_NJ
#define MAX_CYCLES 1000000

static xrng rng; /* the inputs' stream, seeded in main() */
static double urand(double lo, double hi)
{
    return xrng_range(&rng, lo, hi);
}

/* A mass matrix of the iiwa's magnitudes (kg m^2) with coupling, SPD by construction. */
static void mass(double m[N * N])
{
    static const double diag[N] = {2.8, 2.4, 1.0, 0.9, 0.2, 0.1, 0.02};
    double b[N * N];
    for (int i = 0; i < N * N; ++i) b[i] = urand(-0.3, 0.3);
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) {
            double t = 0.0;
            for (int k = 0; k < N; ++k) t += b[i * N + k] * b[j * N + k];
            m[i * N + j] = sqrt(diag[i] * diag[j]) * (0.3 * t / N + (i == j ? 1.0 : 0.0));
        }
}

int main(int argc, char **argv)
{
    long cycles = 20000;
    if (argc > 1) {
        char *end = NULL;
        cycles = strtol(argv[1], &end, 10);
        if (*end != '\0' || cycles < 100 || cycles > MAX_CYCLES) {
            fprintf(stderr, "imp-bench: CYCLES must be an integer 100..%d\n", MAX_CYCLES);
            return 2;
        }
    }
    static double t_us[MAX_CYCLES];
    xrng_seed(&rng, 1, 0);
    printf("imp_process, one 1 kHz cycle, %ld timed cycles per method (native build)\n", cycles);
    for (int method = 0; method < 2; ++method) {
        imp_settings s;
        imp_settings_default(&s);
        s.damping = method ? IMP_DAMP_MODAL : IMP_DAMP_DIAG;
        imp_ws ws;
        if (imp_init(&ws, &s, NULL, 0) != IMP_OK) return 1;
        imp_in in;
        memset(&in, 0, sizeof in);
        imp_out out;
        double sink = 0.0;
        for (long c = -2000; c < cycles; ++c) {
            if ((c & 63) == 0) mass(in.m_kgm2);
            for (int i = 0; i < N; ++i) {
                in.q_rad[i] = urand(-1, 1);
                in.q_des_rad[i] = in.q_rad[i] + urand(-0.05, 0.05);
                in.qd_rad_s[i] = urand(-1, 1);
                in.qd_des_rad_s[i] = urand(-1, 1);
                in.g_nm[i] = urand(-30, 30);
                in.dist_link_m[i] = urand(0.05, 0.6);
            }
            const uint64_t t0 = bc_now_ns();
            imp_process(&ws, &in, &out, 1000u);
            const uint64_t t1 = bc_now_ns();
            sink += out.tau_nm[0];
            if (c >= 0) t_us[c] = bc_elapsed_us(t0, t1);
        }
        const bc_stats st = bc_summarise(t_us, (uint32_t)cycles);
        printf("  damping %-5s  median %6.2f us   p99 %6.2f us   max %6.2f us   (refused %llu, "
               "sink %.3g)\n",
               method ? "modal" : "diag", st.median, st.p99, st.max,
               (unsigned long long)ws.tank.n_refused, sink);
    }
    /* p99 and max include preemption by whatever else runs on the machine: say how busy it was. */
    FILE *la = fopen("/proc/loadavg", "r");
    double l1 = -1.0;
    if (la) {
        if (fscanf(la, "%lf", &l1) != 1) l1 = -1.0;
        fclose(la);
    }
    if (l1 >= 0.0) printf("  (1-minute load average during the run: %.2f)\n", l1);
    return 0;
}
