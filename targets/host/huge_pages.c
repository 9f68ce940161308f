/* huge_pages.c - advise Linux to back the static buffers with huge pages.
 *
 * The core keeps every buffer static (~39 MiB of .bss at the default
 * sizes); one frame touches ~12 MiB of it once.  In 4 KiB pages that is
 * ~3,200 first-touch page faults, each zero-filled by the kernel: on a
 * virtual machine 4-20 ms of a 40-50 ms frame.  In 2 MiB pages it is a
 * few dozen.  Only whole 2 MiB-aligned pages inside .bss are advised; the
 * kernel may decline (transparent huge pages "never", no free huge page),
 * and then the frame runs as before.
 */
#define _DEFAULT_SOURCE /* MADV_HUGEPAGE */
#include <stdint.h>
#include <sys/mman.h>

#include "huge_pages.h"

#define HUGE_PAGE_BYTES ((uintptr_t)2 << 20)

/* The linker's bounds of .bss (GNU ld, gold and lld all provide them). */
extern char __bss_start[], _end[];

void huge_pages_advise(void)
{
#ifdef MADV_HUGEPAGE
    uintptr_t lo = ((uintptr_t)__bss_start + HUGE_PAGE_BYTES - 1) & ~(HUGE_PAGE_BYTES - 1);
    uintptr_t hi = (uintptr_t)_end & ~(HUGE_PAGE_BYTES - 1);
    if (hi > lo)
        (void)madvise((void *)lo, hi - lo, MADV_HUGEPAGE);
#endif
}
