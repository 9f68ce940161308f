/* cortex-m7.ld - an illustrative Cortex-M7 memory map for start.c: one
 * 64 MiB RAM region (external SDRAM at 0x80000000, where an i.MX RT's SEMC
 * maps it) that the whole ELF is loaded into by a debugger or boot ROM.
 * The core's static buffers at the default configuration (~33 MiB: 512^2
 * image and light maps, 4 lights) fit no on-chip SRAM; README "Size" lists
 * the compile-time choices that fit 32 MiB or less. */
ENTRY(Reset_Handler)
MEMORY
{
    RAM (rwx) : ORIGIN = 0x80000000, LENGTH = 64M
}
/* Code read-only and executable, data writable: two segments, the second
 * on its own page (qemu-user maps segments by page). */
PHDRS
{
    text PT_LOAD FLAGS(5);
    data PT_LOAD FLAGS(6);
}
SECTIONS
{
    .text : {
        KEEP(*(.isr_vector))
        *(.text .text.*)
        *(.rodata .rodata.*)
    } > RAM :text
    .ARM.exidx : { *(.ARM.exidx .ARM.exidx.* .gnu.linkonce.armexidx.*) } > RAM :text
    .data : ALIGN(4096) { *(.data .data.*) } > RAM :data
    .bss : {
        . = ALIGN(4);
        __bss_start = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM :data
    .stack (NOLOAD) : {
        . = ALIGN(8);
        __stack_bottom = .;
        . += 0x10000;
        __stack_top = .;
    } > RAM :data
}
