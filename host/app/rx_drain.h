/* rx_drain: hand every frame pending on the cuff bus to the receive side (host/canrx). */
#ifndef HOST_APP_RX_DRAIN_H
#define HOST_APP_RX_DRAIN_H
#include <stdint.h>

#include "host/app/cuffbus.h"
#include "host/canrx/canrx.h"

/* Frames are stamped with stamp_us, or, when stamp_us is RX_DRAIN_BUS_TIME, with the bus's own
 * receive time. Lockstep runs stamp the plant time of the cycle that takes them, so deadlines
 * and heartbeat ages are in plant time, as the nodes' clocks are (cuff-node --clock plant);
 * real-time runs take the bus's receive time. newest_prox_us (may be NULL): the stamp of the
 * newest good PROX frame. Returns the number of frames taken (at most 4096 a call). */
#define RX_DRAIN_BUS_TIME UINT64_MAX
int rx_drain(const cuffbus *bus, const canrx_config *rxc, canrx_state *rx, uint64_t stamp_us, uint64_t *newest_prox_us);

#endif
