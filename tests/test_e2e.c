/* test_e2e.c - the zalpha program end to end, and the host's file writers.
 *
 * Every scene file scenes/NAME.scn (found at run time; none is a failure) is rendered by
 * the real binary (ZALPHA_BIN, default build/zalpha) into a temporary
 * directory, and the EXR is read back with OpenEXR's own reader
 * (exr_reader.c) and checked: size, channel set and types, finite values,
 * coverage and premultiplied colour bounds, depth where covered, and enough
 * content to show that something was rendered.  The PNG preview is read back
 * with libpng, --light-maps must give one file per light (upper.Z lower.Z
 * float depths >= 0, upper.A lower.A half alphas in [0,1]), and a second
 * render must give a byte-identical EXR.  Bad scenes, missing files and
 * usage errors must fail with the documented status and leave no file.
 * Every shadow mode renders each shipped scene that has an area light, and
 * a scene of the test's own (a sphere light, a floor, a floating patch);
 * bad --shadow values exit 2.
 *
 * The writers are also checked directly on synthetic images without
 * symmetry, so that swapped channels, flips and conversion errors show.
 *
 * Environment: ZALPHA_BIN (binary), ZALPHA_SCENES (scene folder, default
 * "scenes").
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <glob.h>
/* half.h's conversions alone, header-only: no libImath to link. */
#define IMATH_HALF_NO_LOOKUP_TABLE
#include <Imath/half.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "exr_reader.h"
#include "exr_writer.h"
#include "png_preview.h"
#include "za_pixel.h"
#include "scene_file.h"
#include "zalpha.h"

#define PATH_LEN 4096

static char tmpdir[PATH_LEN];
static za_scene scene; /* big: off the stack */

/* What a test holds is released by its teardown, also when it fails (a
 * failure longjmps out of the test). */
static exrr_image img;
static char *owned[8];

static char *own(char *p)
{
    size_t i;
    for (i = 0; i < sizeof owned / sizeof owned[0]; i++)
        if (!owned[i]) {
            owned[i] = p;
            return p;
        }
    fail_msg("own(): too many buffers");
    return p;
}

/* ------------------------------------------------------------ helpers */

static const char *zalpha_bin(void)
{
    const char *b = getenv("ZALPHA_BIN");
    return b && *b ? b : "build/zalpha";
}

static const char *scenes_dir(void)
{
    const char *d = getenv("ZALPHA_SCENES");
    return d && *d ? d : "scenes";
}

static void tmp_path(char *dst, const char *name)
{
    int n = snprintf(dst, PATH_LEN, "%s/%s", tmpdir, name);
    assert_true(n > 0 && n < PATH_LEN);
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Run the binary with argv[1..] (argv[0] is filled in); stdout goes to
 * /dev/null, stderr to err_path (or /dev/null).  Returns the exit status,
 * or 128 + signal. */
static int run(const char *argv[], const char *err_path)
{
    pid_t pid;
    int status;

    argv[0] = zalpha_bin();
    fflush(NULL);
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int out = open("/dev/null", O_WRONLY);
        int err = err_path ? open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0644) : out;
        if (out < 0 || err < 0)
            _exit(126);
        dup2(out, STDOUT_FILENO);
        dup2(err, STDERR_FILENO);
        execv(argv[0], (char *const *)argv);
        _exit(127);
    }
    while (waitpid(pid, &status, 0) < 0)
        assert_int_equal(errno, EINTR);
    if (WIFEXITED(status)) {
        if (WEXITSTATUS(status) == 127)
            print_error("cannot run %s (set ZALPHA_BIN)\n", argv[0]);
        return WEXITSTATUS(status);
    }
    return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

/* The whole file, NUL-terminated, or NULL. */
static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    long n;
    if (!f)
        return NULL;
    if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0 &&
        (buf = malloc((size_t)n + 1)) != NULL) {
        if (fread(buf, 1, (size_t)n, f) != (size_t)n) {
            free(buf);
            buf = NULL;
        } else {
            buf[n] = '\0';
            if (len)
                *len = (size_t)n;
        }
    }
    fclose(f);
    return buf;
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fputs(text, f) >= 0, 1);
    assert_int_equal(fclose(f), 0);
}

/* Files in tmpdir whose name starts with prefix (NULL: any) or contains
 * ".tmp." (when tmp_only). */
static int count_files(const char *prefix, int tmp_only)
{
    DIR *d = opendir(tmpdir);
    struct dirent *e;
    int n = 0;
    assert_non_null(d);
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.')
            continue;
        if (tmp_only ? strstr(e->d_name, ".tmp.") != NULL
                     : !prefix || strncmp(e->d_name, prefix, strlen(prefix)) == 0)
            n++;
    }
    closedir(d);
    return n;
}

static void remove_all(void)
{
    DIR *d = opendir(tmpdir);
    struct dirent *e;
    char p[PATH_LEN];
    if (!d)
        return;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        tmp_path(p, e->d_name);
        unlink(p);
    }
    closedir(d);
}

/* Everything in tmpdir but the file keep (a full path, or one elsewhere). */
static void remove_all_but(const char *keep)
{
    DIR *d = opendir(tmpdir);
    struct dirent *e;
    char p[PATH_LEN];
    if (!d)
        return;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        tmp_path(p, e->d_name);
        if (strcmp(p, keep) != 0)
            unlink(p);
    }
    closedir(d);
}

static int group_setup(void **state)
{
    const char *base = getenv("TMPDIR");
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "%s/zalpha_e2e.XXXXXX", base && *base ? base : "/tmp");
    return mkdtemp(tmpdir) ? 0 : -1;
}

/* After every test, whatever happened: an empty temporary folder. */
static int clean(void **state)
{
    size_t i;
    (void)state;
    for (i = 0; i < sizeof owned / sizeof owned[0]; i++) {
        free(owned[i]);
        owned[i] = NULL;
    }
    exrr_free(&img);
    remove_all();
    return 0;
}

static int group_teardown(void **state)
{
    (void)state;
    remove_all();
    rmdir(tmpdir);
    return 0;
}

/* The channel, which must exist with this type. */
static const exrr_channel *need(const exrr_image *im, const char *name, exrr_type type)
{
    const exrr_channel *c = exrr_find(im, name);
    if (!c) {
        fail_msg("channel %s missing", name);
        return NULL;
    }
    if (c->type != type)
        fail_msg("channel %s has type %d, expected %d", name, (int)c->type, (int)type);
    return c;
}

static void load_exr(const char *path, exrr_image *im)
{
    char err[512];
    if (exrr_load(path, im, err, sizeof err) != 0)
        fail_msg("%s: %s", path, err);
}

/* Whether the EXR files a and b hold the same channels with the same
 * pixels, bit for bit. */
static int same_pixels(const char *a, const char *b)
{
    exrr_image ia, ib;
    int same, c;
    load_exr(a, &ia);
    load_exr(b, &ib);
    same = ia.width == ib.width && ia.height == ib.height && ia.n_channels == ib.n_channels &&
           strcmp(ia.compression, ib.compression) == 0;
    for (c = 0; same && c < ia.n_channels; c++)
        same = strcmp(ia.channels[c].name, ib.channels[c].name) == 0 &&
               ia.channels[c].type == ib.channels[c].type &&
               memcmp(ia.channels[c].data, ib.channels[c].data,
                      sizeof(float) * (size_t)ia.width * (size_t)ia.height) == 0;
    exrr_free(&ia);
    exrr_free(&ib);
    return same;
}

/* ------------------------------------------------------ scene checks */

/* The `size` statement read without the core's parser: W and H of the
 * first line whose first token is "size", else the default 512 x 512. */
static void scene_size_by_hand(const char *text, int *w, int *h)
{
    const char *p = text;
    *w = *h = 512;
    while (*p) {
        const char *eol = strchr(p, '\n');
        size_t n = eol ? (size_t)(eol - p) : strlen(p);
        char line[256];
        int a, b;
        if (n >= sizeof line)
            n = sizeof line - 1;
        memcpy(line, p, n);
        line[n] = '\0';
        if (strchr(line, '#'))
            *strchr(line, '#') = '\0';
        if (sscanf(line, " size %d %d", &a, &b) == 2) {
            *w = a;
            *h = b;
            return;
        }
        p = eol ? eol + 1 : p + n;
    }
}

static int grey(const za_vec3 *c) { return c->x == c->y && c->y == c->z; }

/* Does anything in the scene have colour (so R, G, B must differ)? */
static int scene_has_colour(const za_scene *s)
{
    int i;
    if (!grey(&s->ambient) && (s->ambient.x | s->ambient.y | s->ambient.z))
        return 1;
    for (i = 0; i < s->n_lights; i++)
        if (!grey(&s->lights[i].color))
            return 1;
    for (i = 0; i < s->n_patches; i++)
        if (!grey(&s->patches[i].kd))
            return 1;
    return 0;
}

/* Every property a rendered image must have. */
static void check_image(const char *path, const exrr_image *im, const za_scene *s)
{
    const exrr_channel *r = need(im, "R", EXRR_HALF), *g = need(im, "G", EXRR_HALF);
    const exrr_channel *b = need(im, "B", EXRR_HALF), *a = need(im, "A", EXRR_HALF);
    const exrr_channel *z = need(im, "Z", EXRR_FLOAT);
    const exrr_channel *vis[ZA_MAX_LIGHTS];
    size_t n = (size_t)im->width * (size_t)im->height, i;
    long opaque = 0, empty = 0, coloured = 0, varied = 0;
    int l;

    assert_int_equal(im->width, s->width);
    assert_int_equal(im->height, s->height);
    assert_int_equal(im->x_min, 0);
    assert_int_equal(im->y_min, 0);
    assert_int_equal(im->n_channels, 5 + s->n_lights);
    for (l = 0; l < s->n_lights; l++) {
        char name[64];
        snprintf(name, sizeof name, "vis.%s", s->lights[l].name);
        vis[l] = need(im, name, EXRR_HALF);
    }
    for (i = 0; i < n; i++) {
        float A = a->data[i], rgb[3] = {r->data[i], g->data[i], b->data[i]};
        float bound = A * 8.0f * (1.0f + 1.0f / 1024) + 1.0f / 8192;
        int k;
        if (!isfinite(A) || A < 0 || A > 1)
            fail_msg("%s: pixel %zu: A = %g", path, i, A);
        for (k = 0; k < 3; k++)
            if (!isfinite(rgb[k]) || rgb[k] < 0 || rgb[k] > bound)
                fail_msg("%s: pixel %zu: %c = %g with A = %g", path, i, "RGB"[k], rgb[k], A);
        if (!isfinite(z->data[i]) || z->data[i] < 0)
            fail_msg("%s: pixel %zu: Z = %g", path, i, z->data[i]);
        if (A > 0 && !(z->data[i] > 0))
            fail_msg("%s: pixel %zu: covered (A = %g) but Z = %g", path, i, A, z->data[i]);
        if (A == 0 && z->data[i] != 0)
            fail_msg("%s: pixel %zu: empty but Z = %g", path, i, z->data[i]);
        for (l = 0; l < s->n_lights; l++) {
            float v = vis[l]->data[i];
            if (!isfinite(v) || v < 0 || v > 1)
                fail_msg("%s: pixel %zu: vis.%s = %g", path, i, s->lights[l].name, v);
        }
        opaque += A == 1;
        empty += A == 0;
        coloured += rgb[0] != rgb[1] || rgb[1] != rgb[2];
        varied += rgb[0] != r->data[0] || rgb[1] != g->data[0] || rgb[2] != b->data[0];
    }
    print_message("  %s: %dx%d, %ld opaque, %ld empty, %ld coloured pixels\n", path,
                  im->width, im->height, opaque, empty, coloured);
    if (opaque == 0)
        fail_msg("%s: no pixel is fully covered", path);
    if (empty == 0 && varied == 0)
        fail_msg("%s: the image is one flat colour", path);
    if (scene_has_colour(s) && coloured == 0)
        fail_msg("%s: the scene has colour but R = G = B everywhere", path);
}

/* An 8-bit RGB PNG of the expected size, read with libpng. */
static void check_png(const char *path, int width, int height)
{
    FILE *f = fopen(path, "rb");
    png_structp png;
    png_infop info;
    png_uint_32 w, h;
    int depth, type, ilace, y;
    png_bytep row;
    static int failed;

    if (!f)
        fail_msg("%s: %s", path, strerror(errno));
    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    assert_non_null(png);
    info = png_create_info_struct(png);
    assert_non_null(info);
    row = malloc((size_t)width * 3 + 16);
    assert_non_null(row);
    failed = 0;
    if (setjmp(png_jmpbuf(png))) {
        failed = 1;
    } else {
        png_init_io(png, f);
        png_read_info(png, info);
        png_get_IHDR(png, info, &w, &h, &depth, &type, &ilace, NULL, NULL);
        if ((int)w == width && (int)h == height && depth == 8 && type == PNG_COLOR_TYPE_RGB) {
            for (y = 0; y < height; y++)
                png_read_row(png, row, NULL);
            png_read_end(png, NULL);
        }
    }
    png_destroy_read_struct(&png, &info, NULL);
    free(row);
    fclose(f);
    if (failed)
        fail_msg("%s: libpng cannot read it", path);
    assert_int_equal((int)w, width);
    assert_int_equal((int)h, height);
    assert_int_equal(depth, 8);
    assert_int_equal(type, PNG_COLOR_TYPE_RGB);
}

/* A light map: upper.Z and lower.Z FLOAT (depths, finite, >= 0), upper.A and
 * lower.A HALF (alphas in [0,1]), at most ZA_LIGHT_MAP_SIZE square, and the
 * upper layer sees something. */
static void check_light_map(const char *path)
{
    static const char *const zs[] = {"upper.Z", "lower.Z"}, *const as[] = {"upper.A", "lower.A"};
    const exrr_channel *z[2], *a[2];
    size_t i, n, seen = 0;
    int k;
    load_exr(path, &img);
    assert_int_equal(img.n_channels, 4);
    assert_true(img.width >= 1 && img.width <= ZA_LIGHT_MAP_SIZE);
    assert_true(img.height >= 1 && img.height <= ZA_LIGHT_MAP_SIZE);
    for (k = 0; k < 2; k++) {
        z[k] = need(&img, zs[k], EXRR_FLOAT);
        a[k] = need(&img, as[k], EXRR_HALF);
    }
    n = (size_t)img.width * (size_t)img.height;
    for (i = 0; i < n; i++) {
        for (k = 0; k < 2; k++) {
            float d = z[k]->data[i], al = a[k]->data[i];
            if (!isfinite(d) || d < 0)
                fail_msg("%s: texel %zu: %s = %g", path, i, zs[k], d);
            if (!isfinite(al) || al < 0 || al > 1)
                fail_msg("%s: texel %zu: %s = %g", path, i, as[k], al);
        }
        seen += z[0]->data[i] > 0;
    }
    if (seen == 0)
        fail_msg("%s: the light sees nothing", path);
    exrr_free(&img);
}

/* ------------------------------------------------------- scene tests */

static void test_scenes_exist(void **state)
{
    char pat[PATH_LEN];
    glob_t g;
    (void)state;
    snprintf(pat, sizeof pat, "%s/*.scn", scenes_dir());
    if (glob(pat, 0, NULL, &g) != 0 || g.gl_pathc == 0)
        fail_msg("no scenes match %s", pat);
    globfree(&g);
}

static void test_scene(void **state)
{
    const char *scn = *state;
    const char *base = strrchr(scn, '/') ? strrchr(scn, '/') + 1 : scn;
    char stem[256], out[PATH_LEN], again[PATH_LEN], png[PATH_LEN], err[PATH_LEN],
        prefix[300], lm[PATH_LEN], name[600];
    char *text, *x1, *x2;
    size_t n1 = 0, n2 = 0;
    int differ;
    int w, h, l;

    snprintf(stem, sizeof stem, "%.*s", (int)(strcspn(base, ".")), base);
    snprintf(name, sizeof name, "%s.exr", stem);
    tmp_path(out, name);
    snprintf(name, sizeof name, "%s.again.exr", stem);
    tmp_path(again, name);
    snprintf(name, sizeof name, "%s.png", stem);
    tmp_path(png, name);
    snprintf(name, sizeof name, "%s.err", stem);
    tmp_path(err, name);

    /* What the image must be: the scene as the core and as a reader see it. */
    assert_int_equal(scene_file_load(scn, &scene), 0);
    text = own(slurp(scn, NULL));
    assert_non_null(text);
    scene_size_by_hand(text, &w, &h);
    assert_int_equal(scene.width, w);
    assert_int_equal(scene.height, h);

    {
        const char *argv[] = {NULL, "render", scn, "-o", out, "--preview", png,
                              "--light-maps", "--quiet", NULL};
        int rc = run(argv, err);
        if (rc != 0) {
            char *msg = own(slurp(err, NULL));
            fail_msg("zalpha render %s: exit %d: %s", scn, rc, msg ? msg : "");
        }
    }
    assert_int_equal(count_files(NULL, 1), 0); /* no temporary file left */

    load_exr(out, &img);
    check_image(out, &img, &scene);
    exrr_free(&img);
    check_png(png, scene.width, scene.height);

    snprintf(prefix, sizeof prefix, "%s.light.", stem);
    assert_int_equal(count_files(prefix, 0), scene.n_lights);
    for (l = 0; l < scene.n_lights; l++) {
        snprintf(name, sizeof name, "%s.light.%s.exr", stem, scene.lights[l].name);
        tmp_path(lm, name);
        if (!exists(lm))
            fail_msg("%s missing", lm);
        check_light_map(lm);
    }

    {
        const char *argv[] = {NULL, "render", scn, "-o", again, "--quiet", NULL};
        assert_int_equal(run(argv, NULL), 0);
    }
    x1 = own(slurp(out, &n1));
    x2 = own(slurp(again, &n2));
    assert_non_null(x1);
    assert_non_null(x2);
    differ = n1 != n2 || memcmp(x1, x2, n1) != 0;
    if (differ && same_pixels(out, again)) {
        /* ISA-L 2.30's level-1 deflate hashes its first bytes with the
         * stream's address (README, *The image write*): about one process
         * in 8192 codes a chunk in other, equally valid bytes */
        print_message("%s: the two files' ZIP bytes differ, their pixels do not (igzip)\n", scn);
    } else if (differ) {
        /* Both kept beside the temporary folder (which clean() empties):
         * the difference is rare, and the two files are what tells which
         * channels or bytes differ. */
        char keep1[PATH_LEN + 300], keep2[PATH_LEN + 300]; /* tmpdir, stem[256] */
        snprintf(keep1, sizeof keep1, "%s.%s.1.exr", tmpdir, stem);
        snprintf(keep2, sizeof keep2, "%s.%s.2.exr", tmpdir, stem);
        if (rename(out, keep1) != 0 || rename(again, keep2) != 0)
            fail_msg("%s: two renders differ (%zu and %zu bytes)", scn, n1, n2);
        fail_msg("%s: two renders differ (%zu and %zu bytes): kept as %s and %s", scn, n1, n2,
                 keep1, keep2);
    }
    remove_all();
}

/* ------------------------------------------------------- error tests */

#define GOOD_SCENE                                                                         \
    "size 32 24\n"                                                                         \
    "camera eye 0 2 6 look 0 0 0 up 0 1 0 fov 40\n"                                        \
    "light key point 3 5 3\n"                                                              \
    "patch bezier\n"                                                                       \
    " -2 0 -2  -1 0 -2  1 0 -2  2 0 -2   -2 0 -1  -1 1 -1  1 1 -1  2 0 -1\n"               \
    " -2 0  1  -1 1  1  1 1  1  2 0  1   -2 0  2  -1 0  2  1 0  2  2 0  2\n"

static void test_good_scene(void **state)
{
    char scn[PATH_LEN], out[PATH_LEN];
    const char *argv[] = {NULL, "render", scn, "-o", out, "--quiet", NULL};
    (void)state;
    tmp_path(scn, "good.scn");
    tmp_path(out, "good.exr");
    write_text(scn, GOOD_SCENE);
    assert_int_equal(run(argv, NULL), 0);
    assert_true(exists(out));
    remove_all();
}

static void test_bad_scene(void **state)
{
    char scn[PATH_LEN], out[PATH_LEN], png[PATH_LEN], err[PATH_LEN], want[PATH_LEN + 8];
    const char *argv[] = {NULL, "render", scn, "-o", out, "--preview", png, "--light-maps",
                          "--quiet", NULL};
    char *msg;
    (void)state;
    tmp_path(scn, "bad.scn");
    tmp_path(out, "bad.exr");
    tmp_path(png, "bad.png");
    tmp_path(err, "bad.err");
    write_text(scn, "# a scene with a typo\n\nfrobnicate 1 2 3\n" GOOD_SCENE);
    assert_int_not_equal(run(argv, err), 0);
    msg = own(slurp(err, NULL));
    assert_non_null(msg);
    snprintf(want, sizeof want, "%s:3:", scn);
    if (!strstr(msg, want))
        fail_msg("stderr lacks \"%s\": %s", want, msg);
    assert_int_equal(count_files("bad.", 0), 2); /* only bad.scn and bad.err */
    remove_all();
}

static void test_missing_scene(void **state)
{
    char scn[PATH_LEN], out[PATH_LEN], err[PATH_LEN];
    const char *argv[] = {NULL, "render", scn, "-o", out, NULL};
    char *msg;
    (void)state;
    tmp_path(scn, "no_such.scn");
    tmp_path(out, "no_such.exr");
    tmp_path(err, "no_such.err");
    assert_int_equal(run(argv, err), 1);
    msg = own(slurp(err, NULL));
    assert_non_null(msg);
    if (!strstr(msg, scn) || !strstr(msg, strerror(ENOENT)))
        fail_msg("unhelpful message: %s", msg);
    assert_false(exists(out));
    remove_all();
}

static void test_unwritable_output(void **state)
{
    char scn[PATH_LEN], out[PATH_LEN];
    const char *argv[] = {NULL, "render", scn, "-o", out, "--quiet", NULL};
    (void)state;
    tmp_path(scn, "good.scn");
    tmp_path(out, "no_such_dir/good.exr");
    write_text(scn, GOOD_SCENE);
    assert_int_equal(run(argv, NULL), 1);
    assert_int_equal(count_files(NULL, 0), 1); /* just the scene */
    remove_all();
}

/* An output that exists but is not a regular file (a FIFO here; /dev/null
 * as root would be the same) is refused, not renamed over: it stays what it
 * was, and no temporary file is left. */
static void test_output_not_regular(void **state)
{
    static const char *const flags[] = {"-o", "--preview"};
    char scn[PATH_LEN], fifo[PATH_LEN], out[PATH_LEN];
    struct stat st;
    (void)state;
    tmp_path(scn, "good.scn");
    tmp_path(fifo, "fifo");
    tmp_path(out, "good.exr");
    write_text(scn, GOOD_SCENE);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    for (size_t i = 0; i < sizeof flags / sizeof flags[0]; i++) {
        const char *argv[] = {NULL, "render", scn, "-o", i ? out : fifo, flags[i], fifo, "--quiet", NULL};
        if (!i)
            argv[5] = NULL; /* just -o FIFO */
        assert_int_equal(run(argv, NULL), 1);
        assert_int_equal(stat(fifo, &st), 0);
        assert_true(S_ISFIFO(st.st_mode));
        assert_int_equal(count_files(NULL, 1), 0);
        assert_int_equal(access(out, F_OK), -1); /* nothing half done */
    }
    remove_all();
}

static void test_usage(void **state)
{
    char scn[PATH_LEN], out[PATH_LEN];
    (void)state;
    tmp_path(scn, "good.scn");
    tmp_path(out, "u.exr");
    write_text(scn, GOOD_SCENE);
    {
        const char *argv[] = {NULL, NULL};
        assert_int_equal(run(argv, NULL), 2);
    }
    {
        const char *argv[] = {NULL, "paint", scn, "-o", out, NULL};
        assert_int_equal(run(argv, NULL), 2);
    }
    {
        const char *argv[] = {NULL, "render", scn, NULL};
        assert_int_equal(run(argv, NULL), 2);
    }
    {
        const char *argv[] = {NULL, "render", "-o", out, NULL};
        assert_int_equal(run(argv, NULL), 2);
    }
    {
        const char *argv[] = {NULL, "render", scn, "-o", NULL};
        assert_int_equal(run(argv, NULL), 2);
    }
    {
        const char *argv[] = {NULL, "render", scn, "-o", out, "--bias", "steep", NULL};
        assert_int_equal(run(argv, NULL), 2);
    }
    {
        const char *argv[] = {NULL, "render", scn, "-o", out, "--frobnicate", NULL};
        assert_int_equal(run(argv, NULL), 2);
    }
    {
        const char *argv[] = {NULL, "render", scn, "-o", out, "--compression", "lzw", NULL};
        assert_int_equal(run(argv, NULL), 2);
    }
    {
        const char *argv[] = {NULL, "render", scn, "-o", out, "--compression", NULL};
        assert_int_equal(run(argv, NULL), 2);
    }
    assert_false(exists(out));
    {
        const char *argv[] = {NULL, "--help", NULL};
        assert_int_equal(run(argv, NULL), 0);
    }
    {
        const char *argv[] = {NULL, "render", scn, "-o", out, "--bias", "const", "--quiet",
                              "--compression=piz", NULL};
        assert_int_equal(run(argv, NULL), 0);
    }
    assert_true(exists(out));
    load_exr(out, &img);
    assert_string_equal(img.compression, "piz");
    exrr_free(&img);
    remove_all();
}

/* ------------------------------------------------------ shadow modes */

/* A sphere light over a floor, a patch floating between them: a soft
 * shadow whatever the shipped scenes hold. */
#define AREA_SCENE                                                                         \
    "size 64 48\n"                                                                         \
    "camera eye 0 4 6 look 0 0.4 0 up 0 1 0 fov 45\n"                                      \
    "ambient 0.05 0.05 0.05\n"                                                             \
    "light lamp sphere 0.5 5 0.3 radius 0.8\n"                                             \
    "patch bezier kd 0.7 0.7 0.7\n"                                                        \
    " -4 0 4  -1.3333 0 4  1.3333 0 4  4 0 4\n"                                            \
    " -4 0 1.3333  -1.3333 0 1.3333  1.3333 0 1.3333  4 0 1.3333\n"                        \
    " -4 0 -1.3333  -1.3333 0 -1.3333  1.3333 0 -1.3333  4 0 -1.3333\n"                    \
    " -4 0 -4  -1.3333 0 -4  1.3333 0 -4  4 0 -4\n"                                        \
    "patch bezier kd 0.8 0.4 0.2\n"                                                        \
    " -1 1.2 1  -0.3333 1.3 1  0.3333 1.1 1  1 1.2 1\n"                                    \
    " -1 1.1 0.3333  -0.3333 1.4 0.3333  0.3333 1.2 0.3333  1 1.1 0.3333\n"                \
    " -1 1.2 -0.3333  -0.3333 1.0 -0.3333  0.3333 1.3 -0.3333  1 1.2 -0.3333\n"            \
    " -1 1.2 -1  -0.3333 1.3 -1  0.3333 1.1 -1  1 1.2 -1\n"

static int has_area_light(const za_scene *s)
{
    int i;
    for (i = 0; i < s->n_lights; i++)
        if (s->lights[i].kind != ZA_LIGHT_POINT)
            return 1;
    return 0;
}

/* Render scn with `--shadow mode`, check the image (and, when lm, its light
 * maps), that --stats names the mode and counts as covered_px the pixels
 * whose A > 0 in the file; *vis (when given) receives the first light's
 * visibility channel, owned. */
static void render_mode(const char *scn, const char *mode, int lm, float **vis)
{
    char out[PATH_LEN], err[PATH_LEN], want[64], name[600];
    const char *argv[] = {NULL, "render", scn, "-o", out, "--shadow", mode,
                          "--quiet", "--stats", lm ? "--light-maps" : NULL, NULL};
    const char *base = strrchr(scn, '/') ? strrchr(scn, '/') + 1 : scn, *cov;
    unsigned long covered = 0, counted = 0;
    const float *alpha;
    char *msg;
    int rc, l;

    snprintf(name, sizeof name, "mode.%.*s.exr", (int)strcspn(base, "."), base);
    tmp_path(out, name);
    tmp_path(err, "mode.err");
    assert_int_equal(scene_file_load(scn, &scene), 0);
    rc = run(argv, err);
    msg = slurp(err, NULL);
    if (rc != 0) {
        own(msg);
        fail_msg("zalpha render %s --shadow %s: exit %d: %s", scn, mode, rc, msg ? msg : "");
    }
    snprintf(want, sizeof want, " shadow=%s ", mode);
    if (!msg || !strstr(msg, want)) {
        own(msg);
        fail_msg("--shadow %s: the stats line lacks \"%s\": %s", mode, want, msg ? msg : "");
    }
    cov = strstr(msg, " covered_px=");
    if (!cov || sscanf(cov, " covered_px=%lu", &covered) != 1) {
        own(msg);
        fail_msg("--shadow %s: the stats line lacks covered_px: %s", mode, msg);
    }
    free(msg);
    assert_int_equal(count_files(NULL, 1), 0);
    print_message("  --shadow %s:\n", mode);
    load_exr(out, &img);
    check_image(out, &img, &scene);
    alpha = need(&img, "A", EXRR_HALF)->data;
    for (size_t i = 0; i < (size_t)img.width * (size_t)img.height; i++)
        counted += alpha[i] > 0.0f;
    if (covered != counted)
        fail_msg("--shadow %s: covered_px=%lu, %lu pixels with A > 0", mode, covered, counted);
    if (vis) {
        const exrr_channel *v;
        size_t bytes = (size_t)img.width * (size_t)img.height * sizeof(float);
        snprintf(name, sizeof name, "vis.%s", scene.lights[0].name);
        v = need(&img, name, EXRR_HALF);
        *vis = (float *)(void *)own(malloc(bytes));
        assert_non_null(*vis);
        memcpy(*vis, v->data, bytes);
    }
    exrr_free(&img);
    for (l = 0; lm && l < scene.n_lights; l++) {
        char lmp[PATH_LEN];
        snprintf(name, sizeof name, "mode.%.*s.light.%s.exr", (int)strcspn(base, "."), base,
                 scene.lights[l].name);
        tmp_path(lmp, name);
        if (!exists(lmp))
            fail_msg("%s missing", lmp);
        check_light_map(lmp);
    }
    remove_all_but(scn);
}

/* Every shipped scene with an area light, and a scene of our own, render
 * with each shadow mode other than the default; the modes reach the core
 * (a sphere light's penumbra: the reference differs from hard shadows). */
static void test_shadow_modes(void **state)
{
    static const char *const modes[] = {"fossum", "hard", "reference=4"};
    char pat[PATH_LEN], scn[PATH_LEN];
    float *vis_hard = NULL, *vis_ref = NULL;
    size_t i, k, n, differ = 0;
    glob_t g;
    int shipped = 0;
    (void)state;

    snprintf(pat, sizeof pat, "%s/*.scn", scenes_dir());
    if (glob(pat, 0, NULL, &g) != 0)
        g.gl_pathc = 0;
    for (i = 0; i < g.gl_pathc; i++) {
        if (scene_file_load(g.gl_pathv[i], &scene) != 0 || !has_area_light(&scene))
            continue;
        shipped++;
        print_message("  %s (area light)\n", g.gl_pathv[i]);
        for (k = 0; k < sizeof modes / sizeof modes[0]; k++)
            render_mode(g.gl_pathv[i], modes[k], 0, NULL);
    }
    if (g.gl_pathc)
        globfree(&g);
    if (shipped == 0)
        print_message("  no shipped scene has an area light\n");

    tmp_path(scn, "area.scn");
    write_text(scn, AREA_SCENE);
    assert_int_equal(scene_file_load(scn, &scene), 0);
    assert_true(has_area_light(&scene));
    render_mode(scn, "soft", 1, NULL);
    render_mode(scn, "fossum", 1, NULL);
    render_mode(scn, "hard", 1, &vis_hard);
    render_mode(scn, "reference=4", 1, &vis_ref);
    n = (size_t)scene.width * (size_t)scene.height;
    for (i = 0; i < n; i++)
        differ += vis_hard[i] != vis_ref[i];
    print_message("  hard vs reference=4: vis differs in %zu of %zu pixels\n", differ, n);
    if (differ == 0)
        fail_msg("--shadow hard and --shadow reference=4 give the same visibility");
    remove_all();
}

static void test_shadow_usage(void **state)
{
    static const char *const bad[] = {"bogus", "reference=0", "reference=", "reference=4x",
                                      "reference=-4", "reference=4097", "Soft", ""};
    char scn[PATH_LEN], out[PATH_LEN], arg[64];
    size_t i;
    (void)state;
    tmp_path(scn, "good.scn");
    tmp_path(out, "u.exr");
    write_text(scn, GOOD_SCENE);
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        const char *argv[] = {NULL, "render", scn, "-o", out, "--shadow", bad[i], NULL};
        const char *argv_eq[] = {NULL, "render", scn, "-o", out, arg, NULL};
        if (run(argv, NULL) != 2)
            fail_msg("--shadow \"%s\" did not exit 2", bad[i]);
        snprintf(arg, sizeof arg, "--shadow=%s", bad[i]);
        if (run(argv_eq, NULL) != 2)
            fail_msg("%s did not exit 2", arg);
    }
    {
        const char *argv[] = {NULL, "render", scn, "-o", out, "--shadow", NULL};
        assert_int_equal(run(argv, NULL), 2);
    }
    assert_false(exists(out));
    {
        const char *argv[] = {NULL, "render", scn, "-o", out, "--shadow=reference", "--quiet",
                              NULL};
        assert_int_equal(run(argv, NULL), 0);
    }
    assert_true(exists(out));
    remove_all();
}

/* ----------------------------------------------- the writers directly */

/* A 13 x 21 test card without symmetry: an "F" (rows 2..18, columns 2..10)
 * and per-channel ramps that differ, so any swap or flip shows. */
#define CW 13
#define CH 21

static int card_f(int x, int y)
{
    if (x < 2 || x > 10 || y < 2 || y > 18)
        return 0;
    return x <= 4 || y <= 4 || (y >= 9 && y <= 11 && x <= 8);
}

typedef struct {
    za_q3_13 r[CW], g[CW], b[CW];
    za_q1_15 a[CW], v0[CW], v1[CW];
    za_q16 z[CW];
} card_row;

static void card_line(int y, card_row *c, za_scanline *l)
{
    int x;
    for (x = 0; x < CW; x++) {
        int f = card_f(x, y);
        c->a[x] = f ? ZA_Q1_15_ONE : (za_q1_15)(x * 1000 + y);
        c->r[x] = (za_q3_13)(f ? 8192 + x * 1000 : x * 7 + y);
        c->g[x] = (za_q3_13)(y * 3000 + 1);
        c->b[x] = (za_q3_13)(65535 - x * y * 97);
        c->v0[x] = (za_q1_15)(x * 2500);
        c->v1[x] = (za_q1_15)(ZA_Q1_15_ONE - y * 1500);
        c->z[x] = (za_q16)((x + 1) * 65536 + y * 4099 + 1);
    }
    memset(l, 0, sizeof *l);
    l->y = y;
    l->width = CW;
    l->r = c->r;
    l->g = c->g;
    l->b = c->b;
    l->a = c->a;
    l->z = c->z;
    l->n_vis = 2;
    l->vis[0] = c->v0;
    l->vis[1] = c->v1;
}

/* The card through one codec: written, read back by OpenEXRCore's own
 * decoder, every value as converted. */
static void write_card(exrw_compression codec, const char *name)
{
    /* Light 0 is "zeta", light 1 "alpha": the file sorts them the other way. */
    const char *const lights[] = {"zeta", "alpha"};
    char out[PATH_LEN];
    exrr_image *im = &img;
    card_row c;
    za_scanline l;
    exrw *w;
    int x, y;

    tmp_path(out, "card.exr");
    exrw_set_compression(codec);
    w = exrw_open(out, CW, CH, 2, lights);
    exrw_set_compression(EXRW_COMPRESSION_DEFAULT);
    assert_non_null(w);
    for (y = 0; y < CH; y++) {
        card_line(y, &c, &l);
        assert_int_equal(exrw_sink(w, &l), 0);
    }
    assert_false(exists(out)); /* only the temporary file, so far */
    assert_int_equal(exrw_close(w), 0);
    assert_int_equal(exrw_commit(w), 0);
    assert_int_equal(count_files(NULL, 1), 0);

    load_exr(out, im);
    assert_int_equal(im->width, CW);
    assert_int_equal(im->height, CH);
    assert_string_equal(im->compression, name);
    assert_int_equal(im->n_channels, 7);
    {
        const char *order[] = {"A", "B", "G", "R", "Z", "vis.alpha", "vis.zeta"};
        for (x = 0; x < 7; x++)
            assert_string_equal(im->channels[x].name, order[x]);
    }
    for (y = 0; y < CH; y++) {
        card_line(y, &c, &l);
        for (x = 0; x < CW; x++) {
            size_t i = (size_t)y * CW + (size_t)x;
#define SAME(chan, type, want)                                                              \
    do {                                                                                   \
        float got_ = need(im, chan, type)->data[i], want_ = (want);                       \
        if (got_ != want_)                                                                 \
            fail_msg("%s(%d,%d) = %.9g, expected %.9g", chan, x, y, got_, want_);          \
    } while (0)
            SAME("R", EXRR_HALF, imath_half_to_float(imath_float_to_half(c.r[x] / 8192.0f)));
            SAME("G", EXRR_HALF, imath_half_to_float(imath_float_to_half(c.g[x] / 8192.0f)));
            SAME("B", EXRR_HALF, imath_half_to_float(imath_float_to_half(c.b[x] / 8192.0f)));
            SAME("A", EXRR_HALF, imath_half_to_float(imath_float_to_half(c.a[x] / 32768.0f)));
            SAME("vis.zeta", EXRR_HALF,
                 imath_half_to_float(imath_float_to_half(c.v0[x] / 32768.0f)));
            SAME("vis.alpha", EXRR_HALF,
                 imath_half_to_float(imath_float_to_half(c.v1[x] / 32768.0f)));
            SAME("Z", EXRR_FLOAT, (float)(c.z[x] / 65536.0));
#undef SAME
        }
    }
    /* The F reads the right way: top-left stroke set, top-right of the
     * middle bar clear, bottom-right clear. */
    assert_true(need(im, "A", EXRR_HALF)->data[2 * CW + 10] == 1.0f);
    assert_true(need(im, "A", EXRR_HALF)->data[10 * CW + 10] < 1.0f);
    assert_true(need(im, "A", EXRR_HALF)->data[18 * CW + 2] == 1.0f);
    assert_true(need(im, "A", EXRR_HALF)->data[18 * CW + 10] < 1.0f);
}

static void test_exr_writer_card(void **state)
{
    static const char *const names[] = {"none", "rle", "zips", "zip", "piz"};
    exrw_compression codec;
    (void)state;
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        assert_int_equal(exrw_compression_parse(names[i], &codec), 0);
        write_card(codec, names[i]);
        exrr_free(&img);
        remove_all();
    }
    assert_int_equal(exrw_compression_parse("zip", &codec), 0);
    assert_int_equal(codec, EXRW_COMPRESSION_DEFAULT);
    assert_int_equal(exrw_compression_parse("lzw", &codec), -1);
    assert_int_equal(exrw_compression_parse("ZIP", &codec), -1);
}

/* Every 16-bit code through the sink: a 256 x 256 image whose pixel
 * y * 256 + x holds code y * 256 + x in A and the visibility (Q1.15), and
 * in R, G, B (Q3.13, G and B permuted), read back as the half
 * imath_float_to_half makes of code / 32768 or code / 8192 (the writer's
 * tables, built without it). */
#define EVERY_W 256
static void every_code_line(int y, za_q3_13 *r, za_q3_13 *g, za_q3_13 *b, za_q16 *z, za_scanline *l)
{
    for (int x = 0; x < EVERY_W; x++) {
        uint16_t code = (uint16_t)(y * EVERY_W + x);
        r[x] = code, g[x] = (za_q3_13)(code ^ 0x5A5Au), b[x] = (za_q3_13)(65535u - code);
        z[x] = (za_q16)code;
    }
    memset(l, 0, sizeof *l);
    l->y = y, l->width = EVERY_W, l->n_vis = 1;
    l->r = r, l->g = g, l->b = b, l->a = r, l->z = z, l->vis[0] = r;
}

static void test_exr_writer_every_code(void **state)
{
    static const char *const lights[] = {"key"};
    static za_q3_13 r[EVERY_W], g[EVERY_W], b[EVERY_W];
    static za_q16 z[EVERY_W];
    char out[PATH_LEN];
    exrr_image *im = &img;
    za_scanline l;
    exrw *w;
    (void)state;
    tmp_path(out, "every.exr");
    w = exrw_open(out, EVERY_W, EVERY_W, 1, lights);
    assert_non_null(w);
    for (int y = 0; y < EVERY_W; y++) {
        every_code_line(y, r, g, b, z, &l);
        assert_int_equal(exrw_sink(w, &l), 0);
    }
    assert_int_equal(exrw_close(w), 0);
    assert_int_equal(exrw_commit(w), 0);
    load_exr(out, im);
    for (int y = 0; y < EVERY_W; y++) {
        every_code_line(y, r, g, b, z, &l);
        for (int x = 0; x < EVERY_W; x++) {
            size_t i = (size_t)y * EVERY_W + (size_t)x;
            const float q13[3] = {imath_half_to_float(imath_float_to_half(r[x] / 8192.0f)),
                                  imath_half_to_float(imath_float_to_half(g[x] / 8192.0f)),
                                  imath_half_to_float(imath_float_to_half(b[x] / 8192.0f))};
            const float q15 = imath_half_to_float(imath_float_to_half(r[x] / 32768.0f));
            if (need(im, "R", EXRR_HALF)->data[i] != q13[0] || need(im, "G", EXRR_HALF)->data[i] != q13[1] ||
                need(im, "B", EXRR_HALF)->data[i] != q13[2] || need(im, "A", EXRR_HALF)->data[i] != q15 ||
                need(im, "vis.key", EXRR_HALF)->data[i] != q15)
                fail_msg("code %u: R G B %.9g %.9g %.9g A %.9g vis %.9g", (unsigned)r[x],
                         need(im, "R", EXRR_HALF)->data[i], need(im, "G", EXRR_HALF)->data[i],
                         need(im, "B", EXRR_HALF)->data[i], need(im, "A", EXRR_HALF)->data[i],
                         need(im, "vis.key", EXRR_HALF)->data[i]);
        }
    }
    exrr_free(im);
}

/* A line's promise of zeros (zero_left, zero_right) changes no byte: the
 * card's rows zero outside [y, CW - y / 2), written once with the
 * promise and once without, give the same file. */
static void test_exr_writer_zero_promise(void **state)
{
    static const char *const lights[] = {"zeta", "alpha"};
    char out[2][PATH_LEN];
    char *bytes[2];
    size_t len[2];
    (void)state;
    tmp_path(out[0], "promised.exr");
    tmp_path(out[1], "unpromised.exr");
    for (int k = 0; k < 2; k++) {
        exrw *w = exrw_open(out[k], CW, CH, 2, lights);
        assert_non_null(w);
        for (int y = 0; y < CH; y++) {
            card_row c;
            za_scanline l;
            int lo = y < CW ? y : CW, hi = CW - y / 2 > lo ? CW - y / 2 : lo;
            card_line(y, &c, &l);
            for (int x = 0; x < CW; x++)
                if (x < lo || x >= hi)
                    c.r[x] = c.g[x] = c.b[x] = c.a[x] = c.v0[x] = c.v1[x] = 0, c.z[x] = 0;
            if (k == 0)
                l.zero_left = lo, l.zero_right = CW - hi;
            assert_int_equal(exrw_sink(w, &l), 0);
        }
        assert_int_equal(exrw_close(w), 0);
        assert_int_equal(exrw_commit(w), 0);
        bytes[k] = slurp(out[k], &len[k]);
        assert_non_null(bytes[k]);
    }
    assert_int_equal(len[0], len[1]);
    assert_memory_equal(bytes[0], bytes[1], len[0]);
    free(bytes[0]);
    free(bytes[1]);
}

/* Empty chunks between full ones, in every codec: a CW x 140 image (ZIP
 * chunks of 16 lines, the last of 12; PIZ of 32, the last of 12) whose
 * rows are the card's, or 0 outside a span that changes from chunk to
 * chunk, or 0 throughout (most of them, the last chunks too), some with
 * the promise, read back by OpenEXRCore's decoder: every sample as
 * converted, every empty chunk all 0 (the writer makes an empty chunk's
 * bytes once per file and size). */
#define SPARSE_H 140
static int sparse_shift; /* the spans moved down by this many lines */
static void sparse_span(int y, int *lo, int *hi)
{
    y -= sparse_shift;
    *lo = *hi = 0;                           /* empty */
    if (y < 0)                               /* above the moved spans */
        ;
    else if (y < 3)                          /* whole rows */
        *lo = 0, *hi = CW;
    else if (y >= 40 && y < 44)              /* narrowing */
        *lo = y - 38, *hi = CW - (y - 40);
    else if (y >= 56 && y < 60)              /* another span, a chunk later */
        *lo = 5, *hi = 9;
}

static void sparse_line(int y, card_row *c, za_scanline *l)
{
    int lo, hi;
    sparse_span(y, &lo, &hi);
    card_line(y % CH, c, l);
    l->y = y;
    for (int x = 0; x < CW; x++)
        if (x < lo || x >= hi)
            c->r[x] = c->g[x] = c->b[x] = c->a[x] = c->v0[x] = c->v1[x] = 0, c->z[x] = 0;
    if (y % 2 == 0) /* the promise on half the lines */
        l->zero_left = lo < hi ? lo : CW, l->zero_right = lo < hi ? CW - hi : 0;
}

/* Every codec, with 2 lights (a line of 13 pixels is 208 bytes) and 1
 * (182 bytes: Z's floats 2 mod 4 bytes into odd lines), the spans at the
 * top and a ZIP chunk lower (the first chunk empty). */
static void test_exr_writer_empty_chunks(void **state)
{
    static const char *const lights[] = {"zeta", "alpha"};
    static const exrw_compression codecs[] = {EXRW_NONE, EXRW_RLE, EXRW_ZIPS, EXRW_ZIP,
                                              EXRW_PIZ};
    char out[PATH_LEN];
    exrr_image *im = &img;
    card_row c;
    za_scanline l;
    (void)state;
    tmp_path(out, "sparse.exr");
    for (int run = 0; run < 4; run++) {
        const int n_lights = run < 2 ? 2 : 1;
        sparse_shift = run % 2 ? 16 : 0;
        for (size_t k = 0; k < sizeof codecs / sizeof codecs[0]; k++) {
            exrw *w;
            exrw_set_compression(codecs[k]);
            w = exrw_open(out, CW, SPARSE_H, n_lights, lights);
            exrw_set_compression(EXRW_COMPRESSION_DEFAULT);
            assert_non_null(w);
            for (int y = 0; y < SPARSE_H; y++) {
                sparse_line(y, &c, &l);
                l.n_vis = n_lights;
                assert_int_equal(exrw_sink(w, &l), 0);
            }
            assert_int_equal(exrw_close(w), 0);
            assert_int_equal(exrw_commit(w), 0);
            load_exr(out, im);
            assert_int_equal(im->n_channels, 5 + n_lights);
            for (int y = 0; y < SPARSE_H; y++) {
                sparse_line(y, &c, &l);
                for (int x = 0; x < CW; x++) {
                    size_t i = (size_t)y * CW + (size_t)x;
                    const float want[7] = {
                        imath_half_to_float(imath_float_to_half(c.a[x] / 32768.0f)),
                        imath_half_to_float(imath_float_to_half(c.b[x] / 8192.0f)),
                        imath_half_to_float(imath_float_to_half(c.g[x] / 8192.0f)),
                        imath_half_to_float(imath_float_to_half(c.r[x] / 8192.0f)),
                        (float)(c.z[x] / 65536.0),
                        imath_half_to_float(imath_float_to_half(c.v1[x] / 32768.0f)),
                        imath_half_to_float(imath_float_to_half(c.v0[x] / 32768.0f))};
                    static const char *const name[7] = {"A", "B", "G", "R", "Z", "vis.alpha", "vis.zeta"};
                    for (int ch = 0; ch < 7; ch++) {
                        float got;
                        if (ch == 5 && n_lights == 1) /* no light alpha */
                            continue;
                        got = need(im, name[ch], ch == 4 ? EXRR_FLOAT : EXRR_HALF)->data[i];
                        if (got != want[ch])
                            fail_msg("%d lights, shift %d, codec %zu: %s(%d,%d) = %.9g, expected %.9g",
                                     n_lights, sparse_shift, k, name[ch], x, y, got, want[ch]);
                    }
                }
            }
            exrr_free(im);
            remove_all();
        }
    }
    sparse_shift = 0;
}

/* Incomplete or refused images leave nothing behind. */
static void test_exr_writer_failures(void **state)
{
    const char *const lights[] = {"key"};
    char out[PATH_LEN];
    card_row c;
    za_scanline l;
    exrw *w;
    (void)state;

    tmp_path(out, "short.exr");
    w = exrw_open(out, CW, CH, 1, lights);
    assert_non_null(w);
    card_line(0, &c, &l);
    l.n_vis = 1;
    assert_int_equal(exrw_sink(w, &l), 0);
    l.y = 2; /* a line skipped */
    assert_int_not_equal(exrw_sink(w, &l), 0);
    assert_int_not_equal(exrw_close(w), 0);
    assert_int_not_equal(exrw_commit(w), 0);
    assert_int_equal(count_files(NULL, 0), 0);

    w = exrw_open(out, CW, CH, 1, lights);
    assert_non_null(w);
    assert_int_equal(exrw_sink(w, &l) != 0, 1); /* y = 2 first */
    exrw_discard(w);
    assert_int_equal(count_files(NULL, 0), 0);

    w = exrw_open(out, CW, CH, 1, lights);
    assert_non_null(w);
    exrw_discard(w); /* nothing written at all */
    assert_int_equal(count_files(NULL, 0), 0);

    tmp_path(out, "no_such_dir/x.exr");
    assert_null(exrw_open(out, CW, CH, 1, lights));
}

/* Random pixels barely compress: OpenEXRCore 3.1.5's ZIP encoder then
 * sometimes stores deflated bytes exactly as long as the raw ones, which its
 * decoder takes for raw data (OpenEXR issue #2306).  Without the writer's
 * guard, several of these seeds come back corrupted. */
static void test_exr_writer_incompressible(void **state)
{
    enum { RW = 8, RH = 16 };
    static za_q3_13 r[RH][RW], g[RH][RW], b[RH][RW];
    static za_q1_15 a[RH][RW];
    static za_q16 z[RH][RW];
    char out[PATH_LEN];
    uint64_t s;
    int seed, x, y;
    (void)state;

    tmp_path(out, "random.exr");
    for (seed = 0; seed < 100; seed++) {
        exrw *w = exrw_open(out, RW, RH, 0, NULL);
        const exrr_channel *cr, *cz;
        s = 0x9E3779B97F4A7C15ull * (uint64_t)(seed * 1000 + 1);
        for (y = 0; y < RH; y++)
            for (x = 0; x < RW; x++) {
#define RND() (s ^= s << 13, s ^= s >> 7, s ^= s << 17, (uint32_t)(s >> 32))
                r[y][x] = (za_q3_13)RND();
                g[y][x] = (za_q3_13)RND();
                b[y][x] = (za_q3_13)RND();
                a[y][x] = (za_q1_15)(RND() & 0x7fff);
                z[y][x] = (za_q16)RND();
#undef RND
            }
        assert_non_null(w);
        for (y = 0; y < RH; y++) {
            za_scanline l;
            memset(&l, 0, sizeof l);
            l.y = y;
            l.width = RW;
            l.r = r[y];
            l.g = g[y];
            l.b = b[y];
            l.a = a[y];
            l.z = z[y];
            assert_int_equal(exrw_sink(w, &l), 0);
        }
        assert_int_equal(exrw_close(w), 0);
        assert_int_equal(exrw_commit(w), 0);
        load_exr(out, &img);
        cr = need(&img, "R", EXRR_HALF);
        cz = need(&img, "Z", EXRR_FLOAT);
        for (y = 0; y < RH; y++)
            for (x = 0; x < RW; x++)
                if (cr->data[y * RW + x] !=
                        imath_half_to_float(imath_float_to_half(r[y][x] / 8192.0f)) ||
                    cz->data[y * RW + x] != (float)(z[y][x] / 65536.0))
                    fail_msg("seed %d: pixel (%d,%d) corrupted", seed, x, y);
        exrr_free(&img);
    }
}

/* The writer's rounding (Imath's float -> half) is the nearest half, ties
 * to even, for every Q3.13 and Q1.15 value, and the special cases give the
 * bit patterns IEEE 754 binary16 prescribes. */
static void test_half(void **state)
{
    uint32_t v;
    (void)state;
    for (v = 0; v < 65536; v++) {
        int k;
        for (k = 0; k < 2; k++) {
            float f = (float)v / (k ? 32768.0f : 8192.0f);
            uint16_t h = imath_float_to_half(f);
            float got = imath_half_to_float(h), lo, hi;
            lo = h > 0 ? imath_half_to_float((uint16_t)(h - 1)) : -1;
            hi = imath_half_to_float((uint16_t)(h + 1));
            if (fabsf(got - f) > fabsf(lo - f) || fabsf(got - f) > fabsf(hi - f) ||
                ((fabsf(got - f) == fabsf(lo - f) || fabsf(got - f) == fabsf(hi - f)) &&
                 (h & 1)))
                fail_msg("%u/%s: half 0x%04x = %.9g is not the nearest even", v,
                         k ? "32768" : "8192", h, got);
        }
    }
    assert_int_equal(imath_float_to_half(0.0f), 0x0000);
    assert_int_equal(imath_float_to_half(-0.0f), 0x8000);
    assert_int_equal(imath_float_to_half(1.0f), 0x3c00);
    assert_int_equal(imath_float_to_half(-2.0f), 0xc000);
    assert_int_equal(imath_float_to_half(65504.0f), 0x7bff);
    assert_int_equal(imath_float_to_half(65519.0f), 0x7bff);
    assert_int_equal(imath_float_to_half(65520.0f), 0x7c00);
    assert_int_equal(imath_float_to_half(1e9f), 0x7c00);
    assert_int_equal(imath_float_to_half(INFINITY), 0x7c00);
    assert_int_equal(imath_float_to_half(ldexpf(1, -24)), 0x0001);
    assert_int_equal(imath_float_to_half(ldexpf(1, -25)), 0x0000); /* tie to even */
    assert_int_equal(imath_float_to_half(ldexpf(3, -26)), 0x0001);
    assert_int_equal(imath_float_to_half(ldexpf(1, -14)), 0x0400);
    assert_int_equal(imath_float_to_half(1e-30f), 0x0000);
    assert_true(isnan(imath_half_to_float(imath_float_to_half(NAN))));
    assert_true(imath_half_to_float(0x0001) == ldexpf(1, -24));
    assert_true(imath_half_to_float(0x7bff) == 65504.0f);
}

static void test_png_preview_card(void **state)
{
    char out[PATH_LEN];
    card_row c;
    za_scanline l;
    pngp *p;
    FILE *f;
    png_structp png;
    png_infop info;
    png_byte row[CW * 3];
    static int y, failed;
    (void)state;

    /* The transfer function at known points. */
    assert_int_equal(za_srgb8(0), 0);
    assert_int_equal(za_srgb8(ZA_Q3_13_ONE), 255);
    assert_int_equal(za_srgb8(60000), 255);      /* clamped */
    assert_int_equal(za_srgb8(ZA_Q3_13_ONE / 2), 188); /* 0.7354 * 255 = 187.5 */
    assert_int_equal(za_srgb8(ZA_Q3_13_ONE / 100), 25); /* 0.01: 0.0998 * 255 */
    assert_int_equal(za_srgb8(16), 6); /* 0.00195: linear part, 12.92 v */

    tmp_path(out, "card.png");
    p = pngp_open(out, CW, CH);
    assert_non_null(p);
    for (y = 0; y < CH; y++) {
        card_line(y, &c, &l);
        assert_int_equal(pngp_sink(p, &l), 0);
    }
    assert_int_equal(pngp_close(p), 0);
    assert_int_equal(pngp_commit(p), 0);
    assert_int_equal(count_files(NULL, 1), 0);
    check_png(out, CW, CH);

    f = fopen(out, "rb");
    assert_non_null(f);
    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    info = png_create_info_struct(png);
    failed = 0;
    if (setjmp(png_jmpbuf(png))) {
        failed = 1;
    } else {
        png_init_io(png, f);
        png_read_info(png, info);
        assert_true(png_get_valid(png, info, PNG_INFO_sRGB) != 0);
        for (y = 0; y < CH; y++) {
            int x;
            png_read_row(png, row, NULL);
            card_line(y, &c, &l);
            for (x = 0; x < CW; x++)
                if (row[3 * x] != za_srgb8(c.r[x]) || row[3 * x + 1] != za_srgb8(c.g[x]) ||
                    row[3 * x + 2] != za_srgb8(c.b[x]))
                    break;
            if (x < CW)
                break;
        }
    }
    png_destroy_read_struct(&png, &info, NULL);
    fclose(f);
    assert_false(failed);
    if (y < CH)
        fail_msg("PNG row %d differs", y);

    p = pngp_open(out, CW, CH); /* an unfinished preview leaves the old file */
    assert_non_null(p);
    assert_int_not_equal(pngp_close(p), 0);
    pngp_discard(p);
    assert_true(exists(out));
    assert_int_equal(count_files(NULL, 0), 1);
    remove_all();
}

/* ---------------------------------------------------------------- main */

int main(void)
{
    static const struct CMUnitTest fixed[] = {
        cmocka_unit_test_teardown(test_half, clean),
        cmocka_unit_test_teardown(test_exr_writer_card, clean),
        cmocka_unit_test_teardown(test_exr_writer_every_code, clean),
        cmocka_unit_test_teardown(test_exr_writer_zero_promise, clean),
        cmocka_unit_test_teardown(test_exr_writer_empty_chunks, clean),
        cmocka_unit_test_teardown(test_exr_writer_failures, clean),
        cmocka_unit_test_teardown(test_exr_writer_incompressible, clean),
        cmocka_unit_test_teardown(test_png_preview_card, clean),
        cmocka_unit_test_teardown(test_good_scene, clean),
        cmocka_unit_test_teardown(test_bad_scene, clean),
        cmocka_unit_test_teardown(test_missing_scene, clean),
        cmocka_unit_test_teardown(test_unwritable_output, clean),
        cmocka_unit_test_teardown(test_output_not_regular, clean),
        cmocka_unit_test_teardown(test_usage, clean),
        cmocka_unit_test_teardown(test_shadow_usage, clean),
        cmocka_unit_test_teardown(test_shadow_modes, clean),
        cmocka_unit_test_teardown(test_scenes_exist, clean),
    };
    size_t nf = sizeof fixed / sizeof fixed[0], i, n;
    struct CMUnitTest *tests;
    char pat[PATH_LEN];
    glob_t g;
    int rc;

    snprintf(pat, sizeof pat, "%s/*.scn", scenes_dir());
    if (glob(pat, 0, NULL, &g) != 0)
        g.gl_pathc = 0;
    n = nf + g.gl_pathc;
    tests = calloc(n, sizeof *tests);
    if (!tests)
        return 1;
    memcpy(tests, fixed, sizeof fixed);
    for (i = 0; i < g.gl_pathc; i++) {
        struct CMUnitTest *t = &tests[nf + i];
        t->name = g.gl_pathv[i];
        t->test_func = test_scene;
        t->teardown_func = clean;
        t->initial_state = g.gl_pathv[i];
    }
    rc = _cmocka_run_group_tests("e2e", tests, n, group_setup, group_teardown);
    free(tests);
    if (g.gl_pathc)
        globfree(&g);
    return rc;
}
