/* The in-process cuff bus: fixed-size ring queues between the host and three fw_app instances.
 * Like a CAN bus with acceptance filters: every host frame reaches every node (each node
 * ignores what is not for it), node frames reach only the host. */
#include "sim/rig/sil_nodes.h"

#include <string.h>

#include "cuff_desc.h"
#include "firmware/node/fw_app.h"
#include "sim/sensors/stim_enc.h"

#define SIL_Q_LEN       256u /* frames; > a cycle's traffic of all nodes */
#define SIL_SAMPLES_LEN 256u

typedef struct {
    fw_can_frame f[SIL_Q_LEN];
    uint32_t head, tail; /* head: next to pop; tail: next free */
    uint32_t overruns;   /* pushes refused since the last pop that reported them */
} sil_frame_q;

typedef struct {
    fw_sensor_sample s[SIL_SAMPLES_LEN];
    uint32_t head, tail;
} sil_sample_q;

typedef struct {
    uint8_t cuff;
    fw_hal hal;
    fw_app app;
    sil_frame_q rx;       /* host -> node */
    sil_sample_q samples; /* plant -> node */
} sil_node;

typedef struct {
    sil_node node[CUFF_COUNT];
    sil_frame_q host_rx; /* nodes -> host */
    uint64_t now_us;
    uint64_t dropped;
} sil_bus_ctx;

static sil_bus_ctx g_sil;

static int q_push(sil_frame_q *q, const fw_can_frame *f)
{
    if (q->tail - q->head >= SIL_Q_LEN) {
        q->overruns++;
        return -1;
    }
    q->f[q->tail++ % SIL_Q_LEN] = *f;
    return 0;
}

static int q_pop(sil_frame_q *q, fw_can_frame *f)
{
    if (q->head == q->tail) return -1;
    *f = q->f[q->head++ % SIL_Q_LEN];
    return 0;
}

/* --- the nodes' HAL --- */
static fw_hal_status hal_can_send(void *ctx, const fw_can_frame *frame)
{
    (void)ctx;
    if (q_push(&g_sil.host_rx, frame) != 0) {
        g_sil.dropped++;
        return FW_HAL_BUSY;
    }
    return FW_HAL_OK;
}

static fw_hal_status hal_can_recv(void *ctx, fw_can_frame *frame, uint32_t *overruns)
{
    sil_node *n = ctx;
    if (overruns) {
        *overruns = n->rx.overruns;
        n->rx.overruns = 0;
    }
    return q_pop(&n->rx, frame) == 0 ? FW_HAL_OK : FW_HAL_EMPTY;
}

static fw_hal_status hal_sensor_recv(void *ctx, fw_sensor_sample *sample)
{
    sil_node *n = ctx;
    if (n->samples.head == n->samples.tail) return FW_HAL_EMPTY;
    *sample = n->samples.s[n->samples.head++ % SIL_SAMPLES_LEN];
    return FW_HAL_OK;
}

/* --- the rig's side: the sensors' readings --- */
static cuffbus_status push_sample(sil_bus_ctx *b, uint8_t cuff, const fw_sensor_sample *sample)
{
    if (cuff < 1 || cuff > CUFF_COUNT) return CUFFBUS_ERROR;
    sil_sample_q *q = &b->node[cuff - 1].samples;
    if (q->tail - q->head >= SIL_SAMPLES_LEN) {
        b->dropped++;
        return CUFFBUS_ERROR;
    }
    q->s[q->tail++ % SIL_SAMPLES_LEN] = *sample;
    return CUFFBUS_OK;
}

/* The same readings the stimulus bus would carry (sim/sensors/stim_enc.h's mapping), handed to
 * the nodes' HALs as raw samples without the frame round trip. */
static cuffbus_status stimulate(void *ctx, const sens_data *sd, const sens_model *sm, uint64_t t_us)
{
    sil_bus_ctx *b = ctx;
    cuffbus_status st = CUFFBUS_OK;
    (void)t_us;
    for (uint32_t k = 0; k < sm->n_modules; k++) {
        const sens_module_out *o = &sd->out[k];
        fw_sensor_sample s = {.module = sm->module[k]};
        if (o->tof_new && o->tof_status != SENS_TOF_DROPOUT) {
            s.kind = FW_SENSOR_TOF;
            s.tof_status = o->tof_status == SENS_TOF_NO_TARGET ? STIM_TOF_DEV_SIGNAL_FAIL
                                                               : STIM_TOF_DEV_OK;
            s.tof_mm = o->tof_status == SENS_TOF_NO_TARGET ? 0 : o->tof_mm;
            if (push_sample(b, sm->cuff[k], &s) != CUFFBUS_OK) st = CUFFBUS_ERROR;
        }
        if (o->cap_new) {
            s.kind = FW_SENSOR_CAP;
            s.tof_status = 0;
            s.tof_mm = 0;
            s.cap_counts = o->cap_counts > 0xFFFFFFu ? 0xFFFFFFu : o->cap_counts;
            if (push_sample(b, sm->cuff[k], &s) != CUFFBUS_OK) st = CUFFBUS_ERROR;
        }
    }
    return st;
}

static int sink_put(void *ctx, const sens_data *sd, const sens_model *sm, uint64_t t_us)
{
    return stimulate(ctx, sd, sm, t_us) == CUFFBUS_OK ? 0 : -1;
}

/* --- the host's side: its cuff bus --- */
static cuffbus_status bus_send(void *ctx, const canrx_frame *f)
{
    sil_bus_ctx *b = ctx;
    fw_can_frame fr = {.id = f->id, .dlc = f->len};
    memcpy(fr.data, f->data, sizeof fr.data);
    cuffbus_status st = CUFFBUS_OK;
    for (uint32_t i = 0; i < CUFF_COUNT; i++) {
        if (q_push(&b->node[i].rx, &fr) != 0) st = CUFFBUS_ERROR;
    }
    return st;
}

static void bus_advance(void *ctx, uint32_t dt_us)
{
    sil_bus_ctx *b = ctx;
    for (uint32_t i = 0; i < CUFF_COUNT; i++) fw_app_step(&b->node[i].app, dt_us);
    b->now_us += dt_us;
}

static cuffbus_status bus_recv(void *ctx, canrx_frame *f, uint64_t *rx_us)
{
    sil_bus_ctx *b = ctx;
    fw_can_frame fr;
    if (q_pop(&b->host_rx, &fr) != 0) return CUFFBUS_EMPTY;
    f->id = fr.id;
    f->flags = 0;
    f->len = fr.dlc;
    memcpy(f->data, fr.data, sizeof f->data);
    *rx_us = b->now_us;
    return CUFFBUS_OK;
}

static void bus_wait(void *ctx, uint32_t timeout_us)
{
    (void)ctx;
    (void)timeout_us;
}

static uint64_t bus_dropped(void *ctx)
{
    return ((sil_bus_ctx *)ctx)->dropped;
}

static void bus_close(void *ctx)
{
    (void)ctx;
}

void sil_nodes_open(cuffbus *bus, stim_sink *sink)
{
    memset(&g_sil, 0, sizeof g_sil);
    for (uint32_t i = 0; i < CUFF_COUNT; i++) {
        sil_node *n = &g_sil.node[i];
        n->cuff = CUFF_DESC[i].cuff;
        n->hal = (fw_hal){.ctx = n,
                          .can_send = hal_can_send,
                          .can_recv = hal_can_recv,
                          .sensor_recv = hal_sensor_recv,
                          .sensor_set_rates = NULL};
        fw_app_init(&n->app, &n->hal, n->cuff);
        fw_node_set_time_base(&n->app.node, FW_TIME_PLANT); /* stepped by the plant's dt */
    }
    *sink = (stim_sink){.ctx = &g_sil, .put = sink_put, .close = bus_close};
    *bus = (cuffbus){.ctx = &g_sil,
                     .send = bus_send,
                     .advance = bus_advance,
                     .recv = bus_recv,
                     .wait = bus_wait,
                     .dropped = bus_dropped,
                     .close = bus_close};
}
