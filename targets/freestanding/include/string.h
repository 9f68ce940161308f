/* string.h - the four functions the core uses, for builds without a C
 * library (targets/freestanding).  They are defined in start.c. */
#ifndef ZA_FREESTANDING_STRING_H
#define ZA_FREESTANDING_STRING_H

#include <stddef.h>

void *memset(void *s, int c, size_t n);
void *memcpy(void *restrict dst, const void *restrict src, size_t n);
void *memmove(void *dst, const void *src, size_t n);
int memcmp(const void *a, const void *b, size_t n);

#endif
