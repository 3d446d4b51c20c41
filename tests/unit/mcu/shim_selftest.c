/* Known outcomes for the on-target runner (firmware/mcu/cmocka): two tests pass, three fail.
 * Not part of the suite; tests/py/mcu/test_mcu_test.py runs it under qemu and checks that
 * tools/mcu-test reports exactly that and exits non-zero, so the runner cannot pass a broken
 * test. Built with -DSHIM_CRASH it instead faults in a test (no summary: an image failure). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

static void test_pass_ints(void **state)
{
    (void)state;
    assert_int_equal(3 + 4, 7);
    assert_in_range(5, 1, 9);
}

static void test_fail_int(void **state)
{
    (void)state;
    volatile int32_t v = -2;
    assert_int_equal(v, 2);
}

static void test_fail_memory(void **state)
{
    (void)state;
    const uint8_t a[4] = {1, 2, 3, 4}, b[4] = {1, 2, 9, 4};
    assert_memory_equal(a, b, sizeof a);
}

static void test_fail_float(void **state)
{
    (void)state;
    volatile float x = 1.0f;
    assert_float_equal(x * 3.0f, 3.5f, 0.1f);
}

static void test_pass_after_failures(void **state)
{
    (void)state;
    assert_true(strcmp("abc", "abc") == 0);
#ifdef SHIM_CRASH
    /* Read from an address the MPS2 map does not decode: BusFault escalated to HardFault. */
    volatile uint32_t *bad = (volatile uint32_t *)(uintptr_t)0xF0000000u;
    assert_int_equal(*bad, 0);
#endif
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pass_ints),           cmocka_unit_test(test_fail_int),
        cmocka_unit_test(test_fail_memory),         cmocka_unit_test(test_fail_float),
        cmocka_unit_test(test_pass_after_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
