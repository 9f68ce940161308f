/* console.c - see console.h. */
#include "console.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/kd.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>

int fb_console_graphics(fb_console *c, const char *path, char *err, unsigned long errlen)
{
    int mode;
    c->fd = open(path, O_RDWR | O_CLOEXEC);
    if (c->fd < 0) {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    if (ioctl(c->fd, KDGETMODE, &mode) < 0 || ioctl(c->fd, KDSETMODE, KD_GRAPHICS) < 0) {
        snprintf(err, errlen, "%s: not a virtual terminal (KDGETMODE/KDSETMODE: %s)", path, strerror(errno));
        close(c->fd);
        c->fd = -1;
        return -1;
    }
    c->saved_mode = mode;
    return 0;
}

const char *fb_console_restore(fb_console *c)
{
    int ok;
    if (c->fd < 0)
        return NULL;
    ok = ioctl(c->fd, KDSETMODE, c->saved_mode) == 0;
    close(c->fd);
    c->fd = ok ? -1 : -2;
    if (!ok)
        return NULL;
    return c->saved_mode == KD_TEXT ? "text" : "graphics";
}
