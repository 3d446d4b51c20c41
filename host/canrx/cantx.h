/* cantx.h: the host's side of the cuff-bus contract for what the host sends: SYNC, state
 * commands (CMD_Nn) and configuration requests (CFG_REQ_Nn) of proto/cuff.dbc.
 *
 * Every value is range-checked against the DBC (cantools *_is_in_range and the signal
 * widths) before it is packed with the cantools-generated code, because cantools truncates
 * silently; then E2E Profile 11 protects the frame (data ID = CAN id, variant 11A) with one
 * alive counter per message. Pure: it fills a canrx_frame, the caller writes it to the bus.
 */
#ifndef HOST_CANRX_CANTX_H
#define HOST_CANRX_CANTX_H

#include <stdint.h>

#include "host/canrx/canrx.h"

typedef enum {
    CANTX_OK = 0,
    CANTX_BAD_NODE = -1, /* not a configured node id */
    CANTX_BAD_VALUE = -2 /* a signal outside its DBC range */
} cantx_status;

/* Node state commands (VAL_ of CMD_Nn.cmd). */
enum { CANTX_CMD_START = 1, CANTX_CMD_STOP = 2, CANTX_CMD_RESET = 3, CANTX_CMD_CLEAR_FAULT = 4 };
enum { CANTX_CFG_READ = 0, CANTX_CFG_WRITE = 1 };

/* Sender state: the E2E counter of each message the host sends. Zero it (cantx_reset). */
typedef struct {
    e2e_p11_protect_state sync;
    e2e_p11_protect_state cmd[CUFF_COUNT];
    e2e_p11_protect_state cfg_req[CUFF_COUNT];
} cantx_state;

void cantx_reset(cantx_state *st);

/* SYNC for sensor cycle `cycle` (the 16-bit signal carries cycle mod 65536). */
cantx_status cantx_sync(const canrx_config *cfg, cantx_state *st, uint32_t cycle, canrx_frame *out);

/* CMD_Nn: cmd is one of CANTX_CMD_*. */
cantx_status cantx_cmd(const canrx_config *cfg, cantx_state *st, uint32_t node_id, uint32_t cmd,
                       canrx_frame *out);

/* CFG_REQ_Nn: op CANTX_CFG_READ/WRITE, param and index 0..255, value (any int32). */
cantx_status cantx_cfg_req(const canrx_config *cfg, cantx_state *st, uint32_t node_id, uint32_t op,
                           uint32_t param, uint32_t index, int32_t value, canrx_frame *out);

#endif /* HOST_CANRX_CANTX_H */
