/* canrx-bench: cost of the host's cuff-bus receive path per frame and per SYNC cycle.
 *
 * usage: canrx-bench [CYCLES]     (default 20000; 1..10000000)
 *
 * Every cycle: canrx_sync, then each node's PROX frames (made as a node makes them: cantools
 * packing of cuff_fw + E2E protect, prepared before timing), every 10th cycle one heartbeat
 * per node, every 50th one frame with a bad CRC. Prints median and p99 of the time per
 * frame (canrx_process_frame) and per cycle (sync + all of its frames), in ns, measured with
 * CLOCK_MONOTONIC. Run natively (the CAN VM's emulated CPU says nothing about the target). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/pctl.h"
#include "cuff_fw.h"
#include "host/bench/bc_timing.h"
#include "host/canrx/canrx.h"

#define FRAMES_MAX 32u

/* The p-th percentile (p in hundredths of a percent) of v[0..n-1]; v must be sorted. */
static unsigned long long pct(const uint64_t *v, size_t n, uint32_t p_x100)
{
    return (unsigned long long)v[pctl_index(n, p_x100)];
}

static uint8_t ctr[0x800];

static void protect(canrx_frame *f)
{
    e2e_p11_config e = {(uint16_t)f->id, E2E_P11_DATAID_BOTH, 1u};
    e2e_p11_protect_state ps = {ctr[f->id]};
    (void)e2e_p11_protect(&e, &ps, f->data, f->len);
    ctr[f->id] = ps.counter;
}

int main(int argc, char **argv)
{
    long cycles = 20000;
    if (argc > 2 ||
        (argc == 2 && ((cycles = strtol(argv[1], NULL, 10)) < 1 || cycles > 10000000))) {
        fprintf(stderr, "usage: canrx-bench [CYCLES]   (CYCLES 1..10000000, default 20000)\n");
        return 2;
    }
    static canrx_config cfg;
    static canrx_state st;
    canrx_config_init(&cfg);
    canrx_reset(&cfg, &st);
    uint64_t *per_frame = malloc(sizeof(uint64_t) * (size_t)cycles * FRAMES_MAX);
    uint64_t *per_cycle = malloc(sizeof(uint64_t) * (size_t)cycles);
    if (!per_frame || !per_cycle) {
        fprintf(stderr, "canrx-bench: out of memory for %ld cycles\n", cycles);
        return 1;
    }
    size_t nf = 0;
    uint64_t t_us = 1000000u;
    uint32_t rejected = 0;
    for (long c = 0; c < cycles; c++) {
        canrx_frame fr[FRAMES_MAX];
        uint32_t k = 0;
        for (uint32_t i = 0; i < cfg.node_count; i++) {
            uint32_t nid = cfg.node[i].node_id;
            if (c % 10 == 0) {
                struct cuff_fw_hb_n1_t h = {.state = 2, .uptime = (uint32_t)c};
                fr[k] = (canrx_frame){0x700u + nid, 0, 8u, {0}};
                (void)cuff_fw_hb_n1_pack(fr[k].data, &h, 8);
                protect(&fr[k++]);
            }
            for (uint32_t p = 0; p < cfg.node[i].pairs; p++) {
                struct cuff_fw_prox_n1_p0_t m;
                cuff_fw_prox_n1_p0_init(&m);
                m.cycle = (uint8_t)(c & 0xF);
                m.m0_range = (uint16_t)(200 + p);
                m.m1_range = (uint16_t)(300 + p);
                fr[k] = (canrx_frame){0x200u + 16u * nid + p, 0, 8u, {0}};
                (void)cuff_fw_prox_n1_p0_pack(fr[k].data, &m, 8);
                protect(&fr[k++]);
            }
        }
        if (c % 50 == 0) {
            fr[k - 1].data[3] ^= 1u; /* bad CRC */
        }
        uint64_t t0 = bc_now_ns();
        canrx_sync(&cfg, &st, (uint32_t)c, t_us);
        for (uint32_t j = 0; j < k; j++) {
            uint64_t a = bc_now_ns();
            canrx_result r = canrx_process_frame(&cfg, &st, &fr[j], t_us + 100u * (j + 1u));
            per_frame[nf++] = bc_now_ns() - a;
            rejected += (r != CANRX_OK);
        }
        per_cycle[c] = bc_now_ns() - t0;
        t_us += 10000u;
    }
    printf("canrx-bench: %ld cycles, %zu frames (%u not ok, by design: bad CRCs and the frames "
           "after them)\n",
           cycles, nf, rejected);
    pctl_sort_u64(per_frame, nf);
    pctl_sort_u64(per_cycle, (size_t)cycles);
    printf("per frame: median %llu ns, p99 %llu ns\n", pct(per_frame, nf, PCTL_MEDIAN),
           pct(per_frame, nf, PCTL_P99));
    printf("per cycle: median %llu ns, p99 %llu ns (sync + %u..%u frames)\n",
           pct(per_cycle, (size_t)cycles, PCTL_MEDIAN), pct(per_cycle, (size_t)cycles, PCTL_P99),
           16u, 19u);
    free(per_frame);
    free(per_cycle);
    return 0;
}
