/* cli_option.h - option values spelt the same in every program (zalpha,
 * zalpha-raw, zalpha-fb). */
#ifndef ZX_CLI_OPTION_H
#define ZX_CLI_OPTION_H

#include <stddef.h>

#include "zalpha.h"

/* --shadow: soft | fossum | hard | reference | reference=K, K =
 * 1..ZA_REFERENCE_MAX in plain decimal digits.  0 with o->shadow (and
 * o->reference_samples) set, or -1. */
int cli_shadow_parse(const char *v, za_options *o);

/* The mode as --shadow spells it (reference=K with its K); buf holds it
 * when it needs one. */
const char *cli_shadow_name(const za_options *o, char *buf, size_t n);

/* --bias: tan | const.  0 with o->bias set, or -1. */
int cli_bias_parse(const char *v, za_options *o);

/* Whether arg is option `name` with a value, as "--name VALUE" or
 * "--name=VALUE": 0 when it is not; else the number of arguments it takes
 * (1: =VALUE, 2: VALUE is next, which may be NULL when missing), with *v
 * the value or NULL. */
int cli_option_value(const char *arg, const char *name, const char *next, const char **v);

/* A whole decimal number in lo..hi.  0 with *v set, or -1. */
int cli_int_parse(const char *s, long lo, long hi, int *v);

#endif
