/* ARM semihosting for the on-target test images (qemu-system-arm -semihosting-config enable=on).
 *
 * Only the test images use this: on a real part without a debugger attached, BKPT 0xAB is a
 * HardFault, so the product images (cuff_*.elf) never link it.
 */
#ifndef MCU_SEMIHOST_H
#define MCU_SEMIHOST_H
#include <stdint.h>

/* Write a NUL-terminated string to the host console (SYS_WRITE0). */
void sh_puts(const char *s);
/* Write v in decimal / as 0x%08x. */
void sh_put_i32(int32_t v);
void sh_put_hex32(uint32_t v);
/* End the program with a status the host process returns (SYS_EXIT_EXTENDED). */
_Noreturn void sh_exit(int32_t status);

#endif
