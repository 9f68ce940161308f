/* test_centre_surface.c - a silhouette pixel's surface is the one its
 * centre shows.  A plate half a unit above a floor, turned 20 degrees, seen
 * obliquely: at its outline's pixels the plate (nearer, the front layer)
 * covers part of the pixel, the floor the rest.  The shadow pass evaluates
 * each pixel's one recorded surface (za_eye_surface) and the other layer
 * borrows a neighbour's: the recorded one must be what the centre's ray
 * meets first, found here in double from the plate's corners (the plate
 * inside by more than MARGIN, or the floor outside by more than MARGIN),
 * else a floor pixel that the plate covers by a sliver takes the floor's
 * shadow from the next pixel out (test_soft_panel.scn: 0.30 against the
 * oracle's 0.03 at the panel's edge).  Both patch orders (plate pushing
 * the floor to the back, floor landing behind the plate), and a third with
 * a shelf at half the plate's height over the whole floor, walked last: at
 * the outline it takes the back layer from the floor that the plate pushed
 * there, and its piece holding the centre, which need not be the first of
 * its pieces at the pixel, must take the record from the floor's, now
 * hidden (main at d6d3503: the floor's kept, 0.50 below the shelf).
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
#include "select.h"
#include "view.h"

#define H 0.5        /* the plate's height over the floor */
#define MARGIN 0.015 /* world units off the plate's outline (a pixel is ~0.05 here) */
#define PI 3.14159265358979323846

static za_scene sc;
static double plate[4][3]; /* corners a, b, c, d as kit_quad takes them */

enum { FLOOR_FIRST, PLATE_FIRST, SHELF_LAST };

static void build(int order)
{
    const double eye[3] = {0.2, 6, 5}, look[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    const double kd[3] = {0.8, 0.8, 0.8}, kp[3] = {0.4, 0.6, 0.8};
    const double s[4][2] = {{-1, 0.7}, {1, 0.7}, {-1, -0.7}, {1, -0.7}};
    const double c = cos(20 * PI / 180), sn = sin(20 * PI / 180);
    for (int k = 0; k < 4; k++) {
        plate[k][0] = 0.3 + c * s[k][0] - sn * s[k][1];
        plate[k][1] = H;
        plate[k][2] = -0.2 + sn * s[k][0] + c * s[k][1];
    }
    kit_begin(&sc, 160, 120, eye, look, up, 40);
    kit_light(&sc, "key", ZA_LIGHT_POINT, 0, 5, 0);
    if (order == PLATE_FIRST)
        kit_quad(&sc, plate[0], plate[1], plate[2], plate[3], kp);
    kit_flat(&sc, -4, 4, -4, 4, 0, kd);
    if (order != PLATE_FIRST)
        kit_quad(&sc, plate[0], plate[1], plate[2], plate[3], kp);
    if (order == SHELF_LAST)
        kit_flat(&sc, -4, 4, -4, 4, H / 2, kd);
}

/* Signed distance of (x, z) inside the plate's outline a b d c (> 0 inside). */
static double inside_by(double x, double z)
{
    static const int ring[4] = {0, 1, 3, 2};
    double best = INFINITY, area = 0;
    for (int k = 0; k < 4; k++) {
        const double *p = plate[ring[k]], *q = plate[ring[(k + 1) % 4]];
        area += p[0] * q[2] - q[0] * p[2];
    }
    for (int k = 0; k < 4; k++) {
        const double *p = plate[ring[k]], *q = plate[ring[(k + 1) % 4]];
        double ex = q[0] - p[0], ez = q[2] - p[2], d = ((x - p[0]) * ez - (z - p[2]) * ex) / sqrt(ex * ex + ez * ez);
        best = fmin(best, area > 0 ? -d : d);
    }
    return best;
}

static void centre_surface(int order)
{
    kit_image im = {0};
    kit_camera cam;
    za_view eye;
    double ox[4], oy[4];
    int checked = 0, floor_px = 0;
    static const int ring[4] = {0, 1, 3, 2};
    double below = order == SHELF_LAST ? H / 2 : 0; /* the height seen beside the plate */
    build(order);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_HARD, &im), ZA_OK);
    assert_int_equal(za_view_camera(&eye, &sc), ZA_OK);
    kit_camera_of(&sc, &cam);
    for (int k = 0; k < 4; k++) {
        double depth;
        kit_project(&cam, plate[ring[k]], &ox[k], &oy[k], &depth);
    }
    for (int y = 0; y < sc.height; y++)
        for (int x = 0; x < sc.width; x++) {
            double q[3], f = kit_pixel_overlap(ox, oy, 4, x, y), in, want;
            za_surface s;
            if (f <= 0 || f >= 1)
                continue; /* not at the plate's outline */
            assert_true(kit_hit_y(&cam, x + 0.5, y + 0.5, H, q) > 0);
            in = inside_by(q[0], q[2]);
            if (fabs(in) < MARGIN)
                continue;
            want = in > 0 ? H : below;
            assert_true(za_eye_surface(&eye, x, y, &s));
            if (fabs(s.p.y / 65536.0 - want) > H / 4)
                printf("pixel %d %d: plate covers %.3f, the centre shows the %s, the surface is at height %.3f\n", x,
                       y, f, in > 0 ? "plate" : "floor or shelf", s.p.y / 65536.0);
            assert_true(fabs(s.p.y / 65536.0 - want) <= H / 4);
            checked++;
            floor_px += in < 0;
        }
    printf("%s: %d outline pixels, %d of them showing the floor or the shelf at their centre\n",
           order == PLATE_FIRST ? "plate first" : order == FLOOR_FIRST ? "floor first" : "shelf last", checked, floor_px);
    assert_true(floor_px >= 40 && checked - floor_px >= 40);
    kit_free(&im);
}

static void test_floor_first(void **state)
{
    (void)state;
    centre_surface(FLOOR_FIRST);
}

static void test_plate_first(void **state)
{
    (void)state;
    centre_surface(PLATE_FIRST);
}

static void test_shelf_last(void **state)
{
    (void)state;
    centre_surface(SHELF_LAST);
}

int main(void)
{
    struct CMUnitTest tests[] = {
        cmocka_unit_test(test_floor_first),
        cmocka_unit_test(test_plate_first),
        cmocka_unit_test(test_shelf_last),
    };
    return zt_run_group_tests("test_centre_surface", tests);
}
