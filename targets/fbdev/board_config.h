/* board_config.h - which GPIO lines are the buttons of zalpha-fb.
 *
 * File format (boards/rpi.conf documents it): one "key value" per line
 * ("key=value" also works), '#' starts a comment:
 *   chip NAME|PATH|LABEL   active_low 0|1   bias as-is|pull-up|pull-down|disable
 *   debounce_ms N   next|prev|inc|dec|left|right|paint|quit OFFSET|-1|none */
#ifndef FB_BOARD_CONFIG_H
#define FB_BOARD_CONFIG_H

#include <stddef.h>

#include "fb_action.h"

#define FB_MAX_OFFSET 1023     /* line offsets are 0..FB_MAX_OFFSET */
#define FB_MAX_DEBOUNCE_MS 10000

typedef enum { FB_BIAS_AS_IS, FB_BIAS_PULL_UP, FB_BIAS_PULL_DOWN, FB_BIAS_DISABLE } fb_bias;

typedef struct {
    char chip[64];            /* chip name ("gpiochip0"), path ("/dev/gpiochip0") or label
                                 ("pinctrl-rp1"); default "gpiochip0" */
    int line[FB_ACT_COUNT];   /* line offset per action, -1 = no button (index by fb_action;
                                 line[FB_ACT_NONE] is always -1) */
    int active_low;           /* 1: a press pulls the line low (button to ground) */
    fb_bias bias;
    int debounce_ms;          /* presses closer than this to the line's previous edge are
                                 dropped; default 30 */
} fb_board_config;

/* The Raspberry Pi defaults (boards/rpi.conf): gpiochip0, next 5, prev 6,
 * inc 13, dec 19, left 26, right 21, paint 20, quit 16, active_low 1,
 * bias pull-up, debounce_ms 30. */
void fb_board_config_default(fb_board_config *c);

/* Read a config file into *c.  A file describes a whole board: it starts
 * from the defaults with every button removed, so an action the file does
 * not name has no button.  On error returns -1 with "path:line: message" in
 * err (unknown setting, bad number, offset out of 0..1023, offset already
 * used by another action, ...) and leaves *c unchanged; 0 on success. */
int fb_board_config_load(fb_board_config *c, const char *path, char *err, size_t errlen);

/* Apply one command-line assignment ("paint=3", "chip=gpiochip1",
 * "active_low=0", "quit=-1") on top of *c; same messages without path:line.
 * Returns 0, or -1 with *c unchanged. */
int fb_board_config_set(fb_board_config *c, const char *assignment, char *err, size_t errlen);

/* "as-is", "pull-up", "pull-down", "disable". */
const char *fb_bias_name(fb_bias b);

#endif
