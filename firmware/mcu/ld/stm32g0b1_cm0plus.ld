/* Cortex-M0+ cuff node, fixed-point build: an STM32G0B1KB-class part (Cortex-M0+, 64 MHz,
 * 128 KiB flash at 0x08000000, 144 KiB SRAM at 0x20000000, two FDCAN controllers: one for
 * the cuff bus, one for the stimulus bus in HIL rigs).
 * The regions are the per-node BUDGET (flash 32 KiB, RAM 8 KiB), not the part's size, so an
 * image over budget fails to link. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 32K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 8K
}
MCU_STACK_SIZE = 1536;
INCLUDE sections.ld
