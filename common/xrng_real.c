/* xrng's real-valued draws (the generator is xrng.c). */
#include "common/xrng.h"

#include <math.h>

double xrng_uniform(xrng *r)
{
    return (double)(xrng_next(r) >> 11) * 0x1.0p-53;
}

double xrng_range(xrng *r, double lo, double hi)
{
    return lo + (hi - lo) * xrng_uniform(r);
}

double xrng_gauss(xrng *r)
{
    /* 1 - u is in (0, 1], so the log is finite. */
    const double u1 = 1.0 - xrng_uniform(r);
    const double u2 = xrng_uniform(r);
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}
