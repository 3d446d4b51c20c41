/* compose_config: part of robot-host's composition root (with compose.c): what it runs
 * with (app_config), from one scenario file and its --set overrides.
 *
 * The scenario file (sim/scenario/scen_file.h, keys in docs/plant.md) describes the world
 * (sim/scenario/scen.h) and the controller's choices (host/config/host_config.h); this module
 * turns the controller part into host/ctrl settings and the [trajectory] waypoints into a
 * traj_plan (host_config does both). Anything wrong stops the run with the file, line and
 * reason before the plant or a bus is touched.
 */
#ifndef HOST_APP_COMPOSE_CONFIG_H
#define HOST_APP_COMPOSE_CONFIG_H
#include <stddef.h>
#include <stdint.h>

#include "host/ctrl/ctrl.h"
#include "sim/scenario/scen_file.h"

#define APP_SETS_MAX 64u

typedef struct {
    scen_file sf; /* sf.world: the plant's; sf.ctrl: the controller's sections */
    ctrl_settings ctrl;
} app_config;

/* Load, apply "section.key=value" overrides in order, validate, derive the controller settings.
 * 0, or -1 with the reason in err. */
int app_config_load(app_config *cfg, const char *path, const char *const *sets, uint32_t n_sets,
                    char *err, size_t err_len);
/* The task plan of the scenario's [trajectory], starting at q0. */
void app_config_plan(const app_config *cfg, const kin_model *km, traj_plan *plan);
/* The effective settings as JSON (for run_t.settings_json). */
void app_config_json(const app_config *cfg, char *buf, size_t len);

#endif
