/* bc_timing: what every timing table of the benchmark needs: a monotonic clock, SCHED_FIFO, the
 * machine's name, and median / p99 of a sample (pinning to one CPU: rt_pin_cpu,
 * host/app/rt_pace.h).
 * Not part of the control cycle. */
#ifndef HOST_BENCH_BC_TIMING_H
#define HOST_BENCH_BC_TIMING_H
#include <stddef.h>
#include <stdint.h>

/* CLOCK_MONOTONIC in nanoseconds. */
uint64_t bc_now_ns(void);
/* t1_ns - t0_ns (two bc_now_ns readings) in microseconds. */
double bc_elapsed_us(uint64_t t0_ns, uint64_t t1_ns);

/* prio 1..99: run under SCHED_FIFO at that priority (needs CAP_SYS_NICE); 0: back to
 * SCHED_OTHER. 0, or -1 with the reason in err. */
int bc_set_fifo(int prio, char *err, size_t err_len);

/* Involuntary context switches of the calling thread so far: each one during a timed pass put
 * some other task's run time inside one of the samples. */
uint64_t bc_preemptions(void);

/* "host: CPU model (/proc/cpuinfo), N cores, kernel release". */
void bc_machine(char *buf, size_t len);

typedef struct {
    double median, p99, max, mean;
} bc_stats;

/* Statistics of x[0..n-1] (n >= 1); sorts x in place. median and p99 are nearest-rank
 * percentiles (common/pctl.h): the smallest sample with at least 50 % (99 %) of the samples at
 * or below it. */
bc_stats bc_summarise(double *x, uint32_t n);

#endif
