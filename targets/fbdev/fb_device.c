/* fb_device.c - see fb_device.h. */
#include "fb_device.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/fb.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

static void fail(char *err, size_t n, const char *path, const char *what)
{
    snprintf(err, n, "%s: %s", path, what);
}

static int map(fb_device *d, const char *path, char *err, size_t n)
{
    void *m = mmap(NULL, d->map_size, PROT_READ | PROT_WRITE, MAP_SHARED, d->fd, 0);
    if (m == MAP_FAILED) {
        snprintf(err, n, "%s: mmap: %s", path, strerror(errno));
        return -1;
    }
    d->mem = m;
    return 0;
}

static za_bitfield field(const struct fb_bitfield *b)
{
    za_bitfield f;
    f.offset = (uint8_t)(b->offset > 255 ? 255 : b->offset);
    f.length = (uint8_t)(b->length > 255 ? 255 : b->length);
    return f;
}

int fb_open_device(fb_device *d, const char *path, char *err, size_t errlen)
{
    struct fb_var_screeninfo var;
    struct fb_fix_screeninfo fix;
    char what[160];
    memset(d, 0, sizeof *d);
    d->fd = open(path, O_RDWR | O_CLOEXEC);
    if (d->fd < 0) {
        fail(err, errlen, path, strerror(errno));
        return -1;
    }
    if (ioctl(d->fd, FBIOGET_FSCREENINFO, &fix) < 0 || ioctl(d->fd, FBIOGET_VSCREENINFO, &var) < 0) {
        fail(err, errlen, path, "not a framebuffer device (FBIOGET_*SCREENINFO failed)");
        goto bad;
    }
    /* direct colour would need an identity colour map loaded first */
    if (fix.type != FB_TYPE_PACKED_PIXELS || fix.visual != FB_VISUAL_TRUECOLOR) {
        snprintf(what, sizeof what, "unsupported framebuffer: type %u visual %u (need packed-pixel true colour)",
                 fix.type, fix.visual);
        fail(err, errlen, path, what);
        goto bad;
    }
    if (var.bits_per_pixel != 16 && var.bits_per_pixel != 24 && var.bits_per_pixel != 32) {
        snprintf(what, sizeof what, "unsupported framebuffer: %u bits per pixel (need 16, 24 or 32)",
                 var.bits_per_pixel);
        fail(err, errlen, path, what);
        goto bad;
    }
    d->fmt.bytes_per_pixel = (int)var.bits_per_pixel / 8;
    d->fmt.r = field(&var.red), d->fmt.g = field(&var.green), d->fmt.b = field(&var.blue);
    d->fmt.a = field(&var.transp);
    if (var.red.msb_right || var.green.msb_right || var.blue.msb_right ||
        za_pixel_format_check(&d->fmt) != ZA_OK) {
        snprintf(what, sizeof what, "unsupported pixel layout: red %u:%u green %u:%u blue %u:%u",
                 var.red.offset, var.red.length, var.green.offset, var.green.length, var.blue.offset,
                 var.blue.length);
        fail(err, errlen, path, what);
        goto bad;
    }
    d->width = (int)var.xres, d->height = (int)var.yres, d->stride = (int)fix.line_length;
    d->map_size = fix.smem_len;
    if ((size_t)(var.yoffset + var.yres) * fix.line_length > fix.smem_len ||
        (var.xoffset + var.xres) * (var.bits_per_pixel / 8) > fix.line_length) {
        fail(err, errlen, path, "the visible area lies outside the framebuffer memory");
        goto bad;
    }
    if (map(d, path, err, errlen) < 0)
        goto bad;
    d->origin = d->mem + (size_t)var.yoffset * fix.line_length + (size_t)var.xoffset * (var.bits_per_pixel / 8);
    return 0;
bad:
    close(d->fd);
    d->fd = -1;
    return -1;
}

int fb_open_file(fb_device *d, const char *path, int width, int height, int bpp, int stride,
                 char *err, size_t errlen)
{
    struct stat st;
    memset(d, 0, sizeof *d);
    d->fd = -1;
    if (width < 1 || height < 1 || width > 16384 || height > 16384) {
        fail(err, errlen, path, "--fb-file: width and height must be 1..16384");
        return -1;
    }
    if (bpp == 16)
        d->fmt = za_format_rgb565;
    else if (bpp == 24)
        d->fmt = za_format_rgb888;
    else if (bpp == 32)
        d->fmt = za_format_xrgb8888;
    else {
        fail(err, errlen, path, "--fb-file: bits per pixel must be 16, 24 or 32");
        return -1;
    }
    if (stride < width * d->fmt.bytes_per_pixel || stride > 65536 * 4) {
        fail(err, errlen, path, "--fb-file: the stride must hold a row (W * BPP / 8 .. 262144 bytes)");
        return -1;
    }
    d->width = width, d->height = height, d->stride = stride;
    d->map_size = (size_t)stride * (size_t)height;
    d->fd = open(path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (d->fd < 0 || fstat(d->fd, &st) < 0) {
        fail(err, errlen, path, strerror(errno));
        goto bad;
    }
    if ((size_t)st.st_size < d->map_size && ftruncate(d->fd, (off_t)d->map_size) < 0) {
        fail(err, errlen, path, strerror(errno));
        goto bad;
    }
    if (map(d, path, err, errlen) < 0)
        goto bad;
    d->origin = d->mem;
    return 0;
bad:
    if (d->fd >= 0)
        close(d->fd);
    d->fd = -1;
    return -1;
}

void fb_put_row(fb_device *d, int x, int y, const uint8_t *rgb8, int n)
{
    if (y < 0 || y >= d->height)
        return;
    if (x < 0) {
        rgb8 += 3 * (size_t)-x, n += x, x = 0;
    }
    if (x + n > d->width)
        n = d->width - x;
    if (n <= 0)
        return;
    za_pack_row(&d->fmt, rgb8, n, x, y,
                d->origin + (size_t)y * (size_t)d->stride + (size_t)x * (size_t)d->fmt.bytes_per_pixel);
}

void fb_flush(fb_device *d)
{
    if (d->mem)
        msync(d->mem, d->map_size, MS_SYNC);
}

void fb_close(fb_device *d)
{
    if (d->mem)
        munmap(d->mem, d->map_size);
    if (d->fd >= 0)
        close(d->fd);
    d->mem = NULL;
    d->fd = -1;
}
