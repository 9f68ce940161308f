/* shadow_option.c - see shadow_option.h. */
#include "shadow_option.h"

#include <stdio.h>
#include <string.h>

int shadow_option_parse(const char *v, za_options *o)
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

const char *shadow_option_name(const za_options *o, char *buf, size_t n)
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
