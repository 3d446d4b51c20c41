/* canrx.c: the host's cuff-bus receive path (see canrx.h). */
#include "host/canrx/canrx.h"

#include <assert.h>
#include <string.h>

#include "cuff.h"

/* The id layout of proto/cuff.dbc ("Id layout" in its header), taken from the generated ids
 * of node 1 so that a changed contract changes this too; the asserts pin the per-node step
 * (every node's messages of one kind share node 1's layout, tests/py/firmware checks it). */
#define ID_SYNC          CUFF_SYNC_FRAME_ID
#define ID_CMD_BASE      (CUFF_CMD_N1_FRAME_ID - 1u)      /* + n */
#define ID_PROX_BASE     (CUFF_PROX_N1_P0_FRAME_ID - 16u) /* + 16 n + p */
#define ID_CFG_REQ_BASE  (CUFF_CFG_REQ_N1_FRAME_ID - 1u)  /* + n */
#define ID_CFG_RSP_BASE  (CUFF_CFG_RSP_N1_FRAME_ID - 1u)
#define ID_DIAG_RX_BASE  (CUFF_DIAG_RX_N1_FRAME_ID - 1u)
#define ID_DIAG_SEQ_BASE (CUFF_DIAG_SEQ_N1_FRAME_ID - 1u)
#define ID_DIAG_HW_BASE  (CUFF_DIAG_HW_N1_FRAME_ID - 1u)
#define ID_HB_BASE       (CUFF_HB_N1_FRAME_ID - 1u)
#define NODE_ID_MAX      7u  /* the layout leaves room for node ids 1..7 */
#define PAIR_SLOTS       16u /* PROX ids per node in the layout */

_Static_assert(CUFF_PROX_N2_P0_FRAME_ID == ID_PROX_BASE + 32u, "PROX id step per node");
_Static_assert(CUFF_PROX_N1_P1_FRAME_ID == CUFF_PROX_N1_P0_FRAME_ID + 1u, "PROX id step per pair");
_Static_assert(CUFF_HB_N2_FRAME_ID == ID_HB_BASE + 2u, "HB id step per node");
_Static_assert(CUFF_DIAG_SEQ_N2_FRAME_ID == ID_DIAG_SEQ_BASE + 2u, "DIAG id step per node");
_Static_assert(CANRX_PAIRS_MAX <= 16u, "cycle_mask holds one bit per pair");
_Static_assert(CUFF_PROX_N1_P0_LENGTH <= CANRX_DLC_MAX && CUFF_HB_N1_LENGTH <= CANRX_DLC_MAX,
               "classical CAN frames");

#define MSG_NONE 0xFFu

void canrx_config_init(canrx_config *cfg)
{
    assert(cfg);
    memset(cfg, 0, sizeof *cfg);
    cfg->node_count = (uint8_t)CUFF_COUNT;
    uint8_t pairs_max = 0;
    for (uint32_t i = 0; i < CUFF_COUNT; i++) {
        assert(CUFF_DESC[i].node_id >= 1u && CUFF_DESC[i].node_id <= NODE_ID_MAX);
        assert(CUFF_DESC[i].module_count >= 1u && CUFF_DESC[i].module_count <= CUFF_MODULES_MAX);
        cfg->node[i].node_id = CUFF_DESC[i].node_id;
        cfg->node[i].module_count = CUFF_DESC[i].module_count;
        cfg->node[i].pairs = (uint8_t)((CUFF_DESC[i].module_count + 1u) / 2u);
        if (cfg->node[i].pairs > pairs_max) {
            pairs_max = cfg->node[i].pairs;
        }
    }
    cfg->max_delta_counter = 3u;
    cfg->deadline_us = 5000u;
    cfg->flood_window_us = 10000u;
    cfg->node_frames_max = (uint16_t)(2u * pairs_max + 6u);
    cfg->bus_frames_max = 60u;
}

static void check_config(const canrx_config *cfg)
{
    /* Our own invariant: a config is made by canrx_config_init (maybe then tuned). */
    assert(cfg && cfg->node_count >= 1u && cfg->node_count <= CUFF_COUNT);
    assert(cfg->max_delta_counter >= 1u && cfg->max_delta_counter <= E2E_P11_COUNTER_MAX);
    assert(cfg->flood_window_us > 0u && cfg->node_frames_max > 0u && cfg->bus_frames_max > 0u);
}

void canrx_reset(const canrx_config *cfg, canrx_state *st)
{
    check_config(cfg);
    assert(st);
    memset(st, 0, sizeof *st);
    for (uint32_t i = 0; i < CUFF_COUNT; i++) {
        for (uint32_t m = 0; m < CANRX_MSG_COUNT; m++) {
            e2e_p11_check_init(&st->node[i].e2e[m]);
        }
    }
}

int canrx_node_index(const canrx_config *cfg, uint32_t node_id)
{
    for (uint32_t i = 0; i < cfg->node_count; i++) {
        if (cfg->node[i].node_id == node_id) {
            return (int)i;
        }
    }
    return -1;
}

uint16_t canrx_expected_mask(const canrx_config *cfg, uint32_t idx)
{
    assert(idx < cfg->node_count);
    return (uint16_t)((1u << cfg->node[idx].pairs) - 1u);
}

bool canrx_cycle_complete(const canrx_config *cfg, const canrx_state *st, uint32_t idx)
{
    uint16_t want = canrx_expected_mask(cfg, idx);
    return st->sync_seen && (st->node[idx].cycle_mask & want) == want;
}

static uint32_t popcount16(uint16_t v)
{
    uint32_t n = 0;
    for (uint32_t b = 0; b < 16u; b++) {
        n += (v >> b) & 1u;
    }
    return n;
}

void canrx_sync(const canrx_config *cfg, canrx_state *st, uint32_t cycle, uint64_t sync_us)
{
    check_config(cfg);
    for (uint32_t i = 0; i < cfg->node_count; i++) {
        canrx_node *n = &st->node[i];
        uint16_t want = canrx_expected_mask(cfg, i);
        if (st->sync_seen && n->expected && (n->cycle_mask & want) != want) {
            n->cnt.missing += popcount16((uint16_t)(want & ~n->cycle_mask));
            n->cnt.cycles_incomplete++;
        }
        n->cycle_mask = 0;
        /* Only an OPERATIONAL node answers a SYNC (cuff.dbc, BO_ 128). */
        n->expected = (uint8_t)(n->hb_seen && n->state == CUFF_HB_N1_STATE_OPERATIONAL_CHOICE);
    }
    st->sync_cycle = cycle;
    st->sync_us = sync_us;
    st->sync_seen = 1;
}

/* Count a frame into a window of window_us; false when it is over max (the count saturates
 * at max + 1, so a flood of any length cannot wrap it). A time going backwards (the
 * caller's clock stepped) starts a new window. */
static bool window_admit(uint64_t *start_us, uint16_t *count, uint16_t max, uint32_t window_us,
                         uint64_t rx_us)
{
    if (*count == 0u || rx_us < *start_us || rx_us - *start_us >= window_us) {
        *start_us = rx_us;
        *count = 0;
    }
    if (*count <= max) {
        (*count)++;
    }
    return *count <= max;
}

typedef enum { ID_UNKNOWN, ID_HOST, ID_NODE_UNKNOWN, ID_NODE_MSG } id_kind;

/* Where an 11-bit id belongs: *node = configured node index, *msg = CANRX_MSG_*. */
static id_kind classify_id(const canrx_config *cfg, uint32_t id, int *node, uint8_t *msg)
{
    *node = -1;
    *msg = MSG_NONE;
    if (id == ID_SYNC) {
        return ID_HOST;
    }
    uint32_t nid = 0;
    bool host = false, prox = false;
    if (id >= ID_PROX_BASE + PAIR_SLOTS && id < ID_PROX_BASE + PAIR_SLOTS * (NODE_ID_MAX + 1u)) {
        nid = (id - ID_PROX_BASE) / PAIR_SLOTS;
        *msg = (uint8_t)((id - ID_PROX_BASE) % PAIR_SLOTS); /* the pair; checked below */
        prox = true;
    } else if (id > ID_CMD_BASE && id <= ID_CMD_BASE + NODE_ID_MAX) {
        nid = id - ID_CMD_BASE;
        host = true;
    } else if (id > ID_CFG_REQ_BASE && id <= ID_CFG_REQ_BASE + NODE_ID_MAX) {
        nid = id - ID_CFG_REQ_BASE;
        host = true;
    } else if (id > ID_CFG_RSP_BASE && id <= ID_CFG_RSP_BASE + NODE_ID_MAX) {
        nid = id - ID_CFG_RSP_BASE;
        *msg = CANRX_MSG_CFG_RSP;
    } else if (id > ID_DIAG_RX_BASE && id <= ID_DIAG_RX_BASE + NODE_ID_MAX) {
        nid = id - ID_DIAG_RX_BASE;
        *msg = CANRX_MSG_DIAG_RX;
    } else if (id > ID_DIAG_SEQ_BASE && id <= ID_DIAG_SEQ_BASE + NODE_ID_MAX) {
        nid = id - ID_DIAG_SEQ_BASE;
        *msg = CANRX_MSG_DIAG_SEQ;
    } else if (id > ID_DIAG_HW_BASE && id <= ID_DIAG_HW_BASE + NODE_ID_MAX) {
        nid = id - ID_DIAG_HW_BASE;
        *msg = CANRX_MSG_DIAG_HW;
    } else if (id > ID_HB_BASE && id <= ID_HB_BASE + NODE_ID_MAX) {
        nid = id - ID_HB_BASE;
        *msg = CANRX_MSG_HB;
    } else {
        return ID_UNKNOWN;
    }
    *node = canrx_node_index(cfg, nid);
    if (*node < 0) {
        return ID_UNKNOWN; /* a layout slot of a node id this robot does not have */
    }
    if (host) {
        return ID_HOST;
    }
    if (prox && *msg >= cfg->node[*node].pairs) {
        return ID_NODE_UNKNOWN; /* a PROX slot beyond the node's modules */
    }
    return ID_NODE_MSG;
}

bool canrx_is_prox_id(const canrx_config *cfg, uint32_t id)
{
    int node;
    uint8_t msg;
    return classify_id(cfg, id, &node, &msg) == ID_NODE_MSG && msg < CANRX_PAIRS_MAX;
}

static uint8_t msg_length(uint8_t msg)
{
    switch (msg) {
    case CANRX_MSG_CFG_RSP: return CUFF_CFG_RSP_N1_LENGTH;
    case CANRX_MSG_DIAG_RX: return CUFF_DIAG_RX_N1_LENGTH;
    case CANRX_MSG_DIAG_SEQ: return CUFF_DIAG_SEQ_N1_LENGTH;
    case CANRX_MSG_DIAG_HW: return CUFF_DIAG_HW_N1_LENGTH;
    case CANRX_MSG_HB: return CUFF_HB_N1_LENGTH;
    default: break;
    }
    assert(msg < CANRX_PAIRS_MAX);
    return CUFF_PROX_N1_P0_LENGTH;
}

static void store_module(const canrx_node_config *nc, canrx_node *n, uint32_t m, uint16_t range,
                         uint8_t status, uint8_t cap, uint8_t strength_raw, uint32_t cycle,
                         uint64_t rx_us)
{
    if (m >= nc->module_count) {
        return; /* the unused half of the last pair of an odd module count */
    }
    canrx_module *mod = &n->module[m];
    mod->range_mm = (uint16_t)cuff_prox_n1_p0_m0_range_decode(range);
    mod->tof_status = status;
    mod->cap = cap;
    mod->cap_strength_af = (uint32_t)cuff_prox_n1_p0_m0_cap_strength_decode(strength_raw);
    mod->cycle = cycle;
    mod->rx_us = rx_us;
    mod->seen = 1;
}

/* A PROX frame that passed E2E. Every PROX_Nn_Pp has the layout of PROX_N1_P0. */
static canrx_result rx_prox(const canrx_config *cfg, canrx_state *st, uint32_t idx, uint8_t pair,
                            const uint8_t *data, uint64_t rx_us)
{
    canrx_node *n = &st->node[idx];
    struct cuff_prox_n1_p0_t p;
    int rc = cuff_prox_n1_p0_unpack(&p, data, CUFF_PROX_N1_P0_LENGTH);
    assert(rc == 0);
    (void)rc;
    if (!cuff_prox_n1_p0_cycle_is_in_range(p.cycle) ||
        !cuff_prox_n1_p0_m0_range_is_in_range(p.m0_range) ||
        !cuff_prox_n1_p0_m1_range_is_in_range(p.m1_range) ||
        !cuff_prox_n1_p0_m0_status_is_in_range(p.m0_status) ||
        !cuff_prox_n1_p0_m1_status_is_in_range(p.m1_status) ||
        !cuff_prox_n1_p0_m0_cap_is_in_range(p.m0_cap) ||
        !cuff_prox_n1_p0_m1_cap_is_in_range(p.m1_cap)) {
        n->cnt.bad_value++;
        return CANRX_BAD_VALUE;
    }
    /* Which SYNC it answers: the nibble must be the current cycle's, and it cannot have
     * been sent before that SYNC went out. */
    if (!st->sync_seen || p.cycle != (st->sync_cycle & 0x0Fu) || rx_us < st->sync_us) {
        n->cnt.late++;
        return CANRX_STALE;
    }
    const canrx_node_config *nc = &cfg->node[idx];
    store_module(nc, n, 2u * pair, p.m0_range, p.m0_status, p.m0_cap, p.m0_cap_strength,
                 st->sync_cycle, rx_us);
    store_module(nc, n, 2u * pair + 1u, p.m1_range, p.m1_status, p.m1_cap, p.m1_cap_strength,
                 st->sync_cycle, rx_us);
    n->cnt.frames_ok++;
    if (rx_us - st->sync_us > cfg->deadline_us) {
        n->cnt.late++;
        return CANRX_OK_LATE;
    }
    n->cycle_mask |= (uint16_t)(1u << pair);
    if (canrx_cycle_complete(cfg, st, idx)) {
        n->last_complete_cycle = st->sync_cycle;
        n->any_complete = 1;
    }
    return CANRX_OK;
}

static canrx_result rx_hb(canrx_node *n, const uint8_t *data, uint64_t rx_us)
{
    struct cuff_hb_n1_t h;
    int rc = cuff_hb_n1_unpack(&h, data, CUFF_HB_N1_LENGTH);
    assert(rc == 0);
    (void)rc;
    if (!cuff_hb_n1_state_is_in_range(h.state) || !cuff_hb_n1_fault_is_in_range(h.fault) ||
        !cuff_hb_n1_time_base_is_in_range(h.time_base)) {
        n->cnt.bad_value++;
        return CANRX_BAD_VALUE;
    }
    n->hb_seen = 1;
    n->hb_rx_us = rx_us;
    n->state = h.state;
    n->fault = h.fault;
    n->time_base = h.time_base;
    n->uptime_ms = h.uptime;
    n->cfg_gen = h.cfg_gen;
    n->cnt.frames_ok++;
    return CANRX_OK;
}

static canrx_result rx_cfg_rsp(canrx_node *n, const uint8_t *data)
{
    struct cuff_cfg_rsp_n1_t r;
    int rc = cuff_cfg_rsp_n1_unpack(&r, data, CUFF_CFG_RSP_N1_LENGTH);
    assert(rc == 0);
    (void)rc;
    if (!cuff_cfg_rsp_n1_result_is_in_range(r.result)) {
        n->cnt.bad_value++;
        return CANRX_BAD_VALUE;
    }
    n->cfg_rsp_result = r.result;
    n->cfg_rsp_param = r.param;
    n->cfg_rsp_index = r.index;
    n->cfg_rsp_value = r.value;
    n->cfg_rsp_count++;
    n->cnt.frames_ok++;
    return CANRX_OK;
}

static canrx_result rx_diag(canrx_node *n, uint8_t msg, const uint8_t *data, uint64_t rx_us)
{
    int rc = 0;
    if (msg == CANRX_MSG_DIAG_RX) {
        struct cuff_diag_rx_n1_t d;
        rc = cuff_diag_rx_n1_unpack(&d, data, CUFF_DIAG_RX_N1_LENGTH);
        n->diag_wrong_dlc = d.wrong_dlc;
        n->diag_bad_crc = d.bad_crc;
        n->diag_unknown_id = d.unknown_id;
    } else if (msg == CANRX_MSG_DIAG_SEQ) {
        struct cuff_diag_seq_n1_t d;
        rc = cuff_diag_seq_n1_unpack(&d, data, CUFF_DIAG_SEQ_N1_LENGTH);
        n->diag_repeated = d.repeated;
        n->diag_wrong_seq = d.wrong_seq;
        n->diag_lost = d.lost;
    } else {
        assert(msg == CANRX_MSG_DIAG_HW);
        struct cuff_diag_hw_n1_t d;
        rc = cuff_diag_hw_n1_unpack(&d, data, CUFF_DIAG_HW_N1_LENGTH);
        n->diag_stuck_mask = d.stuck_mask;
        n->diag_invalid_mask = d.invalid_mask;
        n->diag_flood = d.flood;
    }
    assert(rc == 0);
    (void)rc;
    n->diag_rx_us = rx_us;
    n->cnt.frames_ok++;
    return CANRX_OK;
}

canrx_result canrx_process_frame(const canrx_config *cfg, canrx_state *st, const canrx_frame *f,
                                 uint64_t rx_us)
{
    check_config(cfg);
    assert(st && f);
    st->frames_total++;

    if (!window_admit(&st->win_start_us, &st->win_frames, cfg->bus_frames_max, cfg->flood_window_us,
                      rx_us)) {
        st->flood++;
        return CANRX_FLOOD;
    }
    int idx = -1;
    uint8_t msg = MSG_NONE;
    id_kind kind = (f->flags & CANRX_FLAG_EXT) ? ID_UNKNOWN : classify_id(cfg, f->id, &idx, &msg);
    if (kind == ID_UNKNOWN) {
        st->unknown_id++;
        return CANRX_UNKNOWN_ID;
    }
    if (kind == ID_HOST) {
        st->host_id++;
        return CANRX_HOST_ID;
    }
    assert(idx >= 0 && (uint32_t)idx < cfg->node_count);
    canrx_node *n = &st->node[idx];
    if (!window_admit(&n->win_start_us, &n->win_frames, cfg->node_frames_max, cfg->flood_window_us,
                      rx_us)) {
        n->cnt.flood++;
        return CANRX_FLOOD;
    }
    if (kind == ID_NODE_UNKNOWN) {
        n->cnt.unknown_id++;
        return CANRX_UNKNOWN_ID;
    }
    assert(msg < CANRX_MSG_COUNT);
    if ((f->flags & CANRX_FLAG_RTR) || f->len != msg_length(msg)) {
        n->cnt.bad_dlc++;
        return CANRX_BAD_DLC;
    }

    const e2e_p11_config e2e = {(uint16_t)f->id, E2E_P11_DATAID_BOTH, cfg->max_delta_counter};
    uint8_t lost = 0;
    switch (e2e_p11_check(&e2e, &n->e2e[msg], f->data, f->len, &lost)) {
    case E2E_P11_OK: break;
    case E2E_P11_OK_SOME_LOST: n->cnt.lost += lost; break;
    case E2E_P11_REPEATED: n->cnt.repeated++; return CANRX_REPEATED;
    case E2E_P11_WRONG_SEQUENCE: n->cnt.wrong_seq++; return CANRX_WRONG_SEQ;
    case E2E_P11_BAD_CRC: n->cnt.bad_crc++; return CANRX_BAD_CRC;
    }

    if (msg < CANRX_PAIRS_MAX) {
        return rx_prox(cfg, st, (uint32_t)idx, msg, f->data, rx_us);
    }
    if (msg == CANRX_MSG_HB) {
        return rx_hb(n, f->data, rx_us);
    }
    if (msg == CANRX_MSG_CFG_RSP) {
        return rx_cfg_rsp(n, f->data);
    }
    return rx_diag(n, msg, f->data, rx_us);
}

const char *canrx_result_name(canrx_result r)
{
    switch (r) {
    case CANRX_OK: return "ok";
    case CANRX_OK_LATE: return "ok-late";
    case CANRX_UNKNOWN_ID: return "unknown-id";
    case CANRX_HOST_ID: return "host-id";
    case CANRX_FLOOD: return "flood";
    case CANRX_BAD_DLC: return "bad-dlc";
    case CANRX_BAD_CRC: return "bad-crc";
    case CANRX_REPEATED: return "repeated";
    case CANRX_WRONG_SEQ: return "wrong-sequence";
    case CANRX_BAD_VALUE: return "bad-value";
    case CANRX_STALE: return "stale";
    }
    return "invalid-result";
}
