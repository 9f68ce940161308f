/* select.c - see select.h. */
#include <fnmatch.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "select.h"

/* Whether ZA_TEST_SKIP names test `name` of program `prog`. */
static int skipped(const char *prog, const char *name)
{
    const char *s = getenv("ZA_TEST_SKIP");
    size_t lp = strlen(prog);
    while (s && *s) {
        const char *end = strchr(s, ',');
        size_t n = end ? (size_t)(end - s) : strlen(s);
        char pat[256];
        if (n > lp && n - lp - 1 < sizeof pat && !strncmp(s, prog, lp) && s[lp] == ':') {
            memcpy(pat, s + lp + 1, n - lp - 1);
            pat[n - lp - 1] = '\0';
            if (fnmatch(pat, name, 0) == 0)
                return 1;
        }
        s = end ? end + 1 : NULL;
    }
    return 0;
}

size_t zt_select(const char *prog, struct CMUnitTest *tests, size_t n)
{
    size_t kept = 0;
    for (size_t i = 0; i < n; i++) {
        if (skipped(prog, tests[i].name))
            printf("[ SKIPPED  ] %s (ZA_TEST_SKIP)\n", tests[i].name);
        else
            tests[kept++] = tests[i];
    }
    return kept;
}
