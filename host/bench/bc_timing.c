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
#include <unistd.h>

uint64_t bc_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

int bc_pin_cpu(int cpu, char *err, size_t err_len)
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
    snprintf(buf, len, "%s, %ld CPUs online", model, sysconf(_SC_NPROCESSORS_ONLN));
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

bc_stats bc_summarise(double *x, uint32_t n)
{
    assert(n >= 1u);
    qsort(x, n, sizeof *x, cmp_double);
    double sum = 0.0;
    for (uint32_t i = 0; i < n; i++) sum += x[i];
    /* nearest rank: ceil(0.99 n), 1-based */
    const uint64_t rank = ((uint64_t)n * 99u + 99u) / 100u;
    bc_stats s = {
        .median = (n % 2u) ? x[n / 2u] : 0.5 * (x[n / 2u - 1u] + x[n / 2u]),
        .p99 = x[rank - 1u],
        .max = x[n - 1u],
        .mean = sum / (double)n,
    };
    return s;
}
