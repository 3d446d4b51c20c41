/* libFuzzer harness (a): the host's cuff-bus receive path, host/canrx (frame
 * classification, cantools decoding, E2E checking, per-node state), with SYNCs between.
 *
 * op % 4 == 0..2: a received frame (id & 0x7FF, or any 29-bit id with flag EXT), arriving
 *                 arg x 10 µs after the previous event; op % 4 == 3: arg x 10 µs later the
 *                 host sends SYNC, cycle = the record's id field.
 * After every event the module's invariants are checked: a violation is a finding (abort), as is
 * any ASan/UBSan report or assert. */
#include <stdio.h>
#include <stdlib.h>

#include "host/canrx/canrx.h"
#include "tests/fuzz/fuzz_input.h"

const char fuzz_harness_name[] = "canrx";

#define CHECK(c)                                                                                   \
    do {                                                                                           \
        if (!(c)) {                                                                                \
            fprintf(stderr, "fuzz_canrx: invariant broken: %s (%s:%d)\n", #c, __FILE__, __LINE__); \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

static void check_state(const canrx_config *cfg, const canrx_state *st, uint32_t events,
                        uint64_t now_us)
{
    uint32_t handled = st->unknown_id + st->host_id + st->flood;
    for (uint32_t i = 0; i < cfg->node_count; i++) {
        const canrx_node *n = &st->node[i];
        const canrx_counters *c = &n->cnt;
        handled += c->frames_ok + c->repeated + c->wrong_seq + c->bad_crc + c->bad_dlc +
                   c->bad_value + c->unknown_id + c->flood;
        CHECK(n->state <= 3u && n->fault <= 3u);
        CHECK((n->cycle_mask & ~canrx_expected_mask(cfg, i)) == 0u);
        CHECK(n->cfg_rsp_result <= 5u);
        for (uint32_t m = 0; m < CUFF_MODULES_MAX; m++) {
            const canrx_module *mod = &n->module[m];
            CHECK(mod->range_mm <= 1023u && mod->tof_status <= 7u && mod->cap <= 1u);
            CHECK(mod->cap_strength_af <= 255u * 4096u && mod->cap_strength_af % 4096u == 0u);
            CHECK(m < cfg->node[i].module_count || !mod->seen);
            CHECK(!mod->seen || (st->sync_seen && mod->rx_us <= now_us));
        }
        for (uint32_t k = 0; k < CANRX_MSG_COUNT; k++) {
            CHECK(n->e2e[k].last_counter <= E2E_P11_COUNTER_MAX);
        }
    }
    /* Every frame is counted once (stale PROX frames are counted as late only). */
    CHECK(handled <= st->frames_total && st->frames_total <= events);
}

int LLVMFuzzerTestOneInput(const uint8_t *buf, size_t size)
{
    static canrx_config cfg;
    static canrx_state st;
    canrx_config_init(&cfg);
    canrx_reset(&cfg, &st);
    uint64_t t_us = 1000000u;
    uint32_t frames = 0;
    uint32_t stale = 0;
    fuzz_rec r;
    for (size_t i = 0; fuzz_rec_get(buf, size, i, &r); i++) {
        t_us += 10u * (uint64_t)r.arg;
        if (r.op % 4u == 3u) {
            canrx_sync(&cfg, &st, r.id, t_us);
            continue;
        }
        canrx_frame f;
        f.flags = r.flags & (CANRX_FLAG_EXT | CANRX_FLAG_RTR);
        f.id = (f.flags & CANRX_FLAG_EXT) ? (((uint32_t)r.spare << 16 | r.id) & 0x1FFFFFFFu)
                                          : (r.id & 0x7FFu);
        f.len = r.len;
        memcpy(f.data, r.data, sizeof f.data);
        canrx_result res = canrx_process_frame(&cfg, &st, &f, t_us);
        CHECK(res <= CANRX_STALE);
        stale += res == CANRX_STALE;
        frames++;
        check_state(&cfg, &st, frames, t_us);
        if (res == CANRX_OK || res == CANRX_OK_LATE) {
            /* an accepted PROX frame is stored as the current cycle's, at this time */
            if (f.id >= 0x210u && f.id < 0x280u && !(f.flags & CANRX_FLAG_EXT)) {
                CHECK(st.sync_seen);
                int idx = canrx_node_index(&cfg, (f.id - 0x200u) / 16u);
                CHECK(idx >= 0);
                const canrx_module *m = &st.node[idx].module[2u * (f.id & 0xFu)];
                CHECK(m->seen && m->cycle == st.sync_cycle && m->rx_us == t_us);
            }
        }
    }
    uint32_t late = 0;
    for (uint32_t i = 0; i < cfg.node_count; i++) {
        late += st.node[i].cnt.late;
    }
    CHECK(stale <= late);
    return 0;
}
