/* qp-bench: the QP half of `make bench-host`.
 *
 *   qp-bench record FILE [--cycles N]
 *       runs the controller's reactive-motion QP (host/reactive) in closed loop on the
 *       controller's kinematics (host/kin) and perception geometry (host/perception) for N
 *       1 kHz cycles of a scene with obstacles (below), and writes each cycle's exact QP
 *       (1)-(4) as one JSON line (qp-solve format). A summary goes to stderr.
 *   qp-bench time FILE [--rounds R] [--solutions OUT]
 *       solves every instance of FILE in order, cold (no active-set guess) and warm (from the
 *       previous cycle's active set, as the controller does), R rounds, timing each qp_solve()
 *       with CLOCK_MONOTONIC; prints one JSON object with median and p99 (us) to stdout and
 *       writes the warm answers (qp-solve result lines) to OUT.
 *
 * The scene: the flange tracks a horizontal circle (r 0.15 m, 4 s period) at a working
 * posture while (a) a forearm-like row of 16 points swings towards and away from the elbow
 * (closest approach inside d_safe, 2.5 s period) and (b) a 4 x 4 table patch of points lies
 * 0.2 m under the flange. 1 mm uniform noise on every point, fixed seed.
 *
 * tools/bench-qp drives both steps and times daqp, osqp and quadprog on the same FILE.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/xrng.h"
#include "host/bench/bc_timing.h"
#include "host/kin/kin.h"
#include "host/perception/perc.h"
#include "host/qp/qp.h"
#include "host/qp/qp_json.h"
#include "host/reactive/reactive.h"

#define LINE_MAX_CHARS 65536

static int record(const char *path, long cycles)
{
    FILE *out = fopen(path, "w");
    if (!out) {
        fprintf(stderr, "qp-bench: cannot write '%s': %s\n", path, strerror(errno));
        return 2;
    }
    static kin_data kd;
    static perc_model pm;
    static perc_cloud pc;
    static perc_result pr;
    static rx_workspace rw;
    static rx_input in;
    static char line[LINE_MAX_CHARS];
    perc_settings ps;
    rx_model rm;
    rx_settings rs;
    rx_result rr;
    perc_settings_default(&ps);
    perc_model_init(&pm);
    rx_model_iiwa7(&rm);
    rx_settings_default(&rs);
    rx_workspace_init(&rw);
    xrng noise;
    xrng_seed(&noise, 1, 0);

    const double dt = 1e-3, two_pi = 6.283185307179586;
    double q[KIN_NJ] = {0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0};
    kin_forward(&kin_iiwa7, q, &kd);
    double c0[3], elbow0[3];
    memcpy(c0, kd.pos_m[KIN_FLANGE], sizeof c0);
    memcpy(elbow0, kd.pos_m[4], sizeof elbow0);
    long n_mode[3] = {0, 0, 0}, rows = 0, rows_max = 0;
    double dmin = INFINITY, err_max = 0.0, err_sum = 0.0;
    long n_active_obs = 0;
    for (long t = 0; t < cycles; ++t) {
        double ts = (double)t * dt;
        kin_forward(&kin_iiwa7, q, &kd);
        memset(&in, 0, sizeof in);
        kin_jac_flange(&kd, in.J);
        /* task: circle about c0 with a P term on the position error */
        double ph = two_pi * ts / 4.0, r = 0.15, w = two_pi / 4.0;
        double pd[3] = {c0[0] + r * (cos(ph) - 1.0), c0[1] + r * sin(ph), c0[2]};
        double vd[3] = {-r * w * sin(ph), r * w * cos(ph), 0.0};
        double e2 = 0.0;
        for (int k = 0; k < 3; ++k) {
            in.xd[k] = vd[k] + 5.0 * (pd[k] - kd.pos_m[KIN_FLANGE][k]);
            e2 += (pd[k] - kd.pos_m[KIN_FLANGE][k]) * (pd[k] - kd.pos_m[KIN_FLANGE][k]);
        }
        err_max = fmax(err_max, sqrt(e2));
        err_sum += sqrt(e2);
        memcpy(in.q_rad, q, sizeof q);
        /* obstacles */
        perc_cloud_begin(&pm, &kd, &pc);
        double off = 0.26 + 0.16 * cos(two_pi * ts / 2.5);
        for (int i = 0; i < 16; ++i) {
            double p[3] = {elbow0[0] - 0.15 + 0.02 * i, elbow0[1] + off, elbow0[2] + 0.05};
            for (int k = 0; k < 3; ++k) p[k] += 1e-3 * xrng_range(&noise, -1.0, 1.0);
            (void)perc_cloud_add_point(&pc, p);
        }
        for (int i = 0; i < 16; ++i) {
            double p[3] = {c0[0] - 0.15 + 0.1 * (i % 4), c0[1] - 0.15 + 0.1 * (i / 4), c0[2] - 0.2};
            for (int k = 0; k < 3; ++k) p[k] += 1e-3 * xrng_range(&noise, -1.0, 1.0);
            (void)perc_cloud_add_point(&pc, p);
        }
        perc_closest(&ps, &pm, &kd, &pc, &pr);
        for (uint32_t l = 0; l < KIN_NJ; ++l) {
            const perc_link_closest *lc = &pr.link[l];
            if (!lc->valid) continue;
            int32_t i = in.n_obs++;
            in.dist_m[i] = lc->dist_m;
            memcpy(in.s_hat[i], lc->s_hat, sizeof in.s_hat[i]);
            memcpy(in.Jc[i], lc->jc, sizeof in.Jc[i]);
            dmin = fmin(dmin, lc->dist_m);
        }
        in.has_ja = pr.min_dist_m < rs.d_influence_m;
        memcpy(in.Ja, pr.ja, sizeof in.Ja);
        rx_mode mode = rx_process(&rm, &rs, &in, &rw, &rr, 1000);
        n_mode[mode] += 1;
        for (int32_t i = 0; i < in.n_obs; ++i) n_active_obs += rr.obs_active[i];
        rows += rr.n_rows;
        if (rr.n_rows > rows_max) rows_max = rr.n_rows;
        if (!qp_json_problem(&rw.qp, line, sizeof line)) {
            fprintf(stderr, "qp-bench: instance %ld does not fit the line buffer\n", t);
            fclose(out);
            return 2;
        }
        fprintf(out, "%s\n", line);
        for (uint32_t j = 0; j < KIN_NJ; ++j) q[j] += dt * rr.qd_rad_s[j];
    }
    fclose(out);
    fprintf(stderr,
            "qp-bench: recorded %ld cycles to %s: modes qp %ld slack %ld stop %ld; "
            "obstacle rows mean %.2f max %ld, active rows mean %.2f; closest approach %.3f m; "
            "flange tracking error mean %.4f max %.4f m\n",
            cycles, path, n_mode[0], n_mode[1], n_mode[2], (double)rows / (double)cycles, rows_max,
            (double)n_active_obs / (double)cycles, dmin, err_sum / (double)cycles, err_max);
    return 0;
}

static int time_file(const char *path, long rounds, const char *sol_path)
{
    FILE *in = fopen(path, "r");
    if (!in) {
        fprintf(stderr, "qp-bench: cannot open '%s': %s\n", path, strerror(errno));
        return 2;
    }
    size_t cap = 1024, n = 0;
    qp_problem *probs = malloc(cap * sizeof *probs);
    char *line = NULL, err[256];
    size_t lcap = 0;
    ssize_t got;
    while (probs && (got = getline(&line, &lcap, in)) != -1) {
        if (n == cap) {
            cap *= 2;
            qp_problem *np = realloc(probs, cap * sizeof *probs);
            if (!np) break;
            probs = np;
        }
        if (!qp_json_parse(line, &probs[n], err, sizeof err)) {
            fprintf(stderr, "qp-bench: %s: line %zu: %s\n", path, n + 1, err);
            free(line);
            free(probs);
            fclose(in);
            return 2;
        }
        ++n;
    }
    free(line);
    fclose(in);
    if (!probs || n == 0) {
        fprintf(stderr, "qp-bench: %s: no instances\n", path);
        free(probs);
        return 2;
    }
    double *t_cold = malloc(n * (size_t)rounds * sizeof(double));
    double *t_warm = malloc(n * (size_t)rounds * sizeof(double));
    double *t_setup = malloc(n * (size_t)rounds * sizeof(double));
    double *t_active = malloc(n * (size_t)rounds * sizeof(double));
    double *t_csetup = malloc(n * (size_t)rounds * sizeof(double));
    double *t_cactive = malloc(n * (size_t)rounds * sizeof(double));
    qp_result *res = malloc(n * sizeof *res);
    if (!t_cold || !t_warm || !t_setup || !t_active || !t_csetup || !t_cactive || !res) {
        fprintf(stderr, "qp-bench: out of memory\n");
        return 2;
    }
    static qp_workspace w;
    static qp_result r;
    /* The controller builds its QP in one struct right before solving it, so the solver
     * meets the data in cache: copy each instance into that one struct (untimed) rather
     * than time cache misses on a 30 MB array of instances. */
    static qp_problem hot;
    qp_settings cold, warm;
    qp_settings_default(&cold);
    cold.warm_start = false;
    qp_settings_default(&warm);
    long it_cold = 0, it_warm = 0, n_opt = 0, act = 0, rows = 0, kept = 0;
    for (long rd = 0; rd < rounds; ++rd) {
        qp_workspace_init(&w);
        for (size_t i = 0; i < n; ++i) {
            hot = probs[i];
            const uint64_t t0 = bc_now_ns();
            qp_solve(&hot, &cold, &w, &r);
            t_cold[(size_t)rd * n + i] = bc_elapsed_us(t0, bc_now_ns());
            if (rd == 0) it_cold += r.iterations;
        }
        qp_workspace_init(&w);
        for (size_t i = 0; i < n; ++i) {
            hot = probs[i];
            const uint64_t t0 = bc_now_ns();
            qp_solve(&hot, &warm, &w, &r);
            t_warm[(size_t)rd * n + i] = bc_elapsed_us(t0, bc_now_ns());
            if (rd == 0) {
                it_warm += r.iterations;
                kept += r.warm_kept;
                n_opt += r.status == QP_OPTIMAL;
                act += r.n_active;
                rows += probs[i].m;
                res[i] = r;
            }
        }
        /* the same solves again, cold and warm, the two phases timed apart: qp_setup()
         * (checks, factoring H and, warm, the remembered set) and qp_solve_setup() (the
         * active-set phase): the split of daqp's setup_time and solve_time */
        for (int warm_pass = 0; warm_pass < 2; ++warm_pass) {
            const qp_settings *set = warm_pass ? &warm : &cold;
            double *ts = warm_pass ? t_setup : t_csetup, *ta = warm_pass ? t_active : t_cactive;
            qp_workspace_init(&w);
            for (size_t i = 0; i < n; ++i) {
                hot = probs[i];
                const uint64_t t0 = bc_now_ns();
                qp_status st = qp_setup(&hot, set, &w);
                const uint64_t t1 = bc_now_ns();
                if (st == QP_OPTIMAL) qp_solve_setup(&hot, set, &w, &r);
                const uint64_t t2 = bc_now_ns();
                ts[(size_t)rd * n + i] = bc_elapsed_us(t0, t1);
                ta[(size_t)rd * n + i] = bc_elapsed_us(t1, t2);
            }
        }
    }
    const uint32_t ns = (uint32_t)(n * (size_t)rounds);
    const bc_stats c = bc_summarise(t_cold, ns), wa = bc_summarise(t_warm, ns);
    const bc_stats ws = bc_summarise(t_setup, ns), wp = bc_summarise(t_active, ns);
    const bc_stats cs = bc_summarise(t_csetup, ns), cp = bc_summarise(t_cactive, ns);
    printf("{\"instances\":%zu,\"rounds\":%ld,\"optimal\":%ld,\"rows_mean\":%.3f,"
           "\"active_mean\":%.3f,"
           "\"cold\":{\"median_us\":%.4f,\"p99_us\":%.4f,\"iter_mean\":%.3f},"
           "\"warm\":{\"median_us\":%.4f,\"p99_us\":%.4f,\"iter_mean\":%.3f,\"kept\":%.4f},"
           "\"warm_setup\":{\"median_us\":%.4f,\"p99_us\":%.4f},"
           "\"warm_active_set\":{\"median_us\":%.4f,\"p99_us\":%.4f},"
           "\"cold_setup\":{\"median_us\":%.4f,\"p99_us\":%.4f},"
           "\"cold_active_set\":{\"median_us\":%.4f,\"p99_us\":%.4f}}\n",
           n, rounds, n_opt, (double)rows / (double)n, (double)act / (double)n, c.median, c.p99,
           (double)it_cold / (double)n, wa.median, wa.p99, (double)it_warm / (double)n,
           (double)kept / (double)n, ws.median, ws.p99, wp.median, wp.p99, cs.median, cs.p99,
           cp.median, cp.p99);
    int rc = 0;
    if (sol_path) {
        FILE *so = fopen(sol_path, "w");
        static char buf[LINE_MAX_CHARS];
        if (!so) {
            fprintf(stderr, "qp-bench: cannot write '%s': %s\n", sol_path, strerror(errno));
            rc = 2;
        } else {
            for (size_t i = 0; i < n; ++i)
                if (qp_json_result(&probs[i], &res[i], buf, sizeof buf)) fprintf(so, "%s\n", buf);
            fclose(so);
        }
    }
    free(t_cold);
    free(t_warm);
    free(t_setup);
    free(t_active);
    free(t_csetup);
    free(t_cactive);
    free(res);
    free(probs);
    return rc;
}

static long parse_long(const char *s, long lo, long hi, const char *what)
{
    char *end = NULL;
    long v = strtol(s, &end, 10);
    if (!s[0] || *end || v < lo || v > hi) {
        fprintf(stderr, "qp-bench: %s wants an integer %ld..%ld, got '%s'\n", what, lo, hi, s);
        exit(2);
    }
    return v;
}

int main(int argc, char **argv)
{
    if (argc < 3 || (strcmp(argv[1], "record") && strcmp(argv[1], "time"))) {
        fprintf(stderr, "usage: qp-bench record FILE [--cycles N]\n"
                        "       qp-bench time FILE [--rounds R] [--solutions OUT]\n");
        return 2;
    }
    long cycles = 3000, rounds = 5;
    const char *sol = NULL;
    for (int i = 3; i < argc; ++i) {
        if (!strcmp(argv[i], "--cycles") && i + 1 < argc) {
            cycles = parse_long(argv[++i], 1, 1000000, "--cycles");
        } else if (!strcmp(argv[i], "--rounds") && i + 1 < argc) {
            rounds = parse_long(argv[++i], 1, 1000, "--rounds");
        } else if (!strcmp(argv[i], "--solutions") && i + 1 < argc) {
            sol = argv[++i];
        } else {
            fprintf(stderr, "qp-bench: unknown or incomplete option '%s'\n", argv[i]);
            return 2;
        }
    }
    return !strcmp(argv[1], "record") ? record(argv[2], cycles) : time_file(argv[2], rounds, sol);
}
