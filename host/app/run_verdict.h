/* run_verdict: whether a run that reached its end is a result (robot-host exits 0) or not (1),
 * and why, from what the world and the telemetry counted.
 *
 *  - A simulator that warned (MuJoCo: a contact or constraint buffer full, past which it drops
 *    contacts or constraints; a bad number, after which it resets its own state) ran something
 *    else than the scenario from then on, in any mode. A real robot has none.
 *  - A lockstep run's telemetry is its result (the log the report and the campaigns read, which
 *    must be complete: the loop waits for the writer rather than drop a message), so telemetry
 *    not all written (a full disk) fails it. A real-time run drops what finds the ring full by
 *    design: its summary counts them.
 */
#ifndef HOST_APP_RUN_VERDICT_H
#define HOST_APP_RUN_VERDICT_H
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "host/world/world.h"

typedef struct {
    uint64_t failures; /* telem_failures */
    int log_errno;     /* telem_log_errno: the first failed log write's errno, 0 unknown */
    const char *where; /* the log's path or the LCM URL, for the message */
    bool realtime;     /* the run was --realtime */
} run_verdict_telem;

/* "N simulator warnings, the first at t = T s: TEXT" of wst (physics_warnings > 0), into out
 * (truncated to len): the fact both the verdict and the log's physics_warning event state. */
void run_verdict_warnings(const world_stats *wst, char *out, size_t len);

/* 0: the run is a result. 1: it is not; why holds one line per reason (each without the
 * program's name, '\n'-separated, no trailing newline), truncated to why_len. */
int run_verdict(const world_stats *wst, const run_verdict_telem *tv, char *why, size_t why_len);

#endif
