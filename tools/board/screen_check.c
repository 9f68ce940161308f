/* screen_check.c - checks of the emulated board's screen, on the host.
 *
 * The input is QEMU's `screendump FILE.ppm` of the board's 1280x800
 * framebuffer (binary P6, maxval 255).  The image window is W x H pixels
 * (512 x 512 unless a reference image says otherwise), centred on the
 * screen: x0 = (SW - W) / 2, y0 = (SH - H) / 2.
 *
 *   screen_check wire   DUMP.ppm          the wire-frame screen: red-ish
 *                                         (R>0, B=0) and blue-ish (B>0, R=0)
 *                                         line pixels in the window, the
 *                                         valuator bars (non-black) at
 *                                         x >= 3/4 of the width, black
 *                                         everywhere else
 *   screen_check equal  DUMP.ppm REF.png  the window equals REF pixel for
 *                                         pixel (8-bit RGB); a REF as large
 *                                         as the screen is the whole screen
 *                                         (the window is then the screen);
 *                                         a failure gives the count, the
 *                                         first differing pixel and the
 *                                         rows the differences span
 *   screen_check differ DUMP.ppm REF.png  the window is not REF any more:
 *                                         at least half of REF's non-black
 *                                         pixels differ on the screen
 *   screen_check text   DUMP.ppm          the text console is drawn again:
 *                                         non-black pixels in its top
 *                                         line (y < 16), where /init wrote
 *   screen_check bar    DUMP.ppm          the progress bar's 8 rows, 4 px
 *                                         under the window (as wide as it):
 *                                         each row black (not drawn yet) or
 *                                         the bar, done (224,224,224) from
 *                                         the left, then the rest (56,56,56);
 *                                         exit 3 when all 8 rows are black
 *   screen_check png    DUMP.ppm OUT.png  writes the screen as an RGB PNG
 *
 * Exit status 0 when the check passes, 1 when it fails (with a message
 * saying what was wrong on stderr), 2 on bad usage or unreadable files, 3
 * for bar when there is no bar.
 * Figures go to stdout as one line starting "screen_check:".
 */
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define WIN_DEFAULT 512
/* Fewest pixels of each kind that count as "contains". */
#define MIN_LINE_PIXELS 64
#define MIN_BAR_PIXELS 64

typedef struct {
    int w, h;
    unsigned char *rgb; /* w * h * 3 */
} image;

static const char *prog = "screen_check";

static void fail_io(const char *path, const char *what)
{
    fprintf(stderr, "%s: %s: %s\n", prog, path, what);
    exit(2);
}

/* ------------------------------------------------------------ PPM in */

static int ppm_token(FILE *f, int *v)
{
    int c;
    for (;;) {
        c = getc(f);
        if (c == '#') {
            while (c != '\n' && c != EOF)
                c = getc(f);
        } else if (c != ' ' && c != '\t' && c != '\n' && c != '\r') {
            break;
        }
    }
    if (c < '0' || c > '9')
        return -1;
    *v = 0;
    while (c >= '0' && c <= '9') {
        if (*v > 100000)
            return -1;
        *v = *v * 10 + (c - '0');
        c = getc(f);
    }
    /* exactly one whitespace byte ends the header's last field */
    return c == EOF ? -1 : 0;
}

static image read_ppm(const char *path)
{
    image im = { 0, 0, NULL };
    int maxval;
    size_t n;
    FILE *f = fopen(path, "rb");
    if (!f)
        fail_io(path, "cannot open");
    if (getc(f) != 'P' || getc(f) != '6' || ppm_token(f, &im.w) || ppm_token(f, &im.h) ||
        ppm_token(f, &maxval) || im.w <= 0 || im.h <= 0)
        fail_io(path, "not a binary PPM (P6)");
    if (maxval != 255)
        fail_io(path, "PPM maxval is not 255");
    n = (size_t)im.w * (size_t)im.h * 3;
    im.rgb = malloc(n);
    if (!im.rgb)
        fail_io(path, "out of memory");
    if (fread(im.rgb, 1, n, f) != n)
        fail_io(path, "PPM is truncated");
    fclose(f);
    return im;
}

/* ------------------------------------------------------------ PNG in/out */

static image read_png(const char *path)
{
    image im = { 0, 0, NULL };
    png_structp png;
    png_infop info;
    png_bytep *rows = NULL;
    png_byte ct;
    int y;
    FILE *f = fopen(path, "rb");
    unsigned char sig[8];
    if (!f)
        fail_io(path, "cannot open");
    if (fread(sig, 1, 8, f) != 8 || png_sig_cmp(sig, 0, 8))
        fail_io(path, "not a PNG file");
    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    info = png ? png_create_info_struct(png) : NULL;
    if (!info)
        fail_io(path, "libpng set-up failed");
    if (setjmp(png_jmpbuf(png)))
        fail_io(path, "libpng could not read it");
    png_init_io(png, f);
    png_set_sig_bytes(png, 8);
    png_read_info(png, info);
    /* The codes as stored: no gamma or colour-space conversion. */
    png_set_expand(png);
    png_set_strip_16(png);
    png_set_strip_alpha(png);
    ct = png_get_color_type(png, info);
    if (ct == PNG_COLOR_TYPE_GRAY || ct == PNG_COLOR_TYPE_GRAY_ALPHA)
        png_set_gray_to_rgb(png);
    png_read_update_info(png, info);
    im.w = (int)png_get_image_width(png, info);
    im.h = (int)png_get_image_height(png, info);
    if (png_get_rowbytes(png, info) != (size_t)im.w * 3)
        fail_io(path, "unexpected PNG layout");
    im.rgb = malloc((size_t)im.w * (size_t)im.h * 3);
    rows = malloc(sizeof *rows * (size_t)im.h);
    if (!im.rgb || !rows)
        fail_io(path, "out of memory");
    for (y = 0; y < im.h; y++)
        rows[y] = im.rgb + (size_t)y * (size_t)im.w * 3;
    png_read_image(png, rows);
    png_read_end(png, NULL);
    png_destroy_read_struct(&png, &info, NULL);
    free(rows);
    fclose(f);
    return im;
}

static void write_png(const char *path, const image *im)
{
    png_structp png;
    png_infop info;
    int y;
    FILE *f = fopen(path, "wb");
    if (!f)
        fail_io(path, "cannot create");
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    info = png ? png_create_info_struct(png) : NULL;
    if (!info)
        fail_io(path, "libpng set-up failed");
    if (setjmp(png_jmpbuf(png)))
        fail_io(path, "libpng could not write it");
    png_init_io(png, f);
    png_set_IHDR(png, info, (png_uint_32)im->w, (png_uint_32)im->h, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    png_write_info(png, info);
    for (y = 0; y < im->h; y++)
        png_write_row(png, im->rgb + (size_t)y * (size_t)im->w * 3);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    if (fclose(f) != 0)
        fail_io(path, "write error");
}

/* ------------------------------------------------------------ checks */

static const unsigned char *px(const image *im, int x, int y)
{
    return im->rgb + ((size_t)y * (size_t)im->w + (size_t)x) * 3;
}

static int window_fits(const image *s, int ww, int wh, int *x0, int *y0)
{
    if (s->w < ww || s->h < wh) {
        fprintf(stderr, "%s: screen %dx%d is smaller than the %dx%d window\n", prog, s->w, s->h,
                ww, wh);
        return 0;
    }
    *x0 = (s->w - ww) / 2;
    *y0 = (s->h - wh) / 2;
    return 1;
}

static int check_wire(const image *s)
{
    int x0, y0, x, y, bars_x = s->w * 3 / 4;
    long red = 0, blue = 0, other_in = 0, bars = 0, stray = 0;
    int sx = -1, sy = -1, bad = 0;
    if (!window_fits(s, WIN_DEFAULT, WIN_DEFAULT, &x0, &y0))
        return 1;
    for (y = 0; y < s->h; y++) {
        for (x = 0; x < s->w; x++) {
            const unsigned char *p = px(s, x, y);
            int lit = p[0] || p[1] || p[2];
            if (x >= x0 && x < x0 + WIN_DEFAULT && y >= y0 && y < y0 + WIN_DEFAULT) {
                if (p[0] && !p[2])
                    red++;
                else if (p[2] && !p[0])
                    blue++;
                else if (lit)
                    other_in++;
            } else if (x >= bars_x) {
                bars += lit;
            } else if (lit) {
                if (!stray) {
                    sx = x;
                    sy = y;
                }
                stray++;
            }
        }
    }
    printf("screen_check: wire: screen %dx%d, window at %d,%d: red %ld, blue %ld, other %ld; "
           "bars (x >= %d) %ld; lit elsewhere %ld\n",
           s->w, s->h, x0, y0, red, blue, other_in, bars_x, bars, stray);
    if (red < MIN_LINE_PIXELS) {
        fprintf(stderr, "%s: wire: only %ld red-ish (R>0, B=0) pixels in the window x %d..%d y %d..%d (want >= %d)\n",
                prog, red, x0, x0 + WIN_DEFAULT - 1, y0, y0 + WIN_DEFAULT - 1, MIN_LINE_PIXELS);
        bad = 1;
    }
    if (blue < MIN_LINE_PIXELS) {
        fprintf(stderr, "%s: wire: only %ld blue-ish (B>0, R=0) pixels in the window x %d..%d y %d..%d (want >= %d)\n",
                prog, blue, x0, x0 + WIN_DEFAULT - 1, y0, y0 + WIN_DEFAULT - 1, MIN_LINE_PIXELS);
        bad = 1;
    }
    if (bars < MIN_BAR_PIXELS) {
        fprintf(stderr, "%s: wire: only %ld non-black pixels at x >= %d, where the bars are (want >= %d)\n",
                prog, bars, bars_x, MIN_BAR_PIXELS);
        bad = 1;
    }
    if (stray) {
        const unsigned char *p = px(s, sx, sy);
        fprintf(stderr, "%s: wire: %ld non-black pixels outside the window and the bars; first at (%d,%d) = %d %d %d\n",
                prog, stray, sx, sy, p[0], p[1], p[2]);
        bad = 1;
    }
    return bad;
}

/* Window vs reference: the number of differing pixels, and of those the
 * number where the reference is not black. */
static long compare(const image *s, const image *ref, int x0, int y0, int *fx, int *fy,
                    int *ly, long *lit, long *lit_diff)
{
    int x, y;
    long diff = 0;
    *lit = *lit_diff = 0;
    for (y = 0; y < ref->h; y++)
        for (x = 0; x < ref->w; x++) {
            const unsigned char *r = px(ref, x, y);
            int d = memcmp(px(s, x0 + x, y0 + y), r, 3) != 0, l = r[0] || r[1] || r[2];
            *lit += l;
            *lit_diff += l && d;
            if (d) {
                if (!diff) {
                    *fx = x;
                    *fy = y;
                }
                *ly = y;
                diff++;
            }
        }
    return diff;
}

static int check_equal(const image *s, const image *ref, int want_equal)
{
    int x0, y0, fx = 0, fy = 0, ly = 0;
    long diff, lit, lit_diff, total = (long)ref->w * ref->h;
    if (!window_fits(s, ref->w, ref->h, &x0, &y0))
        return 1;
    diff = compare(s, ref, x0, y0, &fx, &fy, &ly, &lit, &lit_diff);
    printf("screen_check: %s: window %dx%d at %d,%d: %ld of %ld pixels differ from the reference "
           "(%ld of its %ld non-black ones)\n",
           want_equal ? "equal" : "differ", ref->w, ref->h, x0, y0, diff, total, lit_diff, lit);
    if (want_equal && diff) {
        const unsigned char *a = px(s, x0 + fx, y0 + fy), *b = px(ref, fx, fy);
        fprintf(stderr, "%s: equal: %ld of %ld window pixels differ; first at image (%d,%d) "
                        "= screen (%d,%d): screen %d %d %d, reference %d %d %d; "
                        "differences on screen rows %d..%d\n",
                prog, diff, total, fx, fy, x0 + fx, y0 + fy, a[0], a[1], a[2], b[0], b[1], b[2],
                y0 + fy, y0 + ly);
        return 1;
    }
    if (!want_equal && (lit == 0 || lit_diff * 2 < lit)) {
        fprintf(stderr, "%s: differ: only %ld of the reference's %ld non-black pixels differ "
                        "on the screen: the painted image is still there\n", prog, lit_diff, lit);
        return 1;
    }
    return 0;
}

static int check_text(const image *s)
{
    int x, y, h = s->h < 16 ? s->h : 16;
    long lit = 0;
    for (y = 0; y < h; y++)
        for (x = 0; x < s->w; x++) {
            const unsigned char *p = px(s, x, y);
            lit += p[0] || p[1] || p[2];
        }
    printf("screen_check: text: %ld non-black pixels in the top %d rows\n", lit, h);
    if (lit < MIN_LINE_PIXELS) {
        fprintf(stderr, "%s: text: only %ld non-black pixels in the top %d rows (want >= %d): "
                        "the text console is not drawn\n", prog, lit, h, MIN_LINE_PIXELS);
        return 1;
    }
    return 0;
}

#define BAR_GAP 4
#define BAR_H 8
static const unsigned char bar_done[3] = { 224, 224, 224 }, bar_todo[3] = { 56, 56, 56 };

static int check_bar(const image *s)
{
    int x0, y0, bx, by, x, y, rows = 0, fmin = WIN_DEFAULT + 1, fmax = -1, bad = 0;
    if (!window_fits(s, WIN_DEFAULT, WIN_DEFAULT, &x0, &y0))
        return 1;
    bx = x0, by = y0 + WIN_DEFAULT + BAR_GAP;
    if (by + BAR_H > s->h) {
        fprintf(stderr, "%s: bar: rows %d..%d are off the %dx%d screen\n", prog, by, by + BAR_H - 1,
                s->w, s->h);
        return 1;
    }
    for (y = by; y < by + BAR_H && !bad; y++) {
        int fill = 0, black = 0;
        for (x = bx; x < bx + WIN_DEFAULT; x++) {
            const unsigned char *p = px(s, x, y);
            black += !(p[0] || p[1] || p[2]);
        }
        if (black == WIN_DEFAULT)
            continue;
        for (x = bx; x < bx + WIN_DEFAULT && !memcmp(px(s, x, y), bar_done, 3); x++)
            fill++;
        for (; x < bx + WIN_DEFAULT && !memcmp(px(s, x, y), bar_todo, 3); x++)
            ;
        if (x < bx + WIN_DEFAULT) {
            const unsigned char *p = px(s, x, y);
            fprintf(stderr, "%s: bar: row %d is not the progress bar: at x %d (after %d done "
                            "pixels) %d %d %d, want %s\n", prog, y, x, fill, p[0], p[1], p[2],
                    x - bx == fill ? "224 224 224 or 56 56 56" : "56 56 56");
            bad = 1;
        }
        rows++;
        fmin = fill < fmin ? fill : fmin;
        fmax = fill > fmax ? fill : fmax;
    }
    if (bad)
        return 1;
    if (!rows) {
        printf("screen_check: bar: rows %d..%d x %d..%d: black (no bar)\n", by, by + BAR_H - 1, bx,
               bx + WIN_DEFAULT - 1);
        return 3;
    }
    printf("screen_check: bar: rows %d..%d x %d..%d: the bar on %d of %d rows, done %d..%d of %d "
           "pixels\n", by, by + BAR_H - 1, bx, bx + WIN_DEFAULT - 1, rows, BAR_H, fmin, fmax,
           WIN_DEFAULT);
    return 0;
}

static void usage(void)
{
    fprintf(stderr, "usage: %s wire DUMP.ppm | equal DUMP.ppm REF.png | differ DUMP.ppm REF.png | "
                    "text DUMP.ppm | bar DUMP.ppm | png DUMP.ppm OUT.png\n", prog);
    exit(2);
}

int main(int argc, char **argv)
{
    image s, ref;
    if (argc < 3)
        usage();
    if (!strcmp(argv[1], "wire") && argc == 3) {
        s = read_ppm(argv[2]);
        return check_wire(&s);
    }
    if (!strcmp(argv[1], "bar") && argc == 3) {
        s = read_ppm(argv[2]);
        return check_bar(&s);
    }
    if (!strcmp(argv[1], "text") && argc == 3) {
        s = read_ppm(argv[2]);
        return check_text(&s);
    }
    if ((!strcmp(argv[1], "equal") || !strcmp(argv[1], "differ")) && argc == 4) {
        s = read_ppm(argv[2]);
        ref = read_png(argv[3]);
        return check_equal(&s, &ref, !strcmp(argv[1], "equal"));
    }
    if (!strcmp(argv[1], "png") && argc == 4) {
        s = read_ppm(argv[2]);
        write_png(argv[3], &s);
        return 0;
    }
    usage();
    return 2;
}
