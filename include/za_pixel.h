/* za_pixel.h - linear light to device pixels: sRGB encoding and packing
 * into a framebuffer's bitfields, with ordered dithering below 8 bits.
 *
 * Everything here is integer and table-driven, so a board's framebuffer,
 * the host's PNG preview and the tests get the same bytes on every
 * architecture.
 */
#ifndef ZA_PIXEL_H
#define ZA_PIXEL_H

#include "zalpha.h"

/* Nearest 8-bit sRGB code of a linear value (Q3.13, clamped to [0, 1]).
 * The decision thresholds are the exact sRGB decodes of (k + 0.5) / 255;
 * a value exactly on one rounds up. */
uint8_t za_srgb8(za_q3_13 linear);

/* One colour channel's bitfield in a pixel, as fbdev reports it. */
typedef struct {
    uint8_t offset, length; /* length 0: the channel is absent */
} za_bitfield;

/* A packed pixel format: 2, 3 or 4 bytes per pixel, little-endian (the
 * byte order of every board zalpha targets), channels of 1..8 bits. */
typedef struct {
    int bytes_per_pixel;
    za_bitfield r, g, b, a; /* a: set to all ones (opaque) when present */
} za_pixel_format;

/* ZA_OK, or ZA_ERR_RANGE for a format this module cannot pack (bytes per
 * pixel not 2..4, a colour channel of 0 or more than 8 bits, fields that
 * overlap or leave the pixel). */
za_status za_pixel_format_check(const za_pixel_format *f);

/* The common formats. */
extern const za_pixel_format za_format_rgb565;   /* 16 bpp: r 11:5, g 5:6, b 0:5 */
extern const za_pixel_format za_format_rgb888;   /* 24 bpp: r 16, g 8, b 0 */
extern const za_pixel_format za_format_xrgb8888; /* 32 bpp: r 16, g 8, b 0, no alpha */

/* An 8-bit sRGB code reduced to `bits` (1..8) at screen position (x, y):
 * with 8 bits the code itself, below that ordered dithering with an 8x8
 * Bayer matrix.  The result is floor(v) or floor(v) + 1 for the exact
 * v = code * (2^bits - 1) / 255, and exactly v when v is a whole number
 * (black stays black, white stays white). */
unsigned za_dither(uint8_t code, unsigned bits, int x, int y);

/* Pack n sRGB pixels (3 bytes each, r g b) into dst (n * bytes_per_pixel
 * bytes); the first one sits at screen position (x, y). */
void za_pack_row(const za_pixel_format *f, const uint8_t *rgb8, int n, int x, int y, uint8_t *dst);

/* A resolved scanline as 8-bit sRGB over black (its colours are
 * premultiplied by coverage): 3 * line->width bytes. */
void za_scanline_srgb8(const za_scanline *line, uint8_t *rgb8);

/* The entries [*lo, *hi) of a scanline outside which its zero_left and
 * zero_right promise every channel 0 ([0, width) when they promise
 * nothing or are out of range). */
void za_scanline_span(const za_scanline *line, int *lo, int *hi);

#endif
