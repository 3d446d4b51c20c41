/* fw_stim: the emulated sensors of a cuff node: frames of the stimulus bus (proto/stimulus.dbc),
 * on which the plant plays the ToF and capacitive parts, turned into raw sensor samples.
 * Shared by the ports that read that bus (Linux: SocketCAN, MCU: FDCAN2); each port only
 * moves frames, this decides what they mean. OS-free, no allocation; bad input is a counted,
 * soft error. A cuff with real VL53L1X / FDC1004 parts needs none of this. */
#ifndef FIRMWARE_PORT_STIM_FW_STIM_H
#define FIRMWARE_PORT_STIM_FW_STIM_H

#include <stdint.h>

#include "firmware/hal/fw_hal.h"

typedef struct {
    uint8_t node_id;
    uint8_t module_count;
    uint8_t has_pending; /* a STIM frame carried both readings: the CAP one waits */
    uint8_t plant_time_seen;
    fw_sensor_sample pending;
    uint64_t plant_time_us; /* last STIM_TIME */
    uint32_t frames;        /* frames that gave a reading or the plant time */
    uint32_t bad;           /* malformed frames: wrong DLC, id or module */
} fw_stim;

/* The stimulus-bus id of node 1..3's readings (the time frame has its own, shared id). */
uint32_t fw_stim_id(uint8_t node_id);
void fw_stim_init(fw_stim *st, uint8_t node_id, uint8_t module_count);
/* The sample a previous frame left waiting: 1 and *s, else 0. */
int fw_stim_take_pending(fw_stim *st, fw_sensor_sample *s);
/* One frame (standard id, payload, DLC): 1 with *s when it yields a sample (a second may then
 * wait, fw_stim_take_pending), 0 when it yields none (the time frame, a frame without a
 * reading, or a malformed one, counted in bad). */
int fw_stim_frame(fw_stim *st, uint32_t id, const uint8_t *data, uint8_t dlc, fw_sensor_sample *s);

#endif /* FIRMWARE_PORT_STIM_FW_STIM_H */
