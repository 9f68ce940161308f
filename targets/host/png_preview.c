/* png_preview.c - 8-bit sRGB PNG preview through libpng (see the header).
 *
 * libpng reports errors by longjmp to the setjmp in the function that
 * called it; every entry point below sets its own.
 *
 * A preview is for a quick look: every row takes the "sub" filter and zlib
 * level 3 instead of libpng's default choice among the five filters per row
 * and level 6, a third of the instructions for files about 1.3 times as
 * large (README).
 */
#include "png_preview.h"
#include "out_file.h"

#include "za_pixel.h"

#include <errno.h>
#include <png.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define PNGP_ZLIB_LEVEL 3

struct pngp {
    char *path, *tmp;
    FILE *f;
    png_structp png;
    png_infop info;
    int width, height, next_y;
    uint8_t *row; /* width * 3 bytes */
    int failed, closed;
};

/* Every Q3.13 value's sRGB code, by za_srgb8 once (a frame encodes
 * three per pixel). */
static uint8_t srgb_of[65536];
static int srgb_ready;

static void srgb_table(void)
{
    if (srgb_ready)
        return;
    for (uint32_t v = 0; v < 65536; v++)
        srgb_of[v] = za_srgb8((za_q3_13)v);
    srgb_ready = 1;
}

/* ------------------------------------------------------------ libpng */

static void pngp_on_error(png_structp png, png_const_charp msg)
{
    pngp *p = png_get_error_ptr(png);
    fprintf(stderr, "zalpha: %s: %s\n", p->path, msg);
    p->failed = 1;
    png_longjmp(png, 1);
}

static void pngp_on_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

static void pngp_free(pngp *p)
{
    if (p->png)
        png_destroy_write_struct(&p->png, p->info ? &p->info : NULL);
    if (p->f)
        fclose(p->f);
    free(p->row);
    free(p->path);
    free(p->tmp);
    free(p);
}

void pngp_discard(pngp *p)
{
    if (!p)
        return;
    if (p->f) {
        fclose(p->f);
        p->f = NULL;
    }
    if (unlink(p->tmp) != 0 && errno != ENOENT)
        fprintf(stderr, "zalpha: %s: cannot remove %s: %s\n", p->path, p->tmp, strerror(errno));
    pngp_free(p);
}

/* Only called with a fresh p; libpng's longjmp lands in the setjmp below. */
static int pngp_start(pngp *p)
{
    if (setjmp(png_jmpbuf(p->png)))
        return -1;
    png_init_io(p->png, p->f);
    png_set_IHDR(p->png, p->info, (png_uint_32)p->width, (png_uint_32)p->height, 8,
                 PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB_gAMA_and_cHRM(p->png, p->info, PNG_sRGB_INTENT_PERCEPTUAL);
    png_set_filter(p->png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_level(p->png, PNGP_ZLIB_LEVEL);
    png_write_info(p->png, p->info);
    return 0;
}

pngp *pngp_open(const char *path, int width, int height)
{
    size_t n = strlen(path) + 32;
    pngp *p;

    if (out_file_check("zalpha", path) != 0)
        return NULL;
    p = calloc(1, sizeof *p);

    if (!p || !(p->path = malloc(strlen(path) + 1)) || !(p->tmp = malloc(n)) ||
        width < 1 || height < 1 || !(p->row = malloc((size_t)width * 3))) {
        fprintf(stderr, "zalpha: %s: cannot start the preview: %s\n", path,
                width < 1 || height < 1 ? "empty image" : strerror(ENOMEM));
        if (p) {
            free(p->row);
            free(p->path);
            free(p->tmp);
            free(p);
        }
        return NULL;
    }
    strcpy(p->path, path);
    snprintf(p->tmp, n, "%s.tmp.%ld", path, (long)getpid());
    srgb_table();
    p->width = width;
    p->height = height;
    p->f = fopen(p->tmp, "wb");
    if (!p->f) {
        fprintf(stderr, "zalpha: %s: %s\n", p->tmp, strerror(errno));
        pngp_free(p);
        return NULL;
    }
    p->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, p, pngp_on_error, pngp_on_warning);
    if (p->png)
        p->info = png_create_info_struct(p->png);
    if (!p->png || !p->info) {
        fprintf(stderr, "zalpha: %s: cannot start libpng\n", path);
        pngp_discard(p);
        return NULL;
    }
    if (pngp_start(p) != 0) {
        pngp_discard(p);
        return NULL;
    }
    return p;
}

static int pngp_write_row(pngp *p)
{
    if (setjmp(png_jmpbuf(p->png)))
        return -1;
    png_write_row(p->png, p->row);
    return 0;
}

int pngp_sink(void *ctx, const za_scanline *line)
{
    pngp *p = ctx;

    if (p->failed || p->closed)
        return 1;
    if (line->y != p->next_y || line->width != p->width) {
        fprintf(stderr, "zalpha: %s: unexpected scanline %d (width %d)\n", p->path, line->y,
                line->width);
        p->failed = 1;
        return 1;
    }
    for (int x = 0; x < line->width; x++) { /* za_scanline_srgb8's bytes */
        p->row[3 * x] = srgb_of[line->r[x]];
        p->row[3 * x + 1] = srgb_of[line->g[x]];
        p->row[3 * x + 2] = srgb_of[line->b[x]];
    }
    if (pngp_write_row(p) != 0)
        return 1;
    p->next_y++;
    return 0;
}

static int pngp_end(pngp *p)
{
    if (setjmp(png_jmpbuf(p->png)))
        return -1;
    png_write_end(p->png, NULL);
    return 0;
}

int pngp_close(pngp *p)
{
    int rc;
    if (p->closed)
        return 0;
    if (!p->failed && p->next_y != p->height) {
        fprintf(stderr, "zalpha: %s: only %d of %d scanlines arrived\n", p->path, p->next_y,
                p->height);
        p->failed = 1;
    }
    if (!p->failed && pngp_end(p) != 0)
        p->failed = 1;
    if (p->f) {
        rc = ferror(p->f);
        if (fclose(p->f) != 0 || rc) {
            if (!p->failed)
                fprintf(stderr, "zalpha: %s: %s\n", p->tmp, strerror(errno ? errno : EIO));
            p->failed = 1;
        }
        p->f = NULL;
    }
    if (p->failed) {
        unlink(p->tmp);
        return -1;
    }
    p->closed = 1;
    return 0;
}

int pngp_commit(pngp *p)
{
    if (!p->closed || p->failed) {
        pngp_discard(p);
        return -1;
    }
    if (rename(p->tmp, p->path) != 0) {
        fprintf(stderr, "zalpha: %s: cannot rename %s: %s\n", p->path, p->tmp, strerror(errno));
        pngp_discard(p);
        return -1;
    }
    pngp_free(p);
    return 0;
}
