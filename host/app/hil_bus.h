/* hil_bus: the cuff bus and the stimulus bus on real SocketCAN interfaces (see cuffbus.h). */
#ifndef HOST_APP_HIL_BUS_H
#define HOST_APP_HIL_BUS_H
#include <stddef.h>

#include "host/app/cuffbus.h"

/* Open raw CAN sockets on bus_if (cuff bus: host frames out, node frames in) and stim_if
 * (stimulus frames out). 0, or -1 with the reason in err (e.g. no such interface, or a kernel
 * without SocketCAN). One HIL bus per process. */
int hil_bus_open(cuffbus *bus, const char *bus_if, const char *stim_if, char *err, size_t err_len);

#endif
