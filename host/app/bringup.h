/* bringup: robot-host's start-up on the cuff bus. Listens for heartbeats and lets the NMT
 * master (nmt_master.h) command every node until all report OPERATIONAL: nodes started
 * before or after robot-host, in any state (BOOT, PRE_OPERATIONAL, FAULT, OPERATIONAL from
 * an earlier run), restarted in the middle. No SYNC and no stimulus flow yet: the nodes arm
 * their timeouts only at the first SYNC after START (firmware/node/fw_nmt.h).
 *
 * Lockstep runs need nodes whose time is the plant's (cuff-node --clock plant): their
 * heartbeat says so (HB time_base), and a node on its own clock is refused at its first
 * heartbeat rather than left to time out (its timeouts would run on wall time while the
 * plant runs at whatever speed the machine gives).
 */
#ifndef HOST_APP_BRINGUP_H
#define HOST_APP_BRINGUP_H
#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#include "host/app/cuffbus.h"
#include "host/app/nmt_master.h"
#include "host/app/rx_clock.h"
#include "host/canrx/cantx.h"

typedef enum {
    BRINGUP_OK = 0,
    BRINGUP_TIMEOUT = 1,     /* not every node OPERATIONAL in time: err names each one's state */
    BRINGUP_WRONG_CLOCK = 2, /* lockstep, and a node runs on its own clock */
    BRINGUP_STOPPED = 3      /* *stop was set (signal) */
} bringup_status;

typedef struct {
    int sil;              /* in-process nodes: time is SIL time, advanced by the bus */
    rx_clock clock;       /* the run's receive clock: frames stamped as the run stamps them
                                 (plant time 0 here in lockstep), so heartbeat ages carry over */
    int need_plant_clock; /* lockstep HIL */
    uint64_t timeout_us;  /* wall time (HIL) or SIL time */
} bringup_settings;

bringup_status bringup_run(const bringup_settings *s, const cuffbus *bus, const canrx_config *rxc,
                           canrx_state *rx, cantx_state *tx, nmt_master *nm,
                           volatile sig_atomic_t *stop, char *err, size_t err_len);

#endif
