/* zalpha_raw.c - render a scene with the core alone and write the resolved
 * image's exact integers, for comparing architectures byte for byte.
 *
 *   zalpha-raw [--shadow soft|fossum|hard|reference|reference=K]
 *              [--bias tan|const] [--six-buffers] [--size WxH] SCENE OUT.raw
 *
 * Only the core, stdio and targets/common: read SCENE (scene_file_load), za_options_default
 * (soft shadows, tan bias) changed by the options, za_render, za_resolve.
 * The options are spelt as `zalpha render`'s (targets/host/main.c), also
 * as --shadow=MODE, --bias=MODE; `--` ends them.  --size (also --size=WxH)
 * replaces the scene's `size` line (the same view at another resolution:
 * the cross-architecture check renders most scenes small).  OUT.raw has no header;
 * per scanline, top row first, the za_scanline channels one after the
 * other, each `width` little-endian values:
 *   r, g, b (Q3.13, 2 bytes), a (Q1.15, 2 bytes), z (Q16.16, 4 bytes),
 *   then vis[0 .. n_vis-1] (Q1.15, 2 bytes each), in the scene's light order.
 * So a W x H scene with L lights gives W * H * (12 + 2 L) bytes.
 *
 * The file is written as OUT.raw.tmp and renamed, so a failed run leaves no
 * OUT.raw.  Errors go to stderr as `file:line: message` (or `file: message`)
 * and the exit status is 1; a usage error exits 2.
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "budget_note.h"
#include "scene_file.h"
#include "cli_option.h"
#include "out_file.h"
#include "zalpha.h"

static za_scene scene;
static unsigned char row[ZA_MAX_W * 4];

typedef struct {
    FILE *f;
    int err; /* errno of the first failed write */
} sink_ctx;

static int put16(sink_ctx *c, const uint16_t *v, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        row[2 * i] = (unsigned char)(v[i] & 0xff);
        row[2 * i + 1] = (unsigned char)(v[i] >> 8);
    }
    if (fwrite(row, 2, (size_t)n, c->f) != (size_t)n) {
        c->err = errno ? errno : EIO;
        return -1;
    }
    return 0;
}

static int put32(sink_ctx *c, const int32_t *v, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        uint32_t u = (uint32_t)v[i];
        row[4 * i] = (unsigned char)(u & 0xff);
        row[4 * i + 1] = (unsigned char)((u >> 8) & 0xff);
        row[4 * i + 2] = (unsigned char)((u >> 16) & 0xff);
        row[4 * i + 3] = (unsigned char)(u >> 24);
    }
    if (fwrite(row, 4, (size_t)n, c->f) != (size_t)n) {
        c->err = errno ? errno : EIO;
        return -1;
    }
    return 0;
}

static int sink(void *ctx, const za_scanline *l)
{
    sink_ctx *c = ctx;
    int k;

    if (put16(c, l->r, l->width) || put16(c, l->g, l->width) || put16(c, l->b, l->width) ||
        put16(c, l->a, l->width) || put32(c, l->z, l->width))
        return 1;
    for (k = 0; k < l->n_vis; k++)
        if (put16(c, l->vis[k], l->width))
            return 1;
    return 0;
}

#define ZR_STR_(x) #x
#define ZR_STR(x) ZR_STR_(x)

static int usage_error(const char *msg, const char *arg)
{
    fprintf(stderr, "zalpha-raw: %s%s%s\n", msg, arg ? ": " : "", arg ? arg : "");
    fputs("usage: zalpha-raw [--shadow soft|fossum|hard|reference|reference=K] [--bias tan|const]\n"
          "                  [--six-buffers] [--size WxH] SCENE OUT.raw\n",
          stderr);
    return 2;
}

/* "WxH", each 1..ZA_MAX_W / ZA_MAX_H, into *w, *h; 0, or -1 if malformed. */
static int parse_size(const char *v, int *w, int *h)
{
    char *end;
    long x = strtol(v, &end, 10), y;
    if (end == v || *end != 'x')
        return -1;
    v = end + 1;
    y = strtol(v, &end, 10);
    if (end == v || *end || x < 1 || x > ZA_MAX_W || y < 1 || y > ZA_MAX_H)
        return -1;
    *w = (int)x;
    *h = (int)y;
    return 0;
}

/* The options and the two file names; 0, or 2 after a usage message.
 * *w stays 0 without --size. */
static int parse_args(int argc, char **argv, za_options *opt, int *w, int *h, const char **in,
                      const char **out)
{
    const char *files[2];
    int i, n = 0, only_files = 0;

    za_options_default(opt);
    for (i = 1; i < argc; i++) {
        const char *s = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL, *v = NULL;
        int took;
        if (only_files || s[0] != '-' || !strcmp(s, "-")) {
            if (n == 2)
                return usage_error("more than two files", s);
            files[n++] = s;
        } else if (!strcmp(s, "--")) {
            only_files = 1;
        } else if ((took = cli_option_value(s, "--bias", val, &v)) != 0) {
            if (!v)
                return usage_error("missing value after", s);
            if (cli_bias_parse(v, opt) != 0)
                return usage_error("--bias takes tan or const, not", v);
            i += took - 1;
        } else if ((took = cli_option_value(s, "--shadow", val, &v)) != 0) {
            if (!v)
                return usage_error("missing value after", s);
            if (cli_shadow_parse(v, opt) != 0)
                return usage_error("--shadow takes soft, fossum, hard, reference or reference=K (K = "
                                   "1.." ZR_STR(ZA_REFERENCE_MAX) "), not",
                                   v);
            i += took - 1;
        } else if ((took = cli_option_value(s, "--size", val, &v)) != 0) {
            if (!v)
                return usage_error("missing value after", s);
            if (parse_size(v, w, h) != 0)
                return usage_error("--size takes WxH (1.." ZR_STR(ZA_MAX_W) " x 1.." ZR_STR(
                                       ZA_MAX_H) "), not",
                                   v);
            i += took - 1;
        } else if (!strcmp(s, "--six-buffers")) {
            opt->six_buffers = 1;
        } else {
            return usage_error("unknown option", s);
        }
    }
    if (n < 2)
        return usage_error(n ? "no output file" : "no scene file", NULL);
    *in = files[0];
    *out = files[1];
    return 0;
}

static void status_error(const char *path, za_status s)
{
    fprintf(stderr, "%s: %s\n", path, za_status_message(s));
}

int main(int argc, char **argv)
{
    const char *in = NULL, *out = NULL;
    int w = 0, h = 0;
    char *tmp;
    za_status s;
    za_options opt;
    za_stats stats;
    sink_ctx c;

    if (parse_args(argc, argv, &opt, &w, &h, &in, &out) != 0)
        return 2;

    if (scene_file_load(in, &scene) != 0 || out_file_check("zalpha-raw", out) != 0)
        return 1;
    if (w) {
        scene.width = w;
        scene.height = h;
    }

    s = za_render(&scene, &opt, NULL, NULL, &stats);
    if (s != ZA_OK) {
        status_error(in, s);
        return 1;
    }
    budget_note(in, &scene, &stats);

    tmp = malloc(strlen(out) + 5);
    if (!tmp) {
        fprintf(stderr, "%s: out of memory\n", out);
        return 1;
    }
    strcpy(tmp, out);
    strcat(tmp, ".tmp");
    c.f = fopen(tmp, "wb");
    if (!c.f) {
        fprintf(stderr, "%s: %s\n", tmp, strerror(errno));
        free(tmp);
        return 1;
    }
    c.err = 0;
    errno = 0;
    s = za_resolve(sink, &c);
    if (fclose(c.f) != 0 && c.err == 0)
        c.err = errno ? errno : EIO;
    if (s != ZA_OK || c.err) {
        if (c.err)
            fprintf(stderr, "%s: %s\n", tmp, strerror(c.err));
        else
            status_error(in, s);
        remove(tmp);
        free(tmp);
        return 1;
    }
    if (rename(tmp, out) != 0) {
        fprintf(stderr, "%s: %s\n", out, strerror(errno));
        remove(tmp);
        free(tmp);
        return 1;
    }
    free(tmp);
    return 0;
}
