/* fw_app.c: the node's main-loop step (see fw_app.h). */
#include "firmware/node/fw_app.h"

#include <assert.h>

void fw_app_init(fw_app *a, const fw_hal *hal, uint8_t cuff)
{
    assert(a && hal && hal->can_send && hal->can_recv && hal->sensor_recv);
    a->hal = hal;
    fw_node_init(&a->node, cuff);
}

void fw_app_step(fw_app *a, uint32_t dt_us)
{
    assert(a);
    const fw_hal *h = a->hal;
    fw_node *n = &a->node;
    /* Samples first, so that a SYNC in this step answers with the newest readings. */
    for (uint32_t i = 0; i < FW_APP_SAMPLES_MAX; i++) {
        fw_sensor_sample s;
        if (h->sensor_recv(h->ctx, &s) != FW_HAL_OK) {
            break;
        }
        fw_node_rx_sample(n, &s);
    }
    fw_node_process(n, dt_us);
    for (uint32_t i = 0; i < FW_APP_RX_MAX; i++) {
        fw_can_frame f;
        uint32_t overruns = 0;
        fw_hal_status st = h->can_recv(h->ctx, &f, &overruns);
        if (overruns) {
            fw_node_rx_overruns(n, overruns);
        }
        if (st != FW_HAL_OK) {
            break;
        }
        fw_node_rx_frame(n, &f);
    }
    if (n->rates_changed && h->sensor_set_rates) {
        h->sensor_set_rates(h->ctx, n->cfg.tof_rate_hz, n->cfg.cap_rate_sps);
    }
    n->rates_changed = 0;
    /* Bounded by the queue length; a busy driver keeps the rest for the next step. */
    for (uint32_t i = 0; i < FW_NODE_TXQ_LEN; i++) {
        fw_can_frame f;
        if (!fw_node_tx_peek(n, &f)) {
            break;
        }
        fw_hal_status st = h->can_send(h->ctx, &f);
        if (st == FW_HAL_BUSY) {
            break;
        }
        if (st != FW_HAL_OK) {
            n->cnt.tx_fail++;
        }
        fw_node_tx_drop(n);
    }
}
