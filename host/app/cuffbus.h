/* cuffbus: how robot-host reaches the cuff nodes, the same for every mode.
 *
 *   SIL  (sim/rig/sil_nodes.c): the three nodes' firmware (firmware/node, the same code as
 *        cuff-node) runs inside this process, part of the simulated rig, on an in-process bus
 *        with fixed-size queues. Deterministic and fast.
 *   HIL  (host/app/hil_bus.c): real SocketCAN (vcan0 or a real bus), the nodes being
 *        separate cuff-node processes or real cuffs.
 * The nodes' sensor readings are not the host's business: the rig feeds them (sim/rig).
 *
 * Per control cycle robot-host calls: send (SYNC or commands, when due), advance (SIL: step
 * the node firmware by dt; HIL: nothing), then recv until empty, or wait (bounded) for more
 * in lockstep mode.
 */
#ifndef HOST_APP_CUFFBUS_H
#define HOST_APP_CUFFBUS_H
#include <stdint.h>

#include "host/canrx/canrx.h"

typedef enum {
    CUFFBUS_OK = 0,
    CUFFBUS_EMPTY = 1, /* recv: nothing pending */
    CUFFBUS_ERROR = 2  /* interface down or write failed (counted; the caller decides) */
} cuffbus_status;

typedef struct cuffbus {
    void *ctx;
    /* Host -> cuff bus. */
    cuffbus_status (*send)(void *ctx, const canrx_frame *f);
    /* Let dt_us pass for the nodes (SIL: step every node's firmware). */
    void (*advance)(void *ctx, uint32_t dt_us);
    /* Cuff bus -> host, non-blocking; rx_us is the receive time on the host's clock. */
    cuffbus_status (*recv)(void *ctx, canrx_frame *f, uint64_t *rx_us);
    /* Block until a frame is pending or timeout_us passed (wall clock). SIL: returns at once. */
    void (*wait)(void *ctx, uint32_t timeout_us);
    /* Frames the bus itself dropped (queue overflow), write failures. */
    uint64_t (*dropped)(void *ctx);
    void (*close)(void *ctx);
} cuffbus;

#endif
