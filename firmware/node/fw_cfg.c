/* fw_cfg.c: configuration defaults, ranges and access (see fw_cfg.h). */
#include "firmware/node/fw_cfg.h"

#include <assert.h>
#include <string.h>

typedef struct {
    int32_t min, max, def;
} fw_cfg_range;

/* Ranges and defaults, indexed by parameter id. The defaults are the design rates of
 * docs/can-bus.md: ToF 50 Hz, capacitive 200 S/s, heartbeat 100 ms, diagnostics 500 ms. */
static const fw_cfg_range RANGES[FW_CFG_PARAM_LAST + 1] = {
    [FW_CFG_CAP_ON_COUNTS] = {1000, 8000000, 40000},
    [FW_CFG_CAP_OFF_COUNTS] = {500, 8000000, 25000},
    [FW_CFG_CAP_DEBOUNCE] = {1, 16, 3},
    [FW_CFG_CAP_BASE_SHIFT] = {0, 16, 10},
    [FW_CFG_TOF_MIN_MM] = {0, 500, 40},
    [FW_CFG_TOF_MAX_MM] = {100, 1000, 1000},
    [FW_CFG_TOF_ALPHA_Q8] = {1, 256, 128},
    [FW_CFG_TOF_OFFSET_MM] = {-200, 200, 0},
    [FW_CFG_HB_PERIOD_MS] = {10, 10000, 100},
    [FW_CFG_DIAG_PERIOD_MS] = {50, 10000, 500},
    [FW_CFG_STUCK_SAMPLES] = {0, 10000, 100},
    [FW_CFG_SYNC_TIMEOUT_MS] = {0, 10000, 1000},
    [FW_CFG_DATA_TIMEOUT_MS] = {10, 10000, 200},
    [FW_CFG_TOF_RATE_HZ] = {10, 50, 50},
    [FW_CFG_CAP_RATE_SPS] = {100, 400, 200},
};

void fw_cfg_defaults(fw_cfg *c)
{
    assert(c);
    memset(c, 0, sizeof *c); /* per-module ToF offsets: 0 */
#define DEF(p) RANGES[p].def
    c->cap_on_counts = DEF(FW_CFG_CAP_ON_COUNTS);
    c->cap_off_counts = DEF(FW_CFG_CAP_OFF_COUNTS);
    c->cap_debounce = (uint8_t)DEF(FW_CFG_CAP_DEBOUNCE);
    c->cap_base_shift = (uint8_t)DEF(FW_CFG_CAP_BASE_SHIFT);
    c->tof_min_mm = (uint16_t)DEF(FW_CFG_TOF_MIN_MM);
    c->tof_max_mm = (uint16_t)DEF(FW_CFG_TOF_MAX_MM);
    c->tof_alpha_q8 = (uint16_t)DEF(FW_CFG_TOF_ALPHA_Q8);
    c->hb_period_ms = (uint16_t)DEF(FW_CFG_HB_PERIOD_MS);
    c->diag_period_ms = (uint16_t)DEF(FW_CFG_DIAG_PERIOD_MS);
    c->stuck_samples = (uint16_t)DEF(FW_CFG_STUCK_SAMPLES);
    c->sync_timeout_ms = (uint16_t)DEF(FW_CFG_SYNC_TIMEOUT_MS);
    c->data_timeout_ms = (uint16_t)DEF(FW_CFG_DATA_TIMEOUT_MS);
    c->tof_rate_hz = (uint16_t)DEF(FW_CFG_TOF_RATE_HZ);
    c->cap_rate_sps = (uint16_t)DEF(FW_CFG_CAP_RATE_SPS);
#undef DEF
}

fw_cfg_result fw_cfg_read(const fw_cfg *c, uint8_t module_count, uint8_t param, uint8_t index,
                          int32_t *value)
{
    assert(c && value);
    if (param == FW_CFG_TOF_OFFSET_MM) {
        if (index >= module_count || index >= CUFF_MODULES_MAX) {
            return FW_CFG_BAD_INDEX;
        }
        *value = c->tof_offset_mm[index];
        return FW_CFG_OK;
    }
    switch (param) {
    case FW_CFG_CAP_ON_COUNTS: *value = c->cap_on_counts; break;
    case FW_CFG_CAP_OFF_COUNTS: *value = c->cap_off_counts; break;
    case FW_CFG_CAP_DEBOUNCE: *value = c->cap_debounce; break;
    case FW_CFG_CAP_BASE_SHIFT: *value = c->cap_base_shift; break;
    case FW_CFG_TOF_MIN_MM: *value = c->tof_min_mm; break;
    case FW_CFG_TOF_MAX_MM: *value = c->tof_max_mm; break;
    case FW_CFG_TOF_ALPHA_Q8: *value = c->tof_alpha_q8; break;
    case FW_CFG_HB_PERIOD_MS: *value = c->hb_period_ms; break;
    case FW_CFG_DIAG_PERIOD_MS: *value = c->diag_period_ms; break;
    case FW_CFG_STUCK_SAMPLES: *value = c->stuck_samples; break;
    case FW_CFG_SYNC_TIMEOUT_MS: *value = c->sync_timeout_ms; break;
    case FW_CFG_DATA_TIMEOUT_MS: *value = c->data_timeout_ms; break;
    case FW_CFG_TOF_RATE_HZ: *value = c->tof_rate_hz; break;
    case FW_CFG_CAP_RATE_SPS: *value = c->cap_rate_sps; break;
    default: return FW_CFG_BAD_PARAM;
    }
    return FW_CFG_OK;
}

fw_cfg_result fw_cfg_write(fw_cfg *c, uint8_t module_count, uint8_t param, uint8_t index,
                           int32_t value)
{
    assert(c);
    if (param == 0u || param > FW_CFG_PARAM_LAST) {
        return FW_CFG_BAD_PARAM;
    }
    if (param == FW_CFG_TOF_OFFSET_MM && (index >= module_count || index >= CUFF_MODULES_MAX)) {
        return FW_CFG_BAD_INDEX;
    }
    if (value < RANGES[param].min || value > RANGES[param].max) {
        return FW_CFG_OUT_OF_RANGE;
    }
    switch (param) {
    case FW_CFG_CAP_ON_COUNTS:
        if (value <= c->cap_off_counts) {
            return FW_CFG_OUT_OF_RANGE;
        }
        c->cap_on_counts = value;
        break;
    case FW_CFG_CAP_OFF_COUNTS:
        if (value >= c->cap_on_counts) {
            return FW_CFG_OUT_OF_RANGE;
        }
        c->cap_off_counts = value;
        break;
    case FW_CFG_CAP_DEBOUNCE: c->cap_debounce = (uint8_t)value; break;
    case FW_CFG_CAP_BASE_SHIFT: c->cap_base_shift = (uint8_t)value; break;
    case FW_CFG_TOF_MIN_MM:
        if (value >= c->tof_max_mm) {
            return FW_CFG_OUT_OF_RANGE;
        }
        c->tof_min_mm = (uint16_t)value;
        break;
    case FW_CFG_TOF_MAX_MM:
        if (value <= c->tof_min_mm) {
            return FW_CFG_OUT_OF_RANGE;
        }
        c->tof_max_mm = (uint16_t)value;
        break;
    case FW_CFG_TOF_ALPHA_Q8: c->tof_alpha_q8 = (uint16_t)value; break;
    case FW_CFG_TOF_OFFSET_MM: c->tof_offset_mm[index] = (int16_t)value; break;
    case FW_CFG_HB_PERIOD_MS: c->hb_period_ms = (uint16_t)value; break;
    case FW_CFG_DIAG_PERIOD_MS: c->diag_period_ms = (uint16_t)value; break;
    case FW_CFG_STUCK_SAMPLES: c->stuck_samples = (uint16_t)value; break;
    case FW_CFG_SYNC_TIMEOUT_MS: c->sync_timeout_ms = (uint16_t)value; break;
    case FW_CFG_DATA_TIMEOUT_MS: c->data_timeout_ms = (uint16_t)value; break;
    case FW_CFG_TOF_RATE_HZ: c->tof_rate_hz = (uint16_t)value; break;
    case FW_CFG_CAP_RATE_SPS: c->cap_rate_sps = (uint16_t)value; break;
    default: return FW_CFG_BAD_PARAM;
    }
    return FW_CFG_OK;
}
