/* nmt_master.c: the NMT master's per-node policy (see nmt_master.h). */
#include "host/app/nmt_master.h"

#include <assert.h>
#include <stdio.h>
#include <string.h>

#include "cuff.h"
#include "host/canrx/cantx.h"

/* Names as proto/cuff.dbc's value tables spell them (the generated choices check the values). */
_Static_assert(CUFF_HB_N1_STATE_BOOT_CHOICE == 0u &&
                   CUFF_HB_N1_STATE_PRE_OPERATIONAL_CHOICE == 1u &&
                   CUFF_HB_N1_STATE_OPERATIONAL_CHOICE == 2u && CUFF_HB_N1_STATE_FAULT_CHOICE == 3u,
               "HB state values");
_Static_assert(CUFF_HB_N1_FAULT_NONE_CHOICE == 0u && CUFF_HB_N1_FAULT_SYNC_TIMEOUT_CHOICE == 1u &&
                   CUFF_HB_N1_FAULT_ALL_SENSORS_FAILED_CHOICE == 2u &&
                   CUFF_HB_N1_FAULT_TX_FAILED_CHOICE == 3u,
               "HB fault values");
static const char *const STATE_NAMES[] = {"BOOT", "PRE_OPERATIONAL", "OPERATIONAL", "FAULT"};
static const char *const FAULT_NAMES[] = {"NONE", "SYNC_TIMEOUT", "ALL_SENSORS_FAILED",
                                          "TX_FAILED"};
static const char *const CMD_NAMES[] = {"?", "START", "STOP", "RESET", "CLEAR_FAULT"};

const char *nmt_state_name(uint8_t state)
{
    return state < sizeof STATE_NAMES / sizeof STATE_NAMES[0] ? STATE_NAMES[state] : "?";
}

const char *nmt_fault_name(uint8_t fault)
{
    return fault < sizeof FAULT_NAMES / sizeof FAULT_NAMES[0] ? FAULT_NAMES[fault] : "?";
}

void nmt_master_init(nmt_master *m)
{
    assert(m);
    memset(m, 0, sizeof *m);
}

uint32_t nmt_master_step(nmt_master *m, const canrx_config *rxc, const canrx_state *rx,
                         uint64_t now_us, nmt_cmd cmds[CUFF_COUNT])
{
    assert(m && rxc && rx && cmds && rxc->node_count <= CUFF_COUNT);
    if (!m->started) {
        m->started = 1;
        m->t0_us = now_us;
    }
    uint32_t n_cmd = 0;
    for (uint32_t i = 0; i < rxc->node_count; i++) {
        const canrx_node *cn = &rx->node[i];
        nmt_node *n = &m->node[i];
        uint8_t cmd;
        uint64_t period;
        if (!cn->hb_seen) {
            if (now_us - m->t0_us < NMT_POKE_AFTER_US) continue;
            cmd = CANTX_CMD_RESET;
            period = NMT_POKE_PERIOD_US;
        } else if (cn->state == CUFF_HB_N1_STATE_OPERATIONAL_CHOICE) {
            continue;
        } else {
            cmd = cn->state == CUFF_HB_N1_STATE_FAULT_CHOICE ? CANTX_CMD_CLEAR_FAULT
                                                             : CANTX_CMD_START;
            period = NMT_RETRY_PERIOD_US;
        }
        if (n->cmd_sent && now_us - n->cmd_us < period) continue;
        cmds[n_cmd].node_id = rxc->node[i].node_id;
        cmds[n_cmd].cmd = cmd;
        n_cmd++;
        n->cmd_us = now_us;
        n->cmd_sent = 1;
        n->last_cmd = cmd;
        n->cmds++;
    }
    return n_cmd;
}

int nmt_all_operational(const canrx_config *rxc, const canrx_state *rx)
{
    for (uint32_t i = 0; i < rxc->node_count; i++) {
        if (!rx->node[i].hb_seen || rx->node[i].state != CUFF_HB_N1_STATE_OPERATIONAL_CHOICE)
            return 0;
    }
    return 1;
}

int nmt_time_base_mismatch(const canrx_config *rxc, const canrx_state *rx, uint8_t want)
{
    for (uint32_t i = 0; i < rxc->node_count; i++) {
        if (rx->node[i].hb_seen && rx->node[i].time_base != want) return (int)i;
    }
    return -1;
}

void nmt_describe(const nmt_master *m, const canrx_config *rxc, const canrx_state *rx, char *out,
                  size_t out_len)
{
    assert(out && out_len > 0);
    out[0] = '\0';
    size_t used = 0;
    for (uint32_t i = 0; i < rxc->node_count && used < out_len; i++) {
        const canrx_node *cn = &rx->node[i];
        const nmt_node *n = &m->node[i];
        char cmds[64] = "";
        if (n->cmds)
            snprintf(cmds, sizeof cmds, ", %u command%s sent (last %s)", (unsigned)n->cmds,
                     n->cmds == 1 ? "" : "s", CMD_NAMES[n->last_cmd < 5 ? n->last_cmd : 0]);
        int w;
        if (!cn->hb_seen)
            w = snprintf(out + used, out_len - used, "%scuff %u (node %u): no heartbeat%s",
                         i ? "; " : "", (unsigned)CUFF_DESC[i].cuff, (unsigned)rxc->node[i].node_id,
                         cmds);
        else
            w = snprintf(out + used, out_len - used,
                         "%scuff %u (node %u): %s, fault %s, %s clock%s", i ? "; " : "",
                         (unsigned)CUFF_DESC[i].cuff, (unsigned)rxc->node[i].node_id,
                         nmt_state_name(cn->state), nmt_fault_name(cn->fault),
                         cn->time_base ? "plant" : "own", cmds);
        if (w < 0) break;
        used += (size_t)w;
    }
}
