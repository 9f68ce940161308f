/* test_self_horizon.c - a concave surface shadowing itself at its
 * terminator under a grazing area light.
 *
 * A parabolic trough y = C x^2 over [XL, XR] x [-1, 1] (one Bezier patch:
 * the quadratic elevated to a cubic, exact), seen from straight above,
 * lit by a light far out along the x-y direction of slope TAN_A, so that
 * the terminator (N.L = 0) runs along x = TAN_A / (2 C) = 0.4, and the
 * rim at XR = 0.5 just past it.  On the lit side near the terminator the
 * light is low over the surface, and the wall rising to the rim hides its
 * lower part: from trough point x0 the wall's highest chord is the one to
 * the rim (the line from the point minus the parabola is (x - x0) (m -
 * C (x + x0))), so a light point is seen exactly when the slope m of the
 * ray to it is above C (XR + x0) (which is above the tangent plane's
 * 2 C x0 too).  The answer is computed here in double, independently of
 * the core: the light seen from each receiver, a sphere's disc (DISC x
 * DISC points inside it) or a segment of the same radius across the
 * light's direction in the x-y plane (DISC points), each ray's slope
 * against the rim's.  Over the pixels of the penumbra (0.02 < answer <
 * 0.98) away from the trough's ends, the RMS of vis - answer must be at
 * most RMS_MAX.  The rays just above the tangent plane meet the wall a few
 * hundredths of a unit from the receiver, where the light buffers' texels
 * of the receiver's own surface are ignored (the bias, 16.5 texels at
 * grazing); main at 1fefab0: RMS 0.179 (sphere, 5,440 pixels) and 0.065
 * (segment, 5,760), far too bright.  With the own surface's texels as
 * points it rises to (soft_shadow.c own_horizon): 0.034 and 0.022.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <cmocka.h>

#include "scene_kit.h"

#define C 0.5       /* the trough's curvature, y = C x^2 */
#define XL (-0.2)   /* the patch's x range: its rim at XR, a little past the terminator */
#define XR 0.5
#define TAN_A 0.4   /* the light's slope above the x axis: the terminator at x = 0.4 */
#define DIST 17.0   /* the light's distance from the origin */
#define RADIUS 0.5  /* its radius (1.7 degrees) */
#define DISC 96     /* light points a side of the answer's grid */
#define RMS_MAX 0.05

static za_scene sc;

/* Where the ray o + t d meets the trough (Newton from the plane y = 0). */
static void on_trough(const double o[3], const double d[3], double p[3])
{
    double t = -o[1] / d[1];
    for (int i = 0; i < 40; i++) {
        double x = o[0] + t * d[0], f = o[1] + t * d[1] - C * x * x, df = d[1] - 2 * C * x * d[0];
        t -= f / df;
    }
    for (int k = 0; k < 3; k++)
        p[k] = o[k] + t * d[k];
}

/* Whether the ray from trough point p to light point q passes over the
 * rim (see above). */
static int over_rim(const double p[3], const double q[3]) { return (q[1] - p[1]) / (q[0] - p[0]) > C * (XR + p[0]); }

/* The visible share of the light from trough point p: a sphere's disc
 * (DISC x DISC points), or a segment across the light's direction in the
 * x-y plane (DISC points), both of radius RADIUS about l. */
static double trough_vis(const double p[3], const double l[3], za_light_kind kind)
{
    double w[3] = {l[0] - p[0], l[1] - p[1], l[2] - p[2]}, e1[3], e2[3], len;
    int seen = 0, all = 0;
    len = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    for (int k = 0; k < 3; k++)
        w[k] /= len;
    /* e1 = w x z (in the x-y plane), e2 = w x e1: the disc's axes; the
     * segment's own direction */
    e1[0] = w[1], e1[1] = -w[0], e1[2] = 0;
    if (kind == ZA_LIGHT_SEGMENT)
        e1[0] = TAN_A, e1[1] = -1;
    len = sqrt(e1[0] * e1[0] + e1[1] * e1[1]);
    e1[0] /= len, e1[1] /= len;
    e2[0] = w[1] * e1[2] - w[2] * e1[1], e2[1] = w[2] * e1[0] - w[0] * e1[2], e2[2] = w[0] * e1[1] - w[1] * e1[0];
    for (int i = 0; i < DISC; i++)
        for (int j = 0; j < (kind == ZA_LIGHT_SEGMENT ? 1 : DISC); j++) {
            double a = (2 * i + 1.0) / DISC - 1, b = kind == ZA_LIGHT_SEGMENT ? 0 : (2 * j + 1.0) / DISC - 1, q[3];
            if (a * a + b * b > 1)
                continue;
            for (int k = 0; k < 3; k++)
                q[k] = l[k] + RADIUS * (a * e1[k] + b * e2[k]);
            all++;
            seen += over_rim(p, q);
        }
    return (double)seen / all;
}

/* The trough under a light of this kind; returns the RMS over its penumbra. */
static double trough(za_light_kind kind)
{
    const double right[3] = {1, 0, 0}, kd[3] = {0.6, 0.6, 0.6};
    const double ca = 1 / sqrt(1 + TAN_A * TAN_A), l[3] = {DIST * ca, DIST * TAN_A * ca, 0};
    double cp[16][3], se = 0;
    int n = 0;
    kit_image im = {0};
    kit_camera cam;
    za_light *li;
    /* y = C x^2 on x = XL + (XR - XL) t: the quadratic's Bernstein
     * coefficients C XL^2, C XL XR, C XR^2 (its blossom), elevated */
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < 4; i++) {
            const double q0 = C * XL * XL, q1 = C * XL * XR, q2 = C * XR * XR;
            const double y[4] = {q0, (q0 + 2 * q1) / 3, (2 * q1 + q2) / 3, q2};
            cp[j * 4 + i][0] = XL + (XR - XL) * i / 3.0, cp[j * 4 + i][1] = y[i], cp[j * 4 + i][2] = -1 + 2 * j / 3.0;
        }
    kit_begin_down(&sc, 160, 160, 0.3, 0, 6, 0.3, right);
    if (kind == ZA_LIGHT_SEGMENT) { /* across the light's direction, in the x-y plane */
        li = kit_light(&sc, "key", kind, l[0] + RADIUS * TAN_A * ca, l[1] - RADIUS * ca, 0);
        li->end = kit_v3(l[0] - RADIUS * TAN_A * ca, l[1] + RADIUS * ca, 0);
    } else {
        li = kit_light(&sc, "key", kind, l[0], l[1], l[2]);
        li->radius = kit_q(RADIUS);
    }
    kit_patch(&sc, ZA_BASIS_BEZIER, (const double(*)[3])cp, kd);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            double d[3], p[3], want, got;
            if (kit_a(&im, x, y) != 1.0)
                continue;
            kit_ray(&cam, x + 0.5, y + 0.5, d);
            on_trough(cam.o, d, p);
            if (fabs(p[2]) > 0.5)
                continue; /* the trough's ends */
            want = trough_vis(p, l, kind);
            if (want <= 0.02 || want >= 0.98)
                continue;
            got = kit_vis(&im, 0, x, y);
            n++;
            se += (got - want) * (got - want);
        }
    kit_free(&im);
    printf("trough, %s light: %d penumbra pixels at the terminator, RMS %.4f\n",
           kind == ZA_LIGHT_SEGMENT ? "segment" : "sphere", n, sqrt(se / n));
    assert_true(n > 500);
    return sqrt(se / n);
}

static void test_trough_sphere(void **state)
{
    (void)state;
    assert_true(trough(ZA_LIGHT_SPHERE) <= RMS_MAX);
}

static void test_trough_segment(void **state)
{
    (void)state;
    assert_true(trough(ZA_LIGHT_SEGMENT) <= RMS_MAX);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_trough_sphere), cmocka_unit_test(test_trough_segment)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
