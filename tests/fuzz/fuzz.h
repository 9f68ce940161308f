/* fuzz.h - the fuzz harnesses (tests/fuzz/fuzz_*.c, mk/fuzz.mk).
 *
 * Each entry point takes one input as libFuzzer hands it over and returns 0;
 * a property that does not hold aborts (FUZZ_CHECK), which libFuzzer reports
 * as a crash.  libfuzzer_entry.c makes one of them a libFuzzer target
 * (make fuzz, clang with ASan + UBSan); tests/test_fuzz_regress.c replays
 * the seeds and every input that ever failed through all of them (make
 * unit, make san). */
#ifndef ZX_FUZZ_H
#define ZX_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int fuzz_scene(const uint8_t *data, size_t size);  /* za_scene_parse, then the round trip */
int fuzz_render(const uint8_t *data, size_t size); /* parse, then a small frame per --shadow */
int fuzz_board(const uint8_t *data, size_t size);  /* board config files and assignments */
int fuzz_keys(const uint8_t *data, size_t size);   /* the terminal key decoder */
int fuzz_exr(const uint8_t *data, size_t size);    /* exr_reader.c on the bytes as a file */

/* The bytes in a file (one memfd, rewritten each call): its path.  Aborts if
 * the memfd cannot be made or written. */
const char *fuzz_file(const uint8_t *data, size_t size);

#define FUZZ_CHECK(c) ((c) ? (void)0 : fuzz_fail(__FILE__, __LINE__, #c))

static inline void fuzz_fail(const char *file, int line, const char *what)
{
    fprintf(stderr, "%s:%d: property broken: %s\n", file, line, what);
    abort();
}

#endif
