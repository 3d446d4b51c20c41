/* fw_node.c: one cuff node (see fw_node.h). Integer only; the two builds differ only in
 * the filters of fw_tof.c and fw_cap.c. Frames are packed and unpacked by the code cantools
 * generates from proto/cuff.dbc (build/gen/cuff_fw.h, node 1's messages: every node's
 * messages of a kind share that layout, only the id differs). */
#include "firmware/node/fw_node.h"

#include <assert.h>
#include <string.h>

#include "cuff_fw.h"

_Static_assert(CUFF_MODULES_MAX <= 16u, "DIAG_HW masks and PROX ids hold 16 modules");
_Static_assert(FW_NODE_PAIRS_MAX <= 8u, "PROX ids leave room for 8 pairs per node");
_Static_assert(FW_ID_PROX(1u, 0u) == CUFF_FW_PROX_N1_P0_FRAME_ID, "id layout");
_Static_assert(FW_ID_HB(1u) == CUFF_FW_HB_N1_FRAME_ID, "id layout");
_Static_assert(FW_ID_CMD(1u) == CUFF_FW_CMD_N1_FRAME_ID, "id layout");
_Static_assert(FW_ID_CFG_REQ(1u) == CUFF_FW_CFG_REQ_N1_FRAME_ID, "id layout");
_Static_assert(FW_ID_CFG_RSP(1u) == CUFF_FW_CFG_RSP_N1_FRAME_ID, "id layout");
_Static_assert(FW_ID_DIAG_RX(1u) == CUFF_FW_DIAG_RX_N1_FRAME_ID, "id layout");
_Static_assert(FW_ID_DIAG_SEQ(1u) == CUFF_FW_DIAG_SEQ_N1_FRAME_ID, "id layout");
_Static_assert(FW_ID_DIAG_HW(1u) == CUFF_FW_DIAG_HW_N1_FRAME_ID, "id layout");
_Static_assert(FW_ID_SYNC == CUFF_FW_SYNC_FRAME_ID, "id layout");

void fw_node_set_time_base(fw_node *n, fw_time_base tb)
{
    assert(n && (tb == FW_TIME_OWN || tb == FW_TIME_PLANT));
    n->time_base = (uint8_t)tb;
}

static void apply_cfg(fw_node *n)
{
    n->cap_set.on_counts = n->cfg.cap_on_counts;
    n->cap_set.off_counts = n->cfg.cap_off_counts;
    n->cap_set.debounce = n->cfg.cap_debounce;
    n->cap_set.base_shift = n->cfg.cap_base_shift;
    n->diag_set.stuck_samples = n->cfg.stuck_samples;
    n->diag_set.timeout_us = (uint32_t)n->cfg.data_timeout_ms * 1000u;
}

static fw_tof_settings tof_settings(const fw_node *n, uint8_t m)
{
    fw_tof_settings s = {n->cfg.tof_offset_mm[m], n->cfg.tof_min_mm, n->cfg.tof_max_mm,
                         n->cfg.tof_alpha_q8};
    return s;
}

void fw_node_init(fw_node *n, uint8_t cuff)
{
    assert(n && cuff >= 1u && cuff <= CUFF_COUNT);
    const cuff_desc *d = &CUFF_DESC[cuff - 1u];
    assert(d->node_id >= 1u && d->node_id <= FW_NODE_ID_MAX);
    assert(d->module_count >= 1u && d->module_count <= CUFF_MODULES_MAX);
    memset(n, 0, sizeof *n);
    n->cuff = cuff;
    n->node_id = d->node_id;
    n->module_count = d->module_count;
    n->pairs = (uint8_t)((d->module_count + 1u) / 2u);
    fw_cfg_defaults(&n->cfg);
    apply_cfg(n);
    n->rates_changed = 1; /* tell the drivers the default rates at start */
    for (uint8_t m = 0; m < CUFF_MODULES_MAX; m++) {
        fw_tof_init(&n->tof[m]);
        fw_cap_init(&n->cap[m]);
        fw_mdiag_init(&n->mdiag[m]);
    }
    fw_nmt_init(&n->nmt);
    e2e_p11_check_init(&n->rx_sync);
    e2e_p11_check_init(&n->rx_cmd);
    e2e_p11_check_init(&n->rx_cfg);
}

/* ---- transmit -------------------------------------------------------------------------- */

static void queue(fw_node *n, uint32_t id, e2e_p11_protect_state *st, uint8_t *data, uint8_t dlc,
                  int packed)
{
    assert(packed == (int)dlc); /* cantools pack returns the length; our sizes are right */
    e2e_p11_config cfg = {(uint16_t)id, E2E_P11_DATAID_BOTH, FW_NODE_E2E_MAX_DELTA};
    if (n->txq_len >= FW_NODE_TXQ_LEN) {
        n->cnt.tx_fail++;
        return;
    }
    int rc = e2e_p11_protect(&cfg, st, data, dlc);
    assert(rc == 0);
    (void)rc;
    fw_can_frame *f = &n->txq[(n->txq_head + n->txq_len) % FW_NODE_TXQ_LEN];
    f->id = id;
    f->dlc = dlc;
    memset(f->data, 0, sizeof f->data);
    memcpy(f->data, data, dlc);
    n->txq_len++;
}

int fw_node_tx_peek(const fw_node *n, fw_can_frame *f)
{
    assert(n && f);
    if (n->txq_len == 0u) {
        return 0;
    }
    *f = n->txq[n->txq_head];
    return 1;
}

void fw_node_tx_drop(fw_node *n)
{
    assert(n && n->txq_len > 0u);
    n->txq_head = (uint8_t)((n->txq_head + 1u) % FW_NODE_TXQ_LEN);
    n->txq_len--;
}

static void send_hb(fw_node *n)
{
    struct cuff_fw_hb_n1_t m;
    cuff_fw_hb_n1_init(&m);
    m.state = n->nmt.state;
    m.fault = n->nmt.fault;
    m.time_base = n->time_base;
    m.uptime = n->uptime_ms;
    m.cfg_gen = n->cfg_gen;
    uint8_t b[CUFF_FW_HB_N1_LENGTH];
    queue(n, FW_ID_HB(n->node_id), &n->tx_hb, b, sizeof b, cuff_fw_hb_n1_pack(b, &m, sizeof b));
    n->hb_us = 0;
}

static void send_diag(fw_node *n)
{
    uint8_t b[8];
    struct cuff_fw_diag_rx_n1_t rx;
    cuff_fw_diag_rx_n1_init(&rx);
    rx.wrong_dlc = (uint16_t)n->cnt.wrong_dlc; /* 16-bit wrapping counters on the wire */
    rx.bad_crc = (uint16_t)n->cnt.bad_crc;
    rx.unknown_id = (uint16_t)n->cnt.unknown_id;
    queue(n, FW_ID_DIAG_RX(n->node_id), &n->tx_diag_rx, b, CUFF_FW_DIAG_RX_N1_LENGTH,
          cuff_fw_diag_rx_n1_pack(b, &rx, sizeof b));
    struct cuff_fw_diag_seq_n1_t sq;
    cuff_fw_diag_seq_n1_init(&sq);
    sq.repeated = (uint16_t)n->cnt.repeated;
    sq.wrong_seq = (uint16_t)n->cnt.wrong_seq;
    sq.lost = (uint16_t)n->cnt.lost;
    queue(n, FW_ID_DIAG_SEQ(n->node_id), &n->tx_diag_seq, b, CUFF_FW_DIAG_SEQ_N1_LENGTH,
          cuff_fw_diag_seq_n1_pack(b, &sq, sizeof b));
    struct cuff_fw_diag_hw_n1_t hw;
    cuff_fw_diag_hw_n1_init(&hw);
    hw.stuck_mask = fw_node_stuck_mask(n);
    hw.invalid_mask = fw_node_invalid_mask(n);
    hw.flood = (uint16_t)n->cnt.flood;
    queue(n, FW_ID_DIAG_HW(n->node_id), &n->tx_diag_hw, b, CUFF_FW_DIAG_HW_N1_LENGTH,
          cuff_fw_diag_hw_n1_pack(b, &hw, sizeof b));
    n->diag_us = 0;
}

fw_prox_status fw_node_module_status(const fw_node *n, uint8_t m)
{
    assert(n && m < CUFF_MODULES_MAX);
    if (m >= n->module_count) {
        return FW_PROX_NOT_FITTED;
    }
    const fw_mdiag *d = &n->mdiag[m];
    if (fw_mdiag_tof_stuck(d, &n->diag_set)) {
        return FW_PROX_STUCK;
    }
    if (fw_mdiag_tof_silent(d, &n->diag_set)) {
        return FW_PROX_NO_DATA;
    }
    if (d->tof_errors >= FW_MDIAG_ERR_LIMIT) {
        return FW_PROX_SENSOR_ERROR;
    }
    return fw_tof_status(&n->tof[m]);
}

uint16_t fw_node_stuck_mask(const fw_node *n)
{
    uint16_t mask = 0;
    for (uint8_t m = 0; m < n->module_count; m++) {
        if (fw_mdiag_tof_stuck(&n->mdiag[m], &n->diag_set) ||
            fw_mdiag_cap_stuck(&n->mdiag[m], &n->diag_set)) {
            mask |= (uint16_t)(1u << m);
        }
    }
    return mask;
}

uint16_t fw_node_invalid_mask(const fw_node *n)
{
    uint16_t mask = 0;
    for (uint8_t m = 0; m < n->module_count; m++) {
        if (fw_mdiag_invalid(&n->mdiag[m], &n->diag_set)) {
            mask |= (uint16_t)(1u << m);
        }
    }
    return mask;
}

static void send_prox(fw_node *n)
{
    for (uint8_t p = 0; p < n->pairs; p++) {
        struct cuff_fw_prox_n1_p0_t m;
        cuff_fw_prox_n1_p0_init(&m);
        m.cycle = (uint8_t)(n->last_cycle & 0x0Fu);
        uint8_t a = (uint8_t)(2u * p), b = (uint8_t)(2u * p + 1u);
        fw_prox_status sa = fw_node_module_status(n, a);
        m.m0_status = (uint8_t)sa;
        m.m0_range = sa == FW_PROX_VALID ? fw_tof_range_mm(&n->tof[a]) : FW_TOF_RANGE_NONE;
        m.m0_cap = fw_cap_flag(&n->cap[a]);
        m.m0_cap_strength = fw_cap_strength(&n->cap[a]);
        fw_prox_status sb = b < CUFF_MODULES_MAX ? fw_node_module_status(n, b) : FW_PROX_NOT_FITTED;
        m.m1_status = (uint8_t)sb;
        m.m1_range = FW_TOF_RANGE_NONE;
        if (sb != FW_PROX_NOT_FITTED) {
            m.m1_range = sb == FW_PROX_VALID ? fw_tof_range_mm(&n->tof[b]) : FW_TOF_RANGE_NONE;
            m.m1_cap = fw_cap_flag(&n->cap[b]);
            m.m1_cap_strength = fw_cap_strength(&n->cap[b]);
        }
        uint8_t buf[CUFF_FW_PROX_N1_P0_LENGTH];
        queue(n, FW_ID_PROX(n->node_id, p), &n->tx_prox[p], buf, sizeof buf,
              cuff_fw_prox_n1_p0_pack(buf, &m, sizeof buf));
    }
    n->cnt.syncs++;
}

static void send_cfg_rsp(fw_node *n, fw_cfg_result r, uint8_t param, uint8_t index, int32_t value)
{
    struct cuff_fw_cfg_rsp_n1_t m;
    cuff_fw_cfg_rsp_n1_init(&m);
    m.result = (uint8_t)r;
    m.param = param;
    m.index = index;
    m.value = value;
    uint8_t b[CUFF_FW_CFG_RSP_N1_LENGTH];
    queue(n, FW_ID_CFG_RSP(n->node_id), &n->tx_cfg_rsp, b, sizeof b,
          cuff_fw_cfg_rsp_n1_pack(b, &m, sizeof b));
}

/* ---- receive --------------------------------------------------------------------------- */

/* E2E check of one received frame; 1 if it is to be acted on. */
static int e2e_accept(fw_node *n, e2e_p11_check_state *st, const fw_can_frame *f)
{
    e2e_p11_config cfg = {(uint16_t)f->id, E2E_P11_DATAID_BOTH, FW_NODE_E2E_MAX_DELTA};
    uint8_t lost = 0;
    switch (e2e_p11_check(&cfg, st, f->data, f->dlc, &lost)) {
    case E2E_P11_OK: return 1;
    case E2E_P11_OK_SOME_LOST: n->cnt.lost += lost; return 1;
    case E2E_P11_REPEATED: n->cnt.repeated++; return 0;
    case E2E_P11_WRONG_SEQUENCE: n->cnt.wrong_seq++; return 0;
    case E2E_P11_BAD_CRC: n->cnt.bad_crc++; return 0;
    }
    assert(0 && "e2e_p11_check returned no status");
    return 0;
}

static void on_cmd(fw_node *n, uint8_t cmd)
{
    uint8_t before = n->nmt.state;
    fw_nmt_result r = fw_nmt_command(&n->nmt, cmd);
    if (r == FW_NMT_DO_RESET) {
        const uint8_t tb = n->time_base;
        fw_node_init(n, n->cuff); /* as after power-up: defaults, counters cleared, BOOT */
        n->time_base = tb;
        return;
    }
    if (r == FW_NMT_DONE && n->nmt.state != before) {
        n->watch_armed = 0; /* entering OPERATIONAL: armed by the first SYNC (fw_nmt.h) */
        send_hb(n);         /* the host sees the new state at once, not a period later */
    }
}

static void on_cfg(fw_node *n, const struct cuff_fw_cfg_req_n1_t *m)
{
    int32_t value = 0;
    fw_cfg_result r;
    if (m->op == 0u) {
        r = fw_cfg_read(&n->cfg, n->module_count, m->param, m->index, &value);
    } else if (m->op == 1u) {
        if (n->nmt.state != FW_NMT_PRE_OP) {
            r = FW_CFG_WRONG_STATE;
        } else {
            r = fw_cfg_write(&n->cfg, n->module_count, m->param, m->index, m->value);
            if (r == FW_CFG_OK) {
                n->cfg_gen++;
                apply_cfg(n);
                if (m->param == FW_CFG_TOF_RATE_HZ || m->param == FW_CFG_CAP_RATE_SPS) {
                    n->rates_changed = 1;
                }
            }
        }
        /* Read back what is in effect now, whatever the result. */
        if (fw_cfg_read(&n->cfg, n->module_count, m->param, m->index, &value) != FW_CFG_OK) {
            value = 0;
        }
    } else {
        r = FW_CFG_BAD_OP;
    }
    send_cfg_rsp(n, r, m->param, m->index, value);
}

/* A host message to another node of this robot (cuff description): not ours, not an error.
 * Ids the layout reserves for node ids no cuff has are unknown. */
static int known_other_node(uint32_t id, uint8_t self)
{
    for (uint8_t c = 0; c < CUFF_COUNT; c++) {
        uint8_t k = CUFF_DESC[c].node_id;
        if (k != self && (id == FW_ID_CMD(k) || id == FW_ID_CFG_REQ(k))) {
            return 1;
        }
    }
    return 0;
}

void fw_node_rx_frame(fw_node *n, const fw_can_frame *f)
{
    assert(n && f);
    uint32_t range = f->id & FW_RX_RANGE_MASK;
    if (f->id > 0x7FFu || (range != FW_RX_RANGE_A && range != FW_RX_RANGE_B)) {
        return; /* another node's traffic: a port without hardware filter passes it */
    }
    if (n->window_rx >= FW_NODE_RX_PER_WINDOW) {
        n->cnt.flood++;
        return;
    }
    n->window_rx++;
    uint8_t want;
    if (f->id == FW_ID_SYNC) {
        want = CUFF_FW_SYNC_LENGTH;
    } else if (f->id == FW_ID_CMD(n->node_id)) {
        want = CUFF_FW_CMD_N1_LENGTH;
    } else if (f->id == FW_ID_CFG_REQ(n->node_id)) {
        want = CUFF_FW_CFG_REQ_N1_LENGTH;
    } else {
        if (!known_other_node(f->id, n->node_id)) {
            n->cnt.unknown_id++;
        }
        return;
    }
    if (f->dlc != want) {
        n->cnt.wrong_dlc++;
        return;
    }
    if (f->id == FW_ID_SYNC) {
        if (!e2e_accept(n, &n->rx_sync, f)) {
            return;
        }
        struct cuff_fw_sync_t m;
        int rc = cuff_fw_sync_unpack(&m, f->data, f->dlc);
        assert(rc == 0);
        (void)rc;
        n->cnt.accepted++;
        n->last_cycle = m.cycle;
        if (n->nmt.state == FW_NMT_OP) {
            if (!n->watch_armed) {
                /* The cycle starts: silence of a sensor counts from here, not from boot. */
                n->watch_armed = 1;
                for (uint8_t k = 0; k < n->module_count; k++) {
                    fw_mdiag_rearm(&n->mdiag[k]);
                }
            }
            n->sync_age_us = 0;
            send_prox(n);
        }
    } else if (f->id == FW_ID_CMD(n->node_id)) {
        if (!e2e_accept(n, &n->rx_cmd, f)) {
            return;
        }
        struct cuff_fw_cmd_n1_t m;
        int rc = cuff_fw_cmd_n1_unpack(&m, f->data, f->dlc);
        assert(rc == 0);
        (void)rc;
        n->cnt.accepted++;
        on_cmd(n, m.cmd);
    } else {
        if (!e2e_accept(n, &n->rx_cfg, f)) {
            return;
        }
        struct cuff_fw_cfg_req_n1_t m;
        int rc = cuff_fw_cfg_req_n1_unpack(&m, f->data, f->dlc);
        assert(rc == 0);
        (void)rc;
        n->cnt.accepted++;
        on_cfg(n, &m);
    }
}

void fw_node_rx_overruns(fw_node *n, uint32_t dropped)
{
    assert(n);
    n->cnt.flood += dropped;
}

void fw_node_rx_sample(fw_node *n, const fw_sensor_sample *s)
{
    assert(n && s);
    if (s->module >= n->module_count || (s->kind != FW_SENSOR_TOF && s->kind != FW_SENSOR_CAP)) {
        n->cnt.bad_sample++;
        return;
    }
    uint8_t m = s->module;
    if (s->kind == FW_SENSOR_TOF) {
        fw_mdiag_tof(&n->mdiag[m], s->tof_status, s->tof_mm);
        fw_tof_settings ts = tof_settings(n, m);
        fw_tof_process(&n->tof[m], &ts, s->tof_status, s->tof_mm);
    } else {
        fw_mdiag_cap(&n->mdiag[m], s->cap_counts);
        fw_cap_process(&n->cap[m], &n->cap_set, s->cap_counts);
    }
}

/* ---- time ------------------------------------------------------------------------------ */

static uint32_t sat_add(uint32_t a, uint32_t b)
{
    return (UINT32_MAX - a < b) ? UINT32_MAX : a + b;
}

void fw_node_process(fw_node *n, uint32_t dt_us)
{
    assert(n);
    n->uptime_rem_us += dt_us % 1000u;
    n->uptime_ms += dt_us / 1000u + n->uptime_rem_us / 1000u;
    n->uptime_rem_us %= 1000u;
    n->window_us = sat_add(n->window_us, dt_us);
    if (n->window_us >= FW_NODE_RX_WINDOW_US) {
        n->window_us = 0;
        n->window_rx = 0;
    }
    for (uint8_t m = 0; m < n->module_count; m++) {
        fw_mdiag_process(&n->mdiag[m], dt_us);
    }
    if (n->nmt.state == FW_NMT_BOOT) {
        send_hb(n); /* boot-up heartbeat, state BOOT */
        fw_nmt_booted(&n->nmt);
        n->diag_us = 0;
        return;
    }
    if (n->nmt.state == FW_NMT_OP && n->watch_armed) {
        n->sync_age_us = sat_add(n->sync_age_us, dt_us);
        if (n->cfg.sync_timeout_ms != 0u &&
            n->sync_age_us > (uint32_t)n->cfg.sync_timeout_ms * 1000u) {
            fw_nmt_raise(&n->nmt, FW_FAULT_SYNC_TIMEOUT);
            send_hb(n);
        } else if (fw_node_invalid_mask(n) == (uint16_t)((1u << n->module_count) - 1u)) {
            fw_nmt_raise(&n->nmt, FW_FAULT_ALL_SENSORS_FAILED);
            send_hb(n);
        }
    }
    /* At most one heartbeat and one diagnostics set per call, however long dt was. */
    n->hb_us = sat_add(n->hb_us, dt_us);
    if (n->hb_us >= (uint32_t)n->cfg.hb_period_ms * 1000u) {
        send_hb(n);
    }
    n->diag_us = sat_add(n->diag_us, dt_us);
    if (n->diag_us >= (uint32_t)n->cfg.diag_period_ms * 1000u) {
        send_diag(n);
    }
}
