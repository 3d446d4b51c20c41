/* e2e_p11.h: AUTOSAR E2E Profile 11 protection of classical CAN frames (wire contract code,
 * shared by the cuff firmware and the host).
 *
 * Layout (CRC offset 0, counter offset 8): byte 0 = CRC-8/SAE-J1850 polynomial 0x1D; Profile
 * 11 runs the register from 0x00 without final xor (checked against the published vectors
 * and the autosar-e2e package), bits 8..11 = alive counter 0..14 (14 wraps to 0). The CRC
 * covers the 16-bit data ID, which is never sent, then bytes 1..len-1:
 *   variant 11A (E2E_P11_DATAID_BOTH):   id low byte, id high byte, data[1..]
 *   variant 11C (E2E_P11_DATAID_NIBBLE): id low byte, 0x00, data[1..]; the low nibble of the
 *                                        id's high byte is sent in bits 12..15 and checked.
 * OS-free, no heap; every loop is bounded by the frame length (<= 8 on classical CAN, the
 * functions accept up to E2E_P11_LEN_MAX).
 */
#ifndef PROTO_E2E_E2E_P11_H
#define PROTO_E2E_E2E_P11_H

#include <stddef.h>
#include <stdint.h>

#define E2E_P11_COUNTER_MAX 14u /* counter runs 0..14 */
#define E2E_P11_LEN_MIN     2u  /* CRC byte + counter byte */
#define E2E_P11_LEN_MAX     64u

typedef enum {
    E2E_P11_DATAID_BOTH = 0,  /* variant 11A */
    E2E_P11_DATAID_NIBBLE = 1 /* variant 11C */
} e2e_p11_dataid_mode;

/* Settings of one protected message (sender and receiver use the same). */
typedef struct {
    uint16_t data_id;          /* 11C: only the low 12 bits are used */
    uint8_t mode;              /* e2e_p11_dataid_mode */
    uint8_t max_delta_counter; /* receiver: largest counter step still OK_SOME_LOST, 1..14 */
} e2e_p11_config;

/* Sender state: the counter the next frame carries. */
typedef struct {
    uint8_t counter;
} e2e_p11_protect_state;

/* Receiver state. Zero-initialise (or e2e_p11_check_init) before the first frame. */
typedef struct {
    uint8_t last_counter;
    uint8_t synced; /* 0 until the first frame with a good CRC */
} e2e_p11_check_state;

/* The receiver's classification of one frame. */
typedef enum {
    E2E_P11_OK = 0,             /* counter advanced by 1, or first frame after init */
    E2E_P11_OK_SOME_LOST = 1,   /* counter advanced by 2..max_delta_counter */
    E2E_P11_REPEATED = 2,       /* same counter as the last frame */
    E2E_P11_WRONG_SEQUENCE = 3, /* counter jumped further, went back, or is 15 */
    E2E_P11_BAD_CRC = 4         /* CRC (or 11C id nibble, or length) wrong: state unchanged */
} e2e_p11_status;

/* CRC-8/SAE-J1850 (init 0xFF, xorout 0xFF) of len bytes continuing from crc_in: pass 0x00 to
 * start; pass a previous result to chain, as AUTOSAR Crc_CalculateCRC8 does. */
uint8_t e2e_crc8_sae_j1850(const uint8_t *data, size_t len, uint8_t crc_in);

/* The Profile 11 CRC of frame data[0..len-1] (byte 0 is not included). */
uint8_t e2e_p11_crc(const e2e_p11_config *cfg, const uint8_t *data, size_t len);

/* Write the state's counter (and the 11C id nibble) into data, then the CRC into byte 0,
 * then advance the counter. The payload outside bits 0..11 (0..15 for 11C) is kept.
 * Returns 0, or -1 if len is outside E2E_P11_LEN_MIN..E2E_P11_LEN_MAX (nothing written). */
int e2e_p11_protect(const e2e_p11_config *cfg, e2e_p11_protect_state *st, uint8_t *data,
                    size_t len);

void e2e_p11_check_init(e2e_p11_check_state *st);

/* Classify a received frame and update the receiver state (on any good CRC the state
 * takes the frame's counter, as AUTOSAR does, so a sender restart resynchronises after
 * one WRONG_SEQUENCE). *lost (may be NULL) is set to the frames missed before this one
 * (0 unless OK_SOME_LOST). */
e2e_p11_status e2e_p11_check(const e2e_p11_config *cfg, e2e_p11_check_state *st,
                             const uint8_t *data, size_t len, uint8_t *lost);

/* Short name of a status for logs and error messages. */
const char *e2e_p11_status_name(e2e_p11_status s);

#endif /* PROTO_E2E_E2E_P11_H */
