/* test_testbed.c - the testbed's core parts:
 *   - za_scene_write: every shipped scene, and random Q16.16 values, parse
 *     back exactly;
 *   - valuators: the mapping to control points, clamping, wrapping;
 *   - the eye orbit: distance kept, direction, a full turn returns exactly;
 *   - the anaglyph wire frame: the two eyes' images differ by the parallax
 *     f * sep * (1/w - 1/D) computed here from the camera, with the sign
 *     of the depth, and coincide at the distance of `look`;
 *   - the bars move by the expected rows when a value changes; the layout;
 *   - za_render's progress: every report advances, both phases reach their
 *     totals, and a callback asking to stop stops it with nothing to stream.
 * Core only (plus stdio to read scenes): runs on the host and under qemu.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "scene_round_trip.h"
#include "za_testbed.h"

#define PI 3.14159265358979323846

static za_scene scene_a, scene_b;

/* ------------------------------------------------------------ scene text */

/* write a, parse it into b, compare everything but line numbers */
static void round_trip(za_scene *a)
{
    int line;
    za_status st = scene_round_trip(a, &scene_b, &line);
    if (st != ZA_OK)
        fail_msg("written scene does not parse: line %d: %s", line, za_status_message(st));
    assert_int_equal(a->n_patches, scene_b.n_patches);
    assert_int_equal(a->n_lights, scene_b.n_lights);
    assert_memory_equal(a->lights, scene_b.lights, sizeof a->lights[0] * (size_t)a->n_lights);
    assert_memory_equal(a->patches, scene_b.patches, sizeof a->patches[0] * (size_t)a->n_patches);
    assert_true(a->width == scene_b.width && a->height == scene_b.height);
    assert_memory_equal(&a->eye, &scene_b.eye, sizeof a->eye);
    assert_memory_equal(&a->look, &scene_b.look, sizeof a->look);
    assert_memory_equal(&a->up, &scene_b.up, sizeof a->up);
    assert_int_equal(a->fov_deg, scene_b.fov_deg);
    assert_memory_equal(&a->ambient, &scene_b.ambient, sizeof a->ambient);
}

static void load(const char *path, za_scene *s)
{
    static char buf[1 << 20];
    FILE *f = fopen(path, "rb");
    size_t n;
    int line = 0;
    if (!f)
        fail_msg("%s: cannot open (run from the repository root)", path);
    n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    if (za_scene_parse(buf, n, s, &line) != ZA_OK)
        fail_msg("%s:%d: does not parse", path, line);
}

static const char *const shipped[] = {"scenes/testbed.scn",     "scenes/floating.scn",
                                      "scenes/teapot.scn",      "scenes/soft_sphere.scn",
                                      "scenes/soft_panel.scn",  "scenes/soft_tube.scn",
                                      "scenes/testbed_soft.scn"};

static void test_write_shipped_scenes(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof shipped / sizeof shipped[0]; i++) {
        load(shipped[i], &scene_a);
        round_trip(&scene_a);
    }
}

static uint64_t rng = 0x243f6a8885a308d3u;
static uint32_t next32(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (uint32_t)(rng >> 16);
}

/* every control coordinate a random Q16.16 value, including the extremes */
static void test_write_random_values(void **state)
{
    (void)state;
    load("scenes/testbed.scn", &scene_a);
    for (int round = 0; round < 50; round++) {
        for (int k = 0; k < 16; k++) {
            za_vec3 *p = &scene_a.patches[0].cp[k];
            p->x = (za_q16)next32();
            p->y = (za_q16)(next32() >> (next32() & 31)); /* small magnitudes too */
            p->z = -(za_q16)(next32() & 0xFFFF);
        }
        scene_a.patches[0].cp[0].x = INT32_MIN;
        scene_a.patches[0].cp[1].x = INT32_MAX;
        scene_a.patches[0].cp[2].x = 1;
        scene_a.patches[0].cp[3].x = -1;
        round_trip(&scene_a);
    }
}

/* ------------------------------------------------------------- valuators */

static void test_valuators(void **state)
{
    za_testbed t;
    (void)state;
    load("scenes/testbed.scn", &scene_a);
    za_testbed_init(&t, &scene_a);
    /* valuator 3k + axis is control point k's coordinate */
    for (int i = 0; i < ZA_VALUATORS; i++) {
        const za_vec3 *p = &scene_a.patches[0].cp[i / 3];
        assert_int_equal(za_valuator(&t, i), i % 3 == 0 ? p->x : i % 3 == 1 ? p->y : p->z);
    }
    za_testbed_select(&t, -1);
    assert_int_equal(t.selected, 47);
    za_testbed_select(&t, 2);
    assert_int_equal(t.selected, 1);
    za_testbed_select(&t, 4 * 48 + 4); /* wraps any distance */
    assert_int_equal(t.selected, 5);  /* point 1, z = -1 */
    za_testbed_adjust(&t, 1);
    assert_int_equal(scene_a.patches[0].cp[1].z, -65536 + ZA_VALUATOR_STEP_Q16);
    za_testbed_adjust(&t, -100);
    assert_int_equal(scene_a.patches[0].cp[1].z, -65536); /* clamped */
    za_testbed_adjust(&t, 1000);
    assert_int_equal(scene_a.patches[0].cp[1].z, 65536);
    /* out-of-range coordinates show clamped and step from where they are */
    scene_a.patches[0].cp[1].z = 5 * 65536;
    assert_int_equal(za_valuator(&t, 5), 65536);
    za_testbed_adjust(&t, -1);
    assert_int_equal(scene_a.patches[0].cp[1].z, 5 * 65536 - ZA_VALUATOR_STEP_Q16);
    za_testbed_adjust(&t, 1000);
    assert_int_equal(scene_a.patches[0].cp[1].z, 5 * 65536 + 999 * ZA_VALUATOR_STEP_Q16);
    scene_a.patches[0].cp[1].z = INT32_MAX - 10;
    za_testbed_adjust(&t, 1);
    assert_int_equal(scene_a.patches[0].cp[1].z, INT32_MAX); /* saturates */
}

static void test_orbit(void **state)
{
    za_testbed t;
    double d0, dx, dz;
    (void)state;
    load("scenes/testbed.scn", &scene_a);
    za_testbed_init(&t, &scene_a);
    dx = (scene_a.eye.x - scene_a.look.x) / 65536.0, dz = (scene_a.eye.z - scene_a.look.z) / 65536.0;
    d0 = hypot(dx, dz);
    za_testbed_orbit(&t, 1);
    /* the eye moved to its right: along forward x up, forward = look - eye */
    {
        double fx = -dx, fz = -dz, rx = -fz, rz = fx; /* (f x y) for y up: (-fz, 0, fx) */
        double mx = (t.eye0.x - scene_a.eye.x) / -65536.0, mz = (t.eye0.z - scene_a.eye.z) / -65536.0;
        assert_true(mx * rx + mz * rz > 0);
    }
    for (int k = 1; k <= 40; k++) {
        double ex = (scene_a.eye.x - scene_a.look.x) / 65536.0, ez = (scene_a.eye.z - scene_a.look.z) / 65536.0;
        double a = atan2(ex, ez) - atan2(dx, dz), want = k * ZA_ORBIT_STEP_DEG * PI / 180;
        assert_true(fabs(hypot(ex, ez) - d0) < 4.0 / 65536);
        assert_true(fabs(remainder(a - want, 2 * PI)) < 1e-4);
        assert_int_equal(scene_a.eye.y, t.eye0.y);
        za_testbed_orbit(&t, 1);
    }
    za_testbed_orbit(&t, -41 + 36); /* net orbit 36 steps = a full turn */
    assert_memory_equal(&scene_a.eye, &t.eye0, sizeof t.eye0);
}

/* ------------------------------------------------------------ wire frame */

/* A flat Bezier patch, the square [-1,1]^2 at depth z, camera on +z. */
static void flat_scene(za_scene *s, double z)
{
    static const char head[] = "size 512 512\n"
                               "camera eye 0 0 5 look 0 0 0 up 0 1 0 fov 40\n"
                               "light l point 0 0 10\n"
                               "patch bezier\n";
    char buf[2048];
    int n = snprintf(buf, sizeof buf, "%s", head), line;
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            n += snprintf(buf + n, sizeof buf - (size_t)n, " %.5f %.5f %.5f", -1 + 2 * c / 3.0,
                          -1 + 2 * r / 3.0, z);
    assert_int_equal(za_scene_parse(buf, (size_t)n, s, &line), ZA_OK);
}

/* The leftmost column on row y holding a bit, -1 if none. */
static int leftmost(int y, uint8_t bit)
{
    int w, h;
    za_wire_size(&w, &h);
    for (int x = 0; x < w; x++)
        if (za_wire_row(y)[x] & bit)
            return x;
    return -1;
}

static double expected_parallax(double w)
{
    double focal = 256 / tan(20 * PI / 180), sep = 5.0 / 30; /* default: D / 30 */
    return focal * sep * (1 / w - 1 / 5.0);
}

static void test_wire_parallax(void **state)
{
    static const double depth[] = {1.0, -2.0, 2.0};
    (void)state;
    for (size_t i = 0; i < sizeof depth / sizeof depth[0]; i++) {
        double want = expected_parallax(5 - depth[i]);
        flat_scene(&scene_a, depth[i]);
        assert_int_equal(za_wire_draw(&scene_a, 0), ZA_OK);
        /* the patch's left edge (u = 0) on the middle rows */
        for (int y = 236; y <= 276; y += 10) {
            int xl = leftmost(y, ZA_WIRE_LEFT), xr = leftmost(y, ZA_WIRE_RIGHT);
            assert_true(xl >= 0 && xr >= 0);
            if (fabs((xl - xr) - want) > 1.0)
                fail_msg("depth %.1f row %d: left %d right %d, parallax %d, want %.2f", depth[i], y, xl,
                         xr, xl - xr, want);
        }
    }
    /* a given separation scales it */
    flat_scene(&scene_a, 1.0);
    assert_int_equal(za_wire_draw(&scene_a, 2 * 65536 / 3), ZA_OK); /* 4x the default 1/6 */
    {
        int d = leftmost(256, ZA_WIRE_LEFT) - leftmost(256, ZA_WIRE_RIGHT);
        assert_true(fabs(d - 4 * expected_parallax(4)) <= 1.0);
    }
}

/* At the distance of `look` the two images coincide. */
static void test_wire_convergence(void **state)
{
    int w, h, both = 0, one = 0;
    (void)state;
    flat_scene(&scene_a, 0.0);
    assert_int_equal(za_wire_draw(&scene_a, 0), ZA_OK);
    za_wire_size(&w, &h);
    assert_true(w == 512 && h == 512);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            uint8_t m = za_wire_row(y)[x];
            both += m == (ZA_WIRE_LEFT | ZA_WIRE_RIGHT);
            one += m == ZA_WIRE_LEFT || m == ZA_WIRE_RIGHT;
        }
    assert_true(both > 2000);  /* 18 curves, each over 100 pixels long */
    assert_true(one * 50 < both); /* rounding apart, the same pixels */
}

/* A patch behind the eye or crossing it: no crash, nothing out of the mask. */
static void test_wire_behind_eye(void **state)
{
    (void)state;
    flat_scene(&scene_a, 4.99);
    assert_int_equal(za_wire_draw(&scene_a, 0), ZA_OK);
    flat_scene(&scene_a, 7.0);
    assert_int_equal(za_wire_draw(&scene_a, 0), ZA_OK);
    assert_int_equal(leftmost(256, ZA_WIRE_LEFT | ZA_WIRE_RIGHT), -1);
}

/* ---------------------------------------------------------------- screen */

static void test_layout(void **state)
{
    za_layout l;
    (void)state;
    za_layout_make(&l, 1280, 800, 512, 512);
    assert_true(l.image.x == 384 && l.image.y == 144); /* centred */
    assert_true(l.bars.x == 960 && l.bars.w == 320 && l.bars.h == 512 && l.bars.y == 144);
    assert_true(l.progress.y >= l.image.y + 512 && l.progress.y + l.progress.h <= 800);
    za_layout_make(&l, 800, 480, 512, 512);
    assert_true(l.image.x + l.image.w <= l.bars.x); /* moved left of the bars */
    assert_true(l.image.y == -16);
    assert_true(l.progress.y >= 0 && l.progress.y + l.progress.h <= 480);
    za_layout_make(&l, 320, 240, 512, 512); /* a small TFT: the bar spans what is visible */
    assert_true(l.progress.x == 0 && l.progress.w == l.bars.x);
    for (int i = 0; i < ZA_VALUATORS; i++) {
        za_rect a, b;
        za_bar_rect(&l, i, &a);
        assert_true(a.x >= l.bars.x && a.x + a.w <= l.bars.x + l.bars.w && a.w >= 1);
        assert_true(a.y >= l.bars.y && a.y + a.h <= l.bars.y + l.bars.h && (a.h & 1));
        if (i > 0) {
            za_bar_rect(&l, i - 1, &b);
            assert_true(b.x + b.w <= a.x); /* left to right, no overlap */
        }
    }
}

static void find_fill(const za_testbed *t, const za_layout *l, const za_rect *tr, int *top, int *bottom)
{
    static uint8_t row[3 * 2048];
    const uint8_t track[3] = {40, 40, 40};
    *top = *bottom = -1;
    for (int y = tr->y; y < tr->y + tr->h; y++) {
        za_testbed_row(t, l, y, row);
        if (memcmp(row + 3 * tr->x, track, 3) != 0) {
            if (*top < 0)
                *top = y;
            *bottom = y;
        }
    }
}

static void test_bars_move(void **state)
{
    za_testbed t;
    za_layout l;
    za_rect tr;
    int top, bottom, half;
    (void)state;
    load("scenes/testbed.scn", &scene_a);
    za_testbed_init(&t, &scene_a);
    assert_int_equal(za_wire_draw(&scene_a, 0), ZA_OK);
    za_layout_make(&l, 1024, 512, 512, 512);
    scene_a.patches[0].cp[2].y = 0; /* valuator 7 */
    za_bar_rect(&l, 7, &tr);
    half = tr.h / 2;
    find_fill(&t, &l, &tr, &top, &bottom);
    assert_true(top == tr.y + half && bottom == top); /* 0: the middle row only */
    t.selected = 7;
    for (int k = 1; k <= 16; k++) {
        za_testbed_adjust(&t, 1);
        find_fill(&t, &l, &tr, &top, &bottom);
        int want = tr.y + half - (int)lround(k * half / 16.0);
        if (top != want || bottom != tr.y + half)
            fail_msg("value %d/16: fill rows %d..%d, want %d..%d", k, top, bottom, want, tr.y + half);
    }
    assert_int_equal(top, tr.y); /* +1 reaches the top */
    for (int k = 0; k < 32; k++)
        za_testbed_adjust(&t, -1);
    find_fill(&t, &l, &tr, &top, &bottom);
    assert_true(top == tr.y + half && bottom == tr.y + tr.h - 1); /* -1 reaches the bottom */
    /* the selected bar is marked, the others are not */
    {
        static uint8_t row[3 * 1024];
        za_rect other;
        za_bar_rect(&l, 8, &other);
        za_testbed_row(&t, &l, tr.y + tr.h + 6, row);
        assert_true(row[3 * tr.x] == 255 && row[3 * tr.x + 1] == 224 && row[3 * tr.x + 2] == 0);
        assert_true(row[3 * other.x] == 0 && row[3 * other.x + 1] == 0);
    }
}

/* ------------------------------------------------------------- progress */

typedef struct {
    int calls[2], last[2], total[2], stop_after;
} progress_log;

static int on_progress(void *ctx, za_phase phase, int done, int total)
{
    progress_log *p = ctx;
    int ph = phase == ZA_PHASE_PAINT;
    assert_true(done > p->last[ph] && done <= total); /* steady: every call advances */
    assert_true(p->total[ph] == 0 || p->total[ph] == total);
    if (ph == 1)
        assert_int_equal(p->last[0], p->total[0]); /* the lights finished first */
    p->last[ph] = done, p->total[ph] = total, p->calls[ph]++;
    return p->stop_after && p->calls[1] == p->stop_after;
}

static int count_lines(void *ctx, const za_scanline *line)
{
    (void)line;
    ++*(int *)ctx;
    return 0;
}

static void test_progress_and_stop(void **state)
{
    progress_log p;
    za_options o;
    int lines = 0;
    (void)state;
    load("scenes/testbed.scn", &scene_a);
    za_options_default(&o);
    memset(&p, 0, sizeof p);
    assert_int_equal(za_render(&scene_a, &o, on_progress, &p, NULL), ZA_OK);
    /* lights: a step per light and patch; paint: 32 per patch and pass, one at a time */
    assert_true(p.calls[0] == 2 && p.last[0] == 2);
    assert_int_equal(p.total[1], 2 * ZA_PROGRESS_PER_PATCH);
    assert_int_equal(p.calls[1], p.total[1]);
    assert_int_equal(p.last[1], p.total[1]);
    /* asking to stop: za_render returns at once, nothing to stream */
    memset(&p, 0, sizeof p);
    p.stop_after = 10;
    assert_int_equal(za_render(&scene_a, &o, on_progress, &p, NULL), ZA_ERR_STOPPED);
    assert_int_equal(p.calls[1], 10);
    assert_int_not_equal(za_resolve(count_lines, &lines), ZA_OK);
    assert_int_equal(lines, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_write_shipped_scenes),
        cmocka_unit_test(test_write_random_values),
        cmocka_unit_test(test_valuators),
        cmocka_unit_test(test_orbit),
        cmocka_unit_test(test_wire_parallax),
        cmocka_unit_test(test_wire_convergence),
        cmocka_unit_test(test_wire_behind_eye),
        cmocka_unit_test(test_layout),
        cmocka_unit_test(test_bars_move),
        cmocka_unit_test(test_progress_and_stop),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
