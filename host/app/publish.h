/* publish: robot-host's per-cycle telemetry messages, built from the controller's data. */
#ifndef HOST_APP_PUBLISH_H
#define HOST_APP_PUBLISH_H
#include <stdint.h>

#include "host/app/telem.h"
#include "host/canrx/canrx.h"
#include "host/ctrl/ctrl.h"
#include "host/supervisor/supervisor.h"
#include "host/world/world.h"

/* What ran (run_t), at the start and at the end. */
typedef struct {
    const char *scenario; /* its name */
    uint64_t seed;
    const char *settings_json;
} publish_run_info;

void publish_run(telem *tm, const publish_run_info *ri, const ctrl_settings *cs, const char *mode,
                 int64_t utime, int finished);
/* What the world counted over the run (world_stats_t), at its end (plant time utime). */
void publish_world_stats(telem *tm, const world_stats *ws, int64_t utime);
/* The supervisor's events since the last call, in order (then cleared). */
void publish_sup_events(telem *tm, supervisor *sv);
/* Every cycle: robot state, proximity, impedance, QP, m_c, cycle timing; node health every
 * SYNC period (cycle k % 10 == 0). */
void publish_cycle(telem *tm, const ctrl_settings *cs, const ctrl_data *cd, const world_state *ws,
                   const world_truth *wt, const ctrl_out *out, const canrx_state *rx,
                   const supervisor *sv, const cuffsafe_cycle_t *cy, uint64_t t_us, uint64_t k);

#endif
