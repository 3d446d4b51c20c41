/* publish: robot-host's per-cycle telemetry messages, built from the controller's data. */
#ifndef HOST_APP_PUBLISH_H
#define HOST_APP_PUBLISH_H
#include <stdint.h>

#include "host/app/app_config.h"
#include "host/app/supervisor.h"
#include "host/app/telem.h"
#include "host/canrx/canrx.h"
#include "host/ctrl/ctrl.h"
#include "sim/plant/plant.h"

void publish_run(telem *tm, const app_config *cfg, const char *mode, int64_t utime, int finished);
/* Every cycle: robot state, proximity, impedance, QP, m_c, cycle timing; node health every
 * SYNC period (cycle k % 10 == 0). */
void publish_cycle(telem *tm, const ctrl_settings *cs, const ctrl_data *cd, const plant_state *ps,
                   const plant_contact *pc, const ctrl_out *out, const canrx_state *rx, const supervisor *sv,
                   const cuffsafe_cycle_t *cy, uint64_t t_us, uint64_t k);

#endif
