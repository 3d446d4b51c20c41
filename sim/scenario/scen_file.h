/* scen_file: a scenario file (INI, read with inih) and its two owners.
 *
 * The controller's sections ([impedance], [controller], [trajectory]) belong to the host's
 * configuration (host/config/host_config.h), the world's ([scenario], [robot], [sensors],
 * [obstacleN], [sensor_faultN]) to sim/scenario/scen.h. Every key, from the file or from a
 * "section.key=value" override, is offered to host_config_set_key, then to scen_set_key; a
 * section neither owns is an error that lists the sections of both. Sections and keys:
 * docs/plant.md.
 *
 * Errors: "FILE:LINE: reason" for a key in the file (unknown section or key, duplicate key,
 * bad value), "--set 'a.b=c': reason" for an override, "FILE: reason" for a cross-key rule
 * (checked after the file and every override). */
#ifndef SIM_SCENARIO_SCEN_FILE_H
#define SIM_SCENARIO_SCEN_FILE_H

#include <stddef.h>
#include <stdint.h>

#include "host/config/host_config.h"
#include "sim/scenario/scen.h"

typedef struct {
    scen_scenario world; /* the plant's */
    host_config ctrl;    /* the controller's */
    char path[256];      /* the file */
} scen_file;

/* Defaults of both owners, then the file, then the overrides sets[0..n_sets-1] in order, then
 * both owners' cross-key checks. 0, or -1 with the reason in err. */
int scen_file_load(scen_file *f, const char *path, const char *const *sets, uint32_t n_sets,
                   char *err, size_t err_len);
/* One override "section.key=value" (no cross-key checks: scen_file_validate). 0, or -1 with
 * "--set 'section.key=value': reason" in err. */
int scen_file_set(scen_file *f, const char *assignment, char *err, size_t err_len);
/* Both owners' cross-key checks (controller first). 0, or -1 with "FILE: reason" in err. */
int scen_file_validate(const scen_file *f, char *err, size_t err_len);

#endif
