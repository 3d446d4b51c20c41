/* sil_nodes: the simulated rig's three cuff nodes in-process (SIL): the nodes' firmware
 * (fixed-point build, the same code as cuff-node) behind in-process HALs. To the host they are
 * its cuff bus (host/app/cuffbus.h); to the rig, where the sensors' readings go (stim_sink). */
#ifndef SIM_RIG_SIL_NODES_H
#define SIM_RIG_SIL_NODES_H
#include "host/app/cuffbus.h"
#include "sim/rig/stim_sink.h"

/* Boots the nodes' firmware. Static storage: one per process. */
void sil_nodes_open(cuffbus *bus, stim_sink *sink);

#endif
