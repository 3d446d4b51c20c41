/* compose.c: see compose.h. */
#include "host/app/compose.h"

#include <stdio.h>
#include <string.h>

#include "host/app/hil_bus.h"
#include "sim/plant/plant.h"
#include "sim/rig/rig_world.h"
#include "sim/rig/sil_nodes.h"
#include "sim/rig/stim_socketcan.h"

static plant *g_plant;
static stim_sink g_sink;

compose_status compose_open(const compose_settings *s, const app_config *cfg, world *w,
                            cuffbus *bus, char *err, size_t err_len)
{
    char why[256];
    g_plant = plant_open(s->model, why, sizeof why);
    if (!g_plant) {
        snprintf(err, err_len, "cannot open the plant model %s: %s", s->model, why);
        return COMPOSE_RUNTIME;
    }
    if (plant_reset(g_plant, &cfg->sf.world, why, sizeof why) != 0) {
        snprintf(err, err_len, "scenario %s: %s", cfg->sf.path, why);
        plant_close(g_plant);
        return COMPOSE_SCENARIO;
    }
    if (s->sil) {
        sil_nodes_open(bus, &g_sink);
    } else {
        if (hil_bus_open(bus, s->bus_if, err, err_len) != 0) {
            plant_close(g_plant);
            return COMPOSE_RUNTIME;
        }
        if (stim_socketcan_open(&g_sink, s->stim_if, err, err_len) != 0) {
            bus->close(bus->ctx);
            plant_close(g_plant);
            return COMPOSE_RUNTIME;
        }
    }
    const int rc = rig_world_open(w, g_plant, &g_sink, s->plant_thread);
    if (rc) {
        snprintf(err, err_len, "cannot start the plant's thread: %s (--threads 1 runs without it)",
                 strerror(rc));
        bus->close(bus->ctx);
        if (g_sink.close) g_sink.close(g_sink.ctx);
        plant_close(g_plant);
        return COMPOSE_RUNTIME;
    }
    return COMPOSE_OK;
}

void compose_close(world *w, cuffbus *bus)
{
    w->close(w->ctx);
    bus->close(bus->ctx);
    if (g_sink.close) g_sink.close(g_sink.ctx);
    plant_close(g_plant);
    g_plant = NULL;
}
