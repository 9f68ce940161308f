/* test_shadow_fit.c - the light frustum fitted to where shadows can fall
 * (src/shadow_fit.c), against the shadow's extent from similar triangles.
 *
 * A square plate (half-side 0.5, y = 1) over a floor (half-side 4, y = 0)
 * under a sphere light of radius 0.3 at (0, 4, 0): the floor points some
 * light point sees the plate in front of lie within |x|, |z| <= (0.5 + 0.3)
 * * 4 / 3 - 0.3 = 0.767 (a light point at l projects the plate's edge e to
 * l + (e - l) * 4 / 3).  The fitted view must hold those points and the
 * plate (its blockers) inside its buffer, and be ZA_FIT_FINEST times
 * finer than the view of the whole floor (the shadow's window alone would
 * be over 3 times: the bound sets it); the floor alone casts on nothing;
 * the eye's box reaching behind a point light still gives a window. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "scene_kit.h"
#include "shadow_fit.h"

static const double grey[3] = {0.7, 0.7, 0.7};

/* The scene's box (the floor and 2 units above it) as eight corners. */
static void box_corners(za_vec3 c[8])
{
    for (int i = 0; i < 8; i++)
        c[i] = kit_v3(i & 1 ? 4 : -4, i & 2 ? 2 : 0, i & 4 ? 4 : -4);
}

static void scene(za_scene *s, int plate)
{
    const double eye[3] = {0, 6, 9}, look[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    za_light *l;
    kit_begin(s, 64, 64, eye, look, up, 50);
    kit_flat(s, -4, 4, -4, 4, 0, grey);
    if (plate)
        kit_flat(s, -0.5, 0.5, -0.5, 0.5, 1, grey);
    l = kit_light(s, "key", ZA_LIGHT_SPHERE, 0, 4, 0);
    l->radius = kit_q(0.3);
}

/* Whether world point (x, y, z) lands inside view v's buffer. */
static int inside(const za_view *v, double x, double y, double z)
{
    za_vec3 p = kit_v3(x, y, z);
    za_q16 e[3];
    int64_t px, py;
    za_view_eye_q16(v, &p, e);
    if (e[2] <= 0)
        return 0;
    px = v->cx_q16 + v->focal_q16 * e[0] / e[2];
    py = v->cy_q16 - v->focal_q16 * e[1] / e[2];
    return px >= 0 && py >= 0 && px <= ((int64_t)v->width << 16) && py <= ((int64_t)v->height << 16);
}

static void test_plate_window(void **state)
{
    static za_scene s;
    za_view v, f;
    za_vec3 seen[8], out[4];
    const double r = 0.8 * 4 / 3 - 0.3;
    (void)state;
    scene(&s, 1);
    box_corners(seen);
    assert_int_equal(za_view_light(&v, &s, &s.lights[0].pos, 512, seen, 8, NULL, NULL), ZA_OK);
    assert_int_equal(za_shadow_fit(&v, &s, &s.lights[0].pos, s.lights[0].radius, 0, seen, out), 4);
    assert_int_equal(za_view_light(&f, &s, &s.lights[0].pos, 512, out, 4, NULL, NULL), ZA_OK);
    for (int i = 0; i < 4; i++) {
        double sx = i & 1 ? 1 : -1, sz = i & 2 ? 1 : -1;
        assert_true(inside(&f, sx * r, 0, sz * r));     /* the penumbra's outer corners */
        assert_true(inside(&f, sx * 0.5, 1, sz * 0.5)); /* the blocker */
    }
    /* the shadow's window is narrower than 1/ZA_FIT_FINEST of the floor's:
     * the bound sets it, ZA_FIT_FINEST times finer than the whole floor */
    assert_true(f.focal_q16 > (ZA_FIT_FINEST - 0.01) * v.focal_q16);
    assert_true(f.focal_q16 < (ZA_FIT_FINEST + 0.01) * v.focal_q16);
}

/* The eye's box reaching above a point light at (0, 4, 0) (a corner behind
 * it, as a low light over a wide floor has): the window is still fitted,
 * to the plate's shadow, |x|, |z| <= 0.5 * 4 / 3 on the floor, and, a point
 * light having no soft search to bound, finer than ZA_FIT_FINEST times the
 * unfitted view. */
static void test_light_in_box(void **state)
{
    static za_scene s;
    za_view v, f;
    za_vec3 seen[8], out[4];
    const double r = 0.5 * 4 / 3;
    (void)state;
    scene(&s, 1);
    s.lights[0].kind = ZA_LIGHT_POINT;
    s.lights[0].radius = 0;
    box_corners(seen);
    for (int i = 0; i < 8; i++)
        if (i & 2)
            seen[i].y = kit_q(5);
    assert_int_equal(za_view_light(&v, &s, &s.lights[0].pos, 512, seen, 8, NULL, NULL), ZA_OK);
    assert_int_equal(za_shadow_fit(&v, &s, &s.lights[0].pos, 0, 0, seen, out), 4);
    assert_int_equal(za_view_light(&f, &s, &s.lights[0].pos, 512, out, 4, NULL, NULL), ZA_OK);
    for (int i = 0; i < 4; i++) {
        double sx = i & 1 ? 1 : -1, sz = i & 2 ? 1 : -1;
        assert_true(inside(&f, sx * r, 0, sz * r));     /* the shadow's corners */
        assert_true(inside(&f, sx * 0.5, 1, sz * 0.5)); /* the blocker */
    }
    assert_true(f.focal_q16 > (ZA_FIT_FINEST + 0.5) * v.focal_q16);
}

static void test_floor_alone(void **state)
{
    static za_scene s;
    za_view v;
    za_vec3 seen[8], out[4];
    (void)state;
    scene(&s, 0);
    box_corners(seen);
    assert_int_equal(za_view_light(&v, &s, &s.lights[0].pos, 512, seen, 8, NULL, NULL), ZA_OK);
    assert_int_equal(za_shadow_fit(&v, &s, &s.lights[0].pos, s.lights[0].radius, 0, seen, out), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plate_window),
        cmocka_unit_test(test_light_in_box),
        cmocka_unit_test(test_floor_alone),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
