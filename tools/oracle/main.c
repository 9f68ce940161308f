/* main.c - zalpha-oracle SCENE -o OUT.exr [--spp N] [--light-samples N]
 *          [--seed S] [--threads T] [--quiet]
 *
 * Ray-traces SCENE (read by the core's own parser) into OUT.exr, FLOAT
 * channels: R G B A (premultiplied), Z (eye depth along the view axis, 0
 * where nothing is hit), and per light vis.NAME and ndl.NAME (see trace.c).
 * Exit status: 0 done, 1 scene or render or output error, 2 usage. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "exr_writer.h"
#include "oracle.h"
#include "scene_file.h"

static za_scene scene;

static int usage(const char *msg, const char *arg)
{
    if (msg)
        fprintf(stderr, "zalpha-oracle: %s%s%s\n", msg, arg ? ": " : "", arg ? arg : "");
    fputs("usage: zalpha-oracle SCENE -o OUT.exr [--spp N] [--light-samples N] [--seed S]\n"
          "                     [--threads T] [--quiet]\n"
          "  --spp N            eye rays per pixel, a square (default 16)\n"
          "  --light-samples N  area-light samples per pixel, a square and a multiple of\n"
          "                     --spp (default 256), shared out over the pixel's rays\n",
          msg ? stderr : stdout);
    return msg ? 2 : 0;
}

static int whole(const char *s, long lo, long hi, long *out)
{
    char *end;
    long v;
    if (!s)
        return -1;
    v = strtol(s, &end, 10);
    if (*s == '\0' || *end != '\0' || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

static int is_number_option(const char *a)
{
    return !strcmp(a, "--spp") || !strcmp(a, "--light-samples") || !strcmp(a, "--seed") || !strcmp(a, "--threads");
}

/* zo_render checks the values. */
static void set_number_option(zo_options *o, const char *a, long n)
{
    if (!strcmp(a, "--spp"))
        o->spp = (int)n;
    else if (!strcmp(a, "--light-samples"))
        o->light_samples = (int)n;
    else if (!strcmp(a, "--seed"))
        o->seed = (uint64_t)n;
    else
        o->threads = (int)n;
}

static int write_image(const char *path, const zo_image *img)
{
    char names[2 * ZA_MAX_LIGHTS][40];
    const char *ch[5 + 2 * ZA_MAX_LIGHTS] = {"R", "G", "B", "A", "Z"};
    const float *planes[5 + 2 * ZA_MAX_LIGHTS] = {img->r, img->g, img->b, img->a, img->z};
    const float *rows[5 + 2 * ZA_MAX_LIGHTS];
    int nch = 5, ok = 1;
    exrw *w;
    for (int l = 0; l < img->n_lights; l++) {
        snprintf(names[2 * l], sizeof names[0], "vis.%s", scene.lights[l].name);
        snprintf(names[2 * l + 1], sizeof names[0], "ndl.%s", scene.lights[l].name);
        ch[nch] = names[2 * l], planes[nch++] = img->vis[l];
        ch[nch] = names[2 * l + 1], planes[nch++] = img->ndl[l];
    }
    if (!(w = exrw_open_float(path, img->width, img->height, nch, ch)))
        return -1;
    for (int y = 0; ok && y < img->height; y++) {
        for (int c = 0; c < nch; c++)
            rows[c] = planes[c] + (size_t)y * (size_t)img->width;
        ok = exrw_float_line(w, y, rows) == 0;
    }
    if (!ok || exrw_close(w) != 0) {
        exrw_discard(w);
        return -1;
    }
    return exrw_commit(w);
}

int main(int argc, char **argv)
{
    const char *in = NULL, *out = NULL;
    zo_options o;
    zo_image img;
    int quiet = 0;
    struct timespec t0, t1;
    zo_options_default(&o);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        long n;
        if (!strcmp(a, "--help") || !strcmp(a, "-h"))
            return usage(NULL, NULL);
        if (!strcmp(a, "-o")) {
            if (!v)
                return usage("missing file name after", a);
            out = v, i++;
        } else if (is_number_option(a)) {
            if (whole(v, 0, 1L << 30, &n) != 0)
                return usage("bad or missing number after", a);
            set_number_option(&o, a, n);
            i++;
        } else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) {
            quiet = 1;
        } else if (a[0] == '-') {
            return usage("unknown option", a);
        } else if (in) {
            return usage("more than one scene", a);
        } else {
            in = a;
        }
    }
    if (!in || !out)
        return usage(!in ? "no scene file" : "no output file (-o OUT.exr)", NULL);
    if (scene_file_load(in, &scene) != 0)
        return 1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    if (zo_render(&scene, &o, &img) != 0)
        return 1;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (write_image(out, &img) != 0) {
        zo_image_free(&img);
        return 1;
    }
    zo_image_free(&img);
    if (!quiet)
        printf("wrote %s (%d x %d, spp %d, light samples %d, seed %lu, %.1f s)\n", out, scene.width,
               scene.height, o.spp, o.light_samples, (unsigned long)o.seed,
               (double)(t1.tv_sec - t0.tv_sec) + (t1.tv_nsec - t0.tv_nsec) * 1e-9);
    return 0;
}
