/* tools/telemetry/lcmlog_index: the events of logs built here byte by byte (LCM's framing:
 * 28-byte big-endian header, channel name, payload), with the sync word inside payloads, and
 * every way the framing can be broken, each LLI_IRREGULAR without reading past the buffer (the
 * test runs under ASan, and each log sits at the end of its own allocation). The Python side
 * (tests/py/telemetry/test_fastlog.py) compares whole real logs with lcm's reader. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "tools/telemetry/lcmlog_index.h"

#define LOG_MAX 4096
#define EV_MAX  64
#define CH_MAX  4

typedef struct {
    uint8_t b[LOG_MAX];
    int64_t n;
} logbuf;

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24);
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 8);
    p[3] = (uint8_t)v;
}

/* Appends an event; returns its payload's offset. */
static int64_t add(logbuf *l, const char *channel, const uint8_t *data, int32_t dlen)
{
    const int32_t clen = (int32_t)strlen(channel);
    uint8_t *h = l->b + l->n;
    assert_true(l->n + LLI_HEADER_BYTES + clen + dlen <= LOG_MAX);
    memset(h, 0, LLI_HEADER_BYTES);
    put32(h, LLI_SYNC);
    put32(h + 12, 0x01020304u); /* event number and timestamp: not looked at */
    put32(h + 20, (uint32_t)clen);
    put32(h + 24, (uint32_t)dlen);
    memcpy(h + LLI_HEADER_BYTES, channel, (size_t)clen);
    if (dlen > 0) memcpy(h + LLI_HEADER_BYTES + clen, data, (size_t)dlen);
    l->n += LLI_HEADER_BYTES + clen + dlen;
    return l->n - dlen;
}

typedef struct {
    int64_t off[EV_MAX];
    int32_t len[EV_MAX], ch[EV_MAX];
    int64_t name_off[CH_MAX];
    int32_t name_len[CH_MAX];
    int64_t n_events;
    int32_t n_channels;
} result;

/* lli_index over a copy of the log at the end of its own allocation, so that ASan sees any
 * read past it. */
static lli_status index_log(const uint8_t *b, int64_t n, int64_t max_events, result *r)
{
    uint8_t *copy = malloc((size_t)(n > 0 ? n : 1));
    assert_non_null(copy);
    if (n > 0) memcpy(copy, b, (size_t)n);
    memset(r, 0xA5, sizeof *r);
    lli_events ev = {max_events, r->off, r->len, r->ch};
    lli_channels ch = {CH_MAX, r->name_off, r->name_len};
    const lli_status s = lli_index(copy, n, &ev, &ch, &r->n_events, &r->n_channels);
    free(copy);
    return s;
}

static void test_events_and_channels_in_log_order(void **st)
{
    (void)st;
    logbuf l = {.n = 0};
    static const uint8_t sync_inside[] = {0xED, 0xA1, 0xDA, 0x01, 0, 0, 0, 0, 0, 0, 0, 0,
                                          0,    0,    0,    0,    0, 0, 0, 0, 0, 0, 0, 9};
    const int64_t p0 = add(&l, "CUFF_STATE", (const uint8_t *)"abc", 3);
    const int64_t p1 = add(&l, "CUFF_QP", sync_inside, (int32_t)sizeof sync_inside);
    const int64_t p2 = add(&l, "CUFF_STATE", (const uint8_t *)"defg", 4);
    const int64_t p3 = add(&l, "X", NULL, 0);
    result r;
    assert_int_equal(index_log(l.b, l.n, EV_MAX, &r), LLI_OK);
    assert_int_equal(r.n_events, 4);
    assert_int_equal(r.n_channels, 3);
    const int64_t off[] = {p0, p1, p2, p3};
    const int32_t len[] = {3, (int32_t)sizeof sync_inside, 4, 0}, chan[] = {0, 1, 0, 2};
    for (int i = 0; i < 4; ++i) {
        assert_int_equal(r.off[i], off[i]);
        assert_int_equal(r.len[i], len[i]);
        assert_int_equal(r.ch[i], chan[i]);
    }
    assert_int_equal(r.name_off[0], LLI_HEADER_BYTES);
    assert_int_equal(r.name_len[0], 10);
    assert_memory_equal(l.b + r.name_off[1], "CUFF_QP", 7);
    assert_int_equal(r.name_len[2], 1);
    assert_int_equal(l.b[r.name_off[2]], 'X');
}

static void test_names_that_share_a_prefix_or_length_are_distinct(void **st)
{
    (void)st;
    logbuf l = {.n = 0};
    add(&l, "AB", NULL, 0);
    add(&l, "ABC", NULL, 0);
    add(&l, "ABD", NULL, 0);
    add(&l, "ABC", NULL, 0);
    result r;
    assert_int_equal(index_log(l.b, l.n, EV_MAX, &r), LLI_OK);
    assert_int_equal(r.n_channels, 3);
    const int32_t chan[] = {0, 1, 2, 1};
    for (int i = 0; i < 4; ++i) assert_int_equal(r.ch[i], chan[i]);
}

/* A log of two good events, then the second broken at its header's field at `at` (bytes from
 * its start) set to v: every one is irregular, none reads past the buffer. */
static void test_every_broken_framing_is_irregular(void **st)
{
    (void)st;
    logbuf l = {.n = 0};
    add(&l, "CUFF_A", (const uint8_t *)"0123456789", 10);
    const int64_t second = l.n;
    add(&l, "CUFF_B", (const uint8_t *)"01234", 5);
    result r;
    struct {
        int at;
        uint32_t v;
    } const breaks[] = {
        {0, 0xEDA1DA00u},  /* not the sync word */
        {20, 0u},          /* channel length 0 */
        {20, 1000u},       /* past the longest channel name lcm accepts */
        {20, 0x80000000u}, /* negative channel length */
        {24, 0xFFFFFFFFu}, /* negative data length */
        {24, 6u},          /* one byte past the end */
        {24, 0x7FFFFFFFu}, /* far past the end */
        {24, 4u},          /* ends one byte early: a byte left that is no header */
    };
    for (size_t k = 0; k < sizeof breaks / sizeof breaks[0]; ++k) {
        logbuf b = l;
        put32(b.b + second + breaks[k].at, breaks[k].v);
        assert_int_equal(index_log(b.b, b.n, EV_MAX, &r), LLI_IRREGULAR);
    }
    /* cut anywhere inside the second event, or a partial header after it */
    for (int64_t cut = second + 1; cut < l.n; ++cut)
        assert_int_equal(index_log(l.b, cut, EV_MAX, &r), LLI_IRREGULAR);
    logbuf tail = l;
    memset(tail.b + tail.n, 0, 10);
    assert_int_equal(index_log(tail.b, tail.n + 10, EV_MAX, &r), LLI_IRREGULAR);
    /* not starting with an event at offset 0 */
    assert_int_equal(index_log(l.b + 1, l.n - 1, EV_MAX, &r), LLI_IRREGULAR);
    assert_int_equal(index_log(l.b, 0, EV_MAX, &r), LLI_IRREGULAR);
    assert_int_equal(r.n_events, 0);
    /* and the unbroken log is fine */
    assert_int_equal(index_log(l.b, l.n, EV_MAX, &r), LLI_OK);
    assert_int_equal(r.n_events, 2);
}

static void test_limits_are_status_codes(void **st)
{
    (void)st;
    logbuf l = {.n = 0};
    for (int i = 0; i < 5; ++i) add(&l, "C", NULL, 0);
    result r;
    assert_int_equal(index_log(l.b, l.n, 4, &r), LLI_TOO_MANY_EVENTS);
    assert_int_equal(index_log(l.b, l.n, 5, &r), LLI_OK);
    logbuf m = {.n = 0};
    const char *names[] = {"A", "B", "C", "D", "E"};
    for (int i = 0; i < 5; ++i) add(&m, names[i], NULL, 0);
    assert_int_equal(index_log(m.b, m.n, EV_MAX, &r), LLI_TOO_MANY_CHANNELS); /* CH_MAX 4 */
}

static void test_max_events_bounds_the_smallest_events(void **st)
{
    (void)st;
    logbuf l = {.n = 0};
    while (l.n + LLI_HEADER_BYTES + 1 <= 1000) add(&l, "C", NULL, 0); /* 29-byte events */
    result r;
    const int64_t bound = lli_max_events(l.n);
    assert_true(bound <= EV_MAX);
    assert_int_equal(index_log(l.b, l.n, bound, &r), LLI_OK);
    assert_true(r.n_events <= bound);
    assert_int_equal(r.n_events, l.n / (LLI_HEADER_BYTES + 1));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_events_and_channels_in_log_order),
        cmocka_unit_test(test_names_that_share_a_prefix_or_length_are_distinct),
        cmocka_unit_test(test_every_broken_framing_is_irregular),
        cmocka_unit_test(test_limits_are_status_codes),
        cmocka_unit_test(test_max_events_bounds_the_smallest_events),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
