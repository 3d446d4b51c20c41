#define _DEFAULT_SOURCE /* struct ifreq, SIOCGIFINDEX */
#include "common/socketcan.h"

#include <errno.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

int socketcan_open(const char *ifname, int receive, char *err, size_t err_len)
{
    const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        snprintf(err, err_len, "cannot open a CAN socket (%s)%s", strerror(errno),
                 errno == EAFNOSUPPORT ? ": this kernel has no SocketCAN; run inside tools/canvm"
                                       : "");
        return -1;
    }
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", ifname);
    if (strlen(ifname) >= IFNAMSIZ || ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
        snprintf(err, err_len, "no CAN interface '%s' (%s); create it with tools/vcan-up", ifname,
                 strerror(errno));
        close(fd);
        return -1;
    }
    if (!receive) {
        /* A writer only: no receive filter passes anything. */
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

int socketcan_write(int fd, uint32_t id, const uint8_t *data, uint8_t dlc)
{
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = id;
    cf.can_dlc = dlc;
    memcpy(cf.data, data, dlc);
    for (int tries = 0; tries < 50; tries++) {
        if (write(fd, &cf, sizeof cf) == (ssize_t)sizeof cf) return 0;
        if (errno != EAGAIN && errno != ENOBUFS) break;
        struct pollfd p = {.fd = fd, .events = POLLOUT};
        poll(&p, 1, 1);
    }
    return -1;
}
