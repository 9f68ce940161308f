/* input.h - the buttons and keys of zalpha-fb, as a stream of actions.
 *
 * GPIO buttons (libgpiod v1, edge events) and terminal keys are polled
 * together; fb_input_next hands out one action at a time. */
#ifndef FB_INPUT_H
#define FB_INPUT_H

#include <stddef.h>

#include "fb_action.h"
#include "board_config.h"

typedef struct fb_input fb_input;

/* Open the inputs: GPIO buttons when cfg != NULL, terminal keys when
 * key_fd >= 0 (both may be on; poll() waits on all of them; with neither,
 * fb_input_next reports end of input at once).  A tty key_fd is put in raw
 * (non-canonical, no echo; ^C still signals) mode and restored by
 * fb_input_close; a non-tty fd (a pipe or file of scripted key presses) is
 * read as is.  key_fd stays the caller's: it is not closed.
 * Returns NULL with a one-line message in err on failure, e.g.
 *   "gpiochip7: no such GPIO chip"
 *   "gpiochip0: line 40: no such line (chip has 8)"
 *   "gpiochip0 line 3: busy (used by gpio_keys)"
 *   "gpiochip0: permission denied (...)" */
fb_input *fb_input_open(const fb_board_config *cfg, int key_fd, char *err, size_t errlen);

/* Wait at most timeout_ms (-1: forever) for the next action.  Returns 1
 * with *act set; 0 on timeout or when a signal interrupted the wait
 * (EINTR; the caller checks its own stop flag); -1 at end of input (key_fd
 * reached EOF and there is no GPIO); -2 on an error (message in err). */
int fb_input_next(fb_input *in, int timeout_ms, fb_action *act, char *err, size_t errlen);

/* Also wake on fd (e.g. the read end of a pipe a signal handler writes
 * to): once it is readable, fb_input_next returns 0 at once, as for a
 * signal, and keeps doing so.  Closes the window between checking a stop
 * flag and waiting.  -1 turns it off. */
void fb_input_wake_on(fb_input *in, int fd);

/* Forget what arrived so far: queued actions, GPIO edges waiting in the
 * kernel, keys typed on a terminal (a pipe of scripted keys is kept: a
 * script means every key). */
void fb_input_drain(fb_input *in);

/* Releases the lines, closes the chip, restores the terminal; NULL is a no-op. */
void fb_input_close(fb_input *in);

#endif
