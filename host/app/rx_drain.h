/* rx_drain: hand every frame pending on the cuff bus to the receive side (host/canrx). */
#ifndef HOST_APP_RX_DRAIN_H
#define HOST_APP_RX_DRAIN_H
#include <stdint.h>

#include "host/app/cuffbus.h"
#include "host/app/rx_clock.h"
#include "host/canrx/canrx.h"

/* Frames are stamped on the run's receive clock (rx_clock.h): plant time t_us, the host's
 * clock once per call, or the bus's own receive stamp. newest_prox_us (may be NULL) gets the
 * stamp of the newest accepted PROX frame. Returns the number of frames taken (bounded). */
int rx_drain(const cuffbus *bus, const canrx_config *rxc, canrx_state *rx, rx_clock clock,
             uint64_t t_us, uint64_t *newest_prox_us);

#endif
