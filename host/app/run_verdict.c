/* Whether a finished run is a result (see run_verdict.h). */
#include "host/app/run_verdict.h"

#include <stdio.h>
#include <string.h>

/* Appends one reason line to why (n: bytes used so far); returns the new n. */
static size_t add_line(char *why, size_t why_len, size_t n, const char *line)
{
    if (n >= why_len) return n;
    const int k = snprintf(why + n, why_len - n, "%s%s", n ? "\n" : "", line);
    return k < 0 ? n : n + (size_t)k;
}

void run_verdict_warnings(const world_stats *wst, char *out, size_t len)
{
    snprintf(out, len, "%llu simulator warnings, the first at t = %.3f s: %s",
             (unsigned long long)wst->physics_warnings, wst->first_warning_t_s, wst->first_warning);
}

int run_verdict(const world_stats *wst, const run_verdict_telem *tv, char *why, size_t why_len)
{
    char line[WORLD_WARNING_TEXT + 256], warned[WORLD_WARNING_TEXT + 96];
    size_t n = 0;
    if (why_len) why[0] = '\0';
    if (wst->physics_warnings) {
        run_verdict_warnings(wst, warned, sizeof warned);
        snprintf(line, sizeof line,
                 "the simulation is not valid: %s (the plant's model or the scenario needs "
                 "changing: docs/plant.md)",
                 warned);
        n = add_line(why, why_len, n, line);
    }
    if (!tv->realtime && tv->failures) {
        snprintf(line, sizeof line,
                 "the run's telemetry is incomplete: %llu failed writes or messages LCM refused, "
                 "to %s%s%s%s; a lockstep run's log must be complete, so the run failed (make "
                 "room there or choose another place, and run it again)",
                 (unsigned long long)tv->failures, tv->where, tv->log_errno ? " (" : "",
                 tv->log_errno ? strerror(tv->log_errno) : "", tv->log_errno ? ")" : "");
        n = add_line(why, why_len, n, line);
    }
    return n ? 1 : 0;
}
