/* gpio_buttons.h - buttons on GPIO lines through libgpiod v1 edge events. */
#ifndef FB_GPIO_BUTTONS_H
#define FB_GPIO_BUTTONS_H

#include <poll.h>
#include <stddef.h>

#include "board_config.h"

typedef struct fb_gpio fb_gpio;

/* Open cfg->chip and request every configured line for both-edge events
 * (consumer "zalpha-fb", cfg's bias and active-low).  NULL with a one-line
 * message in err on failure. */
fb_gpio *fb_gpio_open(const fb_board_config *cfg, char *err, size_t errlen);
/* Fill pfd[0..] with the lines' event fds (at most max); returns how many. */
int fb_gpio_pollfds(const fb_gpio *g, struct pollfd *pfd, int max);
/* Read one pending event of line i (the i-th pollfd).  Returns 1 with *act
 * set when it is a press, 0 when it is not (a release, a bounce), -1 on an
 * error with a message in err (errno EINTR: interrupted, no message). */
int fb_gpio_read(fb_gpio *g, int i, fb_action *act, char *err, size_t errlen);
void fb_gpio_close(fb_gpio *g);

/* Debounce state of one line. */
typedef struct {
    int seen;           /* an edge was seen */
    long long last_ns;  /* its timestamp */
} fb_button_state;

/* Decide whether one edge is a press: the edge that makes the line active
 * (active = 1), at least debounce_ms after the line's previous edge of either
 * kind.  Measuring from any edge drops the bounce of a release as well as
 * that of a press.  t_ns is the event's timestamp. */
int fb_button_edge(fb_button_state *s, int active, long long t_ns, int debounce_ms);

#endif
