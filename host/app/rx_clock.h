/* rx_clock: the one choice of the clock robot-host's receive side runs on, made once from the
 * mode; every stamp and every "now" of the cuff bus side (frame receive times, SYNC times,
 * heartbeat ages, the supervisor's and the NMT master's periods) follows from it.
 *
 *   RX_CLOCK_PLANT  lockstep (SIL or HIL): plant time, so a run is the same however fast the
 *                   machine; frames received during a cycle carry that cycle's plant time.
 *   RX_CLOCK_HOST   SIL real time: CLOCK_MONOTONIC when the frame is taken off the bus (the
 *                   in-process bus itself stamps plant time).
 *   RX_CLOCK_BUS    HIL real time: the bus driver's own receive stamp (CLOCK_MONOTONIC at read).
 */
#ifndef HOST_APP_RX_CLOCK_H
#define HOST_APP_RX_CLOCK_H

#include <stdint.h>

#include "host/app/mono_clock.h"

typedef enum { RX_CLOCK_PLANT = 0, RX_CLOCK_HOST = 1, RX_CLOCK_BUS = 2 } rx_clock;

static inline rx_clock rx_clock_for(int sil, int realtime)
{
    return !realtime ? RX_CLOCK_PLANT : sil ? RX_CLOCK_HOST : RX_CLOCK_BUS;
}

/* Now, on the clock the stamps are on, at plant time t_us. */
static inline uint64_t rx_clock_now(rx_clock c, uint64_t t_us)
{
    return c == RX_CLOCK_PLANT ? t_us : app_mono_us();
}

#endif
