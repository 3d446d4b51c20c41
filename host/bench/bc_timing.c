/* sched_setaffinity and CPU_SET are GNU extensions. */
#define _GNU_SOURCE
#include "host/bench/bc_timing.h"

#include <assert.h>
#include <errno.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <unistd.h>

#include "common/pctl.h"

uint64_t bc_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

double bc_elapsed_us(uint64_t t0_ns, uint64_t t1_ns)
{
    return 1e-3 * (double)(t1_ns - t0_ns);
}

int bc_set_fifo(int prio, char *err, size_t err_len)
{
    struct sched_param sp = {.sched_priority = prio};
    if (sched_setscheduler(0, prio > 0 ? SCHED_FIFO : SCHED_OTHER, &sp) != 0) {
        snprintf(err, err_len, "sched_setscheduler(%s, %d): %s",
                 prio > 0 ? "SCHED_FIFO" : "SCHED_OTHER", prio, strerror(errno));
        return -1;
    }
    return 0;
}

uint64_t bc_preemptions(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_THREAD, &ru) != 0) return 0;
    return (uint64_t)ru.ru_nivcsw;
}

void bc_machine(char *buf, size_t len)
{
    char model[256] = "unknown CPU";
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (f) {
        char line[512];
        while (fgets(line, sizeof line, f)) {
            if (strncmp(line, "model name", 10) != 0) continue;
            const char *v = strchr(line, ':');
            if (!v) continue;
            v++;
            while (*v == ' ' || *v == '\t') v++;
            snprintf(model, sizeof model, "%s", v);
            model[strcspn(model, "\n")] = '\0';
            break;
        }
        fclose(f);
    }
    /* The same shape as tools/bench-qp's machine line, so the two tables name it alike. */
    struct utsname u;
    if (uname(&u) != 0) {
        snprintf(buf, len, "%s, %ld cores", model, sysconf(_SC_NPROCESSORS_ONLN));
        return;
    }
    snprintf(buf, len, "%.64s: %s, %ld cores, %.32s %.64s", u.nodename, model,
             sysconf(_SC_NPROCESSORS_ONLN), u.sysname, u.release);
}

bc_stats bc_summarise(double *x, uint32_t n)
{
    assert(n >= 1u);
    pctl_sort_f64(x, n);
    double sum = 0.0;
    for (uint32_t i = 0; i < n; i++) sum += x[i];
    bc_stats s = {
        .median = x[pctl_index(n, PCTL_MEDIAN)],
        .p99 = x[pctl_index(n, PCTL_P99)],
        .max = x[n - 1u],
        .mean = sum / (double)n,
    };
    return s;
}
