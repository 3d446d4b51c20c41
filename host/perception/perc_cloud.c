/* Readings of the cuff modules to obstacle points in the base frame. */
#include "host/perception/perc.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#include "host/kin/kin_vec.h"

void perc_cloud_begin(const perc_model *pm, const kin_data *d, perc_cloud *pc)
{
    assert(pm != NULL && d != NULL && pc != NULL);
    for (uint32_t k = 0; k < PERC_NMOD; ++k) {
        const uint32_t l = pm->mod_link[k];
        kin_frame_point(d, l, pm->mod_pos_m[k], pc->mod_pos_w[k]);
        kv_mat_vec(d->rot[l], pm->mod_dir[k], pc->mod_dir_w[k]);
    }
    pc->n_pts = 0;
    pc->n_bad = pc->n_blind = pc->n_no_target = pc->n_full = 0;
}

static void perc_push(perc_cloud *pc, uint32_t k, double range_m, uint8_t kind)
{
    /* at most two points per module, so this never overflows: our own invariant */
    assert(pc->n_pts < PERC_NPTS);
    const uint32_t n = pc->n_pts++;
    kv_axpy(pc->mod_pos_w[k], range_m, pc->mod_dir_w[k], pc->pt_w[n]);
    memcpy(pc->pt_dir_w[n], pc->mod_dir_w[k], sizeof pc->pt_dir_w[n]);
    pc->pt_module[n] = (uint8_t)k;
    pc->pt_kind[n] = kind;
}

uint32_t perc_cloud_add_readings(const perc_settings *s, const perc_reading rd[PERC_NMOD],
                                 perc_cloud *pc)
{
    assert(s != NULL && rd != NULL && pc != NULL);
    const uint32_t bad0 = pc->n_bad;
    for (uint32_t k = 0; k < PERC_NMOD; ++k) {
        if (rd[k].tof_valid) {
            const double r = rd[k].tof_range_m;
            if (!isfinite(r) || r < 0.0) {
                /* a range cannot be negative: it would put the obstacle behind the sensor */
                ++pc->n_bad;
            } else if (r < s->tof_min_m) {
                ++pc->n_blind;
            } else if (r > s->tof_max_m) {
                ++pc->n_no_target;
            } else {
                perc_push(pc, k, r, PERC_PT_TOF);
            }
        }
        if (rd[k].cap_active) {
            perc_push(pc, k, s->cap_range_m, PERC_PT_CAP);
        }
    }
    return pc->n_bad - bad0;
}

int perc_cloud_add_point(perc_cloud *pc, const double p_w[3])
{
    if (!isfinite(p_w[0]) || !isfinite(p_w[1]) || !isfinite(p_w[2])) {
        ++pc->n_bad;
        return -1;
    }
    if (pc->n_pts >= PERC_NPTS) {
        ++pc->n_full;
        return -1;
    }
    const uint32_t n = pc->n_pts++;
    memcpy(pc->pt_w[n], p_w, sizeof pc->pt_w[n]);
    memset(pc->pt_dir_w[n], 0, sizeof pc->pt_dir_w[n]);
    pc->pt_module[n] = PERC_NO_MODULE;
    pc->pt_kind[n] = PERC_PT_EXT;
    return 0;
}
