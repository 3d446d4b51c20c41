/* rig_world: the simulated rig as robot-host's world (host/world/world.h): the MuJoCo plant
 * (sim/plant) stepped at the control rate, and after every step its sensors' new readings
 * handed to the cuff nodes through a stimulus sink (stim_sink.h). */
#ifndef SIM_RIG_RIG_WORLD_H
#define SIM_RIG_RIG_WORLD_H

#include "host/world/world.h"
#include "sim/plant/plant.h"
#include "sim/rig/stim_sink.h"

/* p: an open plant, reset to its scenario; sink: where the readings go (may be NULL: none).
 * Both stay the caller's (closed by it). One rig world per process. */
void rig_world_open(world *w, plant *p, const stim_sink *sink);

#endif
