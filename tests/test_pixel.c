/* test_pixel.c - linear light to device pixels (src/pixel.c):
 *   - za_srgb8 against the sRGB curve in double precision, every Q3.13 value;
 *   - packing into RGB565, RGB888, XRGB8888 and other bitfield layouts,
 *     against hand-computed words;
 *   - ordered dithering stays within one level of the exact value, keeps
 *     black and white exact, and averages to the exact value over the 8x8
 *     matrix.
 * Core only: runs on the host and under qemu-user for the boards.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "za_pixel.h"

static double srgb_encode(double v)
{
    return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

static void test_srgb8_nearest(void **state)
{
    int ties = 0;
    (void)state;
    for (int i = 0; i <= ZA_Q3_13_ONE; i++) {
        double s = 255.0 * srgb_encode((double)i / ZA_Q3_13_ONE);
        int want = (int)floor(s + 0.5), got = za_srgb8((za_q3_13)i);
        if (fabs(s - floor(s) - 0.5) < 1e-9) {
            ties++; /* exactly on a boundary: either neighbour is nearest */
            assert_true(got == want || got == want - 1);
            continue;
        }
        if (got != want)
            fail_msg("Q3.13 %d: sRGB %.6f, got %d, want %d", i, s, got, want);
    }
    assert_int_equal(ties, 0);
    assert_int_equal(za_srgb8(0), 0);
    assert_int_equal(za_srgb8(ZA_Q3_13_ONE), 255);
    assert_int_equal(za_srgb8(ZA_Q3_13_ONE + 1), 255); /* clamped */
    assert_int_equal(za_srgb8(65535), 255);
}

static void pack1(const za_pixel_format *f, uint8_t r, uint8_t g, uint8_t b, uint8_t *out)
{
    uint8_t rgb[3] = {r, g, b};
    za_pack_row(f, rgb, 1, 0, 0, out);
}

static uint32_t word(const uint8_t *p, int n)
{
    uint32_t w = 0;
    for (int i = n - 1; i >= 0; i--)
        w = w << 8 | p[i];
    return w;
}

static void test_pack_formats(void **state)
{
    uint8_t px[4];
    za_pixel_format bgr565 = {2, {0, 5}, {5, 6}, {11, 5}, {0, 0}};
    za_pixel_format argb8888 = {4, {16, 8}, {8, 8}, {0, 8}, {24, 8}};
    za_pixel_format rgb555 = {2, {10, 5}, {5, 5}, {0, 5}, {15, 1}};
    (void)state;
    /* RGB565: values whose 5/6-bit levels are whole numbers need no dither */
    pack1(&za_format_rgb565, 255, 255, 255, px);
    assert_int_equal(word(px, 2), 0xFFFF);
    pack1(&za_format_rgb565, 255, 0, 0, px);
    assert_int_equal(word(px, 2), 0xF800);
    pack1(&za_format_rgb565, 0, 255, 0, px);
    assert_int_equal(word(px, 2), 0x07E0);
    pack1(&za_format_rgb565, 0, 0, 255, px);
    assert_int_equal(word(px, 2), 0x001F);
    pack1(&za_format_rgb565, 0, 0, 0, px);
    assert_int_equal(word(px, 2), 0x0000);
    /* 85 * 63 / 255 = 21 exactly: a whole level, no dither */
    pack1(&za_format_rgb565, 0, 85, 0, px);
    assert_int_equal(word(px, 2), 21u << 5);
    /* mid grey 128: v = 128 * 31 / 255 = 15.56 (red, blue), 128 * 63 / 255 =
     * 31.62 (green); Bayer threshold (2b + 1) / 128 with b = 0 at (0, 0)
     * gives 15 / 31 / 15, with b = 32 at (1, 0) 16 / 32 / 16 */
    {
        uint8_t grey[6] = {128, 128, 128, 128, 128, 128};
        za_pack_row(&za_format_rgb565, grey, 2, 0, 0, px);
        assert_int_equal(word(px, 2), 0x7BEF);
        assert_int_equal(word(px + 2, 2), 0x8410);
    }
    /* little-endian byte order */
    pack1(&za_format_rgb565, 255, 0, 0, px);
    assert_int_equal(px[0], 0x00);
    assert_int_equal(px[1], 0xF8);
    /* 24 and 32 bits: the codes themselves */
    pack1(&za_format_rgb888, 0x12, 0x34, 0x56, px);
    assert_int_equal(px[0], 0x56);
    assert_int_equal(px[1], 0x34);
    assert_int_equal(px[2], 0x12);
    memset(px, 0xAA, sizeof px);
    pack1(&za_format_xrgb8888, 0x12, 0x34, 0x56, px);
    assert_int_equal(word(px, 4), 0x00123456u); /* the X byte is written as 0 */
    pack1(&argb8888, 0x12, 0x34, 0x56, px);
    assert_int_equal(word(px, 4), 0xFF123456u); /* alpha present: opaque */
    pack1(&bgr565, 255, 0, 0, px);
    assert_int_equal(word(px, 2), 0x001F);
    pack1(&rgb555, 0, 0, 255, px);
    assert_int_equal(word(px, 2), 0x801F);
}

static void test_format_check(void **state)
{
    za_pixel_format f = za_format_rgb565;
    (void)state;
    assert_int_equal(za_pixel_format_check(&za_format_rgb565), ZA_OK);
    assert_int_equal(za_pixel_format_check(&za_format_rgb888), ZA_OK);
    assert_int_equal(za_pixel_format_check(&za_format_xrgb8888), ZA_OK);
    f.g.offset = 4; /* overlaps red */
    assert_int_equal(za_pixel_format_check(&f), ZA_ERR_RANGE);
    f = za_format_rgb565;
    f.r.offset = 12; /* leaves the 16-bit pixel */
    assert_int_equal(za_pixel_format_check(&f), ZA_ERR_RANGE);
    f = za_format_xrgb8888;
    f.b.length = 10; /* more than 8 bits */
    f.g.offset = 10;
    assert_int_equal(za_pixel_format_check(&f), ZA_ERR_RANGE);
    f = za_format_rgb888;
    f.bytes_per_pixel = 1;
    assert_int_equal(za_pixel_format_check(&f), ZA_ERR_RANGE);
    f = za_format_rgb565;
    f.g.length = 0; /* a colour channel missing */
    assert_int_equal(za_pixel_format_check(&f), ZA_ERR_RANGE);
}

static void test_dither_bounds(void **state)
{
    (void)state;
    for (unsigned bits = 1; bits <= 8; bits++) {
        unsigned top = (1u << bits) - 1;
        for (int c = 0; c < 256; c++) {
            double v = (double)c * top / 255.0, sum = 0;
            for (int y = 0; y < 8; y++)
                for (int x = 0; x < 8; x++) {
                    unsigned l = za_dither((uint8_t)c, bits, x + 8, y + 16);
                    sum += l;
                    if (l > top || fabs(l - v) >= 1.0)
                        fail_msg("code %d to %u bits at (%d,%d): %u, exact %.4f", c, bits, x, y, l, v);
                    if ((c * top) % 255 == 0 && l != c * top / 255)
                        fail_msg("code %d to %u bits: whole level %u dithered to %u", c, bits,
                                 c * top / 255, l);
                }
            /* the 64 thresholds are (2b + 1) / 128: the mean is within 1/64 */
            if (fabs(sum / 64 - v) > 1.0 / 64 + 1e-12)
                fail_msg("code %d to %u bits: mean %.5f, exact %.5f", c, bits, sum / 64, v);
        }
    }
    /* the matrix repeats every 8 pixels in both directions */
    assert_int_equal(za_dither(100, 5, 3, 5), za_dither(100, 5, 11, 13));
}

static void test_scanline_srgb8(void **state)
{
    za_q3_13 r[3] = {0, ZA_Q3_13_ONE / 2, ZA_Q3_13_ONE}, g[3] = {ZA_Q3_13_ONE, 0, 40000}, b[3] = {16, 82, 0};
    za_scanline line;
    uint8_t out[9];
    (void)state;
    memset(&line, 0, sizeof line);
    line.width = 3, line.r = r, line.g = g, line.b = b;
    za_scanline_srgb8(&line, out);
    assert_int_equal(out[0], 0);
    assert_int_equal(out[1], 255);
    assert_int_equal(out[2], za_srgb8(16));
    assert_int_equal(out[3], 188); /* 0.5: 0.7354 * 255 = 187.5 */
    assert_int_equal(out[7], 255); /* clamped */
    assert_int_equal(out[5], 25);  /* 0.01: 0.0998 * 255 */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_srgb8_nearest),
        cmocka_unit_test(test_pack_formats),
        cmocka_unit_test(test_format_check),
        cmocka_unit_test(test_dither_bounds),
        cmocka_unit_test(test_scanline_srgb8),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
