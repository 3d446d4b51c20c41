/* nmt_master: brings the cuff nodes to OPERATIONAL and keeps them there, as a CANopen NMT
 * master does (CiA 302 boot-up, reduced to what the cuff protocol has). Per node, from its
 * last heartbeat (host/canrx):
 *
 *   no heartbeat yet        RESET, so that a node that booted before we listened boots
 *                           again and says so (its boot-up heartbeat is gone)
 *   FAULT                   CLEAR_FAULT (-> PRE_OPERATIONAL)
 *   BOOT, PRE_OPERATIONAL   START
 *   OPERATIONAL             nothing
 *
 * Commands are repeated while the state does not change, each node at most once per
 * NMT_RETRY_PERIOD_US (RESET once per NMT_POKE_PERIOD_US): a command lost on the bus, a
 * node that rebooted in between or fell to FAULT, a node that comes up later, all end in
 * OPERATIONAL without a special case. The nodes arm their own timeouts only at the first
 * SYNC after START (firmware/node/fw_nmt.h), so the master may take its time.
 *
 * Pure logic: the caller gives the time (any monotonic clock in us, the same for every call
 * until the next nmt_master_init) and sends the commands. The model is canrx's.
 */
#ifndef HOST_APP_NMT_MASTER_H
#define HOST_APP_NMT_MASTER_H
#include <stddef.h>
#include <stdint.h>

#include "cuff_desc.h"
#include "host/canrx/canrx.h"

#define NMT_RETRY_PERIOD_US 100000u /* START / CLEAR_FAULT: one heartbeat period */
#define NMT_POKE_PERIOD_US  500000u /* RESET of a node never heard from */
#define NMT_POKE_AFTER_US   100000u /* ... first after one heartbeat period of silence */

typedef struct {
    uint8_t node_id;
    uint8_t cmd; /* CANTX_CMD_* of host/canrx/cantx.h */
} nmt_cmd;

typedef struct {
    uint64_t cmd_us; /* time of the last command (valid if cmd_sent) */
    uint32_t cmds;   /* commands sent since nmt_master_init */
    uint8_t cmd_sent;
    uint8_t last_cmd;
} nmt_node;

typedef struct {
    uint64_t t0_us; /* time of nmt_master_init's first step */
    uint8_t started;
    nmt_node node[CUFF_COUNT];
} nmt_master;

void nmt_master_init(nmt_master *m);
/* The commands due at now_us into cmds; returns how many. */
uint32_t nmt_master_step(nmt_master *m, const canrx_config *rxc, const canrx_state *rx,
                         uint64_t now_us, nmt_cmd cmds[CUFF_COUNT]);
/* Every node OPERATIONAL by its last heartbeat. */
int nmt_all_operational(const canrx_config *rxc, const canrx_state *rx);
/* The first node (index) whose heartbeat reports a time base other than want
 * (CUFF_HB_N1_TIME_BASE_*_CHOICE), or -1. */
int nmt_time_base_mismatch(const canrx_config *rxc, const canrx_state *rx, uint8_t want);
/* One line naming each node's state and fault code by their proto/cuff.dbc names, e.g.
 * "cuff 1 (node 1): FAULT, fault ALL_SENSORS_FAILED, 12 commands sent; cuff 2 (node 2): no
 * heartbeat; ...". */
void nmt_describe(const nmt_master *m, const canrx_config *rxc, const canrx_state *rx, char *out,
                  size_t out_len);
const char *nmt_state_name(uint8_t state);
const char *nmt_fault_name(uint8_t fault);

#endif
