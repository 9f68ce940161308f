/* wire_cmd.c - `zalpha wire SCENE -o OUT.exr`: the screen zalpha-fb shows in
 * wire-frame mode (anaglyph wire frame, valuator bars), drawn by the same
 * core code, written as an OpenEXR image (and optionally a PNG).
 *
 * The core makes 8-bit sRGB rows; they become linear Q3.13 for the
 * writers by the exact sRGB decoding, rounded to nearest, which za_srgb8
 * encodes back to the same codes (tested), so the PNG holds the screen's
 * bytes exactly. */
#include "wire_cmd.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli_option.h"
#include "exr_writer.h"
#include "png_preview.h"
#include "scene_file.h"
#include "za_testbed.h"

#define SCREEN_MAX 8192

typedef struct {
    const char *scene, *out, *preview;
    int screen_w, screen_h, select, orbit;
    za_q16 eye_sep;
} wire_args;

static za_scene scene;

static void wire_usage(FILE *f)
{
    fputs("usage: zalpha wire SCENE -o OUT.exr [--screen W H] [--select N] [--orbit STEPS]\n"
          "                   [--eye-sep S] [--preview OUT.png]\n"
          "  Draws the testbed's wire-frame screen as zalpha-fb shows it: the scene's\n"
          "  patches as a red (left eye) / blue (right eye) anaglyph wire frame in the\n"
          "  image window, the 48 valuator bars of the first patch in the rightmost\n"
          "  quarter.  OUT.exr: R G B A (half, linear), A = 1.\n"
          "  --screen W H     screen size (default: twice the scene's width, its height)\n"
          "  --select N       the marked valuator, 0..47 (default 0)\n"
          "  --orbit STEPS    the eye orbited by STEPS x 10 degrees (default 0)\n"
          "  --eye-sep S      distance between the eyes, scene units (default: 1/30 of\n"
          "                   the distance to `look`)\n"
          "  --preview OUT.png  also an 8-bit sRGB PNG of the same screen\n",
          f);
}

static int wire_usage_error(const char *msg, const char *arg)
{
    fprintf(stderr, "zalpha: %s%s%s\n", msg, arg ? ": " : "", arg ? arg : "");
    wire_usage(stderr);
    return 2;
}

static int parse(int argc, char **argv, wire_args *a)
{
    memset(a, 0, sizeof *a);
    for (int i = 1; i < argc; i++) {
        const char *s = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            wire_usage(stdout);
            return 1;
        } else if (!strcmp(s, "-o") || !strcmp(s, "--output") || !strcmp(s, "--preview")) {
            if (!v)
                return wire_usage_error("missing file name after", s);
            *(s[2] == 'p' ? &a->preview : &a->out) = v;
            i++;
        } else if (!strcmp(s, "--screen")) {
            if (i + 2 >= argc || cli_int_parse(argv[i + 1], 1, SCREEN_MAX, &a->screen_w) ||
                cli_int_parse(argv[i + 2], 1, SCREEN_MAX, &a->screen_h))
                return wire_usage_error("--screen takes W H, 1..8192 each", NULL);
            i += 2;
        } else if (!strcmp(s, "--select")) {
            if (!v || cli_int_parse(v, 0, ZA_VALUATORS - 1, &a->select))
                return wire_usage_error("--select takes 0..47, not", v);
            i++;
        } else if (!strcmp(s, "--orbit")) {
            if (!v || cli_int_parse(v, -1000, 1000, &a->orbit))
                return wire_usage_error("--orbit takes a whole number of steps, not", v);
            i++;
        } else if (!strcmp(s, "--eye-sep")) {
            char *end;
            double d = v ? strtod(v, &end) : -1;
            if (!v || *end || !(d >= 1.0 / 65536 && d < 32767))
                return wire_usage_error("--eye-sep takes a distance of 1/65536 .. 32767, not", v);
            a->eye_sep = (za_q16)lround(d * 65536);
            i++;
        } else if (s[0] == '-' && s[1]) {
            return wire_usage_error("unknown option", s);
        } else if (a->scene) {
            return wire_usage_error("more than one scene", s);
        } else {
            a->scene = s;
        }
    }
    if (!a->scene)
        return wire_usage_error("no scene file", NULL);
    if (!a->out)
        return wire_usage_error("no output file (-o OUT.exr)", NULL);
    if (a->preview && !strcmp(a->preview, a->out))
        return wire_usage_error("the preview and the image are the same file", a->out);
    return 0;
}

/* 8-bit sRGB code to linear Q3.13, nearest. */
static za_q3_13 srgb_decode(uint8_t c)
{
    double s = c / 255.0, v = s <= 0.04045 ? s / 12.92 : pow((s + 0.055) / 1.055, 2.4);
    return (za_q3_13)lround(v * ZA_Q3_13_ONE);
}

int wire_main(int argc, char **argv)
{
    wire_args a;
    za_testbed tb;
    za_layout lay;
    za_status st;
    exrw *exr = NULL;
    pngp *png = NULL;
    uint8_t *rgb8;
    za_q3_13 *chan, lut[256];
    za_q1_15 *alpha;
    za_q16 *z;
    int ok, r = parse(argc, argv, &a);
    if (r)
        return r == 1 ? 0 : 2;
    if (scene_file_load(a.scene, &scene) != 0)
        return 1;
    if (!a.screen_w)
        a.screen_w = 2 * scene.width, a.screen_h = scene.height;
    if (a.screen_w < ZA_SCREEN_MIN_W || a.screen_h < ZA_SCREEN_MIN_H) {
        fprintf(stderr, "zalpha: a %dx%d screen is smaller than the testbed's %dx%d\n", a.screen_w,
                a.screen_h, ZA_SCREEN_MIN_W, ZA_SCREEN_MIN_H);
        return 2;
    }
    za_testbed_init(&tb, &scene);
    za_testbed_select(&tb, a.select);
    za_testbed_orbit(&tb, a.orbit);
    st = za_wire_draw(&scene, a.eye_sep);
    if (st != ZA_OK) {
        fprintf(stderr, "%s: %s\n", a.scene, za_status_message(st));
        return 1;
    }
    za_layout_make(&lay, a.screen_w, a.screen_h, scene.width, scene.height);
    for (int c = 0; c < 256; c++)
        lut[c] = srgb_decode((uint8_t)c);
    rgb8 = malloc(3 * (size_t)a.screen_w);
    chan = malloc(3 * sizeof *chan * (size_t)a.screen_w);
    alpha = malloc(sizeof *alpha * (size_t)a.screen_w);
    z = calloc((size_t)a.screen_w, sizeof *z);
    ok = rgb8 && chan && alpha && z;
    if (!ok)
        fprintf(stderr, "zalpha: out of memory\n");
    ok = ok && (exr = exrw_open(a.out, a.screen_w, a.screen_h, 0, NULL)) != NULL;
    ok = ok && (!a.preview || (png = pngp_open(a.preview, a.screen_w, a.screen_h)) != NULL);
    for (int y = 0; ok && y < a.screen_h; y++) {
        za_scanline line;
        za_testbed_row(&tb, &lay, y, rgb8);
        for (int x = 0; x < a.screen_w; x++) {
            for (int k = 0; k < 3; k++)
                chan[k * a.screen_w + x] = lut[rgb8[3 * x + k]];
            alpha[x] = ZA_Q1_15_ONE;
        }
        memset(&line, 0, sizeof line);
        line.y = y, line.width = a.screen_w;
        line.r = chan, line.g = chan + a.screen_w, line.b = chan + 2 * a.screen_w;
        line.a = alpha, line.z = z;
        ok = exrw_sink(exr, &line) == 0 && (!png || pngp_sink(png, &line) == 0);
    }
    ok = ok && exrw_close(exr) == 0 && (!png || pngp_close(png) == 0);
    /* the image last: if OUT.exr exists, everything was written */
    if (png)
        ok = ok ? pngp_commit(png) == 0 : (pngp_discard(png), 0);
    if (exr)
        ok = ok ? exrw_commit(exr) == 0 : (exrw_discard(exr), 0);
    if (ok) {
        if (a.preview)
            printf("wrote %s\n", a.preview);
        printf("wrote %s\n", a.out);
    }
    free(rgb8);
    free(chan);
    free(alpha);
    free(z);
    return ok ? 0 : 1;
}
