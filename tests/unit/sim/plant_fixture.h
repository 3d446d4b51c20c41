/* The cmocka group fixture the plant-level sim tests share: one plant opened on the generated
 * model for the whole group (setup / teardown), the scenario last loaded (load), an error buffer.
 * Include after cmocka.h. */
#ifndef TESTS_UNIT_SIM_PLANT_FIXTURE_H
#define TESTS_UNIT_SIM_PLANT_FIXTURE_H

#include <stdio.h>

#include "sim/plant/plant_mujoco.h"
#include "sim/scenario/scen_file.h"

#define MODEL "build/gen/sim/iiwa7_cuffs.xml"

static plant *p;
static scen_file sf; /* sf.world: the plant's; sf.ctrl: [trajectory] for pd_hold */
static char err[512];

static int setup(void **state)
{
    (void)state;
    p = plant_open(MODEL, err, sizeof err);
    if (!p) fprintf(stderr, "%s\n", err);
    return p ? 0 : -1;
}

/* Load the scenario file into sf and reset pl to it; a failure fails the test. */
static inline void load(plant *pl, const char *path)
{
    if (scen_file_load(&sf, path, NULL, 0, err, sizeof err) ||
        plant_reset(pl, &sf.world, err, sizeof err))
        fail_msg("%s", err);
}

static int teardown(void **state)
{
    (void)state;
    plant_close(p);
    return 0;
}

#endif
