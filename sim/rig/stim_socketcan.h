/* stim_socketcan: the rig's stimulus bus on SocketCAN: the sensors' readings as
 * proto/stimulus.dbc frames (sim/sensors/stim_enc), for cuff-node processes (--stim IF). */
#ifndef SIM_RIG_STIM_SOCKETCAN_H
#define SIM_RIG_STIM_SOCKETCAN_H

#include <stddef.h>

#include "sim/rig/stim_sink.h"

/* 0, or -1 with the reason in err (no SocketCAN, no such interface). One per process. */
int stim_socketcan_open(stim_sink *sink, const char *stim_if, char *err, size_t err_len);

#endif
