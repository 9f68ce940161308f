/* select.h - leave some tests of a cmocka program out, from the
 * environment: ZA_TEST_SKIP=PROG:PATTERN[,PROG:PATTERN...] skips the tests
 * of program PROG whose names match PATTERN (fnmatch: * ? [...]).  make san
 * uses it for the brute-force comparisons whose code the other tests run
 * too (Makefile, SAN_SKIP).
 */
#ifndef ZT_SELECT_H
#define ZT_SELECT_H

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>

#include <cmocka.h>

/* Moves the kept tests to the front of tests[0..n) and returns how many;
 * names each skipped one on stdout. */
size_t zt_select(const char *prog, struct CMUnitTest *tests, size_t n);

/* cmocka_run_group_tests over the kept tests of a non-const array. */
#define zt_run_group_tests(prog, tests)                                                            \
    _cmocka_run_group_tests(prog, tests, zt_select(prog, tests, sizeof tests / sizeof tests[0]), \
                            NULL, NULL)

#endif
