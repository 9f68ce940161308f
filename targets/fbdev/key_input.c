/* key_input.c - terminal keys: the byte decoder and the raw tty mode. */
#include "key_input.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

enum { PLAIN, ESC, CSI, SS3 };

void fb_key_decoder_init(fb_key_decoder *d)
{
    d->state = PLAIN;
}

static fb_action plain_key(unsigned char c)
{
    switch (c) {
    case 'n': case ']': return FB_ACT_NEXT;
    case 'b': case '[': return FB_ACT_PREV;
    case '+': case '=': return FB_ACT_INC;
    case '-': case '_': return FB_ACT_DEC;
    case 'a': case ',': return FB_ACT_ORBIT_LEFT;
    case 'd': case '.': return FB_ACT_ORBIT_RIGHT;
    case ' ': case 'p': return FB_ACT_PAINT;
    case 'q': return FB_ACT_QUIT;
    default: return FB_ACT_NONE;
    }
}

static fb_action arrow_key(unsigned char c)
{
    switch (c) {
    case 'A': return FB_ACT_INC;   /* up */
    case 'B': return FB_ACT_DEC;   /* down */
    case 'C': return FB_ACT_NEXT;  /* right */
    case 'D': return FB_ACT_PREV;  /* left */
    default: return FB_ACT_NONE;
    }
}

fb_action fb_key_decoder_feed(fb_key_decoder *d, unsigned char c)
{
    switch (d->state) {
    case ESC:
        if (c == '[') {
            d->state = CSI;
            return FB_ACT_NONE;
        }
        if (c == 'O') {  /* arrows in the terminal's application cursor mode */
            d->state = SS3;
            return FB_ACT_NONE;
        }
        break;  /* a lone ESC: dropped, c is a key of its own */
    case CSI:
        /* ESC [ params... final: parameters and intermediates 0x20..0x3f
         * are skipped (so ctrl-arrow still moves), a final 0x40..0x7e ends it. */
        if (c >= 0x20 && c <= 0x3f)
            return FB_ACT_NONE;
        if (c >= 0x40 && c <= 0x7e) {
            d->state = PLAIN;
            return arrow_key(c);
        }
        break;  /* a broken sequence: c starts afresh */
    case SS3:
        d->state = PLAIN;
        return arrow_key(c);
    default:
        break;
    }
    d->state = PLAIN;
    if (c == 0x1b) {
        d->state = ESC;
        return FB_ACT_NONE;
    }
    return plain_key(c);
}

int fb_key_tty_raw(fb_key_tty *t, int fd, char *err, size_t errlen)
{
    struct termios raw;

    t->fd = -1;
    if (!isatty(fd))
        return 0;  /* a pipe or a file of scripted keys: read as is */
    if (tcgetattr(fd, &t->saved) != 0) {
        snprintf(err, errlen, "keys: tcgetattr: %s", strerror(errno));
        return -1;
    }
    raw = t->saved;
    /* Keys arrive one at a time and unechoed; ISIG stays so ^C still stops the program. */
    raw.c_lflag &= ~(tcflag_t)(ICANON | ECHO | ECHONL);
    raw.c_cc[VMIN] = 1;
    raw.c_cc[VTIME] = 0;
    if (tcsetattr(fd, TCSANOW, &raw) != 0) {
        snprintf(err, errlen, "keys: tcsetattr: %s", strerror(errno));
        return -1;
    }
    t->fd = fd;
    return 0;
}

void fb_key_tty_restore(fb_key_tty *t)
{
    if (t->fd >= 0) {
        tcsetattr(t->fd, TCSANOW, &t->saved);
        t->fd = -1;
    }
}
