#include "sim/sensors/stim_enc.h"

#include <assert.h>
#include <string.h>

#include "stimulus.h"

void stim_enc_reset(stim_enc *e)
{
    memset(e, 0, sizeof *e);
}

/* The STIM_Nn messages share one layout; cantools gives each node its own struct and packer. */
static int pack_module(uint8_t node_id, uint8_t module, uint8_t tof_new, uint8_t cap_new,
                       uint8_t tof_status, uint16_t tof_mm, uint32_t cap, uint8_t seq, uint8_t *dst)
{
#define PACK_NODE(N)                                                          \
    do {                                                                      \
        struct stimulus_stim_n##N##_t m = {                                   \
            .module = stimulus_stim_n##N##_module_encode(module),             \
            .tof_new = stimulus_stim_n##N##_tof_new_encode(tof_new),          \
            .cap_new = stimulus_stim_n##N##_cap_new_encode(cap_new),          \
            .tof_status = stimulus_stim_n##N##_tof_status_encode(tof_status), \
            .tof_mm = stimulus_stim_n##N##_tof_mm_encode(tof_mm),             \
            .cap_counts = stimulus_stim_n##N##_cap_counts_encode(cap),        \
            .seq = stimulus_stim_n##N##_seq_encode(seq),                      \
        };                                                                    \
        assert(stimulus_stim_n##N##_module_is_in_range(m.module));            \
        return stimulus_stim_n##N##_pack(dst, &m, 8);                         \
    } while (0)
    switch (node_id) {
    case 1: PACK_NODE(1);
    case 2: PACK_NODE(2);
    case 3: PACK_NODE(3);
    default: assert(0 && "stim_enc: node id without a STIM_Nn message in proto/stimulus.dbc");
    }
#undef PACK_NODE
    return -1;
}

#define CAP_COUNTS_MAX 16777215u /* 24-bit signal */

uint32_t stim_enc_frames(stim_enc *e, const sens_data *sd, const sens_model *sm, uint64_t t_us,
                         stim_frame out[STIM_FRAMES_MAX])
{
    uint32_t n = 0;
    for (uint32_t i = 0; i < sm->n_modules; i++) {
        const sens_module_out *o = &sd->out[i];
        const uint8_t tof_new = o->tof_new && o->tof_status != SENS_TOF_DROPOUT;
        const uint8_t cap_new = o->cap_new;
        if (!tof_new && !cap_new) continue;
        if (n == 0) {
            /* scale 1, offset 0: the raw value is the time; no trip through a double */
            const struct stimulus_stim_time_t t = {.time = t_us};
            out[0].id = STIMULUS_STIM_TIME_FRAME_ID;
            out[0].len = (uint8_t)stimulus_stim_time_pack(out[0].data, &t, sizeof out[0].data);
            n = 1;
        }
        uint8_t status = STIM_TOF_DEV_OK;
        uint16_t mm = o->tof_mm;
        if (o->tof_status == SENS_TOF_NO_TARGET) {
            status = STIM_TOF_DEV_SIGNAL_FAIL;
            mm = 0;
        }
        uint32_t cap = o->cap_counts;
        if (cap > CAP_COUNTS_MAX) {
            cap = CAP_COUNTS_MAX;
            e->clamped++;
        }
        const uint8_t cuff = sm->cuff[i];
        assert(cuff >= 1u && cuff <= CUFF_COUNT);
        const uint8_t node = CUFF_DESC[cuff - 1u].node_id;
        stim_frame *f = &out[n];
        f->id = STIMULUS_STIM_N1_FRAME_ID - 1u + node;
        const int len = pack_module(node, sm->module[i], tof_new, cap_new, status, mm, cap,
                                    e->seq[cuff - 1u]++, f->data);
        assert(len == 8);
        f->len = (uint8_t)len;
        n++;
    }
    e->frames += n;
    return n;
}
