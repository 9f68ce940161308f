/* shadow_option.h - `--shadow MODE`, spelt the same in every program:
 * soft | fossum | hard | reference | reference=K, K = 1..ZA_REFERENCE_MAX
 * in plain decimal digits. */
#ifndef ZX_SHADOW_OPTION_H
#define ZX_SHADOW_OPTION_H

#include <stddef.h>

#include "zalpha.h"

/* 0 with o->shadow (and o->reference_samples) set, or -1. */
int shadow_option_parse(const char *v, za_options *o);

/* The mode as --shadow spells it (reference=K with its K); buf holds it
 * when it needs one. */
const char *shadow_option_name(const za_options *o, char *buf, size_t n);

#endif
