/* test_fb_run.c - the whole zalpha-fb program (ZALPHA_FB_BIN, default
 * build/zalpha-fb) against a plain file standing in for the framebuffer
 * (--fb-file), driven by scripted key presses on its standard input:
 *   - after a paint, the file equals the host's rendering (the PNG preview
 *     of `zalpha render`, ZALPHA_BIN) packed into the device's format in the
 *     centred window, over the wire-frame screen drawn by the core, for
 *     16, 24 and 32 bits per pixel and strides longer than a row; bytes
 *     outside what is drawn are left alone;
 *   - every key changes the screen as the same action applied in-process
 *     does (select, change, orbit, the press that leaves a paint);
 *   - a paint saves the edited scene and its image, and the host renders
 *     the saved scene to the same image;
 *   - a missing device, GPIO chip or bad scene: a clear message, a
 *     non-zero exit, and the file untouched.
 */
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <fcntl.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "za_pixel.h"
#include "za_testbed.h"

#define PATH_LEN 1024
#define SCENE "scenes/testbed.scn"

static char tmpdir[256];
static za_scene scene;

static const char *bin(const char *var, const char *def)
{
    const char *b = getenv(var);
    return b && *b ? b : def;
}

static void tmp_path(char *dst, const char *name)
{
    snprintf(dst, PATH_LEN, "%s/%s", tmpdir, name);
}

/* Run argv (argv[0] the program) with `input` on stdin and stderr into
 * err_path; returns the exit status or 128 + signal. */
static int run(const char *const argv[], const char *input, const char *err_path)
{
    int fds[2], status;
    pid_t pid;
    assert_int_equal(pipe(fds), 0);
    fflush(NULL);
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int out = open("/dev/null", O_WRONLY), err = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (out < 0 || err < 0)
            _exit(126);
        close(fds[1]);
        dup2(fds[0], STDIN_FILENO);
        dup2(out, STDOUT_FILENO);
        dup2(err, STDERR_FILENO);
        execv(argv[0], (char *const *)argv);
        _exit(127);
    }
    close(fds[0]);
    if (input && *input) {
        /* a child that fails at start may exit before it reads its input:
         * EPIPE then (SIGPIPE is ignored, see setup), not a failure */
        ssize_t n = write(fds[1], input, strlen(input));
        assert_true(n == (ssize_t)strlen(input) || (n < 0 && errno == EPIPE));
    }
    close(fds[1]);
    while (waitpid(pid, &status, 0) < 0)
        assert_int_equal(errno, EINTR);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
        fail_msg("cannot run %s (set ZALPHA_FB_BIN / ZALPHA_BIN)", argv[0]);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

static uint8_t *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    uint8_t *buf;
    long n;
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    buf = malloc((size_t)n + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    buf[n] = 0;
    *len = (size_t)n;
    return buf;
}

static int contains(const char *path, const char *needle)
{
    size_t n;
    uint8_t *t = slurp(path, &n);
    int found = t && strstr((char *)t, needle) != NULL;
    free(t);
    return found;
}

static void fill_file(const char *path, size_t n, uint8_t byte)
{
    uint8_t *b = malloc(n);
    FILE *f = fopen(path, "wb");
    assert_true(b && f);
    memset(b, byte, n);
    assert_int_equal(fwrite(b, 1, n, f), n);
    fclose(f);
    free(b);
}

static void load_scene(const char *path)
{
    size_t n;
    uint8_t *t = slurp(path, &n);
    int line;
    assert_non_null(t);
    assert_int_equal(za_scene_parse((char *)t, n, &scene, &line), ZA_OK);
    free(t);
}

/* The host program's PNG preview of a scene: 8-bit sRGB rows. */
static uint8_t *host_render(const char *scene_path, int *w, int *h)
{
    char exr[PATH_LEN], png_path[PATH_LEN], err[PATH_LEN];
    png_image img;
    uint8_t *rgb;
    tmp_path(exr, "host.exr");
    tmp_path(png_path, "host.png");
    tmp_path(err, "host.err");
    const char *argv[] = {bin("ZALPHA_BIN", "build/zalpha"), "render", scene_path, "-o", exr,
                          "--preview", png_path, "--quiet", NULL};
    assert_int_equal(run(argv, NULL, err), 0);
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    assert_true(png_image_begin_read_from_file(&img, png_path));
    img.format = PNG_FORMAT_RGB;
    rgb = malloc(PNG_IMAGE_SIZE(img));
    assert_non_null(rgb);
    assert_true(png_image_finish_read(&img, NULL, rgb, 0, NULL));
    *w = (int)img.width, *h = (int)img.height;
    return rgb;
}

typedef struct {
    int w, h, bpp, stride;
} geometry;

static const za_pixel_format *format_of(int bpp)
{
    return bpp == 16 ? &za_format_rgb565 : bpp == 24 ? &za_format_rgb888 : &za_format_xrgb8888;
}

/* Pack n sRGB pixels at (x, y) into a screen image, clipped, as a device would hold them. */
static void put(uint8_t *screen, const geometry *g, int x, int y, const uint8_t *rgb8, int n)
{
    const za_pixel_format *f = format_of(g->bpp);
    if (y < 0 || y >= g->h)
        return;
    if (x < 0)
        rgb8 += 3 * -x, n += x, x = 0;
    if (x + n > g->w)
        n = g->w - x;
    if (n > 0)
        za_pack_row(f, rgb8, n, x, y, screen + (size_t)y * g->stride + (size_t)x * f->bytes_per_pixel);
}

/* zalpha-fb starts by blanking the visible screen; row padding stays. */
static void expect_clear(uint8_t *screen, const geometry *g)
{
    for (int y = 0; y < g->h; y++)
        memset(screen + (size_t)y * g->stride, 0, (size_t)g->w * (size_t)(g->bpp / 8));
}

/* The wire-frame screen for the testbed state t, drawn over `screen`. */
static void expect_wire(uint8_t *screen, const geometry *g, const za_testbed *t, const za_layout *l)
{
    static uint8_t row[3 * 4096];
    int y0 = za_min32(za_min32(l->bars.y, l->image.y), l->progress.y);
    int y1 = za_max32(za_max32(l->bars.y + l->bars.h, l->image.y + l->image.h), l->progress.y + l->progress.h);
    assert_int_equal(za_wire_draw(t->scene, 0), ZA_OK);
    for (int y = za_max32(y0, 0); y < za_min32(y1, g->h); y++) {
        za_testbed_row(t, l, y, row);
        put(screen, g, 0, y, row, g->w);
    }
}

/* After a paint: the progress bar blanked, then the image in its window. */
static void expect_paint(uint8_t *screen, const geometry *g, const za_layout *l, const uint8_t *rgb, int w, int h)
{
    static uint8_t black[3 * 4096];
    for (int y = l->progress.y; y < l->progress.y + l->progress.h; y++)
        put(screen, g, l->progress.x, y, black, l->progress.w);
    for (int y = 0; y < h; y++)
        put(screen, g, l->image.x, l->image.y + y, rgb + 3 * (size_t)y * (size_t)w, w);
}

static void compare(const uint8_t *got, const uint8_t *want, size_t n, const geometry *g, const char *what)
{
    for (size_t i = 0; i < n; i++)
        if (got[i] != want[i])
            fail_msg("%s (%dx%d, %d bpp, stride %d): byte %zu (row %zu, column byte %zu) is %u, want %u",
                     what, g->w, g->h, g->bpp, g->stride, i, i / (size_t)g->stride, i % (size_t)g->stride,
                     got[i], want[i]);
}

/* Run zalpha-fb on a pre-filled file with a key script; returns the file. */
static uint8_t *run_fb(const geometry *g, const char *keys, const char *save_dir, int want_status,
                       const char *want_msg, const char *scene_path)
{
    char fb[PATH_LEN], err[PATH_LEN], w[16], h[16], bpp[16], stride[16];
    size_t n;
    uint8_t *got;
    tmp_path(fb, "fb.raw");
    tmp_path(err, "fb.err");
    snprintf(w, sizeof w, "%d", g->w);
    snprintf(h, sizeof h, "%d", g->h);
    snprintf(bpp, sizeof bpp, "%d", g->bpp);
    snprintf(stride, sizeof stride, "%d", g->stride);
    fill_file(fb, (size_t)g->stride * (size_t)g->h, 0x5A);
    const char *argv[] = {bin("ZALPHA_FB_BIN", "build/zalpha-fb"), "--fb-file", fb, w, h, bpp, stride, "--keys",
                          save_dir ? "--save-dir" : "--no-save", save_dir ? save_dir : scene_path,
                          save_dir ? scene_path : NULL, NULL};
    int status = run(argv, keys, err);
    if (status != want_status || (want_msg && !contains(err, want_msg))) {
        size_t m;
        uint8_t *e = slurp(err, &m);
        fail_msg("zalpha-fb keys \"%s\": exit %d (want %d), stderr: %s", keys, status, want_status,
                 e ? (char *)e : "?");
    }
    got = slurp(fb, &n);
    assert_non_null(got);
    assert_int_equal(n, (size_t)g->stride * (size_t)g->h);
    return got;
}

static void test_paint_each_format(void **state)
{
    static const geometry geos[] = {
        {800, 600, 16, 1664}, /* RGB565, dithered, padded rows */
        {1024, 600, 24, 3076},
        {1280, 800, 32, 5120}, /* the emulated board's screen */
        {640, 480, 32, 2560},  /* smaller than the image: clipped */
    };
    int w, h;
    uint8_t *rgb = host_render(SCENE, &w, &h);
    (void)state;
    for (size_t i = 0; i < sizeof geos / sizeof geos[0]; i++) {
        const geometry *g = &geos[i];
        size_t n = (size_t)g->stride * (size_t)g->h;
        uint8_t *want = malloc(n), *got;
        za_testbed t;
        za_layout l;
        load_scene(SCENE);
        za_testbed_init(&t, &scene);
        za_layout_make(&l, g->w, g->h, scene.width, scene.height);
        memset(want, 0x5A, n);
        expect_clear(want, g);
        expect_wire(want, g, &t, &l);
        expect_paint(want, g, &l, rgb, w, h);
        got = run_fb(g, "p", NULL, 0, "paint done", SCENE);
        compare(got, want, n, g, "after a paint");
        free(got);
        free(want);
    }
    free(rgb);
}

/* Each script against the same actions applied in-process. */
static void test_keys_drive_the_testbed(void **state)
{
    static const struct {
        const char *keys;
        int select, adjust, orbit;
    } cases[] = {
        {"", 0, 0, 0},
        {"n", 1, 0, 0},
        {"]]\033[C", 3, 0, 0},     /* ] ] and the right arrow */
        {"b", -1, 0, 0},
        {"+", 0, 1, 0},
        {"nn--\033[B", 2, -3, 0}, /* the down arrow decreases */
        {"d", 0, 0, 1},
        {"aa,", 0, 0, -3},
        {"n+pn", 1, 1, 0},         /* after a paint, a press only returns to the wire frame */
    };
    geometry g = {1024, 640, 32, 4096};
    (void)state;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        size_t n = (size_t)g.stride * (size_t)g.h;
        uint8_t *want = malloc(n), *got;
        za_testbed t;
        za_layout l;
        load_scene(SCENE);
        za_testbed_init(&t, &scene);
        za_testbed_select(&t, cases[i].select);
        za_testbed_adjust(&t, cases[i].adjust);
        za_testbed_orbit(&t, cases[i].orbit);
        za_layout_make(&l, g.w, g.h, scene.width, scene.height);
        memset(want, 0x5A, n);
        expect_clear(want, &g);
        expect_wire(want, &g, &t, &l);
        got = run_fb(&g, cases[i].keys, NULL, 0, "exit 0", SCENE);
        if (memcmp(got, want, n) != 0)
            fail_msg("keys \"%s\": the screen differs from the in-process testbed", cases[i].keys);
        free(got);
        free(want);
    }
}

/* A paint after edits saves the edited scene and its image; the host renders
 * the saved scene to the same image, which is what the window shows. */
static void test_paint_saves(void **state)
{
    geometry g = {1280, 800, 32, 5120};
    char scn[PATH_LEN], ppm[PATH_LEN];
    size_t n;
    uint8_t *got, *img, *rgb;
    int w, h;
    za_testbed t;
    za_layout l;
    (void)state;
    tmp_path(scn, "zalpha-paint-0001.scn");
    tmp_path(ppm, "zalpha-paint-0001.ppm");
    unlink(scn);
    unlink(ppm);
    got = run_fb(&g, "nnn++++ddp", tmpdir, 0, "saved", SCENE);
    load_scene(SCENE);
    za_testbed_init(&t, &scene);
    za_testbed_select(&t, 3);
    za_testbed_adjust(&t, 4);
    za_testbed_orbit(&t, 2);
    {
        static za_scene saved;
        size_t m;
        uint8_t *text = slurp(scn, &m);
        int line;
        assert_non_null(text);
        assert_int_equal(za_scene_parse((char *)text, m, &saved, &line), ZA_OK);
        assert_memory_equal(saved.patches[0].cp, scene.patches[0].cp, sizeof scene.patches[0].cp);
        assert_memory_equal(&saved.eye, &scene.eye, sizeof scene.eye);
        free(text);
    }
    rgb = host_render(scn, &w, &h);
    img = slurp(ppm, &n);
    assert_non_null(img);
    assert_int_equal(n, 15 + 3 * (size_t)w * (size_t)h); /* "P6\n512 512\n255\n" */
    assert_memory_equal(img + 15, rgb, 3 * (size_t)w * (size_t)h);
    /* and the window shows it */
    za_layout_make(&l, g.w, g.h, w, h);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            const uint8_t *p = got + (size_t)(l.image.y + y) * g.stride + 4 * (size_t)(l.image.x + x);
            const uint8_t *q = rgb + 3 * ((size_t)y * w + x);
            if (p[2] != q[0] || p[1] != q[1] || p[0] != q[2])
                fail_msg("window pixel (%d, %d) differs from the saved scene's rendering", x, y);
        }
    free(got);
    free(img);
    free(rgb);
}

/* Errors: message, non-zero exit, the "screen" untouched. */
static void expect_untouched(const char *fb, size_t n)
{
    size_t m;
    uint8_t *b = slurp(fb, &m);
    assert_non_null(b);
    assert_int_equal(m, n);
    for (size_t i = 0; i < n; i++)
        if (b[i] != 0x5A)
            fail_msg("the file was written at byte %zu after an error", i);
    free(b);
}

static void check_error(const char *const *args, const char *want_msg, int want_status)
{
    char fb[PATH_LEN], err[PATH_LEN];
    const char *argv[16];
    int k = 0, status;
    size_t n = 640 * 4 * 480;
    tmp_path(fb, "fb.raw");
    tmp_path(err, "fb.err");
    fill_file(fb, n, 0x5A);
    argv[k++] = bin("ZALPHA_FB_BIN", "build/zalpha-fb");
    for (; *args; args++)
        argv[k++] = !strcmp(*args, "FB") ? fb : *args;
    argv[k] = NULL;
    status = run(argv, "p", err);
    if (status != want_status || !contains(err, want_msg)) {
        size_t m;
        uint8_t *e = slurp(err, &m);
        fail_msg("%s %s: exit %d (want %d), stderr \"%s\" lacks \"%s\"", argv[1], argv[2], status, want_status,
                 e ? (char *)e : "", want_msg);
    }
    expect_untouched(fb, n);
}

static void test_errors_leave_the_screen(void **state)
{
    char bad_scene[PATH_LEN];
    FILE *f;
    (void)state;
    tmp_path(bad_scene, "bad.scn");
    f = fopen(bad_scene, "w");
    fputs("size 512 512\ncamera eye 0 0 5 look 0 0 0 up 0 1 0 fov 40\nlight a point 0 1 0\npatch bezier\n 1 2\n",
          f);
    fclose(f);
    {
        const char *a[] = {"--fb-file", "FB", "640", "480", "32", "2560", "--gpio", "chip=gpiochip99", SCENE, NULL};
        check_error(a, "gpiochip99: no such GPIO chip", 1);
    }
    {
        /* a stand-in file is not even created when the buttons fail */
        char fresh[PATH_LEN], err[PATH_LEN];
        struct stat st;
        tmp_path(fresh, "never.raw");
        tmp_path(err, "never.err");
        const char *argv[] = {bin("ZALPHA_FB_BIN", "build/zalpha-fb"), "--fb-file", fresh, "640", "480", "32",
                              "2560", "--gpio", "chip=gpiochip99", SCENE, NULL};
        assert_int_equal(run(argv, "p", err), 1);
        assert_int_not_equal(stat(fresh, &st), 0);
    }
    {
        const char *a[] = {"--fb-file", "FB", "100", "480", "32", "400", "--keys", SCENE, NULL};
        check_error(a, "a 100x480 screen is smaller than the testbed's 192x64", 1);
    }
    {
        const char *a[] = {"--fb", "/nonexistent/fb9", "--keys", SCENE, NULL};
        check_error(a, "/nonexistent/fb9: No such file or directory", 1);
    }
    {
        const char *a[] = {"--fb", "/dev/null", "--keys", SCENE, NULL};
        check_error(a, "/dev/null: not a framebuffer device", 1);
    }
    {
        const char *a[] = {"--fb-file", "FB", "640", "480", "8", "640", "--keys", SCENE, NULL};
        check_error(a, "bits per pixel must be 16, 24 or 32", 1);
    }
    {
        const char *a[] = {"--fb-file", "FB", "640", "480", "32", "2560", "--keys", bad_scene, NULL};
        check_error(a, "bad.scn:4: wrong number of values", 1);
    }
    {
        const char *a[] = {"--fb-file", "FB", "640", "480", "32", "2560", "--keys", "--frobnicate", SCENE, NULL};
        check_error(a, "unknown option --frobnicate", 2);
    }
}

static int setup(void **state)
{
    (void)state;
    signal(SIGPIPE, SIG_IGN); /* under load the test died of it (exit 141) in test_errors_leave_the_screen */
    snprintf(tmpdir, sizeof tmpdir, "/tmp/zalpha-fb-test.XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state)
{
    char cmd[PATH_LEN + 16];
    (void)state;
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_paint_each_format),
        cmocka_unit_test(test_keys_drive_the_testbed),
        cmocka_unit_test(test_paint_saves),
        cmocka_unit_test(test_errors_leave_the_screen),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
