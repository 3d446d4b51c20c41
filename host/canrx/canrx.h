/* canrx.h: the host's receive side of the cuff bus (proto/cuff.dbc), as a pure module.
 *
 * No sockets, no clocks, no heap: the caller hands in each received frame with its receive
 * time in µs, and the SYNC it sent (cycle number and send time). The module decodes every
 * frame with the cantools-generated code of cuff.dbc (build/gen/cuff.h), checks it with the
 * E2E Profile 11 receiver of proto/e2e (data ID = CAN id, variant 11A, one receiver state per
 * message), and keeps per-node counters, the node's last heartbeat and diagnostics, and the
 * newest proximity data per module with the SYNC cycle it answers.
 *
 * MuJoCo-like split: canrx_config (model: what the bus should look like, built once from
 * build/gen/cuff_desc.h by canrx_config_init, then const) and canrx_state (data: everything
 * that changes). Every function does a bounded amount of work per call.
 *
 * Classification of one frame (canrx_process_frame), in this order; the first that applies
 *   is counted and ends processing:
 *   1. bus flood: more than bus_frames_max frames (any id) within one flood window
 *      (flood_window_us, default one SYNC period)     -> bus flood, not decoded
 *   2. extended id, or an 11-bit id outside every configured node's ranges -> bus unknown_id
 *      (the host's own ids SYNC/CMD/CFG_REQ, sent by someone else        -> bus host_id)
 *   3. node flood: more than node_frames_max frames at one node's ids within one window
 *                                                     -> node.flood, not decoded
 *   4. an id in a node's range that is none of its messages (e.g. PROX pair
 *      beyond its module count)                       -> node.unknown_id
 *   5. RTR, or DLC different from the message's       -> node.bad_dlc
 *   6. E2E: BAD_CRC -> node.bad_crc; REPEATED -> node.repeated; WRONG_SEQUENCE ->
 *      node.wrong_seq (all three dropped); OK_SOME_LOST -> node.lost += frames missed, kept
 *   7. decoded; a signal outside its DBC range (cantools *_is_in_range) -> node.bad_value,
 *      dropped
 *   8. node.frames_ok; PROX frames also: the cycle nibble must be that of the current SYNC
 *      and rx time <= sync time + deadline_us, else node.late (data of a late frame of the
 *      current cycle is still stored, as the newest reading; a frame answering an older
 *      SYNC is not).
 */
#ifndef HOST_CANRX_CANRX_H
#define HOST_CANRX_CANRX_H

#include <stdbool.h>
#include <stdint.h>

#include "cuff_desc.h"
#include "proto/e2e/e2e_p11.h"

#define CANRX_PAIRS_MAX ((CUFF_MODULES_MAX + 1u) / 2u) /* PROX frames per node, 2 modules each */
#define CANRX_DLC_MAX   8u                             /* classical CAN */

/* Frame flags (as SocketCAN/python-can report them). */
#define CANRX_FLAG_EXT 0x01u /* 29-bit id */
#define CANRX_FLAG_RTR 0x02u /* remote request: no payload */

/* Which message of a node a receiver slot belongs to (index into canrx_node.e2e). */
enum {
    CANRX_MSG_PROX0 = 0, /* .. CANRX_MSG_PROX0 + pairs - 1 */
    CANRX_MSG_CFG_RSP = CANRX_PAIRS_MAX,
    CANRX_MSG_DIAG_RX,
    CANRX_MSG_DIAG_SEQ,
    CANRX_MSG_DIAG_HW,
    CANRX_MSG_HB,
    CANRX_MSG_COUNT
};

/* One received frame. len is the DLC as received (anything above 8 is malformed). */
typedef struct {
    uint32_t id;
    uint8_t flags; /* CANRX_FLAG_* */
    uint8_t len;
    uint8_t data[CANRX_DLC_MAX];
} canrx_frame;

/* What canrx_process_frame made of a frame (also counted in the state). */
typedef enum {
    CANRX_OK = 0,  /* accepted, data stored */
    CANRX_OK_LATE, /* accepted, but late for its cycle (see 8.) */
    CANRX_UNKNOWN_ID,
    CANRX_HOST_ID,
    CANRX_FLOOD,
    CANRX_BAD_DLC,
    CANRX_BAD_CRC,
    CANRX_REPEATED,
    CANRX_WRONG_SEQ,
    CANRX_BAD_VALUE,
    CANRX_STALE /* good frame answering an older SYNC: counted late, not stored */
} canrx_result;

typedef struct {
    uint8_t node_id;      /* CAN node id (1..7) */
    uint8_t module_count; /* 1..CUFF_MODULES_MAX */
    uint8_t pairs;        /* PROX frames per SYNC = ceil(module_count / 2) */
} canrx_node_config;

/* The model. canrx_config_init fills it from CUFF_DESC with the documented defaults. */
typedef struct {
    uint8_t node_count; /* CUFF_COUNT */
    canrx_node_config node[CUFF_COUNT];
    uint8_t max_delta_counter; /* E2E: largest counter step still OK_SOME_LOST */
    uint32_t deadline_us;      /* PROX frames later than SYNC + this are late */
    uint32_t flood_window_us;  /* flood counting window */
    uint16_t node_frames_max;  /* frames at one node's ids per window */
    uint16_t bus_frames_max;   /* frames on the bus (any id) per window */
} canrx_config;

/* Newest proximity reading of one module. */
typedef struct {
    uint16_t range_mm;        /* filtered ToF range; meaningful when tof_status is 0 (VALID) */
    uint8_t tof_status;       /* PROX mX_status: 0 VALID .. 7 STARTING */
    uint8_t cap;              /* capacitive near flag 0/1 */
    uint32_t cap_strength_af; /* capacitance above baseline, aF (4096 aF steps, saturated) */
    uint32_t cycle;           /* the SYNC cycle this reading answers */
    uint64_t rx_us;           /* when it arrived */
    uint8_t seen;             /* 0 until the first reading */
} canrx_module;

/* Per-node counters (uint32_t, wrap only after > 10^9 frames). */
typedef struct {
    uint32_t frames_ok; /* accepted frames (incl. late) */
    uint32_t lost;      /* frames missed per E2E counter gaps (OK_SOME_LOST) */
    uint32_t repeated;
    uint32_t wrong_seq;
    uint32_t bad_crc;
    uint32_t bad_dlc;
    uint32_t bad_value;         /* decoded signal outside its DBC range */
    uint32_t unknown_id;        /* id in the node's ranges that is none of its messages */
    uint32_t flood;             /* frames dropped above node_frames_max per window */
    uint32_t late;              /* PROX frames after the deadline or for an older SYNC */
    uint32_t missing;           /* PROX frames a SYNC asked for that never came on time */
    uint32_t cycles_incomplete; /* SYNC cycles with at least one missing frame */
} canrx_counters;

typedef struct {
    canrx_counters cnt;
    e2e_p11_check_state e2e[CANRX_MSG_COUNT];

    /* heartbeat (HB_Nn) */
    uint8_t hb_seen;
    uint64_t hb_rx_us; /* receive time of the last good heartbeat */
    uint8_t state;     /* HB state: 0 BOOT, 1 PRE_OPERATIONAL, 2 OPERATIONAL, 3 FAULT */
    uint8_t fault;     /* HB fault code */
    uint8_t time_base; /* HB time_base: 0 OWN (the node's own timer), 1 PLANT */
    uint32_t uptime_ms;
    uint8_t cfg_gen;

    /* the node's own receive diagnostics (DIAG_RX/SEQ/HW), last values reported */
    uint16_t diag_wrong_dlc, diag_bad_crc, diag_unknown_id;
    uint16_t diag_repeated, diag_wrong_seq, diag_lost;
    uint16_t diag_stuck_mask, diag_invalid_mask, diag_flood;
    uint64_t diag_rx_us; /* receive time of the last good DIAG_* frame */

    /* last configuration response (CFG_RSP_Nn) */
    uint32_t cfg_rsp_count; /* good responses so far: lets a caller see a new one */
    uint8_t cfg_rsp_result, cfg_rsp_param, cfg_rsp_index;
    int32_t cfg_rsp_value;

    /* the current SYNC cycle */
    uint16_t cycle_mask; /* bit p: PROX pair p of the current cycle arrived on time */
    uint8_t expected;    /* the node was OPERATIONAL when the current SYNC went out */
    uint32_t last_complete_cycle;
    uint8_t any_complete;

    /* flood window of this node */
    uint64_t win_start_us;
    uint16_t win_frames;

    canrx_module module[CUFF_MODULES_MAX];
} canrx_node;

/* The data. Zero it with canrx_reset before use. */
typedef struct {
    canrx_node node[CUFF_COUNT];
    uint32_t frames_total; /* every frame handed in */
    uint32_t unknown_id;   /* bus-wide: not attributable to a configured node */
    uint32_t host_id;      /* bus-wide: SYNC/CMD/CFG_REQ from someone else */
    uint32_t flood;        /* bus-wide: dropped above bus_frames_max per window */
    uint64_t win_start_us;
    uint16_t win_frames;
    uint32_t sync_cycle; /* current SYNC cycle number (as sent, full width) */
    uint64_t sync_us;    /* when it was sent */
    uint8_t sync_seen;
} canrx_state;

/* Fill cfg from CUFF_DESC with the defaults:
 *   max_delta_counter 3     (up to 2 consecutive lost frames of one message still accepted)
 *   deadline_us 5000        (half the 10 ms SYNC period: nodes answer within ~1 ms)
 *   flood_window_us 10000   (one SYNC period)
 *   node_frames_max 2 * max pairs + 6 = 18: a window not aligned with the SYNCs can hold
 *                     two cycles' PROX frames, plus one HB, three DIAG and a CFG_RSP
 *   bus_frames_max 60       (design load: 16 PROX + SYNC per 10 ms, HB and DIAG on top,
 *                     at most ~45 in a misaligned window; 60 is also below the ~74
 *                     8-byte frames 1 Mbit/s carries in 10 ms, so only a flood exceeds it) */
void canrx_config_init(canrx_config *cfg);

void canrx_reset(const canrx_config *cfg, canrx_state *st);

/* The host sent SYNC `cycle` at sync_us. Closes the previous cycle (counts missing PROX
 * frames of nodes that were OPERATIONAL then) and opens the new one. */
void canrx_sync(const canrx_config *cfg, canrx_state *st, uint32_t cycle, uint64_t sync_us);

/* Classify, check, decode and store one received frame (see the file comment). */
canrx_result canrx_process_frame(const canrx_config *cfg, canrx_state *st, const canrx_frame *f,
                                 uint64_t rx_us);

/* Index 0..node_count-1 of the configured node with this CAN node id, or -1. */
int canrx_node_index(const canrx_config *cfg, uint32_t node_id);

/* id is one of a configured node's PROX frames. */
bool canrx_is_prox_id(const canrx_config *cfg, uint32_t id);

/* Bit mask of the PROX pairs node `idx` answers each SYNC with. */
uint16_t canrx_expected_mask(const canrx_config *cfg, uint32_t idx);

/* All PROX frames of the current SYNC arrived on time from node `idx`. */
bool canrx_cycle_complete(const canrx_config *cfg, const canrx_state *st, uint32_t idx);

/* Short name of a result for logs. */
const char *canrx_result_name(canrx_result r);

#endif /* HOST_CANRX_CANRX_H */
