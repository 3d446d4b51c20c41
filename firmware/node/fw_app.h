/* fw_app.h: the node's main-loop step on top of a HAL (firmware/hal/fw_hal.h): the same
 * code on every port. A port calls fw_app_step() from its loop with the elapsed time. */
#ifndef FIRMWARE_NODE_FW_APP_H
#define FIRMWARE_NODE_FW_APP_H

#include <stdint.h>

#include "firmware/hal/fw_hal.h"
#include "firmware/node/fw_node.h"

#define FW_APP_RX_MAX      64u  /* frames taken from the driver per step (bounded work) */
#define FW_APP_SAMPLES_MAX 128u /* raw samples taken per step */

typedef struct {
    const fw_hal *hal;
    fw_node node;
} fw_app;

void fw_app_init(fw_app *a, const fw_hal *hal, uint8_t cuff);
void fw_app_step(fw_app *a, uint32_t dt_us);

#endif /* FIRMWARE_NODE_FW_APP_H */
