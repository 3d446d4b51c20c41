/* The host's wall clock: CLOCK_MONOTONIC in microseconds. Cycle stamps (cycle_t.mono_us),
 * lockstep waits, receive times and event stamps all read this one clock, the same clock
 * tools/cuff-fault logs injections in, so detection latencies can be measured across processes. */
#ifndef HOST_APP_MONO_CLOCK_H
#define HOST_APP_MONO_CLOCK_H

#include <stdint.h>
#include <time.h>

static inline uint64_t app_mono_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

/* The same clock in nanoseconds: for the split of a cycle of a few microseconds (stats.h). */
static inline uint64_t app_mono_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

#endif
