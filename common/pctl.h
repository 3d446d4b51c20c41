/* pctl: the one percentile of the project's benchmarks (host/bench, sim/tools/bench_plant.c,
 * firmware/port/bench/fw_bench.c); tools/telemetry/pctl.py is its Python twin, which every
 * Python tool uses (tools/report, tools/bench-qp, bench-sil, bench-rt).
 * (robot-host's end-of-run summary is the one other percentile: it keeps a fixed histogram,
 * not its samples, so that its loop never allocates, and reads percentiles off the bins:
 * host/app/stats.h.)
 *
 * Definition, nearest rank: the p-th percentile of n >= 1 samples is the smallest sample with
 * at least p % of the samples at or below it, i.e. the sample of 1-based rank ceil(p n / 100)
 * in ascending order (rank 1 for p = 0). It is always a measured value, never an
 * interpolation between two; the median (p = 50) of an even count is the lower of the two
 * middle samples. numpy's np.percentile(x, p, method="inverted_cdf") is the same definition.
 *
 * p is given in hundredths of a percent (PCTL_MEDIAN = 5000, PCTL_P99 = 9900), so the rank is
 * integer arithmetic, exact for every n. Nothing here uses floating point except the
 * comparison of pctl_sort_f64: the fixed-point firmware's bench, compiled with
 * -mgeneral-regs-only, links this file, and its link drops that one unused function
 * (-ffunction-sections, --gc-sections). */
#ifndef COMMON_PCTL_H
#define COMMON_PCTL_H

#include <stddef.h>
#include <stdint.h>

#define PCTL_MEDIAN 5000u
#define PCTL_P99    9900u
#define PCTL_MAX    10000u

/* 0-based index, in n >= 1 samples sorted ascending, of the p-th percentile (p in hundredths
 * of a percent, 0..10000). */
size_t pctl_index(size_t n, uint32_t p_x100);

/* Sort n samples ascending, in place, for pctl_index. */
void pctl_sort_f64(double *x, size_t n);
void pctl_sort_u64(uint64_t *x, size_t n);
void pctl_sort_u32(uint32_t *x, size_t n);

#endif
