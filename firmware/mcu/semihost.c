/* ARM semihosting calls (ARM IHI 0058, "Semihosting for AArch32 and AArch64"), M-profile form:
 * operation number in r0, parameter (block) address in r1, trap with BKPT 0xAB, result in r0. */
#include "firmware/mcu/semihost.h"

enum {
    SH_SYS_WRITE0 = 0x04,
    SH_SYS_EXIT = 0x18,
    SH_SYS_EXIT_EXTENDED = 0x20,
    SH_ADP_STOPPED_APPLICATION_EXIT = 0x20026,
};

static int32_t sh_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return (int32_t)r0;
}

void sh_puts(const char *s)
{
    (void)sh_call(SH_SYS_WRITE0, s);
}

void sh_put_i32(int32_t v)
{
    char buf[12]; /* "-2147483648" + NUL */
    uint32_t i = sizeof buf - 1u;
    /* Negate in unsigned arithmetic so INT32_MIN does not overflow. */
    uint32_t mag = v < 0 ? 0u - (uint32_t)v : (uint32_t)v;
    buf[i] = '\0';
    do {
        buf[--i] = (char)('0' + mag % 10u);
        mag /= 10u;
    } while (mag != 0u && i > 1u);
    if (v < 0) {
        buf[--i] = '-';
    }
    sh_puts(&buf[i]);
}

void sh_put_hex32(uint32_t v)
{
    static const char digits[] = "0123456789abcdef";
    char buf[11];
    buf[0] = '0';
    buf[1] = 'x';
    for (uint32_t k = 0; k < 8u; k++) {
        buf[2u + k] = digits[(v >> (28u - 4u * k)) & 0xFu];
    }
    buf[10] = '\0';
    sh_puts(buf);
}

_Noreturn void sh_exit(int32_t status)
{
    /* SYS_EXIT on AArch32 only carries a reason code (qemu maps ApplicationExit to 0, anything
     * else to 1); SYS_EXIT_EXTENDED carries the status itself. qemu implements both; try the
     * extended one first and fall back so a host without it still sees pass/fail. */
    const uint32_t block[2] = {SH_ADP_STOPPED_APPLICATION_EXIT, (uint32_t)status};
    (void)sh_call(SH_SYS_EXIT_EXTENDED, block);
    (void)sh_call(SH_SYS_EXIT, (const void *)(uintptr_t)(status == 0 ? SH_ADP_STOPPED_APPLICATION_EXIT : 0x20023u));
    for (;;) {
        __asm__ volatile("wfi");
    }
}
