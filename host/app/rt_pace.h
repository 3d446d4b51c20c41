/* rt_pace: robot-host's real-time pacing (--realtime). An absolute schedule of one slot per
 * period on CLOCK_MONOTONIC; each wait sleeps with clock_nanosleep until the slot's start
 * minus a spin margin, then reads the clock in a loop until the start itself. On a kernel
 * without PREEMPT_RT the sleep alone wakes tens to hundreds of microseconds late (timer
 * interrupt, scheduler and, in a VM, the hypervisor's latency); the spin hides that latency
 * whenever it is shorter than the margin, at the cost of up to margin / period of a CPU.
 * Margin 0 is a pure sleep.
 *
 * A wait that wakes more than a period after its slot has lost the slots in between: it counts
 * them and re-anchors the schedule at the wake time, instead of running the missed cycles back
 * to back.
 *
 * The clock is behind rt_clock so that a test can drive the pacing with a fake one. No heap;
 * the spin ends at the slot's start, and, should a clock never advance, after
 * max_spin_reads reads (then the wake is early and rt_wake.spin_cut says so). */
#ifndef HOST_APP_RT_PACE_H
#define HOST_APP_RT_PACE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

typedef struct {
    uint64_t (*now_ns)(void *ctx);                    /* CLOCK_MONOTONIC, ns */
    void (*sleep_until_ns)(void *ctx, uint64_t t_ns); /* absolute; may return early (signal) */
    void *ctx;
} rt_clock;

/* The process's CLOCK_MONOTONIC, clock_gettime and clock_nanosleep(TIMER_ABSTIME). */
extern const rt_clock rt_clock_monotonic;

/* robot-host's spin margin with --rt-priority when --spin-us is not given (docs/benchmarks.md). */
#define RT_PACE_SPIN_US_DEFAULT 200u

#define RT_PACE_SPIN_READS_MAX 100000000u /* ~1000x the reads a 1 ms spin takes at 10 ns each */

typedef struct {
    uint64_t period_ns;      /* > 0 */
    uint64_t spin_ns;        /* spin margin, < period_ns; 0 = sleep only */
    uint32_t max_spin_reads; /* guard of the spin loop (RT_PACE_SPIN_READS_MAX) */
} rt_pace_settings;

typedef struct {
    uint64_t next_ns; /* start of the slot the next wait is for, minus one period */
} rt_pace;

typedef struct {
    uint64_t wake_ns;      /* the clock when the wait returned: the cycle's start */
    uint64_t sched_ns;     /* the slot's scheduled start */
    double jitter_us;      /* wake_ns - sched_ns in microseconds */
    uint64_t missed_slots; /* slots lost before this one (0 unless it woke > a period late) */
    uint32_t spin_reads;   /* clock reads after the sleep (1 when no spin was needed) */
    bool spin_cut;         /* the guard ended the spin before the slot's start */
} rt_wake;

void rt_pace_settings_default(rt_pace_settings *s, uint64_t period_ns, uint64_t spin_ns);
/* Start the schedule: the first wait is for now_ns + one period. */
void rt_pace_init(rt_pace *p, uint64_t now_ns);
/* Wait for the next slot (see the top of this file). */
rt_wake rt_pace_wait(rt_pace *p, const rt_pace_settings *s, const rt_clock *clk);

/* Where the control thread runs. This machine's kernel is built with preemption "none"
 * (PREEMPT_DYNAMIC booted as none, like many server kernels): a thread that wakes, even under
 * SCHED_FIFO, waits until whatever is in a system call on its CPU finishes it. robot-host's own
 * telemetry writer is in write() calls every 2 ms; on the control thread's CPU that delays wakes
 * by up to ~150 us whatever the spin margin (docs/benchmarks.md). So under --rt-priority the
 * control thread gets one CPU (rt_pin_cpu) and the writer stays off it (telem_writer_avoid_cpu).
 *
 * Pin the calling thread to cpu (-1: the highest CPU it may run on). Returns the CPU pinned to,
 * or -1 with the reason in err. */
int rt_pin_cpu(int cpu, char *err, size_t err_len);
/* cpu is one the calling thread may run on, and not its only one. */
bool rt_cpu_usable(int cpu);
/* How many CPUs the calling thread may run on (0 if that cannot be read). */
int rt_cpus_allowed(void);

#endif
