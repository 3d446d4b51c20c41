/* What the startup code needs in a test image: faults and failed asserts end the qemu run
 * with a non-zero status and say why, over semihosting. */
#include <stdio.h>
#include <stdlib.h>

#include "firmware/mcu/startup.h"

_Noreturn void mcu_fault(mcu_fault_kind kind, uint32_t detail)
{
    if (kind == MCU_FAULT_MAIN_RETURNED) {
        exit((int)detail); /* the test main's status: number of failed tests */
    }
    /* Exception numbers: 3 HardFault (on ARMv6-M every fault), 4..6 MemManage, BusFault,
     * UsageFault; anything else an unexpected interrupt. */
    static const char *const names[] = {"?",         "?",        "NMI",       "HardFault",
                                        "MemManage", "BusFault", "UsageFault"};
    if (kind == MCU_FAULT_EXCEPTION) {
        printf("mcu-test: FAULT: %s (exception %lu)\n",
               detail < 7u ? names[detail] : "unexpected interrupt", (unsigned long)detail);
    } else {
        printf("mcu-test: FAULT: assert at line %lu\n", (unsigned long)detail);
    }
    exit(100 + (int)kind);
}

/* newlib's assert() calls this; its own version would pull fiprintf and abort(). */
_Noreturn void __assert_func(const char *file, int line, const char *func, const char *expr);
_Noreturn void __assert_func(const char *file, int line, const char *func, const char *expr)
{
    printf("mcu-test: assert failed: %s:%d: %s: %s\n", file, line, func ? func : "?", expr);
    mcu_fault(MCU_FAULT_ASSERT, (uint32_t)line);
}
