/* cantx.c: host-side encoder of SYNC, CMD_Nn and CFG_REQ_Nn (see cantx.h). */
#include "host/canrx/cantx.h"

#include <assert.h>
#include <string.h>

#include "cuff.h"

/* Every node's CMD/CFG_REQ has node 1's layout (cuff.dbc); ids step by the node id. */
#define ID_CMD_BASE     (CUFF_CMD_N1_FRAME_ID - 1u)
#define ID_CFG_REQ_BASE (CUFF_CFG_REQ_N1_FRAME_ID - 1u)
_Static_assert(CUFF_CMD_N2_FRAME_ID == ID_CMD_BASE + 2u, "CMD id step per node");
_Static_assert(CUFF_CFG_REQ_N2_FRAME_ID == ID_CFG_REQ_BASE + 2u, "CFG_REQ id step per node");

void cantx_reset(cantx_state *st)
{
    assert(st);
    memset(st, 0, sizeof *st);
}

static void protect(e2e_p11_protect_state *ctr, canrx_frame *out)
{
    const e2e_p11_config e2e = {(uint16_t)out->id, E2E_P11_DATAID_BOTH, 1u};
    int rc = e2e_p11_protect(&e2e, ctr, out->data, out->len);
    assert(rc == 0); /* our own lengths are 3..8 */
    (void)rc;
}

static void frame_init(canrx_frame *out, uint32_t id, uint8_t len)
{
    memset(out, 0, sizeof *out);
    out->id = id;
    out->len = len;
}

cantx_status cantx_sync(const canrx_config *cfg, cantx_state *st, uint32_t cycle, canrx_frame *out)
{
    assert(cfg && st && out);
    struct cuff_sync_t m;
    cuff_sync_init(&m);
    m.cycle = (uint16_t)(cycle & 0xFFFFu); /* wraps by design: "sensor cycle number, wraps" */
    if (!cuff_sync_cycle_is_in_range(m.cycle)) {
        return CANTX_BAD_VALUE;
    }
    frame_init(out, CUFF_SYNC_FRAME_ID, CUFF_SYNC_LENGTH);
    int rc = cuff_sync_pack(out->data, &m, sizeof out->data);
    assert(rc == (int)CUFF_SYNC_LENGTH);
    (void)rc;
    protect(&st->sync, out);
    return CANTX_OK;
}

cantx_status cantx_cmd(const canrx_config *cfg, cantx_state *st, uint32_t node_id, uint32_t cmd,
                       canrx_frame *out)
{
    assert(cfg && st && out);
    int idx = canrx_node_index(cfg, node_id);
    if (idx < 0) {
        return CANTX_BAD_NODE;
    }
    if (cmd > 0xFFu || !cuff_cmd_n1_cmd_is_in_range((uint8_t)cmd)) {
        return CANTX_BAD_VALUE;
    }
    struct cuff_cmd_n1_t m;
    cuff_cmd_n1_init(&m);
    m.cmd = (uint8_t)cmd;
    frame_init(out, ID_CMD_BASE + node_id, CUFF_CMD_N1_LENGTH);
    int rc = cuff_cmd_n1_pack(out->data, &m, sizeof out->data);
    assert(rc == (int)CUFF_CMD_N1_LENGTH);
    (void)rc;
    protect(&st->cmd[idx], out);
    return CANTX_OK;
}

cantx_status cantx_cfg_req(const canrx_config *cfg, cantx_state *st, uint32_t node_id, uint32_t op,
                           uint32_t param, uint32_t index, int32_t value, canrx_frame *out)
{
    assert(cfg && st && out);
    int idx = canrx_node_index(cfg, node_id);
    if (idx < 0) {
        return CANTX_BAD_NODE;
    }
    /* The 8-bit signals first: a uint32_t above 255 would pass is_in_range after a cast. */
    if (op > 0xFu || param > 0xFFu || index > 0xFFu ||
        !cuff_cfg_req_n1_op_is_in_range((uint8_t)op) ||
        !cuff_cfg_req_n1_param_is_in_range((uint8_t)param) ||
        !cuff_cfg_req_n1_index_is_in_range((uint8_t)index) ||
        !cuff_cfg_req_n1_value_is_in_range(value)) {
        return CANTX_BAD_VALUE;
    }
    struct cuff_cfg_req_n1_t m;
    cuff_cfg_req_n1_init(&m);
    m.op = (uint8_t)op;
    m.param = (uint8_t)param;
    m.index = (uint8_t)index;
    m.value = value;
    frame_init(out, ID_CFG_REQ_BASE + node_id, CUFF_CFG_REQ_N1_LENGTH);
    int rc = cuff_cfg_req_n1_pack(out->data, &m, sizeof out->data);
    assert(rc == (int)CUFF_CFG_REQ_N1_LENGTH);
    (void)rc;
    protect(&st->cfg_req[idx], out);
    return CANTX_OK;
}
