/* app_config: what robot-host runs with, from one scenario file and its --set overrides.
 *
 * The scenario (sim/scenario/scen.h, keys in docs/plant.md) describes the world and the
 * controller's choices; this module turns the controller part into host/ctrl settings and the
 * [trajectory] waypoints into a traj_plan. Anything wrong stops the run with the file, line and
 * reason before the plant or a bus is touched.
 */
#ifndef HOST_APP_APP_CONFIG_H
#define HOST_APP_APP_CONFIG_H
#include <stddef.h>
#include <stdint.h>

#include "host/ctrl/ctrl.h"
#include "sim/scenario/scen.h"

#define APP_SETS_MAX 64u

typedef struct {
    scen_scenario sc;
    ctrl_settings ctrl;
    char path[256];
} app_config;

/* Load, apply "section.key=value" overrides in order, validate, derive the controller settings.
 * 0, or -1 with the reason in err. */
int app_config_load(app_config *cfg, const char *path, const char *const *sets, uint32_t n_sets, char *err,
                    size_t err_len);
/* The task plan of the scenario's [trajectory], starting at q0. */
void app_config_plan(const app_config *cfg, const kin_model *km, traj_plan *plan);
/* The effective settings as JSON (for run_t.settings_json). */
void app_config_json(const app_config *cfg, char *buf, size_t len);

#endif
