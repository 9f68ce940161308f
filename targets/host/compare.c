/* compare.c - zalpha compare: an image against a truth (see compare.h). */
#include "compare.h"

#include <errno.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "exr_reader.h"
#include "out_file.h"
#include "za_pixel.h"

#define FULL 0.999f         /* a pixel this covered counts as fully covered */
#define FACING_NDL 0.25f    /* facing: N.L to the light's centre above this */
#define PEN_LO 0.02f        /* penumbra: truth strictly between these */
#define PEN_HI 0.98f
#define OFF 0.25f           /* a pixel "off" differs by more than this */
#define ACNE_NDL 0.1f       /* acne: truly lit (vis >= PEN_HI), N.L above this, */
#define ACNE_VIS 0.5f       /* and the image's vis below this */
#define MAX_LIMITS 64

typedef struct {
    char name[40];
    double facing_rmse, penumbra_rmse;
    long facing_n, penumbra_n, off, acne;
    double off_pct; /* off, in % of facing_n */
} light_stats;

typedef struct {
    double da_mean, z_p99, drgb_mean;
    long z_n;
} image_stats;

typedef struct {
    char key[64]; /* LIGHT.metric, *.metric, or an image metric */
    double max;
} limit;

static void usage(FILE *f)
{
    fputs("usage: zalpha compare TRUTH.exr IMAGE.exr [--map OUT.png] [--map-light NAME]\n"
          "                      [--max KEY=VALUE]... [--off-list OUT.txt]\n"
          "  prints one key=value line per light and one for the image:\n"
          "    light=NAME facing_rmse= facing_n= penumbra_rmse= penumbra_n= off= off_pct= acne=\n"
          "    image dA_mean= z_p99= z_n= dRGB_mean=\n"
          "  facing: truth A = 1 and truth ndl > 0.25; penumbra: truth A = 1 and truth vis\n"
          "  in (0.02, 0.98); off: truth A = 1, ndl > 0, |vis difference| > 0.25 (off_pct:\n"
          "  in % of facing_n); acne: truth A = 1, ndl > 0.1, vis >= 0.98, image vis < 0.5;\n"
          "  z_p99: 99th percentile of |Z difference| where both A = 1.\n"
          "  --map OUT.png     truth | image | error x 4 (red: image too bright, blue: too\n"
          "                    dark), of RGB, or of vis.NAME with --map-light NAME\n"
          "  --max KEY=VALUE   exit 1 when KEY exceeds VALUE; KEY is LIGHT.METRIC (LIGHT\n"
          "                    may be *, every light) or an image metric\n"
          "  --off-list OUT    every off or acne pixel, a line each: x y light class\n"
          "                    truth_vis image_vis ndl acne(0/1); class: silhouette (a\n"
          "                    pixel of its 3x3 less than fully covered in either image),\n"
          "                    depth_edge (1/Z's second difference across it, in x or y,\n"
          "                    over 1 % of its 1/Z: surfaces at different depths meet),\n"
          "                    terminator (truth ndl < 0.1), else shadow_edge; then a\n"
          "                    count per light and class\n"
          "Exit status: 0 within the limits, 1 a limit exceeded or an error, 2 usage.\n",
          f);
}

static const float *chan(const exrr_image *img, const char *name, const char *path)
{
    const exrr_channel *c = exrr_find(img, name);
    if (!c)
        fprintf(stderr, "zalpha compare: %s: no channel %s\n", path, name);
    return c ? c->data : NULL;
}

static void light_compare(const float *ta, const float *tv, const float *tn, const float *iv, size_t n,
                          light_stats *ls)
{
    double sf = 0, sp = 0;
    for (size_t i = 0; i < n; i++) {
        double d = (double)iv[i] - tv[i];
        if (ta[i] < FULL)
            continue;
        if (tn[i] > FACING_NDL)
            sf += d * d, ls->facing_n++;
        if (tv[i] > PEN_LO && tv[i] < PEN_HI)
            sp += d * d, ls->penumbra_n++;
        if (tn[i] > 0 && fabs(d) > OFF)
            ls->off++;
        if (tn[i] > ACNE_NDL && tv[i] >= PEN_HI && iv[i] < ACNE_VIS)
            ls->acne++;
    }
    ls->off_pct = ls->facing_n ? 100.0 * (double)ls->off / (double)ls->facing_n : 0;
    ls->facing_rmse = ls->facing_n ? sqrt(sf / ls->facing_n) : 0;
    ls->penumbra_rmse = ls->penumbra_n ? sqrt(sp / ls->penumbra_n) : 0;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static int image_compare(const float *const t[5], const float *const m[5], size_t n, image_stats *st)
{
    double *dz = malloc(sizeof *dz * (n ? n : 1)), sa = 0, sc = 0;
    if (!dz)
        return -1;
    st->z_n = 0;
    for (size_t i = 0; i < n; i++) {
        sa += fabs((double)m[3][i] - t[3][i]);
        for (int k = 0; k < 3; k++)
            sc += fabs((double)m[k][i] - t[k][i]);
        if (t[3][i] >= FULL && m[3][i] >= FULL)
            dz[st->z_n++] = fabs((double)m[4][i] - t[4][i]);
    }
    qsort(dz, (size_t)st->z_n, sizeof *dz, cmp_double);
    st->da_mean = n ? sa / n : 0;
    st->drgb_mean = n ? sc / (3.0 * n) : 0;
    st->z_p99 = st->z_n ? dz[(size_t)((st->z_n - 1) * 0.99)] : 0;
    free(dz);
    return 0;
}

/* ------------------------------------------------------------ the map */

static uint8_t srgb(float v)
{
    double c = v < 0 ? 0 : v > 1 ? 1 : v;
    return za_srgb8((za_q3_13)lrint(c * 8192));
}

static uint8_t lin8(double v) { return (uint8_t)lrint(255 * (v < 0 ? 0 : v > 1 ? 1 : v)); }

/* truth | image | error x 4; planes: RGB (3 each) or one vis plane (shown
 * linearly, grey = visibility). */
static int write_map(const char *path, int w, int h, const float *const t[3], const float *const m[3], int grey)
{
    png_image png;
    size_t stride = (size_t)w * 3 * 3;
    uint8_t *px = calloc(stride, (size_t)h);
    char tmp[4096];
    int ok;
    if (out_file_check("zalpha compare", path) != 0) {
        free(px);
        return -1;
    }
    if (!px || snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid()) >= (int)sizeof tmp) {
        free(px);
        fprintf(stderr, "zalpha compare: %s: cannot write the map\n", path);
        return -1;
    }
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * (size_t)w + (size_t)x;
            uint8_t *row = px + (size_t)y * stride;
            double d = 0;
            for (int k = 0; k < 3; k++) {
                const float tv = t[grey ? 0 : k][i], mv = m[grey ? 0 : k][i];
                row[3 * x + k] = grey ? lin8(tv) : srgb(tv);
                row[3 * (w + x) + k] = grey ? lin8(mv) : srgb(mv);
                d += ((double)mv - tv) / 3;
            }
            row[3 * (2 * w + x) + 0] = lin8(4 * d);
            row[3 * (2 * w + x) + 2] = lin8(-4 * d);
        }
    memset(&png, 0, sizeof png);
    png.version = PNG_IMAGE_VERSION;
    png.width = (png_uint_32)(3 * w);
    png.height = (png_uint_32)h;
    png.format = PNG_FORMAT_RGB;
    ok = png_image_write_to_file(&png, tmp, 0, px, (png_int_32)stride, NULL) != 0;
    free(px);
    if (!ok || rename(tmp, path) != 0) {
        fprintf(stderr, "zalpha compare: %s: %s\n", path, ok ? strerror(errno) : png.message);
        unlink(tmp);
        return -1;
    }
    return 0;
}

/* ----------------------------------------------------------- off list */

/* Why an off pixel may be off (see usage): the classes --off-list names. */
enum { CL_SILHOUETTE, CL_DEPTH_EDGE, CL_TERMINATOR, CL_SHADOW_EDGE, CL_N };
static const char *const class_name[CL_N] = {"silhouette", "depth_edge", "terminator", "shadow_edge"};
#define TERMINATOR_NDL 0.1f /* a terminator pixel's truth N.L is below this */
#define DEPTH_EDGE 0.01 /* 1/Z's second difference over 1/Z: a plane's is 0 (1/Z affine on screen) */

/* Whether 1/Z bends by more than DEPTH_EDGE at i along a step of `step`
 * pixels (both neighbours inside the image and seen). */
static int bends(const float *z, size_t i, size_t step)
{
    double a = z[i - step], b = z[i], c = z[i + step];
    return a > 0 && b > 0 && c > 0 && fabs(1 / a - 2 / b + 1 / c) > DEPTH_EDGE / b;
}

static int off_class(const float *ta, const float *ia, const float *iz, const float *tn, int w, int h, int x, int y)
{
    size_t i = (size_t)y * (size_t)w + (size_t)x;
    for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++) {
            int nx = x + dx, ny = y + dy;
            size_t j = (size_t)ny * (size_t)w + (size_t)nx;
            if (nx >= 0 && ny >= 0 && nx < w && ny < h && (ta[j] < FULL || ia[j] < FULL))
                return CL_SILHOUETTE;
        }
    if ((x > 0 && x + 1 < w && bends(iz, i, 1)) || (y > 0 && y + 1 < h && bends(iz, i, (size_t)w)))
        return CL_DEPTH_EDGE;
    return tn[i] < TERMINATOR_NDL ? CL_TERMINATOR : CL_SHADOW_EDGE;
}

/* Light ls's off and acne pixels (light_compare's tests) appended to f. */
static void off_list(FILE *f, const char *light, const float *const t[5], const float *const m[5], const float *tv,
                     const float *tn, const float *iv, int w, int h)
{
    long count[CL_N] = {0};
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            size_t i = (size_t)y * (size_t)w + (size_t)x;
            double d = (double)iv[i] - tv[i];
            int acne = tn[i] > ACNE_NDL && tv[i] >= PEN_HI && iv[i] < ACNE_VIS, c;
            if (t[3][i] < FULL || !((tn[i] > 0 && fabs(d) > OFF) || acne))
                continue;
            c = off_class(t[3], m[3], m[4], tn, w, h, x, y);
            count[c]++;
            fprintf(f, "%d %d %s %s %.4f %.4f %.4f %d\n", x, y, light, class_name[c], tv[i], iv[i], tn[i], acne);
        }
    fprintf(f, "# light=%s", light);
    for (int c = 0; c < CL_N; c++)
        fprintf(f, " %s=%ld", class_name[c], count[c]);
    fprintf(f, "\n");
}

/* Close the list f (temporary name tmp): renamed to path when ok and
 * written, else removed; -1 when it could not be written.  f NULL: no list. */
static int list_end(FILE *f, const char *tmp, const char *path, int ok)
{
    if (!f)
        return 0;
    ok &= !ferror(f);
    ok &= fclose(f) == 0;
    if (ok && rename(tmp, path) == 0)
        return 0;
    if (ok)
        fprintf(stderr, "zalpha compare: %s: %s\n", path, strerror(errno));
    unlink(tmp);
    return -1;
}

/* ------------------------------------------------------------- limits */

static int parse_limit(const char *s, limit *l)
{
    const char *eq = strchr(s, '=');
    char *end;
    if (!eq || eq == s || (size_t)(eq - s) >= sizeof l->key)
        return -1;
    memcpy(l->key, s, (size_t)(eq - s));
    l->key[eq - s] = '\0';
    l->max = strtod(eq + 1, &end);
    return eq[1] == '\0' || *end != '\0' ? -1 : 0;
}

/* Checks `value` of metric `metric` (of light `light`, NULL for the image)
 * against every limit naming it; returns how many it exceeds. */
static int check(const limit *lim, int nl, const char *light, const char *metric, double value, int *matched)
{
    int bad = 0;
    for (int i = 0; i < nl; i++) {
        const char *k = lim[i].key, *dot = strchr(k, '.');
        int hit = light ? dot && !strcmp(dot + 1, metric) &&
                              ((dot - k == 1 && k[0] == '*') ||
                               ((size_t)(dot - k) == strlen(light) && !strncmp(k, light, (size_t)(dot - k))))
                        : !strcmp(k, metric);
        if (!hit)
            continue;
        matched[i] = 1;
        if (value > lim[i].max) {
            printf("limit exceeded: %s%s%s = %.6g > %.6g\n", light ? light : "", light ? "." : "", metric, value,
                   lim[i].max);
            bad++;
        }
    }
    return bad;
}

int compare_main(int argc, char **argv)
{
    const char *tpath = NULL, *ipath = NULL, *map = NULL, *map_light = NULL, *list = NULL;
    char list_tmp[4096];
    FILE *lf = NULL;
    limit lim[MAX_LIMITS];
    int matched[MAX_LIMITS] = {0}, nl = 0, bad = 0, rc = 1, map_done = 0, list_ok = 0;
    exrr_image ti, mi;
    char err[512];
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "--map") || !strcmp(a, "--map-light") || !strcmp(a, "--off-list")) {
            if (!v) {
                fprintf(stderr, "zalpha compare: missing value after %s\n", a);
                return 2;
            }
            if (!strcmp(a, "--map"))
                map = v;
            else if (!strcmp(a, "--map-light"))
                map_light = v;
            else
                list = v;
            i++;
        } else if (!strcmp(a, "--max")) {
            if (!v || nl == MAX_LIMITS || parse_limit(v, &lim[nl]) != 0) {
                fprintf(stderr, "zalpha compare: bad --max %s (KEY=NUMBER, at most %d)\n", v ? v : "", MAX_LIMITS);
                return 2;
            }
            nl++, i++;
        } else if (a[0] == '-' || (tpath && ipath)) {
            fprintf(stderr, "zalpha compare: unexpected argument %s\n", a);
            usage(stderr);
            return 2;
        } else {
            *(tpath ? &ipath : &tpath) = a;
        }
    }
    if (!tpath || !ipath) {
        usage(stderr);
        return 2;
    }
    if (list && (out_file_check("zalpha compare", list) != 0 ||
                 snprintf(list_tmp, sizeof list_tmp, "%s.tmp.%ld", list, (long)getpid()) >= (int)sizeof list_tmp ||
                 !(lf = fopen(list_tmp, "w")))) {
        fprintf(stderr, "zalpha compare: %s: cannot write the list\n", list);
        return 1;
    }
    if (exrr_load(tpath, &ti, err, sizeof err) != 0) {
        fprintf(stderr, "zalpha compare: %s: %s\n", tpath, err);
        list_end(lf, list_tmp, list, 0);
        return 1;
    }
    if (exrr_load(ipath, &mi, err, sizeof err) != 0) {
        fprintf(stderr, "zalpha compare: %s: %s\n", ipath, err);
        exrr_free(&ti);
        list_end(lf, list_tmp, list, 0);
        return 1;
    }
    if (ti.width != mi.width || ti.height != mi.height) {
        fprintf(stderr, "zalpha compare: %s is %d x %d, %s is %d x %d\n", tpath, ti.width, ti.height, ipath,
                mi.width, mi.height);
        goto done;
    }
    {
        static const char *const base[5] = {"R", "G", "B", "A", "Z"};
        const float *t[5], *m[5];
        size_t n = (size_t)ti.width * (size_t)ti.height;
        image_stats st;
        int ok = 1;
        for (int k = 0; k < 5; k++) {
            ok &= (t[k] = chan(&ti, base[k], tpath)) != NULL;
            ok &= (m[k] = chan(&mi, base[k], ipath)) != NULL;
        }
        if (!ok)
            goto done;
        for (int c = 0; c < ti.n_channels; c++) {
            const char *name = ti.channels[c].name;
            char nd[64];
            const float *tn, *iv;
            light_stats ls;
            if (strncmp(name, "vis.", 4) != 0)
                continue;
            memset(&ls, 0, sizeof ls);
            snprintf(ls.name, sizeof ls.name, "%s", name + 4);
            snprintf(nd, sizeof nd, "ndl.%s", ls.name);
            if (!(tn = chan(&ti, nd, tpath)) || !(iv = chan(&mi, name, ipath)))
                goto done;
            light_compare(t[3], ti.channels[c].data, tn, iv, n, &ls);
            printf("light=%s facing_rmse=%.4f facing_n=%ld penumbra_rmse=%.4f penumbra_n=%ld off=%ld off_pct=%.4f "
                   "acne=%ld\n",
                   ls.name, ls.facing_rmse, ls.facing_n, ls.penumbra_rmse, ls.penumbra_n, ls.off, ls.off_pct, ls.acne);
            bad += check(lim, nl, ls.name, "facing_rmse", ls.facing_rmse, matched);
            bad += check(lim, nl, ls.name, "penumbra_rmse", ls.penumbra_rmse, matched);
            bad += check(lim, nl, ls.name, "off", (double)ls.off, matched);
            bad += check(lim, nl, ls.name, "off_pct", ls.off_pct, matched);
            bad += check(lim, nl, ls.name, "acne", (double)ls.acne, matched);
            if (lf)
                off_list(lf, ls.name, t, m, ti.channels[c].data, tn, iv, ti.width, ti.height);
            if (map && map_light && !strcmp(map_light, ls.name)) {
                const float *tp[3] = {ti.channels[c].data}, *mp[3] = {iv};
                if (write_map(map, ti.width, ti.height, tp, mp, 1) != 0)
                    goto done;
                map_done = 1;
            }
        }
        if (image_compare(t, m, n, &st) != 0) {
            fprintf(stderr, "zalpha compare: out of memory\n");
            goto done;
        }
        printf("image dA_mean=%.6f z_p99=%.6f z_n=%ld dRGB_mean=%.6f\n", st.da_mean, st.z_p99, st.z_n, st.drgb_mean);
        bad += check(lim, nl, NULL, "dA_mean", st.da_mean, matched);
        bad += check(lim, nl, NULL, "z_p99", st.z_p99, matched);
        bad += check(lim, nl, NULL, "dRGB_mean", st.drgb_mean, matched);
        if (map && !map_light) {
            if (write_map(map, ti.width, ti.height, t, m, 0) != 0)
                goto done;
        } else if (map && !map_done) {
            fprintf(stderr, "zalpha compare: %s: no light %s\n", tpath, map_light);
            goto done;
        }
    }
    for (int i = 0; i < nl; i++)
        if (!matched[i]) {
            fprintf(stderr, "zalpha compare: --max %s: no such metric\n", lim[i].key);
            goto done;
        }
    rc = bad ? 1 : 0;
    list_ok = 1;
done:
    exrr_free(&ti);
    exrr_free(&mi);
    if (list_end(lf, list_tmp, list, list_ok) != 0)
        rc = 1;
    return rc;
}
