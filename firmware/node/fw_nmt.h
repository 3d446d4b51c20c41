/* fw_nmt.h: the node state machine (CANopen NMT-like).
 *
 *   BOOT --(first process: boot-up heartbeat sent)--> PRE_OPERATIONAL
 *   PRE_OPERATIONAL --START--> OPERATIONAL --STOP--> PRE_OPERATIONAL
 *   OPERATIONAL --fault--> FAULT --CLEAR_FAULT--> PRE_OPERATIONAL
 *   any state --RESET--> BOOT (defaults restored, counters cleared by the node)
 *
 * Only OPERATIONAL answers SYNC with proximity frames. The node's watch of the cycle (SYNC
 * timeout, every sensor silent or failed) arms at the first SYNC after START, as CANopen
 * nodes arm their SYNC consumer timeout at the first SYNC received (CiA 301 object 0x1006;
 * CANopenNode's CO_SYNC does the same): a master bringing several nodes up may take its time
 * between a node's START and the first SYNC without the node faulting meanwhile.
 * Configuration writes are accepted
 * only in PRE_OPERATIONAL (a sensor is never reconfigured while the host relies on it).
 * Commands that make no sense in a state (START in FAULT, ...) are refused, not queued.
 */
#ifndef FIRMWARE_NODE_FW_NMT_H
#define FIRMWARE_NODE_FW_NMT_H

#include <stdint.h>

/* Values of HB's `state` and CMD's `cmd` and HB's `fault` (proto/cuff.dbc). */
typedef enum { FW_NMT_BOOT = 0, FW_NMT_PRE_OP = 1, FW_NMT_OP = 2, FW_NMT_FAULT = 3 } fw_nmt_state;
typedef enum {
    FW_CMD_START = 1,
    FW_CMD_STOP = 2,
    FW_CMD_RESET = 3,
    FW_CMD_CLEAR_FAULT = 4
} fw_nmt_cmd;
typedef enum {
    FW_FAULT_NONE = 0,
    FW_FAULT_SYNC_TIMEOUT = 1,
    FW_FAULT_ALL_SENSORS_FAILED = 2,
    FW_FAULT_TX_FAILED = 3
} fw_fault;

typedef struct {
    uint8_t state; /* fw_nmt_state */
    uint8_t fault; /* fw_fault: why the node is (or last was) in FAULT */
} fw_nmt;

typedef enum {
    FW_NMT_DONE = 0,    /* transition made (or already in the target state) */
    FW_NMT_REFUSED = 1, /* not allowed in this state */
    FW_NMT_UNKNOWN = 2, /* not a command */
    FW_NMT_DO_RESET = 3 /* RESET: the caller reinitialises the node, then state is BOOT */
} fw_nmt_result;

void fw_nmt_init(fw_nmt *m);
fw_nmt_result fw_nmt_command(fw_nmt *m, uint8_t cmd);
/* Boot finished: BOOT -> PRE_OPERATIONAL. */
void fw_nmt_booted(fw_nmt *m);
/* A fault condition: OPERATIONAL -> FAULT (ignored in other states). */
void fw_nmt_raise(fw_nmt *m, fw_fault f);

#endif /* FIRMWARE_NODE_FW_NMT_H */
