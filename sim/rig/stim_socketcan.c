#include "sim/rig/stim_socketcan.h"

#include <string.h>
#include <unistd.h>

#include "common/socketcan.h"
#include "sim/sensors/stim_enc.h"

typedef struct {
    int fd;
    stim_enc enc;
    uint64_t failed; /* frames not written */
} stim_socketcan_ctx;

static stim_socketcan_ctx g_stim;

static int put(void *ctx, const sens_data *sd, const sens_model *sm, uint64_t t_us)
{
    stim_socketcan_ctx *s = ctx;
    stim_frame fr[STIM_FRAMES_MAX];
    const uint32_t n = stim_enc_frames(&s->enc, sd, sm, t_us, fr);
    int rc = 0;
    for (uint32_t i = 0; i < n; i++) {
        if (socketcan_write(s->fd, fr[i].id, fr[i].data, fr[i].len) != 0) {
            s->failed++;
            rc = -1;
        }
    }
    return rc;
}

static void close_sink(void *ctx)
{
    stim_socketcan_ctx *s = ctx;
    if (s->fd >= 0) close(s->fd);
    s->fd = -1;
}

int stim_socketcan_open(stim_sink *sink, const char *stim_if, char *err, size_t err_len)
{
    memset(&g_stim, 0, sizeof g_stim);
    stim_enc_reset(&g_stim.enc);
    g_stim.fd = socketcan_open(stim_if, 0, err, err_len);
    if (g_stim.fd < 0) return -1;
    *sink = (stim_sink){.ctx = &g_stim, .put = put, .close = close_sink};
    return 0;
}
