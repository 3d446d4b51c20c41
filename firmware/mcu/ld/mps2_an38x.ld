/* qemu-system-arm -M mps2-an385 (Cortex-M3) / mps2-an386 (Cortex-M4F): the on-target test
 * images. Code in ZBT SSRAM1 (4 MiB at 0x00000000, where the core fetches its vector table at
 * reset), data in ZBT SSRAM2/3 (4 MiB at 0x20000000). ARM AN385/AN386 application notes,
 * "Memory map". Test images carry golden vectors, so they get the board's memory, not the node
 * budget. */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
MCU_STACK_SIZE = 16K;
/* newlib (librdimon) stdio buffers: heap from the end of .bss up to the stack. */
PROVIDE(end = _ebss);
INCLUDE sections.ld
