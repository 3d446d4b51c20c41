/* libFuzzer harness (b): the E2E Profile 11 receiver alone (proto/e2e), any data ID,
 * variant, max delta and frame length 0..64, over a sequence of frames.
 *
 * Record: op selects the variant (bit 0) and max_delta_counter (1 + (op >> 1) % 14) of
 * the whole run (first record only); data id = id; len = DLC & 0x3F (0..63). Every frame
 * is checked as received, then protected and checked again: a frame the sender protected
 * must never be BAD_CRC, and a frame with one flipped bit always is (CRC-8 with 0x1D
 * detects every single-bit error). */
#include <stdio.h>
#include <stdlib.h>

#include "proto/e2e/e2e_p11.h"
#include "tests/fuzz/fuzz_input.h"

const char fuzz_harness_name[] = "e2e";

#define CHECK(c)                                                                                 \
    do {                                                                                         \
        if (!(c)) {                                                                              \
            fprintf(stderr, "fuzz_e2e: invariant broken: %s (%s:%d)\n", #c, __FILE__, __LINE__); \
            abort();                                                                             \
        }                                                                                        \
    } while (0)

int LLVMFuzzerTestOneInput(const uint8_t *buf, size_t size)
{
    fuzz_rec r;
    if (!fuzz_rec_get(buf, size, 0, &r)) {
        return 0;
    }
    e2e_p11_config cfg = {r.id, (uint8_t)(r.op & 1u), (uint8_t)(1u + (r.op >> 1) % 14u)};
    e2e_p11_check_state rx, rx2;
    e2e_p11_check_init(&rx);
    e2e_p11_check_init(&rx2);
    e2e_p11_protect_state tx = {(uint8_t)(r.arg % 15u)};
    uint8_t frame[E2E_P11_LEN_MAX];
    for (size_t i = 0; fuzz_rec_get(buf, size, i, &r); i++) {
        size_t len = r.len & 0x3Fu;
        memset(frame, 0, sizeof frame);
        for (size_t k = 0; k < len; k++) {
            frame[k] = r.data[k % 8u] ^ (uint8_t)(k / 8u * r.spare);
        }
        uint8_t lost = 0xFF;
        e2e_p11_status s = e2e_p11_check(&cfg, &rx, frame, len, &lost);
        CHECK(s <= E2E_P11_BAD_CRC);
        CHECK(lost == 0u || (s == E2E_P11_OK_SOME_LOST && lost < cfg.max_delta_counter));
        CHECK(rx.last_counter <= E2E_P11_COUNTER_MAX);
        if (len < E2E_P11_LEN_MIN) {
            CHECK(s == E2E_P11_BAD_CRC);
            CHECK(e2e_p11_protect(&cfg, &tx, frame, len) == -1);
            continue;
        }
        CHECK(e2e_p11_protect(&cfg, &tx, frame, len) == 0);
        CHECK(tx.counter <= E2E_P11_COUNTER_MAX);
        s = e2e_p11_check(&cfg, &rx2, frame, len, &lost);
        CHECK(s != E2E_P11_BAD_CRC);
        CHECK(s == E2E_P11_OK); /* in order, nothing lost */
        uint8_t bit = (uint8_t)(r.arg % (8u * len));
        frame[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
        e2e_p11_check_state probe = rx2;
        CHECK(e2e_p11_check(&cfg, &probe, frame, len, NULL) == E2E_P11_BAD_CRC);
        CHECK(memcmp(&probe, &rx2, sizeof probe) == 0); /* a bad frame changes nothing */
    }
    return 0;
}
