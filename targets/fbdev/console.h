/* console.h - keeps the kernel's text console off the picture: the virtual
 * terminal goes to KD_GRAPHICS while zalpha-fb draws and back to the mode it
 * had on every exit path. */
#ifndef FB_CONSOLE_H
#define FB_CONSOLE_H

typedef struct {
    int fd;         /* -1: not managing a console; -2: restoring it failed */
    int saved_mode; /* KD_TEXT or KD_GRAPHICS, as found */
} fb_console;

/* Switch `path` (e.g. /dev/tty0) to graphics mode.  Returns 0, or -1 with
 * a message in err when it is not a virtual terminal or cannot be switched. */
int fb_console_graphics(fb_console *c, const char *path, char *err, unsigned long errlen);
/* Put the saved mode back; returns that mode's name ("text" or "graphics"),
 * or NULL when nothing was managed or the ioctl failed (then fd is -2). */
const char *fb_console_restore(fb_console *c);

#endif
