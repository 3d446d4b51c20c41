/* rig_world: the simulated rig as robot-host's world (host/world/world.h): the MuJoCo plant
 * (sim/plant) stepped at the control rate, on the caller's thread or on one of its own, and
 * after every step its sensors' new readings handed to the cuff nodes through a stimulus sink
 * (stim_sink.h). */
#ifndef SIM_RIG_RIG_WORLD_H
#define SIM_RIG_RIG_WORLD_H

#include "host/world/world.h"
#include "sim/plant/plant.h"
#include "sim/rig/stim_sink.h"

/* p: an open plant, reset to its scenario; sink: where the readings go (may be NULL: none).
 * Both stay the caller's (closed by it). One rig world per process.
 * own_thread: step the plant on a thread of its own (sim/rig/plant_thread.h): each call waits
 * only for the part of the step whose results it returns, so the caller's work between the
 * world's calls overlaps the rest of the step; the same run to the bit, in less wall time,
 * with a second CPU busy. 0, or an errno when that thread could not be made. */
int rig_world_open(world *w, plant *p, const stim_sink *sink, int own_thread);

#endif
