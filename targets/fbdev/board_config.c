/* board_config.c - board config files and command-line assignments. */
#include "board_config.h"

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_LINE 256

static const char *const bias_names[] = { "as-is", "pull-up", "pull-down", "disable" };

const char *fb_bias_name(fb_bias b)
{
    return (unsigned)b < sizeof bias_names / sizeof bias_names[0] ? bias_names[b] : "?";
}

void fb_board_config_default(fb_board_config *c)
{
    int a;

    memset(c, 0, sizeof *c);
    strcpy(c->chip, "gpiochip0");
    for (a = 0; a < FB_ACT_COUNT; a++)
        c->line[a] = -1;
    /* BCM numbers on the 40-pin header: pins 29 31 33 35 37 40 38 36. */
    c->line[FB_ACT_NEXT] = 5;
    c->line[FB_ACT_PREV] = 6;
    c->line[FB_ACT_INC] = 13;
    c->line[FB_ACT_DEC] = 19;
    c->line[FB_ACT_ORBIT_LEFT] = 26;
    c->line[FB_ACT_ORBIT_RIGHT] = 21;
    c->line[FB_ACT_PAINT] = 20;
    c->line[FB_ACT_QUIT] = 16;
    c->active_low = 1;
    c->bias = FB_BIAS_PULL_UP;
    c->debounce_ms = 30;
}

/* A whole decimal integer (clamped to long); 0, or -1 if s is not one. */
static int parse_long(const char *s, long *out)
{
    char *end;

    errno = 0;
    *out = strtol(s, &end, 10);
    return end == s || *end != '\0' ? -1 : 0;
}

/* A whole decimal integer in [lo, hi]; 0, or -1 if it is not one. */
static int parse_int(const char *s, long lo, long hi, int *out)
{
    long v;

    if (parse_long(s, &v) != 0 || v < lo || v > hi)
        return -1;
    *out = (int)v;
    return 0;
}

/* Apply key = val to c; 0, or -1 with the message in msg. */
static int apply(fb_board_config *c, const char *key, const char *val, char *msg, size_t n)
{
    int a = fb_action_from_name(key), v, b;
    long l;

    if (a > 0) {
        /* Any integer parses first, so "2000" reads as out of range, not as garbage. */
        if (strcmp(val, "none") == 0) {
            l = -1;
        } else if (parse_long(val, &l) != 0) {
            snprintf(msg, n, "bad number '%s' for %s", val, key);
            return -1;
        } else if (l != -1 && (l < 0 || l > FB_MAX_OFFSET)) {
            snprintf(msg, n, "offset %s for %s out of 0..%d (-1: no button)", val, key, FB_MAX_OFFSET);
            return -1;
        }
        v = (int)l;
        if (v >= 0) {
            for (b = 1; b < FB_ACT_COUNT; b++) {
                if (b != a && c->line[b] == v) {
                    snprintf(msg, n, "offset %d for %s already used by %s", v, key,
                             fb_action_name((fb_action)b));
                    return -1;
                }
            }
        }
        c->line[a] = v;
    } else if (strcmp(key, "chip") == 0) {
        if (strlen(val) >= sizeof c->chip) {
            snprintf(msg, n, "chip '%.20s...' too long (at most %u characters)", val,
                     (unsigned)sizeof c->chip - 1);
            return -1;
        }
        strcpy(c->chip, val);
    } else if (strcmp(key, "active_low") == 0) {
        if (parse_int(val, 0, 1, &v) != 0) {
            snprintf(msg, n, "bad active_low '%s' (0 or 1)", val);
            return -1;
        }
        c->active_low = v;
    } else if (strcmp(key, "bias") == 0) {
        for (b = 0; b < 4 && strcmp(val, bias_names[b]) != 0; b++)
            ;
        if (b == 4) {
            snprintf(msg, n, "bad bias '%s' (as-is, pull-up, pull-down or disable)", val);
            return -1;
        }
        c->bias = (fb_bias)b;
    } else if (strcmp(key, "debounce_ms") == 0) {
        if (parse_int(val, 0, FB_MAX_DEBOUNCE_MS, &v) != 0) {
            snprintf(msg, n, "bad number '%s' for debounce_ms (0..%d)", val, FB_MAX_DEBOUNCE_MS);
            return -1;
        }
        c->debounce_ms = v;
    } else {
        snprintf(msg, n, "unknown setting '%s'", key);
        return -1;
    }
    return 0;
}

/* Split "key value", "key=value" or "key = value" (a '#' ends the text) in
 * place and apply it.  Returns 1 if applied, 0 for a blank line, -1 on error. */
static int parse_setting(fb_board_config *c, char *s, char *msg, size_t n)
{
    char *key, *val, *p;

    if ((p = strchr(s, '#')) != NULL)
        *p = '\0';
    for (p = s + strlen(s); p > s && isspace((unsigned char)p[-1]); p--)
        ;
    *p = '\0';  /* trailing blanks and the newline */
    while (isspace((unsigned char)*s))
        s++;
    if (*s == '\0')
        return 0;
    key = s;
    while (*s && !isspace((unsigned char)*s) && *s != '=')
        s++;
    p = s;  /* the key's end */
    while (isspace((unsigned char)*s))
        s++;
    if (*s == '=')
        s++;
    while (isspace((unsigned char)*s))
        s++;
    *p = '\0';
    if (*key == '\0') {
        snprintf(msg, n, "missing setting name before '='");
        return -1;
    }
    val = s;
    while (*s && !isspace((unsigned char)*s))
        s++;
    p = s;
    while (isspace((unsigned char)*s))
        s++;
    *p = '\0';
    if (*val == '\0') {
        snprintf(msg, n, "missing value for '%s'", key);
        return -1;
    }
    if (*s != '\0') {
        snprintf(msg, n, "extra text after %s %s: '%s'", key, val, s);
        return -1;
    }
    return apply(c, key, val, msg, n) == 0 ? 1 : -1;
}

int fb_board_config_set(fb_board_config *c, const char *assignment, char *err, size_t errlen)
{
    char buf[MAX_LINE];
    fb_board_config t = *c;  /* *c stays as it was on an error */

    if (strlen(assignment) >= sizeof buf) {
        snprintf(err, errlen, "setting too long: '%.20s...'", assignment);
        return -1;
    }
    strcpy(buf, assignment);
    switch (parse_setting(&t, buf, err, errlen)) {
    case 1:
        *c = t;
        return 0;
    case 0:
        snprintf(err, errlen, "empty setting");
        return -1;
    default:
        return -1;
    }
}

int fb_board_config_load(fb_board_config *c, const char *path, char *err, size_t errlen)
{
    char buf[MAX_LINE + 2], msg[200];
    fb_board_config t;
    FILE *f;
    int lineno = 0, a;
    size_t len;

    f = fopen(path, "r");
    if (f == NULL) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    /* A file names all of its board's buttons. */
    fb_board_config_default(&t);
    for (a = 0; a < FB_ACT_COUNT; a++)
        t.line[a] = -1;
    while (fgets(buf, sizeof buf, f) != NULL) {
        lineno++;
        len = strlen(buf);
        if (len > MAX_LINE && buf[len - 1] != '\n') {
            snprintf(err, errlen, "%s:%d: line longer than %d characters", path, lineno, MAX_LINE);
            fclose(f);
            return -1;
        }
        if (parse_setting(&t, buf, msg, sizeof msg) < 0) {
            snprintf(err, errlen, "%s:%d: %s", path, lineno, msg);
            fclose(f);
            return -1;
        }
    }
    if (ferror(f)) {
        snprintf(err, errlen, "%s: read error", path);
        fclose(f);
        return -1;
    }
    fclose(f);
    *c = t;
    return 0;
}
