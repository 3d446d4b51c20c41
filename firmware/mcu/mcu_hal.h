/* mcu_hal: the fw_hal of the Cortex-M node (firmware/hal/fw_hal.h), on two FDCAN instances.
 *
 * The cuff bus is FDCAN1. The sensor samples come from FDCAN2 carrying the stimulus bus
 * (proto/stimulus.dbc), as on the Linux port: that is the hardware-in-the-loop rig, where
 * the plant plays the sensors. A cuff with real VL53L1X / FDC1004 parts would implement
 * sensor_recv with their I2C drivers instead; those drivers are not written (docs/mcu.md).
 */
#ifndef FIRMWARE_MCU_MCU_HAL_H
#define FIRMWARE_MCU_MCU_HAL_H
#include <stdint.h>

#include "firmware/hal/fw_hal.h"
#include "firmware/mcu/fdcan.h"
#include "firmware/port/stim/fw_stim.h"

typedef struct {
    fdcan_dev cuff;
    fdcan_dev stim;
    fw_stim stim_rx; /* the stimulus bus's decoder: node id, samples, plant time, counters */
    uint16_t tof_hz; /* rates the node configured (recorded; the plant decides) */
    uint16_t cap_sps;
} mcu_hal;

/* Program both controllers (bitrate 1 Mbit/s, the node's acceptance filters) and start
 * them. regs/mram: the two instances' register blocks and message RAMs (the board's, or
 * RAM images in tests). FW_HAL_ERROR if a controller does not start. */
fw_hal_status mcu_hal_init(mcu_hal *h, uint8_t node_id, uint8_t module_count,
                           volatile uint32_t *const regs[2], volatile uint32_t *const mram[2],
                           uint32_t can_clock_hz);
void mcu_hal_bind(mcu_hal *h, fw_hal *out);

#endif
