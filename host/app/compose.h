/* compose: robot-host's composition root, beside its main (which only calls it): the one
 * place in host/ that sees both sides of the boundary. It builds, for the chosen mode, the
 * world the run drives (host/world/world.h) and the cuff bus it talks on (cuffbus.h):
 *
 *   SIL  the simulated rig's MuJoCo plant (sim/rig/rig_world) whose sensors feed the three
 *        nodes' firmware in this process (sim/rig/sil_nodes), which are also the cuff bus;
 *   HIL  the same plant, its sensors' readings on the stimulus bus (sim/rig/stim_socketcan,
 *        --stim IF) for cuff-node processes; the cuff bus on SocketCAN (hil_bus, --bus IF).
 * A real robot would be a third case: its driver's world and hil_bus, and no sim/ at all.
 */
#ifndef HOST_APP_COMPOSE_H
#define HOST_APP_COMPOSE_H

#include <stddef.h>

#include "host/app/compose_config.h"
#include "host/app/cuffbus.h"
#include "host/world/world.h"

typedef struct {
    int sil;
    const char *model;   /* MuJoCo model (MJCF) */
    const char *bus_if;  /* HIL */
    const char *stim_if; /* HIL */
    int plant_thread;    /* step the plant on a thread of its own (sim/rig/plant_thread.h) */
} compose_settings;

typedef enum {
    COMPOSE_OK = 0,
    COMPOSE_RUNTIME = 1, /* a model or an interface could not be opened */
    COMPOSE_SCENARIO = 2 /* the scenario does not fit the world (e.g. q0 out of range) */
} compose_status;

/* Open the plant, reset it to the scenario, wrap it as the world and open the cuff bus.
 * On failure err says what; nothing is left open. One composition per process. */
compose_status compose_open(const compose_settings *s, const app_config *cfg, world *w,
                            cuffbus *bus, char *err, size_t err_len);
void compose_close(world *w, cuffbus *bus);

#endif
