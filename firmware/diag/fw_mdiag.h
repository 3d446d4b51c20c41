/* fw_mdiag.h: diagnostics of one module's two sensors: stuck (the same raw value too many
 * times in a row: a live sensor always shows noise), erroring (the part keeps flagging its
 * readings) and silent (no reading for longer than the data timeout).
 *
 * The ToF stuck check looks only at readings the part calls valid: with nothing in view a
 * real part may repeat the same code. Time enters as elapsed microseconds.
 */
#ifndef FIRMWARE_DIAG_FW_MDIAG_H
#define FIRMWARE_DIAG_FW_MDIAG_H

#include <stdint.h>

#define FW_MDIAG_ERR_LIMIT 3u /* consecutive flagged ToF readings that make it invalid */

typedef struct {
    uint16_t stuck_samples; /* identical raw readings that mean stuck; 0 disables */
    uint32_t timeout_us;    /* no reading this long: NO_DATA */
} fw_mdiag_settings;

typedef struct {
    uint32_t last;   /* last raw value */
    uint16_t same;   /* readings equal to `last` in a row, saturating */
    uint32_t age_us; /* time since the last reading, saturating */
    uint8_t seen;    /* at least one reading since init */
} fw_mdiag_chan;

typedef struct {
    fw_mdiag_chan tof;
    fw_mdiag_chan cap;
    uint8_t tof_errors; /* consecutive flagged ToF readings, saturating */
} fw_mdiag;

void fw_mdiag_init(fw_mdiag *d);
void fw_mdiag_tof(fw_mdiag *d, uint8_t dev_status, uint16_t raw_mm);
void fw_mdiag_cap(fw_mdiag *d, uint32_t raw_counts);
void fw_mdiag_process(fw_mdiag *d, uint32_t dt_us);
/* Restart the silence watch of both sensors (the node's cycle starts): a sensor is silent
 * when nothing came for the timeout since then. */
void fw_mdiag_rearm(fw_mdiag *d);

uint8_t fw_mdiag_tof_stuck(const fw_mdiag *d, const fw_mdiag_settings *s);
uint8_t fw_mdiag_cap_stuck(const fw_mdiag *d, const fw_mdiag_settings *s);
uint8_t fw_mdiag_tof_silent(const fw_mdiag *d, const fw_mdiag_settings *s);
uint8_t fw_mdiag_cap_silent(const fw_mdiag *d, const fw_mdiag_settings *s);
/* ToF erroring or silent, or capacitive silent or railed (0 or full scale). */
uint8_t fw_mdiag_invalid(const fw_mdiag *d, const fw_mdiag_settings *s);

#endif /* FIRMWARE_DIAG_FW_MDIAG_H */
