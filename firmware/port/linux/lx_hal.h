/* lx_hal.h: the fw_hal driver of the Linux port: the cuff bus and the stimulus bus on
 * SocketCAN raw sockets (non-blocking), stimulus frames (proto/stimulus.dbc) turned into raw
 * sensor samples. The only place besides cuff_node.c with sockets. */
#ifndef FIRMWARE_PORT_LINUX_LX_HAL_H
#define FIRMWARE_PORT_LINUX_LX_HAL_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/hal/fw_hal.h"
#include "firmware/port/stim/fw_stim.h"

typedef struct {
    int cuff_fd;
    int stim_fd;
    uint32_t ovfl_seen; /* kernel drop counter of the cuff socket, last value read */
    fw_stim stim;       /* the stimulus bus's decoder: node id, samples, plant time, counters */
    uint16_t tof_hz, cap_sps; /* rates the node asked for (the plant decides here) */
    uint32_t tx_busy;         /* sends refused by a full socket buffer */
} lx_hal;

/* Open and bind both sockets; on failure returns -1 with a message naming what failed. */
int lx_hal_open(lx_hal *h, const char *bus_if, const char *stim_if, uint8_t node_id,
                uint8_t module_count, char *err, size_t err_len);
void lx_hal_close(lx_hal *h);
/* Fill in the function table of the driver contract. */
void lx_hal_bind(lx_hal *h, fw_hal *out);

#endif /* FIRMWARE_PORT_LINUX_LX_HAL_H */
