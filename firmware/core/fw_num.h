/* fw_num.h: the one switch between the two builds of the firmware.
 *
 * FW_FIXED=1 (the default): integer Q-format arithmetic only, no float anywhere; this build
 * is compiled with -mgeneral-regs-only on x86 (and links no float routine on Cortex-M0+),
 * so a float that slips in is a compile error. FW_FIXED=0: the same source with single-
 * precision float state in the filters (Cortex-M4F). Only the filter arithmetic of
 * fw_tof.c and fw_cap.c differs; everything else is integer in both builds.
 */
#ifndef FIRMWARE_CORE_FW_NUM_H
#define FIRMWARE_CORE_FW_NUM_H

#include <stdint.h>

#ifndef FW_FIXED
#define FW_FIXED 1
#endif

/* Arithmetic shift right with rounding to nearest (ties away from zero), defined for
 * negative values too (>> of a negative int is implementation-defined in C11). */
static inline int32_t fw_shr_round(int32_t v, uint8_t shift)
{
    if (shift == 0u) {
        return v;
    }
    uint32_t half = 1u << (shift - 1u);
    if (v >= 0) {
        return (int32_t)(((uint32_t)v + half) >> shift);
    }
    return -(int32_t)(((uint32_t)(-(int64_t)v) + half) >> shift);
}

static inline int32_t fw_clamp_i32(int32_t v, int32_t lo, int32_t hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

#endif /* FIRMWARE_CORE_FW_NUM_H */
