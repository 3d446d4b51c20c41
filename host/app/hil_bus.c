/* SocketCAN transport of robot-host's cuff bus: host frames out, node answers in. (The
 * simulated rig's stimulus bus is the rig's: sim/rig/stim_socketcan.) */
#include "host/app/hil_bus.h"

#include <errno.h>
#include <linux/can.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "common/socketcan.h"
#include "host/app/mono_clock.h"

typedef struct {
    int cuff_fd;
    uint64_t dropped;   /* failed writes */
    uint64_t rx_errors; /* failed reads other than "nothing pending" */
} hil_bus_ctx;

static hil_bus_ctx g_hil;

static cuffbus_status bus_send(void *ctx, const canrx_frame *f)
{
    hil_bus_ctx *b = ctx;
    if (socketcan_write(b->cuff_fd, f->id, f->data, f->len) == 0) return CUFFBUS_OK;
    b->dropped++;
    return CUFFBUS_ERROR;
}

static void bus_advance(void *ctx, uint32_t dt_us)
{
    (void)ctx;
    (void)dt_us;
}

static cuffbus_status bus_recv(void *ctx, canrx_frame *f, uint64_t *rx_us)
{
    hil_bus_ctx *b = ctx;
    struct can_frame cf;
    const ssize_t n = read(b->cuff_fd, &cf, sizeof cf);
    if (n != (ssize_t)sizeof cf) {
        if (n < 0 && errno != EAGAIN) b->rx_errors++;
        return n < 0 && errno != EAGAIN ? CUFFBUS_ERROR : CUFFBUS_EMPTY;
    }
    *rx_us = app_mono_us();
    f->flags = (uint8_t)(((cf.can_id & CAN_EFF_FLAG) ? CANRX_FLAG_EXT : 0) |
                         ((cf.can_id & CAN_RTR_FLAG) ? CANRX_FLAG_RTR : 0));
    f->id = cf.can_id & ((cf.can_id & CAN_EFF_FLAG) ? CAN_EFF_MASK : CAN_SFF_MASK);
    f->len = cf.can_dlc;
    memcpy(f->data, cf.data, sizeof f->data);
    return CUFFBUS_OK;
}

static void bus_wait(void *ctx, uint32_t timeout_us)
{
    hil_bus_ctx *b = ctx;
    struct pollfd p = {.fd = b->cuff_fd, .events = POLLIN};
    poll(&p, 1, (int)((timeout_us + 999u) / 1000u));
}

static uint64_t bus_dropped(void *ctx)
{
    const hil_bus_ctx *b = ctx;
    return b->dropped + b->rx_errors;
}

static void bus_close(void *ctx)
{
    hil_bus_ctx *b = ctx;
    if (b->cuff_fd >= 0) close(b->cuff_fd);
    b->cuff_fd = -1;
}

int hil_bus_open(cuffbus *bus, const char *bus_if, char *err, size_t err_len)
{
    memset(&g_hil, 0, sizeof g_hil);
    g_hil.cuff_fd = socketcan_open(bus_if, 1, err, err_len);
    if (g_hil.cuff_fd < 0) return -1;
    *bus = (cuffbus){.ctx = &g_hil,
                     .send = bus_send,
                     .advance = bus_advance,
                     .recv = bus_recv,
                     .wait = bus_wait,
                     .dropped = bus_dropped,
                     .close = bus_close};
    return 0;
}
