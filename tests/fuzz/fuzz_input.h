/* fuzz_input.h: how the fuzz harnesses read libFuzzer's bytes: a sequence of fixed-size
 * records, each one event (a received frame, a SYNC, elapsed time, a sensor sample). A
 * short last record is zero-padded, so every input is a valid sequence and the fuzzer
 * spends its time in the code under test, not in the harness's input checks.
 *
 * Record (16 bytes):  [0] op   [1..2] arg: dt, 10 µs units (LE)   [3..4] CAN id (LE)
 *                     [5] flags   [6] DLC as received (any value, > 8 is malformed)
 *                     [7..14] payload   [15] spare (sensor sample: module)
 * tests/fuzz/gen_seeds.py writes seed inputs in this format from valid frames.
 */
#ifndef TESTS_FUZZ_FUZZ_INPUT_H
#define TESTS_FUZZ_FUZZ_INPUT_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* Each harness names itself; the regression runner (regress_main.c) replays the inputs
 * kept in tests/fuzz/regress/<name>/. */
extern const char fuzz_harness_name[];
int LLVMFuzzerTestOneInput(const uint8_t *buf, size_t size);

#define FUZZ_REC_LEN  16u
#define FUZZ_RECS_MAX 4096u /* bounds one input's work */

typedef struct {
    uint8_t op;
    uint16_t arg; /* dt (10 µs units), or what the harness says */
    uint16_t id;
    uint8_t flags;
    uint8_t len;
    uint8_t data[8];
    uint8_t spare;
} fuzz_rec;

/* Record i of the input; returns 0 past the end. */
static inline int fuzz_rec_get(const uint8_t *buf, size_t size, size_t i, fuzz_rec *r)
{
    if (i >= FUZZ_RECS_MAX || i * FUZZ_REC_LEN >= size) {
        return 0;
    }
    uint8_t b[FUZZ_REC_LEN] = {0};
    size_t n = size - i * FUZZ_REC_LEN;
    memcpy(b, buf + i * FUZZ_REC_LEN, n < FUZZ_REC_LEN ? n : FUZZ_REC_LEN);
    r->op = b[0];
    r->arg = (uint16_t)(b[1] | (b[2] << 8));
    r->id = (uint16_t)(b[3] | (b[4] << 8));
    r->flags = b[5];
    r->len = b[6];
    memcpy(r->data, b + 7, 8);
    r->spare = b[15];
    return 1;
}

#endif
