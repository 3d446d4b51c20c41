/* stim_enc: the sensor physics' raw readings as stimulus-bus frames (proto/stimulus.dbc).
 *
 * A thin layer over the cantools-generated build/gen/stimulus.{c,h} (--node PLANT): it maps
 * sens_module_out onto the STIM_Nn signals and packs them; the bit layout is cantools'.
 * Per plant step that produced a reading: one STIM_TIME frame (plant time, us), then one
 * STIM_Nn frame (0x100 + node id) per module with a new ToF and/or capacitive reading.
 *
 * Mapping: ToF OK -> tof_status 0 and the range; BLIND -> status 0 with the wrong (too short)
 * range sens reports there, which the firmware's min_mm test flags; NO_TARGET -> 2
 * (VL53L1X "signal fail"), range 0; DROPOUT -> no ToF reading (tof_new = 0). Values beyond
 * a signal's range are clamped and counted (cantools does not saturate). */
#ifndef SIM_SENSORS_STIM_ENC_H
#define SIM_SENSORS_STIM_ENC_H

#include <stdint.h>

#include "sim/sensors/sens.h"

#define STIM_FRAMES_MAX          (1u + SENS_MODULES)
#define STIM_TOF_DEV_OK          0u
#define STIM_TOF_DEV_SIGNAL_FAIL 2u

typedef struct {
    uint32_t id; /* 11-bit CAN id */
    uint8_t len;
    uint8_t data[8];
} stim_frame;

typedef struct {
    uint8_t seq[CUFF_COUNT]; /* per-node sequence number of STIM_Nn frames, wraps */
    uint64_t frames;
    uint64_t clamped; /* values clamped into a signal's range */
} stim_enc;

void stim_enc_reset(stim_enc *e);
/* Frames for what the last sens_process sampled, at plant time t_us. Returns the count
 * (0 when nothing was sampled), at most STIM_FRAMES_MAX. */
uint32_t stim_enc_frames(stim_enc *e, const sens_data *sd, const sens_model *sm, uint64_t t_us,
                         stim_frame out[STIM_FRAMES_MAX]);

#endif
