/* test_self_horizon.c - a concave surface shadowing itself at its
 * terminator under a grazing sphere light.
 *
 * A parabolic trough y = C x^2 over [-1, 1] x [-1, 1] (one Bezier patch:
 * the quadratic elevated to a cubic, exact), seen from straight above,
 * lit by a sphere light far out along the x-y direction of slope TAN_A, so
 * that the terminator (N.L = 0) runs along x = TAN_A / (2 C).  On the lit
 * side near it the light is low over the surface, and the trough's far
 * wall, rising towards its rim, hides its lower part: from floor point
 * x0 the wall's highest chord is the one to the rim (x = 1), of slope
 * C (1 + x0) (the line from the point minus the parabola is (x - x0)
 * (m - C (x + x0))), so a light point is seen exactly when the slope m of
 * the ray to it is above C (1 + x0) (which is above the tangent plane's
 * 2 C x0 too).  The answer is computed here in double, independently of
 * the core: the light's disc seen from each receiver, DISC x DISC points
 * (those inside it), each ray's slope against the rim's.  Over the pixels
 * of the penumbra (0.02 < answer < 0.98) away from the trough's ends,
 * the RMS of vis - answer must be at most RMS_MAX.  The rays just above
 * the tangent plane meet the wall within a few hundredths of a unit of
 * the receiver, where the light buffers' texels of the receiver's own
 * surface are ignored (the bias, 16.5 texels at grazing); main at 1fefab0:
 * RMS 0.179 over 5,440 pixels, far too bright.  With the own surface's
 * texels as points it rises to (soft_shadow.c own_horizon): 0.034.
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

/* The visible share of the light's disc from trough point p (see above). */
static double trough_vis(const double p[3], const double l[3])
{
    double w[3] = {l[0] - p[0], l[1] - p[1], l[2] - p[2]}, e1[3], e2[3], len;
    int seen = 0, all = 0;
    len = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    for (int k = 0; k < 3; k++)
        w[k] /= len;
    /* e1 = w x z, e2 = w x e1: the disc's axes */
    e1[0] = w[1], e1[1] = -w[0], e1[2] = 0;
    len = sqrt(e1[0] * e1[0] + e1[1] * e1[1]);
    e1[0] /= len, e1[1] /= len;
    e2[0] = w[1] * e1[2] - w[2] * e1[1], e2[1] = w[2] * e1[0] - w[0] * e1[2], e2[2] = w[0] * e1[1] - w[1] * e1[0];
    for (int i = 0; i < DISC; i++)
        for (int j = 0; j < DISC; j++) {
            double a = (2 * i + 1.0) / DISC - 1, b = (2 * j + 1.0) / DISC - 1, r[3];
            if (a * a + b * b > 1)
                continue;
            for (int k = 0; k < 3; k++)
                r[k] = l[k] + RADIUS * (a * e1[k] + b * e2[k]) - p[k];
            all++;
            seen += r[1] / r[0] > C * (XR + p[0]);
        }
    return (double)seen / all;
}

static void test_trough(void **state)
{
    const double right[3] = {1, 0, 0}, kd[3] = {0.6, 0.6, 0.6};
    const double ca = 1 / sqrt(1 + TAN_A * TAN_A), l[3] = {DIST * ca, DIST * TAN_A * ca, 0};
    double cp[16][3], se = 0;
    int n = 0;
    kit_image im = {0};
    kit_camera cam;
    za_light *li;
    (void)state;
    /* y = C x^2 on x = XL + (XR - XL) t: the quadratic's Bernstein
     * coefficients C XL^2, C XL XR, C XR^2 (its blossom), elevated */
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < 4; i++) {
            const double q0 = C * XL * XL, q1 = C * XL * XR, q2 = C * XR * XR;
            const double y[4] = {q0, (q0 + 2 * q1) / 3, (2 * q1 + q2) / 3, q2};
            cp[j * 4 + i][0] = XL + (XR - XL) * i / 3.0, cp[j * 4 + i][1] = y[i], cp[j * 4 + i][2] = -1 + 2 * j / 3.0;
        }
    kit_begin_down(&sc, 160, 160, 0.3, 0, 6, 0.3, right);
    li = kit_light(&sc, "key", ZA_LIGHT_SPHERE, l[0], l[1], l[2]);
    li->radius = kit_q(RADIUS);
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
            want = trough_vis(p, l);
            if (want <= 0.02 || want >= 0.98)
                continue;
            got = kit_vis(&im, 0, x, y);
            n++;
            se += (got - want) * (got - want);
        }
    kit_free(&im);
    printf("trough: %d penumbra pixels at the terminator, RMS %.4f\n", n, sqrt(se / n));
    assert_true(n > 500);
    assert_true(sqrt(se / n) <= RMS_MAX);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_trough)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
