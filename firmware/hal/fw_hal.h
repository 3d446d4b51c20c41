/* fw_hal.h: the driver contract between the cuff node firmware and its hardware.
 *
 * The firmware logic (firmware/node/, firmware/tof/, ...) is OS-free and never touches
 * hardware or clocks. A port (firmware/port/linux/ for a SocketCAN process, firmware/mcu/
 * for Cortex-M builds) implements the functions of one `fw_hal` and calls
 * fw_app_step(app, dt_us) from its main loop with the microseconds elapsed since the last
 * call; time enters the firmware only that way.
 *
 * What a node needs from hardware:
 *   - the cuff bus: send and receive classical CAN frames (11-bit ids, DLC 0..8);
 *   - its sensors: a stream of raw samples, one ToF range or one capacitance conversion of
 *     one module per sample (on an MCU: the I2C drivers of the VL53L1X / FDC1004 parts;
 *     on Linux: frames of the stimulus bus, proto/stimulus.dbc);
 *   - a way to tell the sensor drivers the configured sample rates (the host can change
 *     them over CAN; on Linux the plant decides, and the port only records them).
 *
 * All calls are non-blocking. The API is stable: the MCU builds depend on it.
 */
#ifndef FIRMWARE_HAL_FW_HAL_H
#define FIRMWARE_HAL_FW_HAL_H

#include <stdint.h>

/* A classical CAN frame (no FD, no RTR, no extended id on the cuff bus). */
typedef struct {
    uint32_t id; /* 11-bit standard identifier, 0..0x7FF */
    uint8_t dlc; /* 0..8 data bytes */
    uint8_t data[8];
} fw_can_frame;

/* Status of a HAL call. */
typedef enum {
    FW_HAL_OK = 0,    /* done: a frame was sent / a frame or sample was returned */
    FW_HAL_EMPTY = 1, /* receive: nothing pending right now */
    FW_HAL_BUSY = 2,  /* send: transmit queue full, frame not sent (counted by the caller) */
    FW_HAL_ERROR = 3  /* driver or bus error (counted by the caller) */
} fw_hal_status;

/* Which sensor of a module a raw sample comes from. */
typedef enum {
    FW_SENSOR_TOF = 0, /* time-of-flight laser ranger (VL53L1X class) */
    FW_SENSOR_CAP = 1  /* capacitive electrode (FDC1004 class) */
} fw_sensor_kind;

/* One raw sensor reading as the part reports it, before any processing. */
typedef struct {
    uint8_t module;     /* 0..module_count-1 of this cuff */
    uint8_t kind;       /* fw_sensor_kind */
    uint8_t tof_status; /* ToF only: the part's range status, 0 = valid range */
    uint8_t reserved;
    uint16_t tof_mm;     /* ToF only: raw range, mm, uncalibrated */
    uint32_t cap_counts; /* CAP only: raw conversion, 24-bit counts (1 count = 1 aF) */
} fw_sensor_sample;

/* The driver of one node. `ctx` belongs to the port and is passed back on every call. */
typedef struct {
    void *ctx;
    /* Queue one frame on the cuff bus. FW_HAL_BUSY if the transmit queue is full. */
    fw_hal_status (*can_send)(void *ctx, const fw_can_frame *frame);
    /* Take the next received cuff-bus frame, FW_HAL_EMPTY if none. Frames whose id the
     * port's acceptance filter rejects never arrive here. `overruns` (may be NULL) is
     * set to how many received frames the driver had to drop since the last call
     * (receive-queue overflow: a flood). */
    fw_hal_status (*can_recv)(void *ctx, fw_can_frame *frame, uint32_t *overruns);
    /* Take the next raw sensor sample, FW_HAL_EMPTY if none. */
    fw_hal_status (*sensor_recv)(void *ctx, fw_sensor_sample *sample);
    /* Tell the sensor drivers the configured rates. May be NULL if the port cannot. */
    void (*sensor_set_rates)(void *ctx, uint16_t tof_hz, uint16_t cap_sps);
} fw_hal;

/* Acceptance filter a port should program (id & mask == code passes); the node also
 * checks every id itself, so a port without hardware filters may pass everything. */
#define FW_HAL_FILTER_NONE_MASK 0x000u

#endif /* FIRMWARE_HAL_FW_HAL_H */
