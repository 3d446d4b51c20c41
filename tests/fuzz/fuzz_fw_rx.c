/* libFuzzer harness (c): the cuff node's receive path, fw_node_rx_frame of firmware/node
 * (fixed-point build), with elapsed time and raw sensor samples in between so received
 * commands and configuration writes reach the state machine and the send path.
 *
 * op % 8: 0..4 a received frame (id & 0x7FF, dlc = len: the port passes any 0..255 it
 * would not, but the node must not trust it), 5 fw_node_process(arg x 10 µs), 6 a raw
 * sensor sample (module = spare, any value), 7 driver overruns (arg). The first record's
 * spare picks the cuff. Every frame the node queues is drained and checked: a good DLC
 * and a good E2E CRC over its id. */
#include <stdio.h>
#include <stdlib.h>

#include "firmware/node/fw_node.h"
#include "tests/fuzz/fuzz_input.h"

const char fuzz_harness_name[] = "fw_rx";

#define CHECK(c)                                                                                   \
    do {                                                                                           \
        if (!(c)) {                                                                                \
            fprintf(stderr, "fuzz_fw_rx: invariant broken: %s (%s:%d)\n", #c, __FILE__, __LINE__); \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

static void drain(fw_node *n)
{
    fw_can_frame f;
    for (uint32_t k = 0; k < FW_NODE_TXQ_LEN + 1u && fw_node_tx_peek(n, &f); k++) {
        CHECK(f.id <= 0x7FFu && f.dlc >= E2E_P11_LEN_MIN && f.dlc <= 8u);
        e2e_p11_config e = {(uint16_t)f.id, E2E_P11_DATAID_BOTH, 1u};
        CHECK(e2e_p11_crc(&e, f.data, f.dlc) == f.data[0]);
        CHECK((f.data[1] & 0x0Fu) <= E2E_P11_COUNTER_MAX);
        fw_node_tx_drop(n);
    }
    CHECK(!fw_node_tx_peek(n, &f));
}

int LLVMFuzzerTestOneInput(const uint8_t *buf, size_t size)
{
    static fw_node n;
    fuzz_rec r;
    uint8_t cuff = 1;
    if (fuzz_rec_get(buf, size, 0, &r)) {
        cuff = (uint8_t)(1u + r.spare % CUFF_COUNT);
    }
    fw_node_init(&n, cuff);
    for (size_t i = 0; fuzz_rec_get(buf, size, i, &r); i++) {
        switch (r.op % 8u) {
        case 5: fw_node_process(&n, 10u * (uint32_t)r.arg); break;
        case 6: {
            fw_sensor_sample s = {r.spare,
                                  (uint8_t)(r.flags & 1u),
                                  r.data[0],
                                  0,
                                  (uint16_t)(r.data[1] | (r.data[2] << 8)),
                                  (uint32_t)r.data[3] | ((uint32_t)r.data[4] << 8) |
                                      ((uint32_t)r.data[5] << 16)};
            fw_node_rx_sample(&n, &s);
            break;
        }
        case 7: fw_node_rx_overruns(&n, r.arg); break;
        default: {
            fw_can_frame f;
            f.id = r.id & 0x7FFu;
            f.dlc = r.len;
            memcpy(f.data, r.data, sizeof f.data);
            fw_node_rx_frame(&n, &f);
            break;
        }
        }
        drain(&n);
        CHECK(n.nmt.state <= 3u);
        CHECK(n.txq_len <= FW_NODE_TXQ_LEN);
    }
    return 0;
}
