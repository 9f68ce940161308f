/* test_fold.c - a contour over a surface behind: the visibility of a pixel
 * that shows both is their mix.  An arch (a cubic Bezier curve in x, y
 * swept along z: one bicubic patch) stands over a floor plate; the eye
 * sees the arch's far shoulder against the floor behind it.  A point light
 * above lights the shoulder; a plate higher still (above the eye, out of
 * its view) shadows the floor seen behind the shoulder.  At the contour the arch folds: its
 * sheet beyond it (facing away on screen) covers, behind the visible sheet,
 * the same part of each contour pixel, within the same layer; counted as
 * cover it hid the floor's share (vis 1 where the truth is the arch's
 * share).
 *
 * The answer is computed here in double, independently of the core: per
 * pixel SUB x SUB rays meet the swept curve exactly (a cubic in the
 * curve's parameter, its roots bracketed and bisected) or the plates; each
 * hit sees the light when N.L > 0 (the exact normal, turned to the eye)
 * and no surface lies on the way; a pixel's truth is the mean over its
 * hits.  On the pixels whose rays meet both the arch and the floor (every
 * ray a hit), the mean |vis error| and the pixels off by more than 0.25
 * (make oracle-check's `off`) must stay small: 302 pixels, mean 0.0341 and
 * 15 off with the fold's far side counted (main at 74b1e9c), 0.0214 and 8
 * without it where the front's pieces overlap by more than the pixel,
 * 0.0086 and 1 without the overlap of the patch's two sheets anywhere.
 *
 * test_past_contour: a shelf (a plate beside the arch, not touching it)
 * seen just past the shoulder's contour, in the shadow of a plate above
 * the eye whose edge the light sees just beside the shoulder: the contour
 * pixels mix the lit shoulder and the dark shelf.  The contour's pieces,
 * slivers across the fold, have planes all but edge-on, so a tolerance
 * from their slope took the shelf into the shoulder's layer: each pixel
 * then the one surface at its centre, 0 or 1 (main at d6d3503: 298 pixels,
 * mean 0.0445, 20 off; with another patch's pieces joining a layer only
 * where their depths and its pieces' meet: 300, 0.0056, 0 off).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "eye_pass.h"
#include "scene_kit.h"

#define W 160
#define H 120
#define SUB 8
#define Z0 -1.5
#define Z1 1.5
#define MEAN_ERR 0.015 /* mean |vis error| over the contour's pixels */
#define OFF 0.25
#define MAX_OFF_SHARE 0.015 /* of the contour's pixels */

static const double CURVE[4][2] = {{-1, 0}, {-1, 1.8}, {1, 1.8}, {1, 0}}; /* x, y */
/* A scene: the light and horizontal rectangles (height, x0, x1, z0, z1). */
typedef struct {
    double light[3];
    int n_rect;
    double rect[3][5];
} fold_scene;
/* the floor and a blocker above the eye */
static const fold_scene FLOOR = {{-2, 9, -2}, 2, {{-0.5, -8, 2, -10, 2}, {5, -8, -2.2, -10, -2.2}}};
/* the floor, a blocker whose edge the light sees beside the shoulder, the shelf */
static const fold_scene SHELF = {{-1.2, 9, 0}, 3, {{-0.5, -8, 2, -10, 2}, {5, -8, -1.1, -10, 10}, {0.6, -8, -1.05, -10, 2}}};
static const fold_scene *fs;
static za_scene sc;

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void curve_at(double t, double p[2], double dp[2])
{
    double s = 1 - t, b[4] = {s * s * s, 3 * s * s * t, 3 * s * t * t, t * t * t};
    double db[4] = {-3 * s * s, 3 * s * s - 6 * s * t, 6 * s * t - 3 * t * t, 3 * t * t};
    p[0] = p[1] = dp[0] = dp[1] = 0;
    for (int k = 0; k < 4; k++)
        for (int j = 0; j < 2; j++)
            p[j] += b[k] * CURVE[k][j], dp[j] += db[k] * CURVE[k][j];
}

/* The ray o + s d's side of the curve at t, in x, y (a cubic in t). */
static double side(const double o[3], const double d[3], double t)
{
    double p[2], dp[2];
    curve_at(t, p, dp);
    return (p[0] - o[0]) * d[1] - (p[1] - o[1]) * d[0];
}

/* The nearest s in (smin, smax) where o + s d meets the arch; its unit
 * normal in n.  0 when none. */
static double hit_arch(const double o[3], const double d[3], double smin, double smax, double n[3])
{
    enum { STEPS = 64 }; /* two roots closer than 1/64 in t: a ray within ~1e-4 of tangency, far under a pixel */
    double best = 0, dd = d[0] * d[0] + d[1] * d[1];
    for (int k = 0; k < STEPS; k++) {
        double a = (double)k / STEPS, b = (double)(k + 1) / STEPS, fa = side(o, d, a), fb = side(o, d, b);
        double p[2], dp[2], s, z, l;
        if ((fa > 0) == (fb > 0))
            continue;
        for (int i = 0; i < 60; i++) {
            double m = (a + b) / 2, fm = side(o, d, m);
            if ((fm > 0) == (fa > 0))
                a = m, fa = fm;
            else
                b = m;
        }
        curve_at((a + b) / 2, p, dp);
        s = ((p[0] - o[0]) * d[0] + (p[1] - o[1]) * d[1]) / dd;
        z = o[2] + s * d[2];
        if (s <= smin || s >= smax || z < Z0 || z > Z1 || (best > 0 && s >= best))
            continue;
        best = s;
        l = sqrt(dp[0] * dp[0] + dp[1] * dp[1]);
        n[0] = dp[1] / l, n[1] = -dp[0] / l, n[2] = 0;
    }
    return best;
}

/* The nearest s in (smin, smax) where o + s d meets a rectangle (*which:
 * its index).  0 when none. */
static double hit_rect(const double o[3], const double d[3], double smin, double smax, int *which)
{
    double best = 0;
    for (int k = 0; k < fs->n_rect; k++) {
        const double *r = fs->rect[k];
        double s = d[1] != 0 ? (r[0] - o[1]) / d[1] : 0, x = o[0] + s * d[0], z = o[2] + s * d[2];
        if (s > smin && s < smax && x >= r[1] && x <= r[2] && z >= r[3] && z <= r[4] && (best == 0 || s < best))
            best = s, *which = k;
    }
    return best;
}

/* Whether point p (normal n facing the eye) sees the light. */
static int sees_light(const double p[3], const double n[3])
{
    double d[3], q[3], nn[3];
    int which;
    for (int k = 0; k < 3; k++)
        d[k] = fs->light[k] - p[k];
    if (dot3(n, d) <= 0)
        return 0;
    for (int k = 0; k < 3; k++)
        q[k] = p[k] + 1e-7 * n[k];
    return !hit_arch(q, d, 1e-9, 1, nn) && !hit_rect(q, d, 1e-9, 1, &which);
}

/* Pixel (x, y): its truth vis, and how many of its rays x rays meet the
 * arch and a plate. */
static double truth(const kit_camera *c, int x, int y, int rays, int *arch, int *floor_n)
{
    double sum = 0;
    *arch = *floor_n = 0;
    for (int j = 0; j < rays; j++)
        for (int i = 0; i < rays; i++) {
            double d[3], n[3], p[3], sa, sf;
            int which;
            kit_ray(c, x + (i + 0.5) / rays, y + (j + 0.5) / rays, d);
            sa = hit_arch(c->o, d, 1e-9, 1e9, n);
            sf = hit_rect(c->o, d, 1e-9, 1e9, &which);
            if (sf > 0 && (sa == 0 || sf < sa))
                n[0] = 0, n[1] = 1, n[2] = 0, sa = sf, ++*floor_n;
            else if (sa > 0)
                ++*arch;
            else
                continue;
            if (dot3(n, d) > 0)
                for (int k = 0; k < 3; k++)
                    n[k] = -n[k];
            for (int k = 0; k < 3; k++)
                p[k] = c->o[k] + sa * d[k];
            sum += sees_light(p, n);
        }
    return *arch + *floor_n ? sum / (*arch + *floor_n) : 0;
}

static void build(void)
{
    const double eye[3] = {3, 3.5, 5}, look[3] = {-0.4, 0.4, -0.5}, up[3] = {0, 1, 0};
    const double kd[3] = {0.7, 0.7, 0.7};
    double cp[16][3];
    kit_begin(&sc, W, H, eye, look, up, 40);
    kit_light(&sc, "key", ZA_LIGHT_POINT, fs->light[0], fs->light[1], fs->light[2]);
    for (int r = 0; r < 4; r++)
        for (int k = 0; k < 4; k++)
            cp[r * 4 + k][0] = CURVE[k][0], cp[r * 4 + k][1] = CURVE[k][1], cp[r * 4 + k][2] = Z0 + (Z1 - Z0) * r / 3;
    kit_patch(&sc, ZA_BASIS_BEZIER, (const double(*)[3])cp, kd);
    for (int k = 0; k < fs->n_rect; k++)
        kit_flat(&sc, fs->rect[k][1], fs->rect[k][2], fs->rect[k][3], fs->rect[k][4], fs->rect[k][0], kd);
}

/* Scene `scene` rendered: over the pixels whose rays meet both the arch
 * and a plate (every ray a hit), how many (*n), their mean |vis error|
 * (returned) and how many are off by more than OFF (*off). */
static double contour_error(const fold_scene *scene, int *n, int *off)
{
    static unsigned char mixed[H][W];
    kit_image im;
    kit_camera c;
    double err = 0;
    *n = *off = 0;
    memset(&im, 0, sizeof im);
    fs = scene;
    build();
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &c);
    /* 3 x 3 rays find the contour's pixels, give or take one: a smooth
     * contour that crosses a pixel has such rays on either side in it or
     * in an 8-neighbour */
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int arch, fl;
            truth(&c, x, y, 3, &arch, &fl);
            mixed[y][x] = arch && fl;
        }
    for (int y = 1; y + 1 < H; y++)
        for (int x = 1; x + 1 < W; x++) {
            int arch, fl, near = 0;
            double t, e;
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++)
                    near |= mixed[y + dy][x + dx];
            if (!near)
                continue;
            t = truth(&c, x, y, SUB, &arch, &fl);
            if (!arch || !fl || arch + fl < SUB * SUB || kit_a(&im, x, y) < 0.999)
                continue;
            e = fabs(kit_vis(&im, 0, x, y) - t);
            err += e, ++*n, *off += e > OFF;
        }
    print_message("contour pixels %d: mean |vis error| %.4f, off by > %.2f: %d\n", *n, *n ? err / *n : 0, OFF, *off);
    kit_free(&im);
    return *n ? err / *n : 0;
}

/* The contour pixels of scene: enough of them, within the bounds. */
static void assert_contour(const fold_scene *scene)
{
    int n, off;
    double err = contour_error(scene, &n, &off);
    assert_true(n >= 40);
    assert_true(err <= MEAN_ERR);
    assert_true(off <= MAX_OFF_SHARE * n);
}

static void test_contour_mix(void **state)
{
    (void)state;
    assert_contour(&FLOOR);
}

static void test_past_contour(void **state)
{
    (void)state;
    assert_contour(&SHELF);
}

/* Whether the ray through image point (px, py) meets the arch first. */
static int arch_first(const kit_camera *c, double px, double py)
{
    double d[3], n[3], sa, sf;
    int which;
    kit_ray(c, px, py, d);
    sa = hit_arch(c->o, d, 1e-9, 1e9, n);
    sf = hit_rect(c->o, d, 1e-9, 1e9, &which);
    return sa > 0 && !(sf > 0 && sf < sa);
}

/* test_centre_held: a pixel whose centre, and the centres of its
 * 4-neighbours, see the arch first has a surface whose piece holds its
 * centre (za_eye_centre_held), else the shadow pass takes it for a
 * silhouette pixel and it borrows a neighbour's light.  Where a fold's
 * sheets share a layer, a sliver of the near sheet missing the centre,
 * nearer than the layer by more than its tolerance, pushed the layer to
 * the back and took the record from the near sheet's piece holding the
 * centre (at eff09f7: 12 such pixels here; at the rim of teapot.scn's
 * lid the surface left was then the far sheet's, in the near sheet's
 * shadow: acne). */
static void test_centre_held(void **state)
{
    kit_image im;
    kit_camera c;
    int inner = 0, unheld = 0;
    (void)state;
    memset(&im, 0, sizeof im);
    fs = &FLOOR;
    build();
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &c);
    for (int y = 1; y + 1 < H; y++)
        for (int x = 1; x + 1 < W; x++) {
            if (!arch_first(&c, x + 0.5, y + 0.5) || !arch_first(&c, x - 0.5, y + 0.5) ||
                !arch_first(&c, x + 1.5, y + 0.5) || !arch_first(&c, x + 0.5, y - 0.5) ||
                !arch_first(&c, x + 0.5, y + 1.5))
                continue;
            inner++;
            if (!za_eye_centre_held(x, y)) {
                print_message("pixel %d %d: inside the arch, its surface's piece misses the centre\n", x, y);
                unheld++;
            }
        }
    print_message("pixels inside the arch: %d, %d of them not held\n", inner, unheld);
    assert_true(inner >= 1000);
    assert_int_equal(unheld, 0);
    kit_free(&im);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_contour_mix),
        cmocka_unit_test(test_past_contour),
        cmocka_unit_test(test_centre_held),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
