#include "common/pctl.h"

#include <assert.h>
#include <stdlib.h>

size_t pctl_index(size_t n, uint32_t p_x100)
{
    assert(n >= 1u && p_x100 <= PCTL_MAX);
    /* rank = ceil(p n / 10000), at least 1; n * p fits 64 bits for any n an array can hold */
    const uint64_t rank = ((uint64_t)n * p_x100 + (PCTL_MAX - 1u)) / PCTL_MAX;
    return rank == 0u ? 0u : (size_t)(rank - 1u);
}

static int cmp_f64(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int cmp_u64(const void *a, const void *b)
{
    const uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

static int cmp_u32(const void *a, const void *b)
{
    const uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

void pctl_sort_f64(double *x, size_t n)
{
    qsort(x, n, sizeof *x, cmp_f64);
}
void pctl_sort_u64(uint64_t *x, size_t n)
{
    qsort(x, n, sizeof *x, cmp_u64);
}
void pctl_sort_u32(uint32_t *x, size_t n)
{
    qsort(x, n, sizeof *x, cmp_u32);
}
