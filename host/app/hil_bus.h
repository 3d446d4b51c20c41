/* hil_bus: the cuff bus on a real SocketCAN interface (see cuffbus.h). */
#ifndef HOST_APP_HIL_BUS_H
#define HOST_APP_HIL_BUS_H
#include <stddef.h>

#include "host/app/cuffbus.h"

/* Open a raw CAN socket on bus_if (host frames out, node frames in). 0, or -1 with the reason
 * in err (e.g. no such interface, or a kernel without SocketCAN). One HIL bus per process. */
int hil_bus_open(cuffbus *bus, const char *bus_if, char *err, size_t err_len);

#endif
