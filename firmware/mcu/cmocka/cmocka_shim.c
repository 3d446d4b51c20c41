/* The runner behind firmware/mcu/cmocka/cmocka.h: runs a group over semihosting stdio
 * (newlib's librdimon), one setjmp per test so a failed check ends only that test. */
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "cmocka.h"
#include "firmware/mcu/startup.h"

extern void initialise_monitor_handles(void); /* librdimon: semihosting stdin/stdout/stderr */

static jmp_buf cm_env;
static int cm_in_test;
static const char *cm_current = "(none)";

enum { CM_FAILED = 1, CM_SKIPPED = 2 };

static void vreport(const char *file, int line, const char *fmt, va_list ap)
{
    printf("[  ERROR   ] --- ");
    vprintf(fmt, ap);
    printf("\n[   LINE   ] --- %s:%d: error: Failure!\n", file, line);
}

_Noreturn void _cm_fail(const char *file, int line, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vreport(file, line, fmt, ap);
    va_end(ap);
    if (cm_in_test) {
        longjmp(cm_env, CM_FAILED);
    }
    /* A check outside any test (group setup): nothing to unwind to. */
    mcu_fault(MCU_FAULT_ASSERT, (uint32_t)line);
}

_Noreturn void _cm_skip(const char *file, int line)
{
    printf("[  SKIPPED ] %s (%s:%d)\n", cm_current, file, line);
    if (cm_in_test) {
        longjmp(cm_env, CM_SKIPPED);
    }
    mcu_fault(MCU_FAULT_ASSERT, (uint32_t)line);
}

void print_message(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
}

void print_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
}

/* Values printed both ways, as cmocka does (signed reading and hex), without relying on
 * newlib-nano's long long printf support. */
static const char *u64s(uintmax_t v, char buf[24])
{
    char *p = buf + 23;
    *p = '\0';
    const int neg = (intmax_t)v < 0;
    uintmax_t m = neg ? 0u - v : v;
    do {
        *--p = (char)('0' + (int)(m % 10u));
        m /= 10u;
    } while (m != 0u && p > buf + 1);
    if (neg) {
        *--p = '-';
    }
    return p;
}

void _cm_int_equal(uintmax_t a, uintmax_t b, int want_equal, const char *ea, const char *eb,
                   const char *file, int line)
{
    if ((a == b) == (want_equal != 0)) {
        return;
    }
    char ba[24], bb[24];
    _cm_fail(file, line, "%s (%s) %s %s (%s)", ea, u64s(a, ba), want_equal ? "!=" : "==", eb,
             u64s(b, bb));
}

void _cm_in_range(uintmax_t v, uintmax_t lo, uintmax_t hi, int want_in, const char *ev,
                  const char *file, int line)
{
    /* cmocka compares as unsigned LargestIntegralType; so does this. */
    const int in = v >= lo && v <= hi;
    if (in == (want_in != 0)) {
        return;
    }
    char bv[24], bl[24], bh[24];
    _cm_fail(file, line, "%s = %s is %s range [%s, %s]", ev, u64s(v, bv),
             want_in ? "outside" : "inside", u64s(lo, bl), u64s(hi, bh));
}

void _cm_float_equal(double a, double b, double eps, int want_equal, const char *ea, const char *eb,
                     const char *file, int line)
{
    const double d = a > b ? a - b : b - a;
    const int eq = d <= eps;
    if (eq == (want_equal != 0)) {
        return;
    }
    _cm_fail(file, line, "%s (%.9g) %s %s (%.9g), epsilon %.3g", ea, a,
             want_equal ? "!=" : "==", eb, b, eps);
}

void _cm_memory_equal(const void *a, const void *b, size_t n, int want_equal, const char *ea,
                      const char *eb, const char *file, int line)
{
    const unsigned char *pa = a, *pb = b;
    size_t first = n;
    for (size_t i = 0; i < n; i++) {
        if (pa[i] != pb[i]) {
            first = i;
            break;
        }
    }
    const int eq = first == n;
    if (eq == (want_equal != 0)) {
        return;
    }
    if (want_equal) {
        _cm_fail(file, line, "%s and %s differ at byte %u: 0x%02x != 0x%02x", ea, eb,
                 (unsigned)first, pa[first], pb[first]);
    }
    _cm_fail(file, line, "%s and %s are equal (%u bytes)", ea, eb, (unsigned)n);
}

void _cm_string_equal(const char *a, const char *b, int want_equal, const char *file, int line)
{
    const int eq = strcmp(a, b) == 0;
    if (eq == (want_equal != 0)) {
        return;
    }
    _cm_fail(file, line, "\"%s\" %s \"%s\"", a, want_equal ? "!=" : "==", b);
}

void _cm_in_set(uintmax_t v, const uintmax_t *set, size_t n, int want_in, const char *ev,
                const char *file, int line)
{
    int in = 0;
    for (size_t i = 0; i < n; i++) {
        in |= set[i] == v;
    }
    if (in == (want_in != 0)) {
        return;
    }
    char bv[24];
    _cm_fail(file, line, "%s = %s is %s the set", ev, u64s(v, bv), want_in ? "not in" : "in");
}

int _cmocka_run_group_tests(const char *group_name, const struct CMUnitTest *tests, size_t n,
                            CMFixtureFunction group_setup, CMFixtureFunction group_teardown)
{
    initialise_monitor_handles();
    setvbuf(stdout, NULL, _IONBF, 0); /* a crash must not swallow buffered output */
    unsigned passed = 0, failed = 0, skipped = 0;
    void *group_state = NULL;
    printf("[==========] Running %u test(s).\n", (unsigned)n);
    if (group_setup != NULL && group_setup(&group_state) != 0) {
        printf("[  FAILED  ] GROUP SETUP %s\n", group_name);
        printf("mcu-test: %s: 0 passed, %u failed\n", group_name, (unsigned)n);
        return (int)n;
    }
    for (size_t i = 0; i < n; i++) {
        const struct CMUnitTest *t = &tests[i];
        void *state = t->initial_state != NULL ? t->initial_state : group_state;
        cm_current = t->name;
        printf("[ RUN      ] %s\n", t->name);
        int outcome = 0;
        if (t->setup_func != NULL && t->setup_func(&state) != 0) {
            outcome = CM_FAILED;
            printf("[  ERROR   ] --- setup of %s failed\n", t->name);
        }
        if (outcome == 0) {
            cm_in_test = 1;
            outcome = setjmp(cm_env);
            if (outcome == 0) {
                t->test_func(&state);
            }
            cm_in_test = 0;
            if (t->teardown_func != NULL && t->teardown_func(&state) != 0 && outcome == 0) {
                outcome = CM_FAILED;
                printf("[  ERROR   ] --- teardown of %s failed\n", t->name);
            }
        }
        if (outcome == 0) {
            passed++;
            printf("[       OK ] %s\n", t->name);
        } else if (outcome == CM_SKIPPED) {
            skipped++;
        } else {
            failed++;
            printf("[  FAILED  ] %s\n", t->name);
        }
    }
    if (group_teardown != NULL) {
        (void)group_teardown(&group_state);
    }
    printf("[==========] %u test(s) run.\n[  PASSED  ] %u test(s).\n", (unsigned)n, passed);
    printf("mcu-test: %s: %u passed, %u failed, %u skipped\n", group_name, passed, failed, skipped);
    return (int)failed;
}
