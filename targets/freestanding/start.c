/* start.c - the smallest program around the core for a machine without a C
 * library: an entry point, memset / memcpy / memmove / memcmp, and a render
 * of a built-in scene (tiny.scn) through za_scene_parse, za_render and
 * za_resolve into a sink that checksums the image.
 *
 * The checksum is POSIX cksum's CRC over exactly the bytes zalpha-raw would
 * write for the same scene (per scanline r, g, b, a as 2 little-endian
 * bytes, z as 4, then each light's vis as 2), so `cksum` of the host's
 * zalpha-raw output of tiny.scn must print the same two numbers.  They are
 * left in za_bare_crc / za_bare_length (and za_bare_status, za_bare_stack)
 * for a debugger, then za_bare_exit is called: here a weak halt; the
 * `-linux` ELFs link exit_linux.c instead, which prints them and exits, so
 * the same code can be run under qemu-user.
 *
 * Entry: Cortex-M: a vector table (initial SP, Reset_Handler) in
 * .isr_vector; RISC-V: _start.  Both set sp to __stack_top from the linker
 * script and call za_bare_main, which zeroes .bss and paints the stack (to
 * measure its high-water mark).  The linker script loads everything into
 * one RAM region, so there is no .data to copy.
 *
 * Built with -fno-tree-loop-distribute-patterns, so that the loops below
 * are not themselves turned into calls to memset / memcpy.
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "zalpha.h"

/* --------------------------------------------------------------- mem* */

void *memset(void *s, int c, size_t n)
{
    unsigned char *p = s;
    while (n--)
        *p++ = (unsigned char)c;
    return s;
}

void *memcpy(void *restrict dst, const void *restrict src, size_t n)
{
    unsigned char *d = dst;
    const unsigned char *s = src;
    while (n--)
        *d++ = *s++;
    return dst;
}

void *memmove(void *dst, const void *src, size_t n)
{
    unsigned char *d = dst;
    const unsigned char *s = src;
    if ((uintptr_t)d < (uintptr_t)s) {
        while (n--)
            *d++ = *s++;
    } else if ((uintptr_t)d > (uintptr_t)s) {
        d += n;
        s += n;
        while (n--)
            *--d = *--s;
    }
    return dst;
}

int memcmp(const void *a, const void *b, size_t n)
{
    const unsigned char *p = a, *q = b;
    for (; n; n--, p++, q++)
        if (*p != *q)
            return *p < *q ? -1 : 1;
    return 0;
}

/* -------------------------------------------------------------- entry */

extern unsigned char __bss_start[], __bss_end[];     /* linker script */
extern unsigned char __stack_bottom[], __stack_top[];

void za_bare_main(void);

#if defined(__arm__)
void Reset_Handler(void);
/* Initial SP and reset vector; the other exceptions are never taken. */
const uintptr_t za_vectors[2] __attribute__((section(".isr_vector"), used)) = {
    (uintptr_t)__stack_top, (uintptr_t)Reset_Handler};
__asm__(".section .text.Reset_Handler,\"ax\",%progbits\n"
        ".syntax unified\n"
        ".thumb\n"
        ".globl Reset_Handler\n"
        ".type Reset_Handler, %function\n"
        ".thumb_func\n"
        "Reset_Handler:\n"
        "    ldr r0, =__stack_top\n"
        "    mov sp, r0\n"
        "    bl za_bare_main\n"
        "1:  b 1b\n"
        ".ltorg\n"
        ".size Reset_Handler, . - Reset_Handler\n"
        ".text\n");
#elif defined(__riscv)
__asm__(".section .text._start,\"ax\",@progbits\n"
        ".globl _start\n"
        ".type _start, @function\n"
        "_start:\n"
        "    la sp, __stack_top\n"
        "    call za_bare_main\n"
        "1:  j 1b\n"
        ".size _start, . - _start\n"
        ".text\n");
#else
#error "start.c: an entry point for this architecture is missing"
#endif

/* ----------------------------------------------------- the render */

static const char tiny_scene[] =
#include "tiny_scene.inc"
    ;

static za_scene scene;

volatile uint32_t za_bare_crc;    /* POSIX cksum CRC of the image bytes */
volatile uint32_t za_bare_length; /* their number */
volatile int32_t za_bare_status = -1; /* za_status once done */
volatile uint32_t za_bare_stack;  /* bytes of stack used (high-water mark) */

static uint32_t crc;
static uint32_t length;

static void crc_byte(unsigned b)
{
    int k;
    crc ^= (uint32_t)(b & 0xff) << 24;
    for (k = 0; k < 8; k++)
        crc = (crc & 0x80000000u) ? (crc << 1) ^ 0x04c11db7u : crc << 1;
}

static void crc16s(const uint16_t *v, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        crc_byte(v[i]);
        crc_byte((unsigned)v[i] >> 8);
    }
    length += 2u * (uint32_t)n;
}

static int sink(void *ctx, const za_scanline *l)
{
    int i, k;

    (void)ctx;
    crc16s(l->r, l->width);
    crc16s(l->g, l->width);
    crc16s(l->b, l->width);
    crc16s(l->a, l->width);
    for (i = 0; i < l->width; i++) {
        uint32_t u = (uint32_t)l->z[i];
        crc_byte(u);
        crc_byte(u >> 8);
        crc_byte(u >> 16);
        crc_byte(u >> 24);
    }
    length += 4u * (uint32_t)l->width;
    for (k = 0; k < l->n_vis; k++)
        crc16s(l->vis[k], l->width);
    return 0;
}

/* cksum appends the length, least significant byte first, then inverts. */
static uint32_t crc_finish(void)
{
    uint32_t n;
    for (n = length; n; n >>= 8)
        crc_byte(n);
    return ~crc;
}

#define STACK_PAINT 0xa5u

__attribute__((weak)) void za_bare_exit(int32_t status, uint32_t crc_out, uint32_t len,
                                        uint32_t stack)
{
    (void)status;
    (void)crc_out;
    (void)len;
    (void)stack;
    for (;;)
        __asm__ volatile("");
}

void za_bare_main(void)
{
    unsigned char here;
    unsigned char *p;
    za_options opt;
    za_status s;
    int line = 0;

    memset(__bss_start, 0, (size_t)(__bss_end - __bss_start));
    /* Paint the stack below this frame, leaving a margin for it. */
    for (p = __stack_bottom; (uintptr_t)p + 256 < (uintptr_t)&here; p++)
        *p = STACK_PAINT;

    s = za_scene_parse(tiny_scene, sizeof tiny_scene - 1, &scene, &line);
    if (s == ZA_OK) {
        za_options_default(&opt);
        s = za_render(&scene, &opt, NULL, NULL, NULL);
    }
    if (s == ZA_OK)
        s = za_resolve(sink, NULL);

    for (p = __stack_bottom; p < __stack_top && *p == STACK_PAINT; p++)
        ;
    za_bare_stack = (uint32_t)(__stack_top - p);
    za_bare_crc = crc_finish();
    za_bare_length = length;
    za_bare_status = (int32_t)s;
    za_bare_exit(za_bare_status, za_bare_crc, za_bare_length, za_bare_stack);
}
