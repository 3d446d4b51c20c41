/* stim_sink: where the simulated rig delivers what its sensors sampled, for the cuff nodes.
 *
 * In the real product a cuff's sensors are wired to its node; in the rig the plant's sensor
 * physics (sim/sensors) produce the readings, and a sink carries them to the nodes: the
 * stimulus bus (stim_socketcan: proto/stimulus.dbc frames for cuff-node processes) or the
 * in-process nodes of SIL (sil_nodes). The host never sees this path. */
#ifndef SIM_RIG_STIM_SINK_H
#define SIM_RIG_STIM_SINK_H

#include <stdint.h>

#include "sim/sensors/sens.h"

typedef struct {
    void *ctx;
    /* The readings of the plant step that ended at plant time t_us: the samples it took (a
     * step that took none delivers nothing, which the threaded rig world relies on to skip the
     * call). 0, or -1: some could not be delivered (counted by the sink). */
    int (*put)(void *ctx, const sens_data *sd, const sens_model *sm, uint64_t t_us);
    void (*close)(void *ctx);
} stim_sink;

#endif
