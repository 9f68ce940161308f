/* fb_device.h - a Linux framebuffer (/dev/fbN through the fbdev ioctls), or
 * a plain file standing in for one, mapped into memory.  Rows are packed
 * straight into the mapping: there is no off-screen copy of the screen. */
#ifndef FB_DEVICE_H
#define FB_DEVICE_H

#include <stddef.h>
#include <stdint.h>

#include "za_pixel.h"

typedef struct {
    int fd;
    uint8_t *mem;       /* the mapping */
    size_t map_size;
    uint8_t *origin;    /* the visible page's first pixel */
    int width, height;  /* visible pixels */
    int stride;         /* bytes from one row to the next (line_length) */
    za_pixel_format fmt;
} fb_device;

/* Open a framebuffer device: 16, 24 or 32 bits per pixel, packed pixels,
 * true colour, the layout taken from the bitfields it reports.  Returns 0,
 * or -1 with a one-line message in err; nothing is drawn either way. */
int fb_open_device(fb_device *d, const char *path, char *err, size_t errlen);

/* A file standing in for a device of the given geometry (bpp 16: RGB565,
 * 24: RGB888, 32: XRGB8888); it is created or grown to stride * height
 * bytes, never shrunk. */
int fb_open_file(fb_device *d, const char *path, int width, int height, int bpp, int stride,
                 char *err, size_t errlen);

/* Pack n sRGB pixels into row y from column x, clipped to the screen. */
void fb_put_row(fb_device *d, int x, int y, const uint8_t *rgb8, int n);

/* Make sure what was written reaches the file (a device needs nothing). */
void fb_flush(fb_device *d);
void fb_close(fb_device *d);

#endif
