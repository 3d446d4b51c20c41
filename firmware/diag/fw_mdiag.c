/* fw_mdiag.c: module sensor diagnostics (see fw_mdiag.h). Integer only in both builds. */
#include "firmware/diag/fw_mdiag.h"

#include <assert.h>
#include <string.h>

#include "firmware/cap/fw_cap.h"
#include "firmware/tof/fw_tof.h"

void fw_mdiag_init(fw_mdiag *d)
{
    assert(d);
    memset(d, 0, sizeof *d);
}

static void chan_sample(fw_mdiag_chan *c, uint32_t raw)
{
    if (c->seen && raw == c->last) {
        if (c->same < UINT16_MAX) {
            c->same++;
        }
    } else {
        c->same = 1;
        c->last = raw;
    }
    c->seen = 1;
    c->age_us = 0;
}

void fw_mdiag_tof(fw_mdiag *d, uint8_t dev_status, uint16_t raw_mm)
{
    assert(d);
    d->tof.age_us = 0;
    if (dev_status == FW_TOF_DEV_OK) {
        d->tof_errors = 0;
        chan_sample(&d->tof, raw_mm);
    } else if (dev_status == FW_TOF_DEV_SIGNAL_FAIL || dev_status == FW_TOF_DEV_OUT_OF_BOUNDS) {
        d->tof_errors = 0; /* nothing in view: healthy, but breaks a stuck run */
        d->tof.same = 0;
        d->tof.seen = 1;
    } else if (d->tof_errors < UINT8_MAX) {
        d->tof_errors++;
        d->tof.seen = 1;
    }
}

void fw_mdiag_cap(fw_mdiag *d, uint32_t raw_counts)
{
    assert(d);
    chan_sample(&d->cap, raw_counts & FW_CAP_COUNTS_MAX);
}

static void age(fw_mdiag_chan *c, uint32_t dt_us)
{
    c->age_us = (UINT32_MAX - c->age_us < dt_us) ? UINT32_MAX : c->age_us + dt_us;
}

void fw_mdiag_process(fw_mdiag *d, uint32_t dt_us)
{
    assert(d);
    age(&d->tof, dt_us);
    age(&d->cap, dt_us);
}

void fw_mdiag_rearm(fw_mdiag *d)
{
    assert(d);
    d->tof.age_us = 0;
    d->cap.age_us = 0;
}

uint8_t fw_mdiag_tof_stuck(const fw_mdiag *d, const fw_mdiag_settings *s)
{
    return s->stuck_samples != 0u && d->tof.same >= s->stuck_samples;
}

uint8_t fw_mdiag_cap_stuck(const fw_mdiag *d, const fw_mdiag_settings *s)
{
    return s->stuck_samples != 0u && d->cap.same >= s->stuck_samples;
}

uint8_t fw_mdiag_tof_silent(const fw_mdiag *d, const fw_mdiag_settings *s)
{
    return d->tof.age_us > s->timeout_us;
}

uint8_t fw_mdiag_cap_silent(const fw_mdiag *d, const fw_mdiag_settings *s)
{
    return d->cap.age_us > s->timeout_us;
}

uint8_t fw_mdiag_invalid(const fw_mdiag *d, const fw_mdiag_settings *s)
{
    uint8_t railed = d->cap.seen && (d->cap.last == 0u || d->cap.last == FW_CAP_COUNTS_MAX);
    return d->tof_errors >= FW_MDIAG_ERR_LIMIT || fw_mdiag_tof_silent(d, s) ||
           fw_mdiag_cap_silent(d, s) || railed;
}
