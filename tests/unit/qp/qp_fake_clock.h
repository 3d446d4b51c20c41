/* A fake clock for qp_settings.clock in the unit tests: each read returns the time and then
 * advances it by step_ns, and is counted, so a test knows what a timed solve must report. */
#ifndef TESTS_UNIT_QP_QP_FAKE_CLOCK_H
#define TESTS_UNIT_QP_QP_FAKE_CLOCK_H

#include <stdint.h>

#include "host/qp/qp.h"

typedef struct {
    uint64_t t_ns;    /* what the next read returns */
    uint64_t step_ns; /* added after each read */
    uint32_t reads;
} qp_fake_clock;

static inline uint64_t qp_fake_now(void *ctx)
{
    qp_fake_clock *f = ctx;
    const uint64_t t = f->t_ns;
    f->t_ns += f->step_ns;
    f->reads += 1;
    return t;
}

static inline qp_clock qp_fake_clock_of(qp_fake_clock *f)
{
    return (qp_clock){.now_ns = qp_fake_now, .ctx = f};
}

#endif
