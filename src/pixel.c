/* pixel.c - linear light to packed device pixels (see za_pixel.h). */
#include "za_pixel.h"

#include "srgb_table.h"

const za_pixel_format za_format_rgb565 = {2, {11, 5}, {5, 6}, {0, 5}, {0, 0}};
const za_pixel_format za_format_rgb888 = {3, {16, 8}, {8, 8}, {0, 8}, {0, 0}};
const za_pixel_format za_format_xrgb8888 = {4, {16, 8}, {8, 8}, {0, 8}, {0, 0}};

uint8_t za_srgb8(za_q3_13 linear)
{
    /* the number of thresholds <= linear: a binary search by steps of 128,
     * 64, ..., 1, which sum to the table's 255 entries, so every probe lies
     * inside it and each step is a compare and an add, no branch */
    unsigned n = 0;
    if (linear < za_srgb_threshold_q3_13[0])
        return 0; /* black: where nothing is seen */
    for (unsigned step = 128; step > 0; step >>= 1)
        n += za_srgb_threshold_q3_13[n + step - 1] <= linear ? step : 0;
    return (uint8_t)n;
}

/* The classic recursive Bayer matrix: every 2x2, 4x4 and 8x8 block spreads
 * its thresholds evenly. */
static const uint8_t bayer8[8][8] = {
    {0, 32, 8, 40, 2, 34, 10, 42},  {48, 16, 56, 24, 50, 18, 58, 26},
    {12, 44, 4, 36, 14, 46, 6, 38}, {60, 28, 52, 20, 62, 30, 54, 22},
    {3, 35, 11, 43, 1, 33, 9, 41},  {51, 19, 59, 27, 49, 17, 57, 25},
    {15, 47, 7, 39, 13, 45, 5, 37}, {63, 31, 55, 23, 61, 29, 53, 21},
};

unsigned za_dither(uint8_t code, unsigned bits, int x, int y)
{
    unsigned top = (1u << bits) - 1, b;
    if (bits >= 8)
        return code;
    /* floor(v + (2b + 1) / 128) with v = code * top / 255: the offset lies
     * strictly inside (0, 1), so the result is floor(v) or floor(v) + 1. */
    b = bayer8[(unsigned)y & 7][(unsigned)x & 7];
    return (code * top * 128u + (2 * b + 1) * 255u) / (255u * 128u);
}

static int field_ok(za_bitfield f, int bits, int colour)
{
    if (f.length == 0)
        return !colour;
    return f.length <= 8 && f.offset + f.length <= bits;
}

static uint32_t field_mask(za_bitfield f)
{
    return f.length ? ((1u << f.length) - 1) << f.offset : 0;
}

za_status za_pixel_format_check(const za_pixel_format *f)
{
    int bits = 8 * f->bytes_per_pixel;
    uint32_t m[4];
    if (f->bytes_per_pixel < 2 || f->bytes_per_pixel > 4)
        return ZA_ERR_RANGE;
    if (!field_ok(f->r, bits, 1) || !field_ok(f->g, bits, 1) || !field_ok(f->b, bits, 1) ||
        !field_ok(f->a, bits, 0))
        return ZA_ERR_RANGE;
    m[0] = field_mask(f->r), m[1] = field_mask(f->g), m[2] = field_mask(f->b), m[3] = field_mask(f->a);
    for (int i = 0; i < 4; i++)
        for (int j = i + 1; j < 4; j++)
            if (m[i] & m[j])
                return ZA_ERR_RANGE;
    return ZA_OK;
}

void za_pack_row(const za_pixel_format *f, const uint8_t *rgb8, int n, int x, int y, uint8_t *dst)
{
    uint32_t opaque = field_mask(f->a);
    for (int i = 0; i < n; i++, x++, rgb8 += 3) {
        uint32_t p = opaque;
        p |= (uint32_t)za_dither(rgb8[0], f->r.length, x, y) << f->r.offset;
        p |= (uint32_t)za_dither(rgb8[1], f->g.length, x, y) << f->g.offset;
        p |= (uint32_t)za_dither(rgb8[2], f->b.length, x, y) << f->b.offset;
        for (int k = 0; k < f->bytes_per_pixel; k++)
            *dst++ = (uint8_t)(p >> (8 * k)); /* little-endian */
    }
}

void za_scanline_srgb8(const za_scanline *line, uint8_t *rgb8)
{
    for (int i = 0; i < line->width; i++) {
        *rgb8++ = za_srgb8(line->r[i]);
        *rgb8++ = za_srgb8(line->g[i]);
        *rgb8++ = za_srgb8(line->b[i]);
    }
}

void za_scanline_span(const za_scanline *line, int *lo, int *hi)
{
    int ok = line->zero_left >= 0 && line->zero_right >= 0 && line->zero_left <= line->width - line->zero_right;
    *lo = ok ? line->zero_left : 0;
    *hi = ok ? line->width - line->zero_right : line->width;
}
