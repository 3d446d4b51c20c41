/* SocketCAN transport of robot-host: host frames and node answers on the cuff bus, the plant's
 * raw readings as proto/stimulus.dbc frames (sim/sensors/stim_enc) on the stimulus bus. */
#define _DEFAULT_SOURCE /* struct ifreq, SIOCGIFINDEX */
#include "host/app/hil_bus.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "cuff_desc.h"
#include "host/app/mono_clock.h"
#include "sim/sensors/stim_enc.h"

typedef struct {
    int cuff_fd, stim_fd;
    char bus_if[IFNAMSIZ], stim_if[IFNAMSIZ];
    stim_enc enc;
    uint64_t dropped;      /* failed writes */
    uint64_t rx_errors;    /* failed reads other than "nothing pending" */
} hil_bus_ctx;

static hil_bus_ctx g_hil;

static int open_raw(const char *ifname, int receive, char *err, size_t err_len)
{
    const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        snprintf(err, err_len, "cannot open a CAN socket (%s)%s", strerror(errno),
                 errno == EAFNOSUPPORT ? ": this kernel has no SocketCAN; run inside tools/canvm" : "");
        return -1;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", ifname);
    if (strlen(ifname) >= IFNAMSIZ || ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
        snprintf(err, err_len, "no CAN interface '%s' (%s); create it with tools/vcan-up", ifname, strerror(errno));
        close(fd);
        return -1;
    }
    if (!receive) {
        /* The stimulus socket only writes: no receive filter passes anything. */
        setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, NULL, 0);
    }
    struct sockaddr_can addr = {.can_family = AF_CAN, .can_ifindex = ifr.ifr_ifindex};
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
        snprintf(err, err_len, "cannot bind to %s (%s)", ifname, strerror(errno));
        close(fd);
        return -1;
    }
    return fd;
}

static int write_frame(hil_bus_ctx *b, int fd, uint32_t id, const uint8_t *data, uint8_t dlc)
{
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = id;
    cf.can_dlc = dlc;
    memcpy(cf.data, data, dlc);
    /* vcan never blocks for long; a full queue is retried briefly, then counted. */
    for (int tries = 0; tries < 50; tries++) {
        if (write(fd, &cf, sizeof cf) == (ssize_t)sizeof cf) return 0;
        if (errno != EAGAIN && errno != ENOBUFS) break;
        struct pollfd p = {.fd = fd, .events = POLLOUT};
        poll(&p, 1, 1);
    }
    b->dropped++;
    return -1;
}

static cuffbus_status bus_stimulate(void *ctx, const sens_data *sd, const sens_model *sm, uint64_t t_us)
{
    hil_bus_ctx *b = ctx;
    stim_frame fr[STIM_FRAMES_MAX];
    const uint32_t n = stim_enc_frames(&b->enc, sd, sm, t_us, fr);
    cuffbus_status st = CUFFBUS_OK;
    for (uint32_t i = 0; i < n; i++)
        if (write_frame(b, b->stim_fd, fr[i].id, fr[i].data, fr[i].len) != 0) st = CUFFBUS_ERROR;
    return st;
}

static cuffbus_status bus_send(void *ctx, const canrx_frame *f)
{
    hil_bus_ctx *b = ctx;
    return write_frame(b, b->cuff_fd, f->id, f->data, f->len) == 0 ? CUFFBUS_OK : CUFFBUS_ERROR;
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
    f->flags = (uint8_t)(((cf.can_id & CAN_EFF_FLAG) ? CANRX_FLAG_EXT : 0) | ((cf.can_id & CAN_RTR_FLAG) ? CANRX_FLAG_RTR : 0));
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
    if (b->stim_fd >= 0) close(b->stim_fd);
    b->cuff_fd = b->stim_fd = -1;
}

int hil_bus_open(cuffbus *bus, const char *bus_if, const char *stim_if, char *err, size_t err_len)
{
    memset(&g_hil, 0, sizeof g_hil);
    stim_enc_reset(&g_hil.enc);
    g_hil.cuff_fd = open_raw(bus_if, 1, err, err_len);
    if (g_hil.cuff_fd < 0) return -1;
    g_hil.stim_fd = open_raw(stim_if, 0, err, err_len);
    if (g_hil.stim_fd < 0) {
        close(g_hil.cuff_fd);
        return -1;
    }
    snprintf(g_hil.bus_if, sizeof g_hil.bus_if, "%s", bus_if);
    snprintf(g_hil.stim_if, sizeof g_hil.stim_if, "%s", stim_if);
    *bus = (cuffbus){.ctx = &g_hil, .stimulate = bus_stimulate,
                     .send = bus_send, .advance = bus_advance, .recv = bus_recv, .wait = bus_wait,
                     .dropped = bus_dropped, .close = bus_close};
    return 0;
}
