/* fw_cap.h: capacitive near-field processing of one module (FDC1004-class channel).
 *
 * Only a binary "something is near" is trustworthy from a bare electrode, so the reading
 * is thresholded: delta = raw - baseline; the flag turns on at delta >= on_counts and off
 * at delta < off_counts (hysteresis, off < on), and a change needs `debounce` consecutive
 * samples that agree. The baseline follows slow drift (temperature, humidity) with a
 * first-order tracker of alpha = 2^-base_shift per sample, but only while nothing is near
 * (flag off and delta below off_counts), so a hand held still is not learnt away.
 */
#ifndef FIRMWARE_CAP_FW_CAP_H
#define FIRMWARE_CAP_FW_CAP_H

#include <stdint.h>

#include "firmware/core/fw_num.h"

#define FW_CAP_COUNTS_MAX     0xFFFFFFu /* 24-bit conversions */
#define FW_CAP_STRENGTH_SHIFT 12u       /* strength LSB = 4096 counts (proto/cuff.dbc) */
#define FW_CAP_STRENGTH_MAX   255u
#define FW_CAP_BASE_Q         6u /* fixed build: baseline in counts * 2^6 (fits int32) */

typedef struct {
    int32_t on_counts; /* > off_counts > 0 */
    int32_t off_counts;
    uint8_t debounce;   /* 1..16 samples */
    uint8_t base_shift; /* 0..16; 0 = baseline jumps to each quiet sample */
} fw_cap_settings;

typedef struct {
    uint8_t primed;       /* the baseline holds a first sample */
    uint8_t flag;         /* debounced near flag */
    uint8_t pending;      /* consecutive samples disagreeing with flag */
    int32_t delta_counts; /* last raw - baseline */
#if FW_FIXED
    int32_t base_q; /* baseline, counts * 2^FW_CAP_BASE_Q */
#else
    uint32_t ref_counts; /* first sample; float holds baseline - ref so that a 24-bit */
    float base_rel;      /* baseline keeps sub-count resolution in a 24-bit mantissa */
#endif
} fw_cap;

void fw_cap_init(fw_cap *c);

/* One raw conversion, counts (1 count = 1 aF). */
void fw_cap_process(fw_cap *c, const fw_cap_settings *s, uint32_t raw_counts);

static inline uint8_t fw_cap_flag(const fw_cap *c)
{
    return c->flag;
}

/* Capacitance above baseline in units of 2^FW_CAP_STRENGTH_SHIFT counts, 0..255. */
uint8_t fw_cap_strength(const fw_cap *c);

/* Baseline rounded to counts (tests and diagnostics). */
int32_t fw_cap_baseline_counts(const fw_cap *c);

#endif /* FIRMWARE_CAP_FW_CAP_H */
