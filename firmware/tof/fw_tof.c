/* fw_tof.c: ToF range processing (see fw_tof.h). Fixed and float builds from this source. */
#include "firmware/tof/fw_tof.h"

#include <assert.h>
#include <string.h>

void fw_tof_init(fw_tof *t)
{
    assert(t);
    memset(t, 0, sizeof *t);
    t->status = FW_PROX_STARTING;
}

static int16_t median_of(const fw_tof *t)
{
    int16_t a = t->hist_mm[0], b = t->hist_mm[1], c = t->hist_mm[2];
    if (t->n_hist == 1u) {
        return t->hist_mm[(t->head + FW_TOF_MEDIAN_N - 1u) % FW_TOF_MEDIAN_N];
    }
    if (t->n_hist == 2u) {
        /* Two readings: the nearer one, the safe side until a third arrives. */
        int16_t x = t->hist_mm[(t->head + FW_TOF_MEDIAN_N - 1u) % FW_TOF_MEDIAN_N];
        int16_t y = t->hist_mm[(t->head + FW_TOF_MEDIAN_N - 2u) % FW_TOF_MEDIAN_N];
        return x < y ? x : y;
    }
    if ((a <= b && b <= c) || (c <= b && b <= a)) {
        return b;
    }
    if ((b <= a && a <= c) || (c <= a && a <= b)) {
        return a;
    }
    return c;
}

void fw_tof_process(fw_tof *t, const fw_tof_settings *s, uint8_t dev_status, uint16_t raw_mm)
{
    assert(t && s);
    assert(s->alpha_q8 >= 1u && s->alpha_q8 <= 256u && s->min_mm < s->max_mm);
    int32_t far = (int32_t)s->max_mm + 1;
    int32_t cal;
    if (dev_status == FW_TOF_DEV_SIGNAL_FAIL || dev_status == FW_TOF_DEV_OUT_OF_BOUNDS) {
        cal = far; /* nothing in view: a "far" reading, so the median also rejects dropouts */
    } else if (dev_status != FW_TOF_DEV_OK) {
        t->status = FW_PROX_SENSOR_ERROR; /* keep the history; the next good reading resumes */
        return;
    } else {
        cal = fw_clamp_i32((int32_t)raw_mm + s->offset_mm, 0, far);
    }
    t->hist_mm[t->head] = (int16_t)cal;
    t->head = (uint8_t)((t->head + 1u) % FW_TOF_MEDIAN_N);
    if (t->n_hist < FW_TOF_MEDIAN_N) {
        t->n_hist++;
    }
    int32_t med = median_of(t);
    if (med > (int32_t)s->max_mm) {
        t->status = FW_PROX_NO_TARGET;
        t->filt_valid = 0; /* re-acquire from the next target's own range, not a blend */
        return;
    }
    if (med < (int32_t)s->min_mm) {
        t->status = FW_PROX_TOO_CLOSE;
        t->filt_valid = 0;
        return;
    }
#if FW_FIXED
    int32_t x_q8 = med * 256;
    if (!t->filt_valid) {
        t->filt_q8 = x_q8;
    } else {
        /* |x - y| < 2^18 (mm * 256, ranges <= 1023 mm), times alpha <= 2^8: fits in int32. */
        t->filt_q8 += fw_shr_round((x_q8 - t->filt_q8) * (int32_t)s->alpha_q8, 8u);
    }
#else
    float x = (float)med;
    if (!t->filt_valid) {
        t->filt_mm = x;
    } else {
        t->filt_mm += ((float)s->alpha_q8 / 256.0f) * (x - t->filt_mm);
    }
#endif
    t->filt_valid = 1;
    t->status = FW_PROX_VALID;
}

uint16_t fw_tof_range_mm(const fw_tof *t)
{
    assert(t);
    if (t->status != FW_PROX_VALID) {
        return FW_TOF_RANGE_NONE;
    }
#if FW_FIXED
    int32_t mm = fw_shr_round(t->filt_q8, 8u);
#else
    int32_t mm = (int32_t)(t->filt_mm + 0.5f);
#endif
    return (uint16_t)fw_clamp_i32(mm, 0, (int32_t)FW_TOF_RANGE_NONE - 1);
}
