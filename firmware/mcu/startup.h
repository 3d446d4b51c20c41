/* What the startup code (startup.c) needs from each image. */
#ifndef FIRMWARE_MCU_STARTUP_H
#define FIRMWARE_MCU_STARTUP_H
#include <stdint.h>

typedef enum {
    MCU_FAULT_EXCEPTION = 1,     /* detail: exception number (IPSR) with no handler */
    MCU_FAULT_MAIN_RETURNED = 2, /* detail: main()'s return value */
    MCU_FAULT_ASSERT = 3,        /* detail: line of the failed assert */
} mcu_fault_kind;

/* Called for unhandled exceptions, a returning main() and failed asserts; never returns.
 * The product image resets the part (the host sees a boot heartbeat again); the test images
 * report over semihosting and exit non-zero. */
_Noreturn void mcu_fault(mcu_fault_kind kind, uint32_t detail);

#endif
