/* socketcan: raw CAN sockets on Linux SocketCAN, shared by the programs that sit on a bus
 * (robot-host's cuff bus, the simulated rig's stimulus bus). Not for the firmware logic,
 * which sees its bus through its HAL only. */
#ifndef COMMON_SOCKETCAN_H
#define COMMON_SOCKETCAN_H

#include <stddef.h>
#include <stdint.h>

/* A non-blocking raw socket bound to ifname; receive = 0: a writer (no frame is received).
 * The fd, or -1 with the reason in err (no SocketCAN in this kernel, no such interface). */
int socketcan_open(const char *ifname, int receive, char *err, size_t err_len);
/* One classic frame; a full queue is retried for up to ~50 ms (vcan never blocks for long).
 * 0, or -1 (the caller counts it). */
int socketcan_write(int fd, uint32_t id, const uint8_t *data, uint8_t dlc);

#endif
