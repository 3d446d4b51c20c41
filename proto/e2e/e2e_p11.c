/* e2e_p11.c: AUTOSAR E2E Profile 11 (see e2e_p11.h). */
#include "proto/e2e/e2e_p11.h"

#include <assert.h>

#define CRC8_SAE_J1850_POLY 0x1Du

uint8_t e2e_crc8_sae_j1850(const uint8_t *data, size_t len, uint8_t crc_in)
{
    /* Bitwise, MSB first: 8 steps per byte keep the MCU build small (no 256-byte table). */
    uint8_t crc = (uint8_t)(crc_in ^ 0xFFu);
    for (size_t i = 0; i < len; i++) {
        crc ^= data[i];
        for (uint8_t b = 0; b < 8u; b++) {
            crc = (crc & 0x80u) ? (uint8_t)((crc << 1) ^ CRC8_SAE_J1850_POLY) : (uint8_t)(crc << 1);
        }
    }
    return (uint8_t)(crc ^ 0xFFu);
}

uint8_t e2e_p11_crc(const e2e_p11_config *cfg, const uint8_t *data, size_t len)
{
    assert(cfg && data && len >= E2E_P11_LEN_MIN && len <= E2E_P11_LEN_MAX);
    uint8_t id[2] = {(uint8_t)(cfg->data_id & 0xFFu), 0u};
    if (cfg->mode == E2E_P11_DATAID_BOTH) {
        id[1] = (uint8_t)(cfg->data_id >> 8);
    }
    /* Profile 11 runs the CRC-8/SAE-J1850 register from 0x00 with no final xor: in the
     * chained AUTOSAR form, start value 0xFF and the result xor-ed with 0xFF. */
    uint8_t crc = e2e_crc8_sae_j1850(id, 2u, 0xFFu);
    crc = e2e_crc8_sae_j1850(data + 1, len - 1u, crc);
    return (uint8_t)(crc ^ 0xFFu);
}

int e2e_p11_protect(const e2e_p11_config *cfg, e2e_p11_protect_state *st, uint8_t *data, size_t len)
{
    assert(cfg && st && data);
    if (len < E2E_P11_LEN_MIN || len > E2E_P11_LEN_MAX) {
        return -1;
    }
    assert(st->counter <= E2E_P11_COUNTER_MAX);
    if (cfg->mode == E2E_P11_DATAID_NIBBLE) {
        data[1] = (uint8_t)((((cfg->data_id >> 8) & 0x0Fu) << 4) | st->counter);
    } else {
        data[1] = (uint8_t)((data[1] & 0xF0u) | st->counter);
    }
    data[0] = e2e_p11_crc(cfg, data, len);
    st->counter = (st->counter >= E2E_P11_COUNTER_MAX) ? 0u : (uint8_t)(st->counter + 1u);
    return 0;
}

void e2e_p11_check_init(e2e_p11_check_state *st)
{
    assert(st);
    st->last_counter = 0;
    st->synced = 0;
}

e2e_p11_status e2e_p11_check(const e2e_p11_config *cfg, e2e_p11_check_state *st,
                             const uint8_t *data, size_t len, uint8_t *lost)
{
    assert(cfg && st && data);
    assert(cfg->max_delta_counter >= 1u && cfg->max_delta_counter <= E2E_P11_COUNTER_MAX);
    if (lost) {
        *lost = 0;
    }
    if (len < E2E_P11_LEN_MIN || len > E2E_P11_LEN_MAX) {
        return E2E_P11_BAD_CRC;
    }
    if (cfg->mode == E2E_P11_DATAID_NIBBLE && (data[1] >> 4) != ((cfg->data_id >> 8) & 0x0Fu)) {
        return E2E_P11_BAD_CRC;
    }
    if (e2e_p11_crc(cfg, data, len) != data[0]) {
        return E2E_P11_BAD_CRC;
    }
    uint8_t rx = data[1] & 0x0Fu;
    if (rx > E2E_P11_COUNTER_MAX) {
        /* A good CRC over counter 15: the sender is broken; not a valid step from anywhere. */
        return E2E_P11_WRONG_SEQUENCE;
    }
    if (!st->synced) {
        st->synced = 1;
        st->last_counter = rx;
        return E2E_P11_OK;
    }
    uint8_t delta = (rx >= st->last_counter)
                        ? (uint8_t)(rx - st->last_counter)
                        : (uint8_t)(E2E_P11_COUNTER_MAX + 1u - st->last_counter + rx);
    st->last_counter = rx;
    if (delta == 0u) {
        return E2E_P11_REPEATED;
    }
    if (delta == 1u) {
        return E2E_P11_OK;
    }
    if (delta <= cfg->max_delta_counter) {
        if (lost) {
            *lost = (uint8_t)(delta - 1u);
        }
        return E2E_P11_OK_SOME_LOST;
    }
    return E2E_P11_WRONG_SEQUENCE;
}

const char *e2e_p11_status_name(e2e_p11_status s)
{
    switch (s) {
    case E2E_P11_OK: return "ok";
    case E2E_P11_OK_SOME_LOST: return "ok-some-lost";
    case E2E_P11_REPEATED: return "repeated";
    case E2E_P11_WRONG_SEQUENCE: return "wrong-sequence";
    case E2E_P11_BAD_CRC: return "bad-crc";
    }
    return "invalid-status";
}
