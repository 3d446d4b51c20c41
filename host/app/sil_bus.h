/* sil_bus: the in-process cuff bus of SIL mode (see cuffbus.h). */
#ifndef HOST_APP_SIL_BUS_H
#define HOST_APP_SIL_BUS_H
#include "host/app/cuffbus.h"

/* Boots the three nodes' firmware (fixed-point build) behind in-process HALs. Static storage:
 * one SIL bus per process. */
void sil_bus_open(cuffbus *bus);

#endif
