/* lx_hal.c: SocketCAN driver of the Linux port (see lx_hal.h). */
#define _DEFAULT_SOURCE /* SO_RXQ_OVFL, struct ifreq: Linux extensions beyond POSIX */
#include "firmware/port/linux/lx_hal.h"

#include <errno.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/raw.h>

#include "firmware/node/fw_node.h"
#include "firmware/port/stim/fw_stim.h"
#include "stimulus_fw.h"

static int open_can(const char *ifname, const struct can_filter *flt, size_t n_flt, int ovfl,
                    char *err, size_t err_len)
{
    if (strlen(ifname) >= IFNAMSIZ) {
        snprintf(err, err_len, "interface name '%s' is longer than %d characters", ifname,
                 IFNAMSIZ - 1);
        return -1;
    }
    int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        snprintf(err, err_len, "cannot open a SocketCAN socket (%s): does this kernel have CAN?",
                 strerror(errno));
        return -1;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    memcpy(ifr.ifr_name, ifname, strlen(ifname));
    if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
        snprintf(err, err_len, "no CAN interface '%s' (%s)", ifname, strerror(errno));
        close(fd);
        return -1;
    }
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, flt, (socklen_t)(n_flt * sizeof *flt)) < 0 ||
        (ovfl && setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &ovfl, sizeof ovfl) < 0)) {
        snprintf(err, err_len, "cannot set socket options on '%s' (%s)", ifname, strerror(errno));
        close(fd);
        return -1;
    }
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
        snprintf(err, err_len, "cannot bind to '%s' (%s)", ifname, strerror(errno));
        close(fd);
        return -1;
    }
    return fd;
}

int lx_hal_open(lx_hal *h, const char *bus_if, const char *stim_if, uint8_t node_id,
                uint8_t module_count, char *err, size_t err_len)
{
    memset(h, 0, sizeof *h);
    h->cuff_fd = h->stim_fd = -1;
    fw_stim_init(&h->stim, node_id, module_count);
    /* The node's receive range only (standard ids; the node checks ids itself too). */
    const struct can_filter cuff_flt[] = {
        {FW_RX_RANGE_A, FW_RX_RANGE_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG},
        {FW_RX_RANGE_B, FW_RX_RANGE_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG},
    };
    const struct can_filter stim_flt[] = {
        {STIMULUS_FW_STIM_TIME_FRAME_ID, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG},
        {fw_stim_id(node_id), CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG},
    };
    h->cuff_fd = open_can(bus_if, cuff_flt, 2, 1, err, err_len);
    if (h->cuff_fd < 0) {
        return -1;
    }
    h->stim_fd = open_can(stim_if, stim_flt, 2, 0, err, err_len);
    if (h->stim_fd < 0) {
        close(h->cuff_fd);
        h->cuff_fd = -1;
        return -1;
    }
    return 0;
}

void lx_hal_close(lx_hal *h)
{
    if (h->cuff_fd >= 0) {
        close(h->cuff_fd);
    }
    if (h->stim_fd >= 0) {
        close(h->stim_fd);
    }
    h->cuff_fd = h->stim_fd = -1;
}

static fw_hal_status lx_send(void *ctx, const fw_can_frame *f)
{
    lx_hal *h = ctx;
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = f->id & CAN_SFF_MASK;
    cf.can_dlc = f->dlc;
    memcpy(cf.data, f->data, f->dlc);
    ssize_t n = write(h->cuff_fd, &cf, sizeof cf);
    if (n == (ssize_t)sizeof cf) {
        return FW_HAL_OK;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) {
        h->tx_busy++;
        return FW_HAL_BUSY;
    }
    return FW_HAL_ERROR;
}

static fw_hal_status lx_recv(void *ctx, fw_can_frame *f, uint32_t *overruns)
{
    lx_hal *h = ctx;
    struct can_frame cf;
    struct iovec iov = {&cf, sizeof cf};
    union {
        char buf[CMSG_SPACE(sizeof(uint32_t))];
        struct cmsghdr align;
    } ctl;
    struct msghdr msg;
    memset(&msg, 0, sizeof msg);
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = ctl.buf;
    msg.msg_controllen = sizeof ctl.buf;
    if (overruns) {
        *overruns = 0;
    }
    ssize_t n = recvmsg(h->cuff_fd, &msg, MSG_DONTWAIT);
    if (n < 0) {
        return (errno == EAGAIN || errno == EWOULDBLOCK) ? FW_HAL_EMPTY : FW_HAL_ERROR;
    }
    for (struct cmsghdr *c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
            uint32_t total;
            memcpy(&total, CMSG_DATA(c), sizeof total);
            if (overruns) {
                *overruns = total - h->ovfl_seen; /* the kernel's count is cumulative */
            }
            h->ovfl_seen = total;
        }
    }
    if (n != (ssize_t)sizeof cf) {
        return FW_HAL_ERROR; /* CAN FD frames never reach a classical socket; be safe */
    }
    f->id = cf.can_id & CAN_SFF_MASK;
    /* A DLC the kernel allows (0..8); the node counts a wrong one. */
    f->dlc = cf.can_dlc > 8u ? 8u : cf.can_dlc;
    memset(f->data, 0, sizeof f->data);
    memcpy(f->data, cf.data, f->dlc);
    return FW_HAL_OK;
}

static fw_hal_status lx_sensor(void *ctx, fw_sensor_sample *s)
{
    lx_hal *h = ctx;
    if (fw_stim_take_pending(&h->stim, s)) {
        return FW_HAL_OK;
    }
    /* Bounded: frames that yield no sample (time, malformed) are skipped, at most 64. */
    for (uint32_t i = 0; i < 64u; i++) {
        struct can_frame cf;
        ssize_t n = read(h->stim_fd, &cf, sizeof cf);
        if (n < 0) {
            return (errno == EAGAIN || errno == EWOULDBLOCK) ? FW_HAL_EMPTY : FW_HAL_ERROR;
        }
        if (n != (ssize_t)sizeof cf) {
            h->stim.bad++;
            continue;
        }
        if (fw_stim_frame(&h->stim, cf.can_id & CAN_SFF_MASK, cf.data, cf.can_dlc, s)) {
            return FW_HAL_OK;
        }
    }
    return FW_HAL_EMPTY;
}

static void lx_rates(void *ctx, uint16_t tof_hz, uint16_t cap_sps)
{
    lx_hal *h = ctx;
    h->tof_hz = tof_hz;
    h->cap_sps = cap_sps;
}

void lx_hal_bind(lx_hal *h, fw_hal *out)
{
    out->ctx = h;
    out->can_send = lx_send;
    out->can_recv = lx_recv;
    out->sensor_recv = lx_sensor;
    out->sensor_set_rates = lx_rates;
}
