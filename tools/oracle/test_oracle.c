/* test_oracle.c - the oracle against analytic answers (cmocka).
 *
 *  - basis: a uniform B-spline over a regular grid of control points
 *    reproduces the plane through them (the central span, exactly);
 *  - tessellation: the grid zo_patch_steps chooses keeps the chord error
 *    of a strongly curved patch below 1/8 pixel;
 *  - a square plate under a point light: the floor pixels wholly outside
 *    the plate's shadow (similar triangles) have vis exactly 1, wholly
 *    inside exactly 0, and the edge pixels the covered fraction of their
 *    footprint within the stratified sampling's error; Z is the floor's
 *    depth along the view axis;
 *  - a half-plane under a sphere light (the disc facing the point): on the
 *    floor, vis is the disc's area on the open side of the plane through
 *    the point and the edge (a circular segment), at every pixel of the
 *    penumbra;
 *  - a parabolic cylinder under a point light: wholly lit where N.L > 0.01
 *    and wholly dark where N.L < -0.01 (the convex surface's own terminator).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "oracle.h"

static za_scene scene;

static void parse(const char *text)
{
    int line = 0;
    za_status st = za_scene_parse(text, strlen(text), &scene, &line);
    if (st != ZA_OK)
        fprintf(stderr, "scene line %d: %s\n", line, za_status_message(st));
    assert_int_equal(st, ZA_OK);
}

/* A flat Bezier patch at height y over [x0, x1] x [z0, z1], as text. */
static void flat_patch(char *out, size_t n, double y, double x0, double x1, double z0, double z1)
{
    size_t k = (size_t)snprintf(out, n, "patch bezier\n");
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            k += (size_t)snprintf(out + k, n - k, "%g %g %g\n", x0 + (x1 - x0) * c / 3, y, z0 + (z1 - z0) * r / 3);
}

/* HEAD (size, camera, light), the floor [-8, 8]^2 at y = 0 and a blocker
 * [x0, x1] x [z0, z1] at height y, parsed into `scene`. */
static void floor_scene(const char *head, double y, double x0, double x1, double z0, double z1)
{
    static char text[8192];
    size_t k = (size_t)snprintf(text, sizeof text, "%s", head);
    flat_patch(text + k, sizeof text - k, 0, -8, 8, -8, 8);
    k = strlen(text);
    flat_patch(text + k, sizeof text - k, y, x0, x1, z0, z1);
    parse(text);
}

static void test_bspline_plane(void **state)
{
    za_patch p;
    zo_vec b[16], pt, du, dv;
    (void)state;
    memset(&p, 0, sizeof p);
    p.basis = ZA_BASIS_BSPLINE;
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            p.cp[r * 4 + c].x = c << 16;
            p.cp[r * 4 + c].y = (r + 2 * c) << 16; /* a tilted plane y = z + 2x */
            p.cp[r * 4 + c].z = r << 16;
        }
    zo_patch_bezier(&p, b);
    for (double u = 0; u <= 1; u += 0.25)
        for (double v = 0; v <= 1; v += 0.25) {
            zo_patch_eval(b, u, v, &pt, &du, &dv);
            assert_true(fabs(pt.x - (1 + u)) < 1e-12);
            assert_true(fabs(pt.z - (1 + v)) < 1e-12);
            assert_true(fabs(pt.y - (pt.z + 2 * pt.x)) < 1e-12);
        }
}

static void test_chord_rule(void **state)
{
    /* a saddle with bulges: big second derivatives in u, v and uv */
    zo_vec b[16], pt, du, dv;
    double ppu = 200, worst = 0; /* 200 pixels per unit */
    int n;
    (void)state;
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            b[r * 4 + c] = zo_v(c, ((c == 1 || c == 2) ? 1.5 : 0) - ((r == 1 || r == 2) ? 1.0 : 0) + 0.3 * r * c, r);
    n = zo_patch_steps(b, ppu);
    assert_true(n > 8 && n < 512);
    /* trace.c's triangles (a,b)(a+1,b)(a+1,b+1) and (a,b)(a+1,b+1)(a,b+1): sample each densely */
    for (int a = 0; a < n; a++)
        for (int bb = 0; bb < n; bb++)
            for (int t = 0; t < 2; t++)
                for (int i = 0; i <= 4; i++)
                    for (int j = 0; i + j <= 4; j++) {
                        double s1 = i / 4.0, s2 = j / 4.0, u, v;
                        zo_vec c0, c1, c2, lin;
                        double u0 = (double)a / n, v0 = (double)bb / n, h = 1.0 / n;
                        const double uc[3] = {u0, u0 + h, t ? u0 : u0 + h};
                        const double vc[3] = {v0, t ? v0 + h : v0, v0 + h};
                        zo_patch_eval(b, uc[0], vc[0], &c0, &du, &dv);
                        zo_patch_eval(b, uc[1], vc[1], &c1, &du, &dv);
                        zo_patch_eval(b, uc[2], vc[2], &c2, &du, &dv);
                        u = (1 - s1 - s2) * uc[0] + s1 * uc[1] + s2 * uc[2];
                        v = (1 - s1 - s2) * vc[0] + s1 * vc[1] + s2 * vc[2];
                        lin = zo_add(zo_add(zo_scale(c0, 1 - s1 - s2), zo_scale(c1, s1)), zo_scale(c2, s2));
                        zo_patch_eval(b, u, v, &pt, &du, &dv);
                        worst = fmax(worst, sqrt(zo_dot(zo_sub(pt, lin), zo_sub(pt, lin))) * ppu);
                    }
    printf("chord rule: n = %d, worst chord error %.4f px (bound 0.125)\n", n, worst);
    assert_true(worst < 0.125);
    assert_true(worst > 0.01); /* the rule is not absurdly fine either */
}

/* The floor point a pixel centre's ray reaches, and its depth. */
static int floor_point(const zo_camera *c, double px, double py, zo_vec *p, double *w)
{
    zo_vec d = zo_camera_ray(c, px, py);
    if (d.y >= 0)
        return 0;
    *w = -c->eye.y / d.y;
    *p = zo_add(c->eye, zo_scale(d, *w));
    return 1;
}

/* Fraction of the square [x0,x1] x [z0,z1] inside [a0,a1] x [b0,b1]. */
static double overlap(double x0, double x1, double z0, double z1, double a0, double a1, double b0, double b1)
{
    double ox = fmax(0, fmin(x1, a1) - fmax(x0, a0)), oz = fmax(0, fmin(z1, b1) - fmax(z0, b0));
    return ox * oz / ((x1 - x0) * (z1 - z0));
}

static void test_point_light_square(void **state)
{
    zo_options o;
    zo_image img;
    zo_camera cam;
    int inside = 0, outside = 0, edge = 0;
    double se = 0, worst = 0;
    (void)state;
    /* camera straight down from 10 over the floor, plate [-0.5,0.5]^2 at
     * y = 1, light at (3, 4, 0): the shadow is x in [3 - 3.5 * 4/3,
     * 3 - 2.5 * 4/3], z in [-2/3, 2/3] (from the light, the floor is 4/3
     * as far as the plate) */
    floor_scene("size 96 96\ncamera eye 0 10 0 look 0 0 0 up 0 0 -1 fov 30\nlight key point 3 4 0\n", 1, -0.5, 0.5,
                -0.5, 0.5);
    zo_options_default(&o);
    o.spp = 64;
    o.light_samples = 64;
    assert_int_equal(zo_render(&scene, &o, &img), 0);
    zo_camera_set(&scene, &cam);
    for (int y = 0; y < 96; y++)
        for (int x = 0; x < 96; x++) {
            size_t i = (size_t)y * 96 + (size_t)x;
            zo_vec p0, p1;
            double w, w1, f;
            assert_true(img.a[i] == 1.0f);
            if (!floor_point(&cam, x, y, &p0, &w) || !floor_point(&cam, x + 1, y + 1, &p1, &w1))
                fail();
            if (img.z[i] < 9.5f) /* sees the plate */
                continue;
            assert_true(fabs(img.z[i] - 10) < 1e-4);
            f = overlap(p0.x, p1.x, p0.z, p1.z, 3 - 3.5 * 4 / 3, 3 - 2.5 * 4 / 3, -2.0 / 3, 2.0 / 3);
            /* the floor's pixels the plate partly hides mix its depth: skip */
            if (f == 0)
                assert_true(img.vis[0][i] == 1.0f), outside++;
            else if (f == 1)
                assert_true(img.vis[0][i] == 0.0f), inside++;
            else {
                double e = img.vis[0][i] - (1 - f);
                se += e * e, edge++;
                worst = fmax(worst, fabs(e));
            }
        }
    printf("point light: %d lit, %d shadowed, %d edge pixels: RMS %.4f, worst %.4f\n", outside, inside, edge,
           sqrt(se / edge), worst);
    assert_true(outside > 5000 && inside > 200 && edge > 60);
    assert_true(sqrt(se / edge) < 0.04);
    assert_true(worst < 0.13); /* 8 x 8 strata: a straight edge misses at most a row */
    zo_image_free(&img);
}

/* Fraction of a unit disc on the side d > 0 of a chord at signed distance
 * t from its centre (the side holding the centre when t > 0). */
static double disc_side(double t)
{
    if (t >= 1)
        return 1;
    if (t <= -1)
        return 0;
    return 1 - (acos(t) - t * sqrt(1 - t * t)) / ZO_PI;
}

static void test_disc_half_plane(void **state)
{
    const zo_vec c = zo_v(0, 3, 0), e0 = zo_v(0, 1, 0), ed = zo_v(0, 0, 1);
    const double rad = 1;
    zo_options o;
    zo_image img;
    zo_camera cam;
    int n = 0;
    double se = 0, worst = 0;
    (void)state;
    /* the blocker covers x <= 0 at y = 1; the camera, at x = 3, sees the
     * floor under the edge past it: the penumbra is x in [-0.5, 0.5] */
    floor_scene("size 96 96\ncamera eye 3 4 0 look 0 0 0 up 0 1 0 fov 30\nlight key sphere 0 3 0 radius 1\n", 1, -8, 0,
                -8, 8);
    zo_options_default(&o);
    assert_int_equal(zo_render(&scene, &o, &img), 0);
    zo_camera_set(&scene, &cam);
    for (int y = 0; y < 96; y++)
        for (int x = 0; x < 96; x++) {
            size_t i = (size_t)y * 96 + (size_t)x;
            zo_vec p, m, w, mi;
            double dw, t, want, err;
            if (!floor_point(&cam, x + 0.5, y + 0.5, &p, &dw) || fabs(img.z[i] - dw) > 1e-3 * dw)
                continue; /* not the floor (the blocker, or nothing) */
            if (p.x < -0.6 || p.x > 0.6 || fabs(p.z) > 3)
                continue;
            /* the plane through p and the edge; its normal m points to the
             * open side (x > 0 at the edge's height) */
            m = zo_norm(zo_cross(zo_sub(e0, p), ed));
            if (m.x < 0)
                m = zo_scale(m, -1);
            w = zo_norm(zo_sub(c, p));
            mi = zo_sub(m, zo_scale(w, zo_dot(m, w))); /* m within the disc's plane */
            t = zo_dot(m, zo_sub(c, p)) / sqrt(zo_dot(mi, mi)) / rad;
            want = disc_side(t);
            err = img.vis[0][i] - want;
            se += err * err, n++;
            worst = fmax(worst, fabs(err));
        }
    printf("disc light: %d penumbra pixels, RMS %.4f, worst %.4f\n", n, sqrt(se / n), worst);
    assert_true(n > 300);
    assert_true(sqrt(se / n) < 0.01);
    assert_true(worst < 0.04);
    zo_image_free(&img);
}

/* A parabolic cylinder y = 1 - x^2 (x, z in [-1, 1]; Bezier in u: x from
 * -1 to 1, y's Bernstein coefficients 0 4/3 4/3 0) lit from (4, 0.5, 0):
 * its terminator, N.L = 0, is at 8x - x^2 - 0.5 = 0 (x = 0.063), and a
 * convex surface never shadows itself on the lit side.  Seen closely from
 * above (a pixel spans N.L by ~0.007), every pixel with N.L > 0.01 is
 * wholly lit, every pixel with N.L < -0.01 wholly dark: the shadow rays
 * start on the surface itself with its own normal, not on the chords
 * (whose normals are off by ~0.04 rad here). */
static void test_terminator_convex(void **state)
{
    static char text[4096];
    static const double yc[4] = {0, 4.0 / 3, 4.0 / 3, 0};
    zo_options o;
    zo_image img;
    int lit = 0, dark = 0, band = 0;
    size_t k = (size_t)snprintf(text, sizeof text, "size 128 128\ncamera eye 0.063 6 0 look 0.063 0 0 up 0 0 -1 fov 5\n"
                                                   "light key point 4 0.5 0\npatch bezier\n");
    (void)state;
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            k += (size_t)snprintf(text + k, sizeof text - k, "%.6f %.6f %.6f\n", -1 + 2.0 * c / 3, yc[c], -1 + 2.0 * r / 3);
    parse(text);
    zo_options_default(&o);
    assert_int_equal(zo_render(&scene, &o, &img), 0);
    for (size_t i = 0; i < 128 * 128; i++) {
        assert_true(img.a[i] == 1.0f);
        if (img.ndl[0][i] > 0.01f)
            assert_true(img.vis[0][i] == 1.0f), lit++;
        else if (img.ndl[0][i] < -0.01f)
            assert_true(img.vis[0][i] == 0.0f), dark++;
        band += img.ndl[0][i] > 0.01f && img.ndl[0][i] < 0.04f;
    }
    printf("terminator: %d lit, %d dark pixels, %d with N.L in (0.01, 0.04)\n", lit, dark, band);
    assert_true(lit > 4000 && dark > 4000 && band > 300);
    zo_image_free(&img);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bspline_plane),
        cmocka_unit_test(test_chord_rule),
        cmocka_unit_test(test_point_light_square),
        cmocka_unit_test(test_disc_half_plane),
        cmocka_unit_test(test_terminator_convex),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
