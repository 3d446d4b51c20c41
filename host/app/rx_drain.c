/* rx_drain.c: see rx_drain.h. */
#include "host/app/rx_drain.h"

#define RX_DRAIN_MAX 4096 /* bounded: a flood cannot hold the cycle here */

int rx_drain(const cuffbus *bus, const canrx_config *rxc, canrx_state *rx, rx_clock clock,
             uint64_t t_us, uint64_t *newest_prox_us)
{
    /* once a call: every frame taken now carries the same stamp (not used on the bus's clock) */
    const uint64_t stamp_us = clock == RX_CLOCK_BUS ? 0 : rx_clock_now(clock, t_us);
    canrx_frame f;
    uint64_t rx_us;
    int n = 0;
    for (int guard = 0; guard < RX_DRAIN_MAX; guard++) {
        if (bus->recv(bus->ctx, &f, &rx_us) != CUFFBUS_OK) break;
        if (clock != RX_CLOCK_BUS) rx_us = stamp_us;
        const canrx_result r = canrx_process_frame(rxc, rx, &f, rx_us);
        if (newest_prox_us && (r == CANRX_OK || r == CANRX_OK_LATE) && canrx_is_prox_id(rxc, f.id))
            *newest_prox_us = rx_us;
        n++;
    }
    return n;
}
