/* The perception model of the iiwa 7 with the cuffs of proto/cuffs.json: link capsules and
 * module poses in link frames. */
#include "host/perception/perc.h"

#include <assert.h>
#include <string.h>

#include "cuff_geom.h"

/* Capsules in link frames (see docs/kinematics.md for the reasoning). Each runs along the arm's
 * centre line from the link's own joint to the next joint, which is offset in y from the frame
 * origin on links 2, 4 and 6 (the URDF puts the frame on the joint axis, 10.5 / 70.7 mm aside).
 * Radii follow the iiwa 7's housings (about 0.15 m across the lower links, thinner at the wrist),
 * kept smaller than the cuff radius (0.08 m on links 3 and 5, 0.06 m on link 7) so every module
 * sits outside its own link's capsule. Link 7's capsule covers flange and tool stub to 0.08 m. */
static const perc_capsule perc_iiwa7_capsules[KIN_NJ] = {
    {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.1925}, 0.075},         /* link 1: A1 .. A2 */
    {{0.0, 0.0105, 0.0}, {0.0, 0.0105, 0.2075}, 0.075},   /* link 2: A2 .. A3 */
    {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.1925}, 0.070},         /* link 3: A3 .. A4 (cuff 1) */
    {{0.0, -0.0105, 0.0}, {0.0, -0.0105, 0.2075}, 0.070}, /* link 4: A4 .. A5 */
    {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.1925}, 0.065},         /* link 5: A5 .. A6 (cuff 2) */
    {{0.0, 0.0707, 0.0}, {0.0, 0.0707, 0.091}, 0.065},    /* link 6: A6 .. A7 */
    {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.080}, 0.050},          /* link 7: A7 .. tool stub (cuff 3) */
};

void perc_model_init(perc_model *pm)
{
    assert(pm != NULL);
    memcpy(pm->capsule, perc_iiwa7_capsules, sizeof pm->capsule);
    uint32_t k = 0;
    for (uint32_t c = 0; c < CUFF_COUNT; ++c) {
        assert(CUFF_DESC[c].link >= 1u && CUFF_DESC[c].link <= KIN_NJ);
        for (uint32_t i = 0; i < CUFF_DESC[c].module_count; ++i) {
            assert(k < PERC_NMOD);
            pm->mod_link[k] = CUFF_DESC[c].link;
            memcpy(pm->mod_pos_m[k], CUFF_GEOM[c].modules[i].pos_m, sizeof pm->mod_pos_m[k]);
            memcpy(pm->mod_dir[k], CUFF_GEOM[c].modules[i].dir, sizeof pm->mod_dir[k]);
            ++k;
        }
    }
    assert(k == PERC_NMOD);
}

void perc_settings_default(perc_settings *s)
{
    /* the ToF blind zone and far limit of the sensor model (sim/sensors, firmware fw_tof min_mm) */
    s->tof_min_m = 0.04;
    s->tof_max_m = 1.0;
    /* a capacitive detection means "something inside the ToF blind zone": put it at that zone's
     * edge, the farthest it can be, so |s| is never overstated by more than the zone itself */
    s->cap_range_m = 0.04;
    s->influence_m = 0.3;
}
