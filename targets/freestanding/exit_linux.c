/* exit_linux.c - za_bare_exit for running a bare-metal ELF under qemu-user
 * (qemu-arm, qemu-riscv64): print "CRC LENGTH" as cksum does, then
 * "status S stack N", and exit with the status, through raw Linux system
 * calls (the ELF has no C library).  Linked only into the *-linux.elf
 * programs; the board programs halt instead (start.c). */
#include <stdint.h>

void za_bare_exit(int32_t status, uint32_t crc, uint32_t len, uint32_t stack);

static long sys3(long n, long a, long b, long c)
{
#if defined(__arm__)
    register long r0 __asm__("r0") = a;
    register long r1 __asm__("r1") = b;
    register long r2 __asm__("r2") = c;
    register long r7 __asm__("r7") = n;
    __asm__ volatile("svc 0" : "+r"(r0) : "r"(r1), "r"(r2), "r"(r7) : "memory");
    return r0;
#elif defined(__riscv)
    register long a0 __asm__("a0") = a;
    register long a1 __asm__("a1") = b;
    register long a2 __asm__("a2") = c;
    register long a7 __asm__("a7") = n;
    __asm__ volatile("ecall" : "+r"(a0) : "r"(a1), "r"(a2), "r"(a7) : "memory");
    return a0;
#else
#error "exit_linux.c: system calls for this architecture are missing"
#endif
}

#if defined(__arm__)
#define SYS_WRITE 4
#define SYS_EXIT 1
#else
#define SYS_WRITE 64
#define SYS_EXIT 93
#endif

static char buf[96];
static int pos;

static void put_str(const char *s)
{
    while (*s && pos < (int)sizeof buf)
        buf[pos++] = *s++;
}

static void put_u32(uint32_t v)
{
    char d[10];
    int n = 0;
    do {
        d[n++] = (char)('0' + v % 10);
        v /= 10;
    } while (v);
    while (n && pos < (int)sizeof buf)
        buf[pos++] = d[--n];
}

void za_bare_exit(int32_t status, uint32_t crc, uint32_t len, uint32_t stack)
{
    put_u32(crc);
    put_str(" ");
    put_u32(len);
    put_str("\nstatus ");
    put_u32((uint32_t)status);
    put_str(" stack ");
    put_u32(stack);
    put_str("\n");
    sys3(SYS_WRITE, 1, (long)buf, pos);
    for (;;)
        sys3(SYS_EXIT, status, 0, 0);
}
