/* mcu_hal: see mcu_hal.h. */
#include "firmware/mcu/mcu_hal.h"

#include <string.h>

#include "firmware/node/fw_node.h"
#include "stimulus_fw.h"

#define MCU_CAN_BITRATE   1000000u /* the cuff bus (proto/cuff.dbc, docs/can-bus.md) */
#define MCU_CAN_SAMPLE_PM 875u     /* CiA 301 recommendation at 1 Mbit/s */
#define MCU_STIM_SCAN_MAX 64u      /* frames looked at per sensor_recv call (bounded) */

fw_hal_status mcu_hal_init(mcu_hal *h, uint8_t node_id, uint8_t module_count,
                           volatile uint32_t *const regs[2], volatile uint32_t *const mram[2],
                           uint32_t can_clock_hz)
{
    memset(h, 0, sizeof *h);
    fw_stim_init(&h->stim_rx, node_id, module_count);
    /* The node's receive ranges only; the node checks every id itself as well. */
    fdcan_settings cuff = {.kernel_clock_hz = can_clock_hz,
                           .bitrate_bps = MCU_CAN_BITRATE,
                           .sample_point_pm = MCU_CAN_SAMPLE_PM,
                           .n_filters = 2};
    cuff.filters[0].code = FW_RX_RANGE_A;
    cuff.filters[0].mask = FW_RX_RANGE_MASK;
    cuff.filters[1].code = FW_RX_RANGE_B;
    cuff.filters[1].mask = FW_RX_RANGE_MASK;
    fdcan_settings stim = {.kernel_clock_hz = can_clock_hz,
                           .bitrate_bps = MCU_CAN_BITRATE,
                           .sample_point_pm = MCU_CAN_SAMPLE_PM,
                           .n_filters = 2};
    stim.filters[0].code = STIMULUS_FW_STIM_TIME_FRAME_ID;
    stim.filters[0].mask = 0x7FFu;
    stim.filters[1].code = (uint16_t)fw_stim_id(node_id);
    stim.filters[1].mask = 0x7FFu;
    if (fdcan_init(&h->cuff, regs[0], mram[0], &cuff) != FW_HAL_OK) {
        return FW_HAL_ERROR;
    }
    return fdcan_init(&h->stim, regs[1], mram[1], &stim);
}

static fw_hal_status hal_send(void *ctx, const fw_can_frame *f)
{
    mcu_hal *h = ctx;
    return fdcan_send(&h->cuff, f);
}

static fw_hal_status hal_recv(void *ctx, fw_can_frame *f, uint32_t *overruns)
{
    mcu_hal *h = ctx;
    return fdcan_recv(&h->cuff, f, overruns);
}

/* One STIM_Nn frame may carry a ToF and a capacitive reading; hand them out one by one. */
static fw_hal_status hal_sensor(void *ctx, fw_sensor_sample *s)
{
    mcu_hal *h = ctx;
    if (fw_stim_take_pending(&h->stim_rx, s)) {
        return FW_HAL_OK;
    }
    for (uint32_t i = 0; i < MCU_STIM_SCAN_MAX; i++) {
        fw_can_frame cf;
        const fw_hal_status st = fdcan_recv(&h->stim, &cf, NULL);
        if (st != FW_HAL_OK) {
            return st;
        }
        if (fw_stim_frame(&h->stim_rx, cf.id, cf.data, cf.dlc, s)) {
            return FW_HAL_OK;
        }
    }
    return FW_HAL_EMPTY;
}

static void hal_rates(void *ctx, uint16_t tof_hz, uint16_t cap_sps)
{
    mcu_hal *h = ctx;
    h->tof_hz = tof_hz;
    h->cap_sps = cap_sps;
}

void mcu_hal_bind(mcu_hal *h, fw_hal *out)
{
    out->ctx = h;
    out->can_send = hal_send;
    out->can_recv = hal_recv;
    out->sensor_recv = hal_sensor;
    out->sensor_set_rates = hal_rates;
}
