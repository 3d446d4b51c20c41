/* On-target stand-in for <cmocka.h>: the subset of the cmocka 1.1 API the firmware's unit tests
 * use, so the same tests/unit/... sources that run on the host under real cmocka (ASan +
 * UBSan) are compiled unchanged for the Cortex-M targets and run under qemu-system-arm.
 *
 * Why not cmocka itself: Debian ships no ARM libcmocka and its source is not available here.
 * This header is only on the include path of the MCU test images (firmware/mcu/mcu.mk); the
 * host build always uses the real library. Mocking (will_return, expect_*) and the TAP/XML
 * output formats are not provided: a test that needs them fails to compile for the target,
 * loudly, rather than running differently.
 *
 * Output keeps cmocka's shape ("[ RUN      ] name", "[       OK ] name", "[  FAILED  ] name")
 * and a last line "mcu-test: <group>: N passed, N failed" that tools/mcu-test reads; the exit
 * status (over semihosting) is the number of failed tests, like cmocka_run_group_tests.
 */
#ifndef FIRMWARE_MCU_CMOCKA_CMOCKA_H
#define FIRMWARE_MCU_CMOCKA_CMOCKA_H

#include <stddef.h>
#include <stdint.h>

typedef uintmax_t LargestIntegralType;

typedef void (*CMUnitTestFunction)(void **state);
typedef int (*CMFixtureFunction)(void **state);

struct CMUnitTest {
    const char *name;
    CMUnitTestFunction test_func;
    CMFixtureFunction setup_func;
    CMFixtureFunction teardown_func;
    void *initial_state;
};

#define cmocka_unit_test(f)     \
    {                           \
#f, f, NULL, NULL, NULL \
    }
#define cmocka_unit_test_setup(f, setup) \
    {                                    \
#f, f, setup, NULL, NULL         \
    }
#define cmocka_unit_test_teardown(f, teardown) \
    {                                          \
#f, f, NULL, teardown, NULL            \
    }
#define cmocka_unit_test_setup_teardown(f, setup, teardown) \
    {                                                       \
#f, f, setup, teardown, NULL                        \
    }
#define cmocka_unit_test_prestate(f, state) \
    {                                       \
#f, f, NULL, NULL, state            \
    }
#define cmocka_unit_test_prestate_setup_teardown(f, setup, teardown, state) \
    {                                                                       \
#f, f, setup, teardown, state                                       \
    }

#define cmocka_run_group_tests(group, setup, teardown) \
    _cmocka_run_group_tests(#group, group, sizeof(group) / sizeof((group)[0]), setup, teardown)
#define cmocka_run_group_tests_name(name, group, setup, teardown) \
    _cmocka_run_group_tests(name, group, sizeof(group) / sizeof((group)[0]), setup, teardown)

int _cmocka_run_group_tests(const char *group_name, const struct CMUnitTest *tests, size_t n,
                            CMFixtureFunction group_setup, CMFixtureFunction group_teardown);

/* Every failed check ends the current test (longjmp back to the runner), as in cmocka. */
_Noreturn void _cm_fail(const char *file, int line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
_Noreturn void _cm_skip(const char *file, int line);
void print_message(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void print_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

void _cm_int_equal(uintmax_t a, uintmax_t b, int want_equal, const char *ea, const char *eb,
                   const char *file, int line);
void _cm_in_range(uintmax_t v, uintmax_t lo, uintmax_t hi, int want_in, const char *ev,
                  const char *file, int line);
void _cm_float_equal(double a, double b, double eps, int want_equal, const char *ea, const char *eb,
                     const char *file, int line);
void _cm_memory_equal(const void *a, const void *b, size_t n, int want_equal, const char *ea,
                      const char *eb, const char *file, int line);
void _cm_string_equal(const char *a, const char *b, int want_equal, const char *file, int line);
void _cm_in_set(uintmax_t v, const uintmax_t *set, size_t n, int want_in, const char *ev,
                const char *file, int line);

#define _CM_U(x) ((uintmax_t)(x))
#define _CM_P(x) ((uintmax_t)(uintptr_t)(x))

#define assert_true(c)     ((c) ? (void)0 : _cm_fail(__FILE__, __LINE__, "%s is not true", #c))
#define assert_false(c)    (!(c) ? (void)0 : _cm_fail(__FILE__, __LINE__, "%s is not false", #c))
#define assert_non_null(c) ((c) != NULL ? (void)0 : _cm_fail(__FILE__, __LINE__, "%s is NULL", #c))
#define _CM_NOT_NULL       "%s is not NULL"
#define assert_null(c)     ((c) == NULL ? (void)0 : _cm_fail(__FILE__, __LINE__, _CM_NOT_NULL, #c))
#define assert_return_code(rc, error) \
    ((int)(rc) >= 0 ? (void)0         \
                    : _cm_fail(__FILE__, __LINE__, "%s < 0 (error %d)", #rc, (int)(error)))
#define assert_int_equal(a, b)     _cm_int_equal(_CM_U(a), _CM_U(b), 1, #a, #b, __FILE__, __LINE__)
#define assert_int_not_equal(a, b) _cm_int_equal(_CM_U(a), _CM_U(b), 0, #a, #b, __FILE__, __LINE__)
#define assert_ptr_equal(a, b)     _cm_int_equal(_CM_P(a), _CM_P(b), 1, #a, #b, __FILE__, __LINE__)
#define assert_ptr_not_equal(a, b) _cm_int_equal(_CM_P(a), _CM_P(b), 0, #a, #b, __FILE__, __LINE__)
#define assert_in_range(v, lo, hi) \
    _cm_in_range(_CM_U(v), _CM_U(lo), _CM_U(hi), 1, #v, __FILE__, __LINE__)
#define assert_not_in_range(v, lo, hi) \
    _cm_in_range(_CM_U(v), _CM_U(lo), _CM_U(hi), 0, #v, __FILE__, __LINE__)
#define assert_in_set(v, set, n)     _cm_in_set(_CM_U(v), set, n, 1, #v, __FILE__, __LINE__)
#define assert_not_in_set(v, set, n) _cm_in_set(_CM_U(v), set, n, 0, #v, __FILE__, __LINE__)
#define assert_float_equal(a, b, eps) \
    _cm_float_equal((double)(a), (double)(b), (double)(eps), 1, #a, #b, __FILE__, __LINE__)
#define assert_float_not_equal(a, b, eps) \
    _cm_float_equal((double)(a), (double)(b), (double)(eps), 0, #a, #b, __FILE__, __LINE__)
#define assert_double_equal(a, b, eps)     assert_float_equal(a, b, eps)
#define assert_double_not_equal(a, b, eps) assert_float_not_equal(a, b, eps)
#define assert_memory_equal(a, b, n)       _cm_memory_equal(a, b, n, 1, #a, #b, __FILE__, __LINE__)
#define assert_memory_not_equal(a, b, n)   _cm_memory_equal(a, b, n, 0, #a, #b, __FILE__, __LINE__)
#define assert_string_equal(a, b)          _cm_string_equal(a, b, 1, __FILE__, __LINE__)
#define assert_string_not_equal(a, b)      _cm_string_equal(a, b, 0, __FILE__, __LINE__)
#define fail()                             _cm_fail(__FILE__, __LINE__, "fail()")
#define fail_msg(...)                      _cm_fail(__FILE__, __LINE__, __VA_ARGS__)
#define skip()                             _cm_skip(__FILE__, __LINE__)

#endif
