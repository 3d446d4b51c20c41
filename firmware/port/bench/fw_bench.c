/* fw_bench.c: native timing of the node firmware's work per event, median and p99 over
 * many repetitions: one raw sample (ToF or capacitive) through processing and diagnostics,
 * one SYNC answered with all PROX frames of cuff 1 (12 modules, 6 frames with E2E), one
 * fw_node_process() tick. Built as fw-bench-fixed and fw-bench-float from this one source.
 *
 * usage: fw-bench-{fixed,float} [REPETITIONS]   (default 20000, at most 200000)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common/pctl.h"
#include "common/xrng.h"
#include "firmware/core/fw_num.h"
#include "firmware/node/fw_node.h"
#include "proto/e2e/e2e_p11.h"

#define REPS_MAX 200000u

static uint32_t g_ns[REPS_MAX];

static uint64_t now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static void report(const char *what, uint32_t n)
{
    pctl_sort_u32(g_ns, n);
    printf("%-34s median %6u ns   p99 %6u ns   (n=%u)\n", what,
           (unsigned)g_ns[pctl_index(n, PCTL_MEDIAN)], (unsigned)g_ns[pctl_index(n, PCTL_P99)],
           (unsigned)n);
}

static fw_can_frame sync_frame(e2e_p11_protect_state *st, uint16_t cycle)
{
    fw_can_frame f = {FW_ID_SYNC, 4, {0, 0, (uint8_t)cycle, (uint8_t)(cycle >> 8)}};
    e2e_p11_config cfg = {FW_ID_SYNC, E2E_P11_DATAID_BOTH, 1};
    (void)e2e_p11_protect(&cfg, st, f.data, f.dlc);
    return f;
}

int main(int argc, char **argv)
{
    uint32_t reps = 20000;
    if (argc > 2 || (argc == 2 && (atol(argv[1]) < 100 || atol(argv[1]) > (long)REPS_MAX))) {
        fprintf(stderr, "usage: %s [REPETITIONS 100..%u]\n", argv[0], (unsigned)REPS_MAX);
        return 2;
    }
    if (argc == 2) {
        reps = (uint32_t)atol(argv[1]);
    }
    static fw_node n;
    fw_node_init(&n, 1);
    fw_node_process(&n, 1000);
    fw_can_frame f;
    while (fw_node_tx_peek(&n, &f)) {
        fw_node_tx_drop(&n);
    }
    /* START, with long timeouts so nothing faults while we measure. */
    n.cfg.sync_timeout_ms = 0;
    n.cfg.data_timeout_ms = 10000;
    n.diag_set.timeout_us = 10000000u;
    n.nmt.state = FW_NMT_OP;
    printf("cuff node firmware, %s build\n", FW_FIXED ? "fixed-point" : "float");
    xrng rng; /* the samples' values (integer draws only: the fixed build has no float) */
    xrng_seed(&rng, 1, 0);
    for (uint32_t i = 0; i < reps; i++) {
        fw_sensor_sample s = {(uint8_t)(i % n.module_count),
                              FW_SENSOR_TOF,
                              0,
                              0,
                              (uint16_t)(200u + xrng_below(&rng, 256u)),
                              0};
        uint64_t t0 = now_ns();
        fw_node_rx_sample(&n, &s);
        g_ns[i] = (uint32_t)(now_ns() - t0);
    }
    report("ToF sample (filter + diagnostics)", reps);
    for (uint32_t i = 0; i < reps; i++) {
        fw_sensor_sample s = {(uint8_t)(i % n.module_count),     FW_SENSOR_CAP, 0, 0, 0,
                              5000000u + xrng_below(&rng, 4096u)};
        uint64_t t0 = now_ns();
        fw_node_rx_sample(&n, &s);
        g_ns[i] = (uint32_t)(now_ns() - t0);
    }
    report("capacitive sample", reps);
    e2e_p11_protect_state host = {0};
    for (uint32_t i = 0; i < reps; i++) {
        fw_can_frame sf = sync_frame(&host, (uint16_t)i);
        uint64_t t0 = now_ns();
        fw_node_rx_frame(&n, &sf);
        g_ns[i] = (uint32_t)(now_ns() - t0);
        n.window_rx = 0;
        while (fw_node_tx_peek(&n, &f)) {
            fw_node_tx_drop(&n);
        }
    }
    report("SYNC -> 6 PROX frames (12 modules)", reps);
    for (uint32_t i = 0; i < reps; i++) {
        uint64_t t0 = now_ns();
        fw_node_process(&n, 1000);
        g_ns[i] = (uint32_t)(now_ns() - t0);
        while (fw_node_tx_peek(&n, &f)) {
            fw_node_tx_drop(&n);
        }
    }
    report("process tick (1 ms)", reps);
    return n.nmt.state == FW_NMT_OP ? 0 : 1;
}
