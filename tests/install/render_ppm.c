/* render_ppm.c - a program of the kind a zalpha user writes, built by
 * tools/install_test.sh against the installed library
 * (pkg-config --cflags --libs zalpha) and against the tree's.
 *
 *   render_ppm SCENE OUT.ppm    parse SCENE, render it with the default
 *                               options, write OUT.ppm: binary P6, 8-bit
 *                               sRGB over black, one za_resolve scanline
 *                               sink call per row
 *   render_ppm --version        the headers' ZA_VERSION
 *
 * Only the public headers and libzalpha.a; C99 and the C library.  Exit
 * status 0, or 1 after a message (FILE:LINE: for a scene error, line 0 when
 * it belongs to no line); the image
 * is written to OUT.ppm.tmp and renamed only when whole.
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "za_pixel.h"
#include "za_version.h"
#include "zalpha.h"

#define TEXT_MAX (4u << 20) /* as the zalpha programs: 4 MiB of scene text */

static char text[TEXT_MAX + 1];
static za_scene scene;
static uint8_t row[3 * ZA_MAX_W];

static int ppm_row(void *ctx, const za_scanline *line)
{
    FILE *f = ctx;
    za_scanline_srgb8(line, row);
    return fwrite(row, 3, (size_t)line->width, f) != (size_t)line->width;
}

static int load(const char *path)
{
    FILE *f = fopen(path, "rb");
    size_t len;
    int line = 0, bad;
    za_status s;
    if (!f) {
        fprintf(stderr, "%s: %s\n", path, strerror(errno));
        return -1;
    }
    len = fread(text, 1, sizeof text, f);
    bad = ferror(f);
    fclose(f);
    if (bad || len > TEXT_MAX) {
        fprintf(stderr, "%s: %s\n", path, bad ? "read error" : "too large");
        return -1;
    }
    s = za_scene_parse(text, len, &scene, &line);
    if (s != ZA_OK) {
        fprintf(stderr, "%s:%d: %s\n", path, line, za_status_message(s)); /* line 0: none */
        return -1;
    }
    return 0;
}

static int render(const char *out)
{
    char tmp[4096];
    za_options opt;
    za_status s;
    FILE *f;
    int ok;
    if (snprintf(tmp, sizeof tmp, "%s.tmp", out) >= (int)sizeof tmp) {
        fprintf(stderr, "%s: file name too long\n", out);
        return -1;
    }
    za_options_default(&opt);
    s = za_render(&scene, &opt, NULL, NULL, NULL);
    if (s != ZA_OK) {
        fprintf(stderr, "render: %s\n", za_status_message(s));
        return -1;
    }
    f = fopen(tmp, "wb");
    if (!f) {
        fprintf(stderr, "%s: %s\n", tmp, strerror(errno));
        return -1;
    }
    ok = fprintf(f, "P6\n%d %d\n255\n", scene.width, scene.height) > 0;
    s = ok ? za_resolve(ppm_row, f) : ZA_ERR_SINK;
    ok = fclose(f) == 0 && s == ZA_OK;
    if (!ok || rename(tmp, out) != 0) {
        fprintf(stderr, "%s: %s\n", out, s != ZA_OK ? za_status_message(s) : strerror(errno));
        remove(tmp);
        return -1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 2 && !strcmp(argv[1], "--version")) {
        printf("zalpha %s\n", ZA_VERSION);
        return 0;
    }
    if (argc != 3) {
        fputs("usage: render_ppm SCENE OUT.ppm | --version\n", stderr);
        return 2;
    }
    return load(argv[1]) == 0 && render(argv[2]) == 0 ? 0 : 1;
}
