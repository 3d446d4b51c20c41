/* fw_tof.h: ToF range processing of one module (VL53L1X-class part).
 *
 * Per reading: calibration offset, then a median of the last 3 readings (a single-sample
 * spike or dropout never reaches the output), then validity (blind zone below min_mm,
 * nothing in view above max_mm), then a first-order low-pass on valid ranges. Readings
 * the part flags as errors do not enter the filter. No clock: the caller ages readings.
 */
#ifndef FIRMWARE_TOF_FW_TOF_H
#define FIRMWARE_TOF_FW_TOF_H

#include <stdint.h>

#include "firmware/core/fw_num.h"

#define FW_TOF_RANGE_NONE 1023u /* range reported when the status is not VALID */
#define FW_TOF_MEDIAN_N   3u

/* Output status; the values are those of the PROX frames' mX_status (proto/cuff.dbc). */
typedef enum {
    FW_PROX_VALID = 0,
    FW_PROX_TOO_CLOSE = 1,
    FW_PROX_NO_TARGET = 2,
    FW_PROX_SENSOR_ERROR = 3,
    FW_PROX_STUCK = 4,
    FW_PROX_NO_DATA = 5,
    FW_PROX_NOT_FITTED = 6,
    FW_PROX_STARTING = 7
} fw_prox_status;

/* VL53L1X range status codes that mean "nothing in view" rather than a fault. */
#define FW_TOF_DEV_OK            0u
#define FW_TOF_DEV_SIGNAL_FAIL   2u
#define FW_TOF_DEV_OUT_OF_BOUNDS 4u

typedef struct {
    int16_t offset_mm; /* added to the raw range (calibration) */
    uint16_t min_mm;   /* calibrated ranges below: TOO_CLOSE (the part reads wrong there) */
    uint16_t max_mm;   /* calibrated ranges above: NO_TARGET; <= 1000 on this bus */
    uint16_t alpha_q8; /* low-pass coefficient /256, 1..256 (256: no smoothing) */
} fw_tof_settings;

typedef struct {
    int16_t hist_mm[FW_TOF_MEDIAN_N]; /* last calibrated readings, clamped to 0..max_mm+1 */
    uint8_t n_hist;                   /* readings in hist_mm, 0..3 */
    uint8_t head;                     /* next slot of hist_mm */
    uint8_t filt_valid;               /* the low-pass holds a valid range */
    uint8_t status;                   /* fw_prox_status of the last reading */
#if FW_FIXED
    int32_t filt_q8; /* low-pass state, mm * 256 */
#else
    float filt_mm; /* low-pass state, mm */
#endif
} fw_tof;

void fw_tof_init(fw_tof *t);

/* One raw reading: dev_status is the part's range status, raw_mm its range. */
void fw_tof_process(fw_tof *t, const fw_tof_settings *s, uint8_t dev_status, uint16_t raw_mm);

/* Filtered range, mm rounded to nearest, or FW_TOF_RANGE_NONE unless VALID. */
uint16_t fw_tof_range_mm(const fw_tof *t);

static inline fw_prox_status fw_tof_status(const fw_tof *t)
{
    return (fw_prox_status)t->status;
}

#endif /* FIRMWARE_TOF_FW_TOF_H */
