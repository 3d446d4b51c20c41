/* The generator (integer only: also linked by the fixed-point firmware's bench, built with
 * -mgeneral-regs-only, where a double is a compile error); the real-valued draws are in
 * xrng_real.c. */
#include "common/xrng.h"

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

void xrng_seed(xrng *r, uint64_t seed, uint64_t stream)
{
    uint64_t x = seed ^ (stream * 0xD1B54A32D192ED03ull);
    for (int i = 0; i < 4; i++)
        r->s[i] = splitmix64(&x); /* splitmix never yields the all-zero state xoshiro forbids */
}

uint64_t xrng_next(xrng *r)
{
    uint64_t *s = r->s;
    const uint64_t result = rotl(s[1] * 5u, 7) * 9u;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

uint32_t xrng_below(xrng *r, uint32_t n)
{
    return (uint32_t)(((xrng_next(r) >> 32) * (uint64_t)n) >> 32);
}
