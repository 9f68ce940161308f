/* riscv64.ld - an illustrative RV64 memory map for start.c: one 64 MiB RAM
 * region at 0x80000000 (where QEMU's virt machine and most RV64 boards put
 * DRAM), the whole ELF loaded into it. */
ENTRY(_start)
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
        KEEP(*(.text._start))
        *(.text .text.*)
        *(.rodata .rodata.* .srodata .srodata.*)
    } > RAM :text
    .data : ALIGN(4096) { *(.data .data.* .sdata .sdata.*) } > RAM :data
    .bss : {
        . = ALIGN(8);
        __bss_start = .;
        *(.sbss .sbss.* .bss .bss.* COMMON)
        . = ALIGN(8);
        __bss_end = .;
    } > RAM :data
    .stack (NOLOAD) : {
        . = ALIGN(16);
        __stack_bottom = .;
        . += 0x10000;
        __stack_top = .;
    } > RAM :data
}
