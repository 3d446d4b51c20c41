/* Output sections shared by every image of firmware/mcu. The including script defines the
 * FLASH and RAM regions and MCU_STACK_SIZE; the stack sits at the top of RAM and the link fails
 * if .data + .bss + stack do not fit (that is how the RAM budget is enforced). */
ENTRY(Reset_Handler)

SECTIONS
{
    .isr_vector : {
        . = ALIGN(4);
        KEEP(*(.isr_vector))
    } > FLASH

    .text : {
        . = ALIGN(4);
        *(.text .text.*)
        *(.rodata .rodata.*)
        KEEP(*(.init)) KEEP(*(.fini))
        . = ALIGN(4);
    } > FLASH

    /* libgcc's unwinder tables; nothing here throws, but keep the sections accounted. */
    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

    .data : {
        . = ALIGN(4);
        _sdata = .;
        *(.data .data.*)
        . = ALIGN(4);
        _edata = .;
    } > RAM AT > FLASH
    _sidata = LOADADDR(.data);

    .bss (NOLOAD) : {
        . = ALIGN(4);
        _sbss = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(4);
        _ebss = .;
    } > RAM

    /* Reserve the stack so an overflowing RAM budget is a link error, not a field failure. */
    .stack (NOLOAD) : {
        . = ALIGN(8);
        . = . + MCU_STACK_SIZE;
        . = ALIGN(8);
    } > RAM
    _estack = ORIGIN(RAM) + LENGTH(RAM);

    /DISCARD/ : { *(.note.GNU-stack) *(.gnu_debuglink) }
}
