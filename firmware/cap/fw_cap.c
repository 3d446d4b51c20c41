/* fw_cap.c: capacitive processing (see fw_cap.h). Fixed and float builds from this source. */
#include "firmware/cap/fw_cap.h"

#include <assert.h>
#include <string.h>

void fw_cap_init(fw_cap *c)
{
    assert(c);
    memset(c, 0, sizeof *c);
}

int32_t fw_cap_baseline_counts(const fw_cap *c)
{
#if FW_FIXED
    return fw_shr_round(c->base_q, FW_CAP_BASE_Q);
#else
    float b = (float)c->ref_counts + c->base_rel;
    return (int32_t)(b + 0.5f);
#endif
}

void fw_cap_process(fw_cap *c, const fw_cap_settings *s, uint32_t raw_counts)
{
    assert(c && s);
    assert(s->off_counts > 0 && s->on_counts > s->off_counts);
    assert(s->debounce >= 1u && s->debounce <= 16u && s->base_shift <= 16u);
    int32_t raw = (int32_t)(raw_counts & FW_CAP_COUNTS_MAX);
    if (!c->primed) {
        /* The first sample is taken as "nothing near": a node must boot uncovered. */
#if FW_FIXED
        c->base_q = raw * (1 << FW_CAP_BASE_Q);
#else
        c->ref_counts = (uint32_t)raw;
        c->base_rel = 0.0f;
#endif
        c->primed = 1;
    }
#if FW_FIXED
    int32_t diff_q = raw * (1 << FW_CAP_BASE_Q) - c->base_q; /* |.| < 2^30 */
    c->delta_counts = fw_shr_round(diff_q, FW_CAP_BASE_Q);
#else
    float diff = (float)(raw - (int32_t)c->ref_counts) - c->base_rel;
    c->delta_counts = (int32_t)(diff >= 0.0f ? diff + 0.5f : diff - 0.5f);
#endif
    uint8_t want = c->flag ? (c->delta_counts >= s->off_counts) : (c->delta_counts >= s->on_counts);
    if (want != c->flag) {
        c->pending++;
        if (c->pending >= s->debounce) {
            c->flag = want;
            c->pending = 0;
        }
    } else {
        c->pending = 0;
    }
    if (!c->flag && c->delta_counts < s->off_counts) {
#if FW_FIXED
        c->base_q += fw_shr_round(diff_q, s->base_shift);
#else
        c->base_rel += diff / (float)(1ul << s->base_shift);
#endif
    }
}

uint8_t fw_cap_strength(const fw_cap *c)
{
    assert(c);
    int32_t d = fw_clamp_i32(c->delta_counts, 0,
                             (int32_t)(FW_CAP_STRENGTH_MAX << FW_CAP_STRENGTH_SHIFT));
    return (uint8_t)(d >> FW_CAP_STRENGTH_SHIFT);
}
