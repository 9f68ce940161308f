/* cli_option.c - see cli_option.h. */
#include "cli_option.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int cli_shadow_parse(const char *v, za_options *o)
{
    if (!strcmp(v, "soft")) {
        o->shadow = ZA_SHADOW_SOFT;
    } else if (!strcmp(v, "fossum")) {
        o->shadow = ZA_SHADOW_FOSSUM;
    } else if (!strcmp(v, "hard")) {
        o->shadow = ZA_SHADOW_HARD;
    } else if (!strcmp(v, "reference")) {
        o->shadow = ZA_SHADOW_REFERENCE;
        o->reference_samples = ZA_REFERENCE_DEFAULT;
    } else if (!strncmp(v, "reference=", 10)) {
        const char *d = v + 10;
        long k = 0;
        if (!*d)
            return -1;
        for (; *d; d++) {
            if (*d < '0' || *d > '9')
                return -1;
            k = k * 10 + (*d - '0');
            if (k > ZA_REFERENCE_MAX)
                return -1;
        }
        if (k < 1)
            return -1;
        o->shadow = ZA_SHADOW_REFERENCE;
        o->reference_samples = (int)k;
    } else {
        return -1;
    }
    return 0;
}

const char *cli_shadow_name(const za_options *o, char *buf, size_t n)
{
    switch (o->shadow) {
    case ZA_SHADOW_SOFT:
        return "soft";
    case ZA_SHADOW_FOSSUM:
        return "fossum";
    case ZA_SHADOW_HARD:
        return "hard";
    case ZA_SHADOW_REFERENCE:
        snprintf(buf, n, "reference=%d", o->reference_samples);
        return buf;
    }
    return "?";
}

int cli_bias_parse(const char *v, za_options *o)
{
    if (!strcmp(v, "tan"))
        o->bias = ZA_BIAS_TAN;
    else if (!strcmp(v, "const"))
        o->bias = ZA_BIAS_CONST;
    else
        return -1;
    return 0;
}

int cli_option_value(const char *arg, const char *name, const char *next, const char **v)
{
    size_t n = strlen(name);
    if (strncmp(arg, name, n) != 0 || (arg[n] != '\0' && arg[n] != '='))
        return 0;
    *v = arg[n] == '=' ? arg + n + 1 : next;
    return arg[n] == '=' ? 1 : 2;
}

int cli_int_parse(const char *s, long lo, long hi, int *v)
{
    char *end;
    long x;
    errno = 0;
    x = strtol(s, &end, 10);
    if (errno || end == s || *end || x < lo || x > hi)
        return -1;
    *v = (int)x;
    return 0;
}
