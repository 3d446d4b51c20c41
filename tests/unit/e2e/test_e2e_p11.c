/* Unit tests of proto/e2e: published AUTOSAR / CRC catalogue vectors, a cross-check against
 * the autosar-e2e package (e2e_vectors.h, from gen_e2e_vectors.py), the counter wrap and
 * every receiver classification. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "proto/e2e/e2e_p11.h"
#include "tests/unit/e2e/e2e_vectors.h"

static const e2e_p11_config CFG_A = {0x123u, E2E_P11_DATAID_BOTH, 3u};
static const e2e_p11_config CFG_C = {0x123u, E2E_P11_DATAID_NIBBLE, 3u};

static void test_crc8_check_value(void **s)
{
    (void)s;
    const uint8_t msg[] = "123456789";
    assert_int_equal(e2e_crc8_sae_j1850(msg, 9, 0x00u), 0x4B);
    /* Chaining: two calls give the CRC of the concatenation. */
    uint8_t part = e2e_crc8_sae_j1850(msg, 4, 0x00u);
    assert_int_equal(e2e_crc8_sae_j1850(msg + 4, 5, part), 0x4B);
}

static void test_p11a_published_vector(void **s)
{
    (void)s;
    uint8_t d[8] = {0};
    e2e_p11_protect_state st = {0};
    assert_int_equal(e2e_p11_protect(&CFG_A, &st, d, 8), 0);
    assert_int_equal(d[0], 0xCC);
    assert_int_equal(d[1], 0x00);
    assert_int_equal(st.counter, 1);
}

static void test_p11c_published_vector(void **s)
{
    (void)s;
    uint8_t d[8] = {0};
    e2e_p11_protect_state st = {0};
    assert_int_equal(e2e_p11_protect(&CFG_C, &st, d, 8), 0);
    assert_int_equal(d[1], 0x10);
    assert_int_equal(d[0], 0x2A);
}

static void test_cross_check_autosar_e2e(void **s)
{
    (void)s;
    for (uint32_t i = 0; i < E2E_VECTOR_COUNT; i++) {
        const e2e_vector *v = &E2E_VECTORS[i];
        e2e_p11_config cfg = {v->data_id, v->nibble ? E2E_P11_DATAID_NIBBLE : E2E_P11_DATAID_BOTH,
                              1u};
        e2e_p11_protect_state st = {v->counter};
        uint8_t d[8];
        memcpy(d, v->in, sizeof d);
        assert_int_equal(e2e_p11_protect(&cfg, &st, d, v->len), 0);
        assert_memory_equal(d, v->out, v->len);
        e2e_p11_check_state rx;
        e2e_p11_check_init(&rx);
        assert_int_equal(e2e_p11_check(&cfg, &rx, v->out, v->len, NULL), E2E_P11_OK);
        /* Any single flipped bit outside the counter is caught as a bad CRC (CRC-8 detects all
         * single-bit errors); flips in the counter of 11A change the counter, also caught. */
        for (uint8_t bit = 0; bit < 8u * v->len; bit++) {
            uint8_t e[8];
            memcpy(e, v->out, sizeof e);
            e[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
            e2e_p11_check_state rx2;
            e2e_p11_check_init(&rx2);
            assert_int_equal(e2e_p11_check(&cfg, &rx2, e, v->len, NULL), E2E_P11_BAD_CRC);
            assert_int_equal(rx2.synced, 0);
        }
    }
}

static void test_counter_wraps_14_to_0(void **s)
{
    (void)s;
    e2e_p11_protect_state st = {0};
    e2e_p11_check_state rx;
    e2e_p11_check_init(&rx);
    for (uint32_t i = 0; i < 40u; i++) {
        uint8_t d[4] = {0, 0xA0, 1, 2};
        assert_int_equal(e2e_p11_protect(&CFG_A, &st, d, 4), 0);
        assert_int_equal(d[1] & 0x0F, i % 15u);
        assert_int_equal(d[1] & 0xF0, 0xA0); /* payload nibble kept in 11A */
        assert_int_equal(e2e_p11_check(&CFG_A, &rx, d, 4, NULL), E2E_P11_OK);
    }
}

static void frame(uint8_t counter, uint8_t *d)
{
    e2e_p11_protect_state st = {counter};
    memset(d, 0x5A, 8);
    assert_int_equal(e2e_p11_protect(&CFG_A, &st, d, 8), 0);
}

static void test_classification(void **s)
{
    (void)s;
    uint8_t d[8];
    uint8_t lost = 99;
    e2e_p11_check_state rx;
    e2e_p11_check_init(&rx);
    frame(5, d);
    assert_int_equal(e2e_p11_check(&CFG_A, &rx, d, 8, &lost), E2E_P11_OK); /* first frame */
    assert_int_equal(lost, 0);
    assert_int_equal(e2e_p11_check(&CFG_A, &rx, d, 8, &lost), E2E_P11_REPEATED);
    frame(6, d);
    assert_int_equal(e2e_p11_check(&CFG_A, &rx, d, 8, &lost), E2E_P11_OK);
    frame(9, d); /* 7, 8 lost: delta 3 == max_delta_counter */
    assert_int_equal(e2e_p11_check(&CFG_A, &rx, d, 8, &lost), E2E_P11_OK_SOME_LOST);
    assert_int_equal(lost, 2);
    frame(13, d); /* delta 4 > 3 */
    assert_int_equal(e2e_p11_check(&CFG_A, &rx, d, 8, &lost), E2E_P11_WRONG_SEQUENCE);
    frame(14, d); /* resynchronised on 13 */
    assert_int_equal(e2e_p11_check(&CFG_A, &rx, d, 8, &lost), E2E_P11_OK);
    frame(1, d); /* 14 -> 0 -> 1: delta 2 across the wrap */
    assert_int_equal(e2e_p11_check(&CFG_A, &rx, d, 8, &lost), E2E_P11_OK_SOME_LOST);
    assert_int_equal(lost, 1);
    frame(0, d); /* backwards by one = delta 14 */
    assert_int_equal(e2e_p11_check(&CFG_A, &rx, d, 8, &lost), E2E_P11_WRONG_SEQUENCE);
    /* Bad CRC leaves the state alone: the successor of 0 is still OK. */
    frame(1, d);
    d[5] ^= 0x01;
    assert_int_equal(e2e_p11_check(&CFG_A, &rx, d, 8, &lost), E2E_P11_BAD_CRC);
    d[5] ^= 0x01;
    assert_int_equal(e2e_p11_check(&CFG_A, &rx, d, 8, &lost), E2E_P11_OK);
}

static void test_counter_15_and_bad_length(void **s)
{
    (void)s;
    uint8_t d[8] = {0, 0x0F, 1, 2, 3, 4, 5, 6};
    d[0] = e2e_p11_crc(&CFG_A, d, 8);
    e2e_p11_check_state rx;
    e2e_p11_check_init(&rx);
    assert_int_equal(e2e_p11_check(&CFG_A, &rx, d, 8, NULL), E2E_P11_WRONG_SEQUENCE);
    assert_int_equal(rx.synced, 0);
    assert_int_equal(e2e_p11_check(&CFG_A, &rx, d, 1, NULL), E2E_P11_BAD_CRC);
    e2e_p11_protect_state st = {0};
    uint8_t one[1] = {0};
    assert_int_equal(e2e_p11_protect(&CFG_A, &st, one, 1), -1);
    assert_int_equal(st.counter, 0);
}

static void test_p11c_wrong_id_nibble(void **s)
{
    (void)s;
    uint8_t d[8] = {0};
    e2e_p11_protect_state st = {0};
    assert_int_equal(e2e_p11_protect(&CFG_C, &st, d, 8), 0);
    /* Same id low byte, other high nibble (0x223): the nibble check rejects it. */
    e2e_p11_config other = CFG_C;
    other.data_id = 0x223u;
    e2e_p11_check_state rx;
    e2e_p11_check_init(&rx);
    assert_int_equal(e2e_p11_check(&other, &rx, d, 8, NULL), E2E_P11_BAD_CRC);
    assert_int_equal(e2e_p11_check(&CFG_C, &rx, d, 8, NULL), E2E_P11_OK);
    assert_string_equal(e2e_p11_status_name(E2E_P11_OK_SOME_LOST), "ok-some-lost");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc8_check_value),
        cmocka_unit_test(test_p11a_published_vector),
        cmocka_unit_test(test_p11c_published_vector),
        cmocka_unit_test(test_cross_check_autosar_e2e),
        cmocka_unit_test(test_counter_wraps_14_to_0),
        cmocka_unit_test(test_classification),
        cmocka_unit_test(test_counter_15_and_bad_length),
        cmocka_unit_test(test_p11c_wrong_id_nibble),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
