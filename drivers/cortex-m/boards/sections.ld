/* sections.ld - the sections of an mdyn bare-metal image, included by the
 * board scripts after their MEMORY block. The stack is STACK_SIZE bytes at
 * the top of RAM; there is no heap (mdyn never allocates). */
ENTRY(mdyn_cm_vectors)
SECTIONS
{
    .text : {
        __text_start__ = .;
        KEEP(*(.vectors))
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
        __text_end__ = .;
    } > FLASH
    .ARM.exidx : { *(.ARM.exidx*) } > FLASH
    .data : {
        . = ALIGN(4);
        __data_start__ = .;
        *(.data*)
        . = ALIGN(4);
        __data_end__ = .;
    } > RAM AT > FLASH
    __data_load__ = LOADADDR(.data);
    .bss (NOLOAD) : {
        . = ALIGN(4);
        __bss_start__ = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        __bss_end__ = .;
    } > RAM
    __stack_top__ = ORIGIN(RAM) + LENGTH(RAM);
    __stack_limit__ = __stack_top__ - STACK_SIZE;
    ASSERT(__bss_end__ <= __stack_limit__, "RAM overflow: data + bss + stack do not fit")
    /DISCARD/ : { *(.ARM.attributes) *(.comment) }
}
