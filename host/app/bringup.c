/* bringup.c: see bringup.h. */
#include "host/app/bringup.h"

#include <assert.h>
#include <stdio.h>

#include "cuff.h"
#include "cuff_desc.h"
#include "host/app/mono_clock.h"
#include "host/app/rx_drain.h"

#define BRINGUP_STEP_US 1000u /* one look at the bus per millisecond */

bringup_status bringup_run(const bringup_settings *s, const cuffbus *bus, const canrx_config *rxc,
                           canrx_state *rx, cantx_state *tx, nmt_master *nm,
                           volatile sig_atomic_t *stop, char *err, size_t err_len)
{
    assert(s && bus && rxc && rx && tx && nm && stop && err);
    nmt_master_init(nm);
    const uint64_t t0 = s->sil ? 0 : app_mono_us();
    uint64_t sil_us = 0;
    /* Bounded: the timeout ends it (SIL time grows by a step per pass, wall time by a wait). */
    for (;;) {
        if (*stop) return BRINGUP_STOPPED;
        bus->advance(bus->ctx, BRINGUP_STEP_US);
        const uint64_t now = s->sil ? (sil_us += BRINGUP_STEP_US) : app_mono_us();
        rx_drain(bus, rxc, rx, s->clock, 0, NULL);
        if (s->need_plant_clock) {
            const int i = nmt_time_base_mismatch(rxc, rx, CUFF_HB_N1_TIME_BASE_PLANT_CHOICE);
            if (i >= 0) {
                snprintf(err, err_len,
                         "--lockstep needs cuff nodes on the plant's clock, but cuff %u (node %u) "
                         "runs on its own "
                         "clock: start the nodes with 'cuff-node --cuff N --bus IF --stim IF "
                         "--clock plant' "
                         "(tools/hil-run does), or run robot-host --realtime",
                         (unsigned)CUFF_DESC[i].cuff, (unsigned)rxc->node[i].node_id);
                return BRINGUP_WRONG_CLOCK;
            }
        }
        if (nmt_all_operational(rxc, rx)) return BRINGUP_OK;
        nmt_cmd cmds[CUFF_COUNT];
        const uint32_t n = nmt_master_step(nm, rxc, rx, now, cmds);
        for (uint32_t c = 0; c < n; c++) {
            canrx_frame f;
            /* A failed write is retried by the master's next period; the timeout bounds it. */
            if (cantx_cmd(rxc, tx, cmds[c].node_id, cmds[c].cmd, &f) == CANTX_OK)
                bus->send(bus->ctx, &f);
        }
        if (now - t0 > s->timeout_us) {
            char who[512];
            nmt_describe(nm, rxc, rx, who, sizeof who);
            snprintf(err, err_len, "cuff nodes not operational after %.0f s%s: %s%s",
                     1e-6 * (double)s->timeout_us, s->sil ? " of SIL time" : "", who,
                     s->sil ? ""
                            : " (is a cuff-node running for each cuff on that bus: cuff-node "
                              "--cuff N --bus IF "
                              "--stim IF?)");
            return BRINGUP_TIMEOUT;
        }
        if (!s->sil) bus->wait(bus->ctx, BRINGUP_STEP_US);
    }
}
