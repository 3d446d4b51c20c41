/* xrng: the project's one seeded PRNG (xoshiro256** seeded by splitmix64): the plant's noise
 * sources (sim/), the benchmarks' inputs and sensor model (host/bench, the firmware's bench),
 * the unit tests' random inputs.
 *
 * Why our own: rand()/random() differ between libcs and share hidden state, which would make
 * "same seed, same run, bit for bit" depend on the platform and on who else draws numbers.
 * Every noise source owns one xrng stream, so adding a draw in one model does not shift another.
 *
 * The generator and its integer draws are common/xrng.c (no floating point: the fixed-point
 * firmware's bench links it), the real-valued draws common/xrng_real.c. */
#ifndef COMMON_XRNG_H
#define COMMON_XRNG_H

#include <stdint.h>

typedef struct {
    uint64_t s[4];
} xrng;

/* Seed a stream from (seed, stream id): distinct ids give independent sequences. */
void xrng_seed(xrng *r, uint64_t seed, uint64_t stream);
uint64_t xrng_next(xrng *r);
/* Uniform integer in [0, n), n >= 1 (the high 32 bits scaled by n: a bias below n / 2^32). */
uint32_t xrng_below(xrng *r, uint32_t n);

/* Uniform in [0, 1) with 53 random bits. */
double xrng_uniform(xrng *r);
/* Uniform in [lo, hi): lo + (hi - lo) * xrng_uniform(r). */
double xrng_range(xrng *r, double lo, double hi);
/* Standard normal N(0, 1) by Box-Muller (one draw per call: no cached state to forget). */
double xrng_gauss(xrng *r);

#endif
