/* test_terminator.c - where a curved surface turns away from a point light.
 *
 * A ridge, one Bezier patch y = h(u) = 3 K u (1 - u) over a square of
 * side S (u, v along axes turned by ROT about y, so that the terminator
 * crosses the pixel grid obliquely), seen from straight above, lit by a
 * point light low on one side.  The ridge curves down in every direction
 * (h'' < 0, no twist): a point facing the light sees it (the surface lies
 * below its tangent plane), so the light's visibility is exactly the share
 * of the pixel whose N.L > 0.  The answer is computed here in double,
 * independently of the core: per pixel SUB x SUB rays, each meeting the
 * height field (fixed-point iteration on the ray's depth), the exact normal
 * from h'.  Over the pixels the terminator crosses (0 < answer < 1), vis
 * must be within WORST_MAX of the answer everywhere (make oracle-check
 * counts 0.25 as off) and within MEAN_MAX on average.  A normal taken per
 * piece, not per point, puts the terminator up to half a piece off, and
 * four sub-positions give it in steps of 1/4 (main at 7cc77b4: mean error
 * 0.117, worst 0.305, 3 of 148 pixels off by > 0.25; with the corners'
 * normals interpolated and the terminator's share from the plane of N.L:
 * 0.0018 and 0.035).  The second case sets the ridge on a floor and the
 * light where the terminator runs about a pixel from the ridge's far foot
 * (the floor never hides the light from the ridge: the light is above it):
 * pixels by the foot share a front layer with the floor's, whose normal a
 * sub-position must not lean towards (main at e6171bb, neighbours by front
 * tag: mean 0.0259, worst 0.250; by the surface's patch: 0.0028, 0.0195).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <cmocka.h>

#include "scene_kit.h"

#define W 160
#define SUB 16
#define S 2.0         /* the patch's side */
#define K 0.5         /* its height: 3 K / 4 at the crest */
#define ROT 0.5       /* radians, u's axis from +x towards +z */
#define WORST_MAX 0.1 /* the largest error over the terminator's pixels */
#define MEAN_MAX 0.02 /* their mean error */
/* The second light's height: N.L = 0 at u = 0.98, about a pixel from the
 * ridge's far foot on the floor (h'(0.98) (-2 - 0.96) + h(0.98) = y). */
#define BASE_Y 2.1606





static const double LOW[3] = {2.6, 0.9, 1.1};
static double AT_BASE[3]; /* set by test_terminator_at_floor */
static const double *LIGHT = LOW;
static za_scene sc;

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* The patch's axes: u along (cos, sin) in x z, v along (-sin, cos). */
static void axes(double au[3], double av[3])
{
    au[0] = cos(ROT), au[1] = 0, au[2] = sin(ROT);
    av[0] = -sin(ROT), av[1] = 0, av[2] = cos(ROT);
}

static double height(double u) { return 3 * K * u * (1 - u); }

/* Where the ray o + t d meets the height field inside the patch: its
 * parameters (u, v); 0 when it misses.  The ray is near vertical and the
 * slopes small: t = (h - o_y) / d_y converges. */
static int hit(const double o[3], const double d[3], double *u, double *v)
{
    double au[3], av[3], t = -o[1] / d[1];
    axes(au, av);
    for (int it = 0; it < 60; it++) {
        double p[3] = {o[0] + t * d[0], 0, o[2] + t * d[2]};
        *u = dot3(p, au) / S + 0.5, *v = dot3(p, av) / S + 0.5;
        t = (height(*u) - o[1]) / d[1];
    }
    return *u >= 0 && *u <= 1 && *v >= 0 && *v <= 1;
}

static void build(int floor)
{
    const double kd[3] = {0.7, 0.7, 0.7}, right[3] = {1, 0, 0};
    double cp[16][3], au[3], av[3];
    axes(au, av);
    kit_begin_down(&sc, W, W, 0, 0, 6, 1.45, right);
    kit_light(&sc, "key", ZA_LIGHT_POINT, LIGHT[0], LIGHT[1], LIGHT[2]);
    if (floor)
        kit_flat(&sc, -2, 2, -2, 2, 0, kd);
    for (int r = 0; r < 4; r++) /* rows along v, columns along u; heights 0 K K 0 */
        for (int c = 0; c < 4; c++) {
            double u = c / 3.0 - 0.5, v = r / 3.0 - 0.5;
            for (int k = 0; k < 3; k++)
                cp[r * 4 + c][k] = S * (u * au[k] + v * av[k]);
            cp[r * 4 + c][1] = c == 1 || c == 2 ? K : 0;
        }
    kit_patch(&sc, ZA_BASIS_BEZIER, (const double(*)[3])cp, kd);
}

/* The share of pixel (x, y) whose surface faces the light; -1 when a ray
 * misses the patch (a silhouette pixel, not counted). */
static double answer(const kit_camera *cam, int x, int y)
{
    int facing = 0;
    double au[3], av[3];
    axes(au, av);
    for (int j = 0; j < SUB; j++)
        for (int i = 0; i < SUB; i++) {
            double d[3], u, v, p[3], n[3], l[3], hu;
            kit_ray(cam, x + (i + 0.5) / SUB, y + (j + 0.5) / SUB, d);
            if (!hit(cam->o, d, &u, &v))
                return -1;
            hu = 3 * K * (1 - 2 * u) / S; /* dh per unit along au */
            for (int k = 0; k < 3; k++) {
                p[k] = S * ((u - 0.5) * au[k] + (v - 0.5) * av[k]);
                n[k] = -hu * au[k];
            }
            p[1] = height(u), n[1] = 1;
            for (int k = 0; k < 3; k++)
                l[k] = LIGHT[k] - p[k];
            facing += dot3(n, l) > 0;
        }
    return (double)facing / (SUB * SUB);
}

static void check(int floor)
{
    kit_image im = {0};
    kit_camera cam;
    double sum = 0, worst = 0;
    int n = 0;
    build(floor);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    for (int y = 0; y < W; y++)
        for (int x = 0; x < W; x++) {
            double want = answer(&cam, x, y), e;
            if (want <= 0 || want >= 1)
                continue;
            e = fabs(kit_vis(&im, 0, x, y) - want);
            sum += e, n++;
            worst = e > worst ? e : worst;
        }
    printf("terminator: %d pixels, mean error %.4f, worst %.4f\n", n, n ? sum / n : 0, worst);
    assert_true(n > (floor ? 40 : 100)); /* the terminator crosses the image */
    assert_true(worst <= WORST_MAX);
    assert_true(sum / n <= MEAN_MAX);
    kit_free(&im);
}

static void test_terminator(void **state)
{
    (void)state;
    check(0);
}

static void test_terminator_at_floor(void **state)
{
    double au[3], av[3];
    (void)state;
    axes(au, av);
    for (int k = 0; k < 3; k++) /* 2 units before the ridge along -u, 2.1606 up */
        AT_BASE[k] = -2 * au[k];
    AT_BASE[1] = BASE_Y;
    LIGHT = AT_BASE;
    check(1);
    LIGHT = LOW;
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_terminator), cmocka_unit_test(test_terminator_at_floor)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
