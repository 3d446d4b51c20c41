/* sched_setaffinity and CPU_SET are GNU extensions. */
#define _GNU_SOURCE
#include "host/app/rt_pace.h"

#include <errno.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static uint64_t mono_now_ns(void *ctx)
{
    (void)ctx;
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static void mono_sleep_until_ns(void *ctx, uint64_t t_ns)
{
    (void)ctx;
    const struct timespec ts = {.tv_sec = (time_t)(t_ns / 1000000000u),
                                .tv_nsec = (long)(t_ns % 1000000000u)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts,
                    NULL); /* early on a signal: the spin covers it */
}

const rt_clock rt_clock_monotonic = {
    .now_ns = mono_now_ns, .sleep_until_ns = mono_sleep_until_ns, .ctx = NULL};

void rt_pace_settings_default(rt_pace_settings *s, uint64_t period_ns, uint64_t spin_ns)
{
    s->period_ns = period_ns;
    s->spin_ns = spin_ns;
    s->max_spin_reads = RT_PACE_SPIN_READS_MAX;
}

void rt_pace_init(rt_pace *p, uint64_t now_ns)
{
    p->next_ns = now_ns;
}

rt_wake rt_pace_wait(rt_pace *p, const rt_pace_settings *s, const rt_clock *clk)
{
    rt_wake w = {0};
    p->next_ns += s->period_ns;
    w.sched_ns = p->next_ns;
    const uint64_t margin = s->spin_ns < s->period_ns ? s->spin_ns : s->period_ns;
    clk->sleep_until_ns(clk->ctx, w.sched_ns - margin);
    /* Spin to the slot's start. After a pure sleep (margin 0) the first read is already there. */
    w.wake_ns = clk->now_ns(clk->ctx);
    for (w.spin_reads = 1; w.wake_ns < w.sched_ns; w.spin_reads++) {
        if (w.spin_reads >= s->max_spin_reads) {
            w.spin_cut = true;
            break;
        }
        w.wake_ns = clk->now_ns(clk->ctx);
    }
    w.jitter_us = 1e-3 * (double)(int64_t)(w.wake_ns - w.sched_ns);
    /* Woke more than a period late: those slots are gone. Count them and re-anchor the
     * schedule here rather than running the missed cycles back to back. */
    if (w.wake_ns > w.sched_ns + s->period_ns) {
        w.missed_slots = (w.wake_ns - w.sched_ns) / s->period_ns;
        p->next_ns = w.wake_ns;
    }
    return w;
}

int rt_pin_cpu(int cpu, char *err, size_t err_len)
{
    cpu_set_t allowed;
    if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) {
        snprintf(err, err_len, "sched_getaffinity: %s", strerror(errno));
        return -1;
    }
    if (cpu < 0) {
        for (int c = CPU_SETSIZE - 1; c >= 0; c--) {
            if (CPU_ISSET(c, &allowed)) {
                cpu = c;
                break;
            }
        }
    }
    if (cpu < 0 || cpu >= CPU_SETSIZE || !CPU_ISSET(cpu, &allowed)) {
        snprintf(err, err_len, "CPU %d is not one this process may run on", cpu);
        return -1;
    }
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    if (sched_setaffinity(0, sizeof one, &one) != 0) {
        snprintf(err, err_len, "sched_setaffinity(CPU %d): %s", cpu, strerror(errno));
        return -1;
    }
    return cpu;
}

bool rt_cpu_usable(int cpu)
{
    cpu_set_t allowed;
    return cpu >= 0 && cpu < CPU_SETSIZE && sched_getaffinity(0, sizeof allowed, &allowed) == 0 &&
           CPU_ISSET(cpu, &allowed) && CPU_COUNT(&allowed) >= 2;
}

int rt_cpus_allowed(void)
{
    cpu_set_t allowed;
    return sched_getaffinity(0, sizeof allowed, &allowed) == 0 ? CPU_COUNT(&allowed) : 0;
}
