/* key_input.h - terminal keys: bytes to actions, and the raw tty mode. */
#ifndef FB_KEY_INPUT_H
#define FB_KEY_INPUT_H

#include <stddef.h>
#include <termios.h>

#include "fb_action.h"

/* Byte-at-a-time decoder; its state carries an escape sequence across reads. */
typedef struct {
    int state;  /* 0 plain, 1 after ESC, 2 inside ESC [ ..., 3 after ESC O */
} fb_key_decoder;

void fb_key_decoder_init(fb_key_decoder *d);
/* Feed one byte; returns the action it completes, or FB_ACT_NONE.
 *   n ]  next      b [  prev      + =  inc      - _  dec
 *   a ,  left      d .  right     space p  paint   q  quit
 *   arrows (ESC [ A/B/C/D, also ESC O A..D): up inc, down dec, right next,
 *   left prev.  Other escape sequences, a lone ESC and every other byte are
 *   ignored. */
fb_action fb_key_decoder_feed(fb_key_decoder *d, unsigned char byte);

/* The terminal's mode, saved to be restored. */
typedef struct {
    int fd;       /* -1: nothing to restore */
    struct termios saved;
} fb_key_tty;

/* If fd is a tty, switch it to non-canonical, no-echo input (signals stay
 * on) and remember the old mode in *t; otherwise leave it alone.  Returns
 * 0, or -1 with a message in err. */
int fb_key_tty_raw(fb_key_tty *t, int fd, char *err, size_t errlen);
void fb_key_tty_restore(fb_key_tty *t);

#endif
