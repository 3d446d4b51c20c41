/* fw_cfg.h: the node's configuration: parameters the host reads and writes over CAN
 * (CFG_REQ / CFG_RSP of proto/cuff.dbc; the parameter ids are those listed there).
 * Every value is range-checked, and pairs that must stay ordered (capacitive off < on,
 * ToF min < max) are checked against the other value in effect.
 */
#ifndef FIRMWARE_NODE_FW_CFG_H
#define FIRMWARE_NODE_FW_CFG_H

#include <stdint.h>

#include "cuff_desc.h"

typedef enum {
    FW_CFG_CAP_ON_COUNTS = 1,
    FW_CFG_CAP_OFF_COUNTS = 2,
    FW_CFG_CAP_DEBOUNCE = 3,
    FW_CFG_CAP_BASE_SHIFT = 4,
    FW_CFG_TOF_MIN_MM = 5,
    FW_CFG_TOF_MAX_MM = 6,
    FW_CFG_TOF_ALPHA_Q8 = 7,
    FW_CFG_TOF_OFFSET_MM = 8, /* per module: index = module */
    FW_CFG_HB_PERIOD_MS = 9,
    FW_CFG_DIAG_PERIOD_MS = 10,
    FW_CFG_STUCK_SAMPLES = 11,
    FW_CFG_SYNC_TIMEOUT_MS = 12,
    FW_CFG_DATA_TIMEOUT_MS = 13,
    FW_CFG_TOF_RATE_HZ = 14,
    FW_CFG_CAP_RATE_SPS = 15,
    FW_CFG_PARAM_LAST = 15
} fw_cfg_param;

/* Result codes; the values are those of CFG_RSP's `result` (proto/cuff.dbc). */
typedef enum {
    FW_CFG_OK = 0,
    FW_CFG_BAD_PARAM = 1,
    FW_CFG_BAD_INDEX = 2,
    FW_CFG_OUT_OF_RANGE = 3,
    FW_CFG_WRONG_STATE = 4,
    FW_CFG_BAD_OP = 5
} fw_cfg_result;

typedef struct {
    int32_t cap_on_counts;
    int32_t cap_off_counts;
    uint8_t cap_debounce;
    uint8_t cap_base_shift;
    uint16_t tof_min_mm;
    uint16_t tof_max_mm;
    uint16_t tof_alpha_q8;
    int16_t tof_offset_mm[CUFF_MODULES_MAX];
    uint16_t hb_period_ms;
    uint16_t diag_period_ms;
    uint16_t stuck_samples;
    uint16_t sync_timeout_ms;
    uint16_t data_timeout_ms;
    uint16_t tof_rate_hz;
    uint16_t cap_rate_sps;
} fw_cfg;

/* Defaults; module_count bounds the per-module parameters. */
void fw_cfg_defaults(fw_cfg *c);

/* Read one parameter into *value. */
fw_cfg_result fw_cfg_read(const fw_cfg *c, uint8_t module_count, uint8_t param, uint8_t index,
                          int32_t *value);

/* Write one parameter if it is valid; on error nothing changes. */
fw_cfg_result fw_cfg_write(fw_cfg *c, uint8_t module_count, uint8_t param, uint8_t index,
                           int32_t value);

#endif /* FIRMWARE_NODE_FW_CFG_H */
