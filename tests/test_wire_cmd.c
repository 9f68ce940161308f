/* test_wire_cmd.c - `zalpha wire` (ZALPHA_BIN): the wire-frame screen as
 * an OpenEXR image, read back with OpenEXR's own reader, and its PNG:
 *   - the PNG holds exactly the screen the core draws (the one zalpha-fb
 *     shows), for the default screen and a given one, with a selection and
 *     an orbit;
 *   - the EXR's linear R G B encode back to the same sRGB codes (half
 *     precision keeps each within one code), A is 1;
 *   - every 8-bit code survives decode-to-Q3.13 and za_srgb8;
 *   - usage errors and a bad scene leave no file.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "exr_reader.h"
#include "za_pixel.h"
#include "za_testbed.h"

#define SCENE "scenes/testbed.scn"

static char tmpdir[256];
static za_scene scene;

static int run(const char *const argv[])
{
    int status;
    pid_t pid;
    fflush(NULL);
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        int null = open("/dev/null", O_WRONLY);
        dup2(null, STDOUT_FILENO);
        dup2(null, STDERR_FILENO);
        execv(argv[0], (char *const *)argv);
        _exit(127);
    }
    while (waitpid(pid, &status, 0) < 0)
        assert_int_equal(errno, EINTR);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

static const char *zalpha(void)
{
    const char *b = getenv("ZALPHA_BIN");
    return b && *b ? b : "build/zalpha";
}

static void load_scene(void)
{
    static char text[1 << 16];
    FILE *f = fopen(SCENE, "rb");
    size_t n;
    int line;
    assert_non_null(f);
    n = fread(text, 1, sizeof text, f);
    fclose(f);
    assert_int_equal(za_scene_parse(text, n, &scene, &line), ZA_OK);
}

static uint8_t *read_png(const char *path, int *w, int *h)
{
    png_image img;
    uint8_t *rgb;
    memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    assert_true(png_image_begin_read_from_file(&img, path));
    img.format = PNG_FORMAT_RGB;
    rgb = malloc(PNG_IMAGE_SIZE(img));
    assert_true(rgb && png_image_finish_read(&img, NULL, rgb, 0, NULL));
    *w = (int)img.width, *h = (int)img.height;
    return rgb;
}

static double srgb_encode(double v)
{
    v = v < 0 ? 0 : v > 1 ? 1 : v;
    return 255 * (v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1 / 2.4) - 0.055);
}

static void check_screen(const char *const extra[], int sw, int sh, int select, int orbit)
{
    char exr[300], png[300], err[256];
    const char *argv[16];
    int k = 0, w, h;
    uint8_t *got, *row = malloc(3 * (size_t)sw);
    exrr_image img;
    za_testbed t;
    za_layout l;
    snprintf(exr, sizeof exr, "%s/w.exr", tmpdir);
    snprintf(png, sizeof png, "%s/w.png", tmpdir);
    argv[k++] = zalpha(), argv[k++] = "wire", argv[k++] = SCENE, argv[k++] = "-o", argv[k++] = exr;
    argv[k++] = "--preview", argv[k++] = png;
    for (; *extra; extra++)
        argv[k++] = *extra;
    argv[k] = NULL;
    assert_int_equal(run(argv), 0);
    got = read_png(png, &w, &h);
    assert_true(w == sw && h == sh);
    assert_int_equal(exrr_load(exr, &img, err, sizeof err), 0);
    assert_true(img.width == sw && img.height == sh);
    const exrr_channel *c[4] = {exrr_find(&img, "R"), exrr_find(&img, "G"), exrr_find(&img, "B"),
                                exrr_find(&img, "A")};
    assert_true(c[0] && c[1] && c[2] && c[3]);
    load_scene();
    za_testbed_init(&t, &scene);
    za_testbed_select(&t, select);
    za_testbed_orbit(&t, orbit);
    assert_int_equal(za_wire_draw(&scene, 0), ZA_OK);
    za_layout_make(&l, sw, sh, scene.width, scene.height);
    for (int y = 0; y < sh; y++) {
        za_testbed_row(&t, &l, y, row);
        if (memcmp(row, got + 3 * (size_t)y * (size_t)sw, 3 * (size_t)sw) != 0)
            fail_msg("PNG row %d differs from the core's wire-frame screen", y);
        for (int x = 0; x < sw; x++) {
            size_t i = (size_t)y * (size_t)sw + (size_t)x;
            for (int ch = 0; ch < 3; ch++)
                if (fabs(srgb_encode(c[ch]->data[i]) - row[3 * x + ch]) > 1.0)
                    fail_msg("EXR (%d,%d) channel %d: %.5f, screen code %d", x, y, ch, c[ch]->data[i],
                             row[3 * x + ch]);
            assert_true(c[3]->data[i] == 1.0f);
        }
    }
    exrr_free(&img);
    free(got);
    free(row);
}

static void test_default_screen(void **state)
{
    const char *none[] = {NULL};
    (void)state;
    check_screen(none, 1024, 512, 0, 0);
}

static void test_given_screen(void **state)
{
    const char *extra[] = {"--screen", "1280", "800", "--select", "17", "--orbit", "-3", NULL};
    (void)state;
    check_screen(extra, 1280, 800, 17, -3);
}

/* The sRGB codes survive the trip through linear Q3.13. */
static void test_codes_round_trip(void **state)
{
    (void)state;
    for (int c = 0; c < 256; c++) {
        double s = c / 255.0, v = s <= 0.04045 ? s / 12.92 : pow((s + 0.055) / 1.055, 2.4);
        assert_int_equal(za_srgb8((za_q3_13)lround(v * ZA_Q3_13_ONE)), c);
    }
}

static void test_errors_leave_no_file(void **state)
{
    char exr[300];
    struct stat st;
    (void)state;
    snprintf(exr, sizeof exr, "%s/bad.exr", tmpdir);
    const char *bad[][12] = {
        {zalpha(), "wire", SCENE, "-o", exr, "--select", "48", NULL},
        {zalpha(), "wire", SCENE, "-o", exr, "--screen", "0", "10", NULL},
        {zalpha(), "wire", SCENE, NULL},
        {zalpha(), "wire", "/nonexistent.scn", "-o", exr, NULL},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_not_equal(run(bad[i]), 0);
        assert_int_not_equal(stat(exr, &st), 0);
    }
}

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/zalpha-wire-test.XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state)
{
    char cmd[300];
    (void)state;
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_screen),
        cmocka_unit_test(test_given_screen),
        cmocka_unit_test(test_codes_round_trip),
        cmocka_unit_test(test_errors_leave_no_file),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
