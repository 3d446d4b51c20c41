/* fw_node.h: one cuff node: its modules' sensor processing, the cuff-bus protocol
 * (proto/cuff.dbc, E2E Profile 11A on every frame), state machine, heartbeat, diagnostics
 * and configuration. OS-free: frames and samples are pushed in, frames to send are popped
 * out, and fw_node_process() is told the elapsed time. Memory is all inside fw_node.
 *
 * Counted soft errors (never a crash, never a state change): received frames with a wrong
 * DLC, a bad E2E CRC, an unknown id in the node's receive range, E2E repeated / wrong
 * sequence frames (dropped), frames lost per E2E, and flood: frames dropped by the
 * driver (overrun) or beyond FW_NODE_RX_PER_WINDOW in one FW_NODE_RX_WINDOW_US window,
 * which bounds the work a babbling sender can cause.
 */
#ifndef FIRMWARE_NODE_FW_NODE_H
#define FIRMWARE_NODE_FW_NODE_H

#include <stdint.h>

#include "cuff_desc.h"
#include "firmware/cap/fw_cap.h"
#include "firmware/diag/fw_mdiag.h"
#include "firmware/hal/fw_hal.h"
#include "firmware/node/fw_cfg.h"
#include "firmware/node/fw_nmt.h"
#include "firmware/tof/fw_tof.h"
#include "proto/e2e/e2e_p11.h"

#define FW_NODE_TXQ_LEN       32u /* > one cycle: 8 PROX + HB + 3 DIAG + CFG_RSP */
#define FW_NODE_PAIRS_MAX     ((CUFF_MODULES_MAX + 1u) / 2u)
#define FW_NODE_RX_WINDOW_US  10000u
#define FW_NODE_RX_PER_WINDOW 32u /* normal load: 1 SYNC + a few commands per 10 ms */
#define FW_NODE_E2E_MAX_DELTA 3u  /* up to 2 lost frames still accepted */

/* The cuff-bus id layout (proto/cuff.dbc; tests/py/firmware/test_dbc.py checks it). */
#define FW_ID_SYNC        0x080u
#define FW_ID_CMD(n)      (0x0A0u + (n))
#define FW_ID_PROX(n, p)  (0x200u + 16u * (n) + (p))
#define FW_ID_CFG_REQ(n)  (0x300u + (n))
#define FW_ID_CFG_RSP(n)  (0x380u + (n))
#define FW_ID_DIAG_RX(n)  (0x480u + (n))
#define FW_ID_DIAG_SEQ(n) (0x490u + (n))
#define FW_ID_DIAG_HW(n)  (0x4A0u + (n))
#define FW_ID_HB(n)       (0x700u + (n))
#define FW_NODE_ID_MAX    7u
/* The node's receive range (host -> node ids): a port's acceptance filter passes these. */
#define FW_RX_RANGE_MASK 0x780u
#define FW_RX_RANGE_A    0x080u /* 0x080..0x0FF: SYNC, CMD */
#define FW_RX_RANGE_B    0x300u /* 0x300..0x37F: CFG_REQ */

typedef struct {
    uint32_t wrong_dlc;
    uint32_t bad_crc;
    uint32_t unknown_id;
    uint32_t repeated;
    uint32_t wrong_seq;
    uint32_t lost;
    uint32_t flood;
    uint32_t tx_fail;    /* frames not queued or not sent (queue full, driver busy) */
    uint32_t bad_sample; /* raw samples naming a module or sensor this cuff lacks */
    uint32_t accepted;   /* frames that passed every check and were acted on */
    uint32_t syncs;      /* SYNCs answered with PROX frames */
} fw_node_counters;

typedef struct {
    /* model (from build/gen/cuff_desc.h) */
    uint8_t cuff;
    uint8_t node_id;
    uint8_t module_count;
    uint8_t pairs;
    /* settings */
    fw_cfg cfg;
    fw_cap_settings cap_set;
    fw_mdiag_settings diag_set;
    uint8_t cfg_gen;       /* accepted configuration writes, wraps */
    uint8_t rates_changed; /* the sensor rates were written: the app tells the HAL */
    uint8_t time_base;     /* fw_time_base the port's dt comes from (HB reports it) */
    /* data */
    fw_tof tof[CUFF_MODULES_MAX];
    fw_cap cap[CUFF_MODULES_MAX];
    fw_mdiag mdiag[CUFF_MODULES_MAX];
    fw_nmt nmt;
    fw_node_counters cnt;
    e2e_p11_check_state rx_sync, rx_cmd, rx_cfg;
    e2e_p11_protect_state tx_prox[FW_NODE_PAIRS_MAX];
    e2e_p11_protect_state tx_hb, tx_cfg_rsp, tx_diag_rx, tx_diag_seq, tx_diag_hw;
    uint16_t last_cycle; /* cycle number of the last SYNC */
    uint8_t watch_armed; /* OPERATIONAL and a SYNC seen since START: timeouts run */
    uint32_t uptime_ms;
    uint32_t uptime_rem_us;
    uint32_t hb_us, diag_us, sync_age_us, window_us;
    uint32_t window_rx;
    fw_can_frame txq[FW_NODE_TXQ_LEN];
    uint8_t txq_head, txq_len;
} fw_node;

/* What the elapsed time handed to fw_node_process is measured on (HB's time_base). */
typedef enum {
    FW_TIME_OWN = 0,  /* the node's own timer: every real node, cuff-node --clock wall */
    FW_TIME_PLANT = 1 /* the emulated plant's time (STIM_TIME frames): cuff-node --clock plant */
} fw_time_base;

/* cuff: 1..CUFF_COUNT (an invariant: the port validates user input first). Time base OWN. */
void fw_node_init(fw_node *n, uint8_t cuff);
/* The port says which clock its dt comes from; kept across RESET (it is the port's, not a
 * setting). */
void fw_node_set_time_base(fw_node *n, fw_time_base tb);
void fw_node_rx_frame(fw_node *n, const fw_can_frame *f);
void fw_node_rx_sample(fw_node *n, const fw_sensor_sample *s);
/* Frames the driver dropped before the node saw them: counted as flood. */
void fw_node_rx_overruns(fw_node *n, uint32_t dropped);
void fw_node_process(fw_node *n, uint32_t dt_us);
/* Oldest frame to send into *f: 1, or 0 when the queue is empty. */
int fw_node_tx_peek(const fw_node *n, fw_can_frame *f);
void fw_node_tx_drop(fw_node *n); /* remove the frame tx_peek returned */

/* Status the PROX frame reports for module m (0..CUFF_MODULES_MAX-1). */
fw_prox_status fw_node_module_status(const fw_node *n, uint8_t m);
uint16_t fw_node_stuck_mask(const fw_node *n);
uint16_t fw_node_invalid_mask(const fw_node *n);

#endif /* FIRMWARE_NODE_FW_NODE_H */
