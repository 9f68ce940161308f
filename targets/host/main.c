/* main.c - the zalpha program: render a scene file into an OpenEXR image.
 *
 *   zalpha render SCENE -o OUT.exr [--bias tan|const]
 *                 [--shadow soft|fossum|hard|reference[=K]] [--six-buffers] [--light-maps]
 *                 [--compression none|rle|zips|zip|piz] [--preview OUT.png] [--quiet] [--stats]
 *   zalpha wire SCENE -o OUT.exr [...]   (the testbed's wire-frame screen)
 *   zalpha compare TRUTH.exr IMAGE.exr [...]   (an image against a truth)
 *   zalpha --help | --version
 *
 * Exit status: 0 success, 1 scene, render or output error, 2 usage error.
 * The scene is parsed before any output is opened, and every output is
 * written to a temporary file renamed only when all of them are complete:
 * after a failure no output file exists (or the previous one is untouched).
 */
#include <stdio.h>
#include <string.h>

#include "exr_writer.h"
#include "huge_pages.h"
#include "png_preview.h"
#include "progress.h"
#include "budget_note.h"
#include "scene_file.h"
#include "cli_option.h"
#include "compare.h"
#include "wire_cmd.h"
#include "za_version.h"
#include "za_pixel.h"
#include "zalpha.h"

typedef struct {
    const char *scene, *out, *preview;
    za_options opt;
    exrw_compression compression;
    int light_maps, quiet, stats;
} args;

static void usage(FILE *f)
{
    fputs("usage: zalpha render SCENE -o OUT.exr [--bias tan|const]\n"
          "                     [--shadow soft|fossum|hard|reference[=K]] [--six-buffers] [--light-maps]\n"
          "                     [--compression none|rle|zips|zip|piz] [--preview OUT.png]\n"
          "                     [--quiet] [--stats]\n"
          "       zalpha wire SCENE -o OUT.exr [--screen W H] [--select N] [--orbit STEPS]\n"
          "                   [--eye-sep S] [--preview OUT.png]   (zalpha wire --help)\n"
          "       zalpha compare TRUTH.exr IMAGE.exr [--map OUT.png] [--max KEY=VALUE]...\n"
          "                   (zalpha compare --help)\n"
          "       zalpha --help | --version\n",
          f);
}

static void help(void)
{
    usage(stdout);
    printf("\n"
           "Renders the bicubic patches of SCENE into OUT.exr: channels R G B A (half,\n"
           "linear, premultiplied), Z (float, eye depth) and vis.NAME (half) per light.\n"
           "\n"
           "  -o, --output OUT.exr  the image to write (required)\n"
           "  --bias tan|const      shadow depth bias: slope-scaled (default) or constant\n"
           "  --shadow MODE         how area lights (sphere, rect, segment) cast shadows;\n"
           "                        point lights always cast hard ones.  MODE is one of\n"
           "       soft             two depths and two alphas per light texel (default)\n"
           "       fossum           the 1986 report's method as written\n"
           "       hard             every light as a point at its centre\n"
           "       reference[=K]    brute force, slow: the average hard shadow of K points\n"
           "                        spread over the light, K = 1..%d (default %d)\n"
           "  --six-buffers         soft and fossum: also keep each layer's area coverage,\n"
           "                        so a blocker covering part of its texel blocks only\n"
           "                        that part (the report's six-buffer variant)\n"
           "  --light-maps          also write each light's buffers to OUT.light.NAME.exr\n"
           "                        (OUT without its .exr): upper.Z, lower.Z (float, depth\n"
           "                        along the light's axis, 0 where empty) and upper.A,\n"
           "                        lower.A (half, in [0,1]: the upper layer's coverage,\n"
           "                        or a layer's visibility of the light once soft\n"
           "                        shadows are computed); upper = the closest surface,\n"
           "                        lower = the next one\n"
           "  --compression C       the EXR files' lossless codec: zip (default: 16\n"
           "                        scanlines a chunk, igzip level 1), zips (one scanline\n"
           "                        a chunk), rle, piz or none\n"
           "  --preview OUT.png     also write an 8-bit sRGB preview over black\n"
           "  --quiet               no progress bar, no \"wrote\" lines\n"
           "  --stats               print one line on stderr:\n"
           "                        stats: parse_ms= lights_ms= paint_ms= render_ms=\n"
           "                        write_ms= total_ms= leaves_light= leaves_eye= dropped=\n"
           "                        max_depth= shadow=MODE soft_receivers=\n"
           "                        soft_texels_per_receiver= (layer texels examined)\n"
           "                        leaves_walked= leaves_planned= budget= coarser=\n"
           "                        (the leaf budget: every leaf cut, the a-priori bound,\n"
           "                        the budget, patch views made coarser to fit it)\n"
           "                        covered_px= (pixels with coverage > 0)\n"
           "                        (lights_ms + paint_ms = render_ms, split at za_render's\n"
           "                        last light-buffer progress report, else its first\n"
           "                        paint report; -1 if it reported nothing; MODE is\n"
           "                        spelt as --shadow takes it, reference=K with its K)\n"
           "\n"
           "Exit status: 0 done, 1 scene/render/output error, 2 usage error.\n",
           ZA_REFERENCE_MAX, ZA_REFERENCE_DEFAULT);
}

static int usage_error(const char *msg, const char *arg)
{
    fprintf(stderr, "zalpha: %s%s%s\n", msg, arg ? ": " : "", arg ? arg : "");
    usage(stderr);
    return 2;
}

#define ZX_STR_(x) #x
#define ZX_STR(x) ZX_STR_(x)
#define SHADOW_VALUES                                                                      \
    "--shadow takes soft, fossum, hard, reference or reference=K (K = 1.." ZX_STR(         \
        ZA_REFERENCE_MAX) "), not"

/* 0: render; 1: help or the version was printed; 2: usage error (printed). */
static int parse_args(int argc, char **argv, args *a)
{
    int i, only_files = 0;

    memset(a, 0, sizeof *a);
    za_options_default(&a->opt);
    a->compression = EXRW_COMPRESSION_DEFAULT;
    if (argc < 2)
        return usage_error("no command", NULL);
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        help();
        return 1;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("zalpha %s\n", ZA_VERSION);
        return 1;
    }
    if (strcmp(argv[1], "render") != 0)
        return usage_error("unknown command", argv[1]);
    for (i = 2; i < argc; i++) {
        const char *s = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL, *v = NULL;
        int took;
        if (only_files || s[0] != '-' || !strcmp(s, "-")) {
            if (a->scene)
                return usage_error("more than one scene", s);
            a->scene = s;
        } else if (!strcmp(s, "--")) {
            only_files = 1;
        } else if (!strcmp(s, "-o") || !strcmp(s, "--output") || !strcmp(s, "--preview")) {
            const char **dst = s[1] == 'o' || s[2] == 'o' ? &a->out : &a->preview;
            if (!val)
                return usage_error("missing file name after", s);
            if (*dst)
                return usage_error("given twice", s);
            *dst = val;
            i++;
        } else if ((took = cli_option_value(s, "--bias", val, &v)) != 0) {
            if (!v)
                return usage_error("missing value after", s);
            if (cli_bias_parse(v, &a->opt) != 0)
                return usage_error("--bias takes tan or const, not", v);
            i += took - 1;
        } else if ((took = cli_option_value(s, "--shadow", val, &v)) != 0) {
            if (!v)
                return usage_error("missing value after", s);
            if (cli_shadow_parse(v, &a->opt) != 0)
                return usage_error(SHADOW_VALUES, v);
            i += took - 1;
        } else if ((took = cli_option_value(s, "--compression", val, &v)) != 0) {
            if (!v)
                return usage_error("missing value after", s);
            if (exrw_compression_parse(v, &a->compression) != 0)
                return usage_error("--compression takes none, rle, zips, zip or piz, not", v);
            i += took - 1;
        } else if (!strcmp(s, "--six-buffers")) {
            a->opt.six_buffers = 1;
        } else if (!strcmp(s, "--light-maps")) {
            a->light_maps = a->opt.light_maps = 1;
        } else if (!strcmp(s, "--quiet") || !strcmp(s, "-q")) {
            a->quiet = 1;
        } else if (!strcmp(s, "--stats")) {
            a->stats = 1;
        } else if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            help();
            return 1;
        } else {
            return usage_error("unknown option", s);
        }
    }
    if (!a->scene)
        return usage_error("no scene file", NULL);
    if (!a->out)
        return usage_error("no output file (-o OUT.exr)", NULL);
    if (a->preview && !strcmp(a->preview, a->out))
        return usage_error("the preview and the image are the same file", a->out);
    return 0;
}

/* OUT without a trailing ".exr" (any case), then ".light.NAME.exr". */
static int light_map_path(char *dst, size_t n, const char *out, const char *name)
{
    size_t len = strlen(out);
    int base = (int)len;
    if (len > 4 && out[len - 4] == '.' && (out[len - 3] | 32) == 'e' &&
        (out[len - 2] | 32) == 'x' && (out[len - 1] | 32) == 'r')
        base -= 4;
    return snprintf(dst, n, "%.*s.light.%s.exr", base, out, name) < (int)n ? 0 : -1;
}

/* Both outputs take every scanline; `covered` counts the pixels with
 * coverage > 0 (for --stats). */
typedef struct {
    exrw *exr;
    pngp *png;
    unsigned long covered;
} outputs;

/* Counted in blocks of this many (16 counters, each at most
 * ZA_MAX_W / 16 a line): a fixed trip count lets the compiler vectorize. */
#define COVER_BLOCK 16

static int tee_sink(void *ctx, const za_scanline *line)
{
    outputs *o = ctx;
    uint16_t n[COVER_BLOCK] = {0};
    int lo, hi, x, j;
    za_scanline_span(line, &lo, &hi);
    for (x = lo; x + COVER_BLOCK <= hi; x += COVER_BLOCK)
        for (j = 0; j < COVER_BLOCK; j++)
            n[j] += line->a[x + j] != 0;
    for (; x < hi; x++)
        o->covered += line->a[x] != 0;
    for (j = 0; j < COVER_BLOCK; j++)
        o->covered += n[j];
    if (exrw_sink(o->exr, line) != 0)
        return 1;
    return o->png ? pngp_sink(o->png, line) : 0;
}

/* Rename a closed output into place if all went well, else remove it;
 * returns whether all is still well. */
static int finish_output(exrw *exr, pngp *png, int ok, const char *path, int quiet)
{
    if (!ok) {
        if (exr)
            exrw_discard(exr);
        else
            pngp_discard(png);
        return 0;
    }
    if ((exr ? exrw_commit(exr) : pngp_commit(png)) != 0)
        return 0;
    if (!quiet)
        printf("wrote %s\n", path);
    return 1;
}

static za_scene scene; /* ~120 KiB: static, like the core's own buffers */

static int render(const args *a)
{
    char lm_path[ZA_MAX_LIGHTS][4096];
    exrw *lm[ZA_MAX_LIGHTS] = {0};
    const char *names[ZA_MAX_LIGHTS];
    outputs o = {NULL, NULL, 0};
    progress bar;
    za_stats st;
    za_status s;
    double t0, t_parsed, t_rendered, t_end;
    int i, ok;

    t0 = progress_now_ms();
    if (scene_file_load(a->scene, &scene) != 0)
        return 1;
    t_parsed = progress_now_ms();
    memset(&st, 0, sizeof st);
    progress_init(&bar, !a->quiet);
    s = za_render(&scene, &a->opt, progress_update, &bar, &st);
    progress_end(&bar);
    t_rendered = progress_now_ms();
    if (s != ZA_OK) {
        fprintf(stderr, "%s: %s\n", a->scene, za_status_message(s));
        return 1;
    }
    budget_note(a->scene, &scene, &st);

    /* Light maps first: the core states them valid after za_render. */
    exrw_set_compression(a->compression);
    ok = 1;
    for (i = 0; ok && a->light_maps && i < scene.n_lights; i++) {
        if (light_map_path(lm_path[i], sizeof lm_path[i], a->out, scene.lights[i].name) != 0) {
            fprintf(stderr, "zalpha: %s: file name too long\n", a->out);
            ok = 0;
        } else {
            ok = (lm[i] = exrw_light_map(lm_path[i], i)) != NULL;
        }
    }
    for (i = 0; i < scene.n_lights; i++)
        names[i] = scene.lights[i].name;
    ok = ok && (o.exr = exrw_open(a->out, scene.width, scene.height, scene.n_lights, names));
    ok = ok && (!a->preview || (o.png = pngp_open(a->preview, scene.width, scene.height)));
    if (ok) {
        s = za_resolve(tee_sink, &o);
        if (s != ZA_OK && s != ZA_ERR_SINK) /* the sinks print their own errors */
            fprintf(stderr, "%s: %s\n", a->scene, za_status_message(s));
        ok = s == ZA_OK;
    }
    ok = ok && exrw_close(o.exr) == 0;
    ok = ok && (!o.png || pngp_close(o.png) == 0);

    /* Commit the image last: if OUT.exr exists, everything was written. */
    for (i = 0; i < scene.n_lights; i++)
        if (lm[i])
            ok = finish_output(lm[i], NULL, ok, lm_path[i], a->quiet);
    if (o.png)
        ok = finish_output(NULL, o.png, ok, a->preview, a->quiet);
    if (o.exr)
        ok = finish_output(o.exr, NULL, ok, a->out, a->quiet);
    t_end = progress_now_ms();

    if (a->stats) {
        /* za_render does both phases: split it at the last light-buffer
         * progress report (else the first paint report). */
        double split = bar.last_ms_of[ZA_PHASE_LIGHTS] >= 0 ? bar.last_ms_of[ZA_PHASE_LIGHTS]
                                                            : bar.first_ms[ZA_PHASE_PAINT];
        char mode[32];
        fprintf(stderr,
                "stats: parse_ms=%.3f lights_ms=%.3f paint_ms=%.3f render_ms=%.3f "
                "write_ms=%.3f total_ms=%.3f leaves_light=%lu leaves_eye=%lu dropped=%lu "
                "max_depth=%d shadow=%s soft_receivers=%lu soft_texels_per_receiver=%.1f "
                "leaves_walked=%llu leaves_planned=%llu budget=%lu coarser=%lu covered_px=%lu\n",
                t_parsed - t0, split < 0 ? -1.0 : split - t_parsed,
                split < 0 ? -1.0 : t_rendered - split, t_rendered - t_parsed,
                t_end - t_rendered, t_end - t0, (unsigned long)st.leaves_light,
                (unsigned long)st.leaves_eye, (unsigned long)st.dropped, st.max_depth,
                cli_shadow_name(&a->opt, mode, sizeof mode), (unsigned long)st.soft_receivers,
                st.soft_receivers ? (double)st.soft_texels / st.soft_receivers : 0.0,
                (unsigned long long)st.leaves_walked, (unsigned long long)st.leaves_planned,
                (unsigned long)st.budget, (unsigned long)st.coarser, o.covered);
    }
    return ok ? 0 : 1;
}

int main(int argc, char **argv)
{
    args a;
    int rc;
    if (argc >= 2 && !strcmp(argv[1], "wire"))
        return wire_main(argc - 1, argv + 1);
    if (argc >= 2 && !strcmp(argv[1], "compare"))
        return compare_main(argc - 1, argv + 1);
    rc = parse_args(argc, argv, &a);
    if (rc == 1)
        return 0;
    if (rc != 0)
        return rc;
    huge_pages_advise();
    return render(&a);
}
