/* Stimulus-bus frames to sensor samples (see fw_stim.h). */
#include "firmware/port/stim/fw_stim.h"

#include "stimulus_fw.h"

uint32_t fw_stim_id(uint8_t node_id)
{
    return STIMULUS_FW_STIM_N1_FRAME_ID - 1u + (uint32_t)node_id;
}

void fw_stim_init(fw_stim *st, uint8_t node_id, uint8_t module_count)
{
    *st = (fw_stim){.node_id = node_id, .module_count = module_count};
}

int fw_stim_take_pending(fw_stim *st, fw_sensor_sample *s)
{
    if (!st->has_pending) {
        return 0;
    }
    *s = st->pending;
    st->has_pending = 0u;
    return 1;
}

int fw_stim_frame(fw_stim *st, uint32_t id, const uint8_t *data, uint8_t dlc, fw_sensor_sample *s)
{
    if (id == STIMULUS_FW_STIM_TIME_FRAME_ID) {
        struct stimulus_fw_stim_time_t t;
        if (dlc != STIMULUS_FW_STIM_TIME_LENGTH ||
            stimulus_fw_stim_time_unpack(&t, data, dlc) != 0) {
            st->bad++;
            return 0;
        }
        st->plant_time_us = t.time;
        st->plant_time_seen = 1u;
        st->frames++;
        return 0;
    }
    struct stimulus_fw_stim_n1_t m;
    if (id != fw_stim_id(st->node_id) || dlc != STIMULUS_FW_STIM_N1_LENGTH ||
        stimulus_fw_stim_n1_unpack(&m, data, dlc) != 0 || m.module >= st->module_count) {
        st->bad++;
        return 0;
    }
    st->frames++;
    const fw_sensor_sample tof = {m.module, FW_SENSOR_TOF, m.tof_status, 0u, m.tof_mm, 0u};
    const fw_sensor_sample cap = {m.module, FW_SENSOR_CAP, 0u, 0u, 0u, m.cap_counts};
    if (m.tof_new && m.cap_new) {
        *s = tof;
        st->pending = cap;
        st->has_pending = 1u;
        return 1;
    }
    if (m.tof_new || m.cap_new) {
        *s = m.tof_new ? tof : cap;
        return 1;
    }
    return 0; /* neither flag: a frame with no reading */
}
