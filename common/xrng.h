/* xrng: the project's one seeded PRNG (xoshiro256** seeded by splitmix64): the plant's noise
 * sources (sim/), the benchmark's sensor model (host/bench), the unit tests' random inputs.
 *
 * Why our own: rand()/random() differ between libcs and share hidden state, which would make
 * "same seed, same run, bit for bit" depend on the platform and on who else draws numbers.
 * Every noise source owns one xrng stream, so adding a draw in one model does not shift another. */
#ifndef COMMON_XRNG_H
#define COMMON_XRNG_H

#include <stdint.h>

typedef struct {
    uint64_t s[4];
} xrng;

/* Seed a stream from (seed, stream id): distinct ids give independent sequences. */
void xrng_seed(xrng *r, uint64_t seed, uint64_t stream);
uint64_t xrng_next(xrng *r);
/* Uniform in [0, 1) with 53 random bits. */
double xrng_uniform(xrng *r);
/* Standard normal N(0, 1) by Box-Muller (one draw per call: no cached state to forget). */
double xrng_gauss(xrng *r);

#endif
