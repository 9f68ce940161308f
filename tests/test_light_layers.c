/* test_light_layers.c - a light's layers, and its pixels, depend on its
 * frame alone.
 *
 * A drawing clears only the box its last drawing left texels in
 * (drawn_box, shadow_pass.c), and the alias-free test's receivers mark the
 * layers used whole: so every texel outside a drawing's box is empty
 * (checked over the whole buffer), and a scene's layers and image, drawn
 * again after frames that filled the same light's layers elsewhere (an
 * area light over another scene) and used them for receivers (a point
 * light, --shadow hard), are those of its first frame, bit for bit.
 *
 * Likewise a light's per-pixel vis and lit: a frame clears only the rows
 * the frames since the last clear wrote (light.h, pixel_rows), so each
 * frame, whatever its method, must leave both 0 below its own rows (checked
 * over the whole arrays), and a small frame after a taller one gives its
 * image of before.  And its thin records (light_thin.h): a table is cleared
 * only after a frame that took records, so a scene's records and image,
 * drawn again after frames with other records and with none, are those of
 * its first frame.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "light.h"
#include "scene_kit.h"
#include "select.h"

static za_scene sc;
static const double grey[3] = {0.6, 0.6, 0.6};
static const double right_x[3] = {1, 0, 0};

/* A small blocker over a floor, its light off to one side: the layers'
 * drawn box is a part of the buffer. */
static void scene_small(za_light_kind kind)
{
    kit_begin_down(&sc, 64, 64, 0, 0, 6, 1.5, right_x);
    kit_light(&sc, "key", kind, 1.0, 3.0, 0.5)->radius = kit_q(0.2);
    kit_flat(&sc, -1.5, 1.5, -1.5, 1.5, 0, grey);
    kit_flat(&sc, -0.3, 0.2, -0.4, 0.1, 0.8, grey);
}

/* A wide wavy sheet filling the light's view, 64 x h pixels. */
static void scene_wide(int h)
{
    double cp[16][3];
    kit_begin_down(&sc, 64, h, 0, 0, 6, 2.5, right_x);
    kit_light(&sc, "key", ZA_LIGHT_SPHERE, -0.5, 4.0, -0.3)->radius = kit_q(0.3);
    for (int i = 0; i < 16; i++)
        cp[i][0] = -2.5 + 5.0 * (i % 4) / 3, cp[i][2] = -2.5 + 5.0 * (i / 4) / 3, cp[i][1] = 0.3 * ((i * 7) % 3);
    kit_patch(&sc, ZA_BASIS_BEZIER, (const double(*)[3])cp, grey);
}

/* Light 0's layers: every texel outside the drawn box is empty. */
static void check_outside_empty(const za_light_buf *b)
{
    long outside = 0, set = 0;
    for (int y = 0; y < ZA_LIGHT_SIZE; y++)
        for (int x = 0; x < ZA_LIGHT_SIZE; x++) {
            int in = x >= b->drawn_box[0] && x <= b->drawn_box[1] && y >= b->drawn_box[2] && y <= b->drawn_box[3];
            int i = y * ZA_LIGHT_SIZE + x;
            set += b->upper[i] != 0;
            outside += !in && (b->upper[i] != 0 || b->lower[i] != 0);
        }
    assert_true(set > 0);
    assert_int_equal(outside, 0);
}

static void test_layers_of_their_frame(void **state)
{
    const size_t bytes = sizeof(uint32_t) * ZA_LIGHT_TEXELS;
    const za_light_buf *b = &za_frame_light(0)->buf;
    uint32_t *up = malloc(bytes), *lo = malloc(bytes);
    kit_image first = {0}, again = {0}, other = {0};
    int32_t box[4];
    (void)state;
    assert_non_null(up);
    assert_non_null(lo);
    scene_small(ZA_LIGHT_SPHERE);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &first), ZA_OK);
    check_outside_empty(b);
    memcpy(box, b->drawn_box, sizeof box);
    print_message("small scene's drawn box: x %d..%d, y %d..%d\n", box[0], box[1], box[2], box[3]);
    /* a part of the buffer, so that what follows writes outside it */
    assert_true((box[1] - box[0] + 1) * (box[3] - box[2] + 1) < ZA_LIGHT_TEXELS);
    memcpy(up, b->upper, bytes);
    memcpy(lo, b->lower, bytes);

    scene_wide(64);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &other), ZA_OK);
    check_outside_empty(b);
    assert_true(b->drawn_box[0] < box[0] || b->drawn_box[1] > box[1] || b->drawn_box[2] < box[2] ||
                b->drawn_box[3] > box[3]);
    scene_small(ZA_LIGHT_POINT);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_HARD, &other), ZA_OK); /* the alias-free test */

    scene_small(ZA_LIGHT_SPHERE);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &again), ZA_OK);
    assert_memory_equal(b->drawn_box, box, sizeof box);
    assert_memory_equal(b->upper, up, bytes);
    assert_memory_equal(b->lower, lo, bytes);
    assert_memory_equal(again.vis[0], first.vis[0], sizeof(za_q1_15) * 64 * 64);
    assert_memory_equal(again.rgb, first.rgb, sizeof(za_q3_13) * 3 * 64 * 64);
    kit_free(&first);
    kit_free(&again);
    kit_free(&other);
    free(up);
    free(lo);
}

/* A wall (x0 .. x0 + w) in the plane z = 0, which holds the centre of a
 * rect light above it (tests/oracle_scenes/edge_on.scn): the light sees it
 * edge-on. */
static void scene_edge_on(double x0, double w)
{
    const double a[3] = {x0, 0, 0}, b[3] = {x0 + w, 0, 0}, c[3] = {x0, 1.5, 0}, d[3] = {x0 + w, 1.5, 0};
    za_light *l;
    kit_begin_down(&sc, 64, 64, 0, 0, 6, 2.5, right_x);
    l = kit_light(&sc, "key", ZA_LIGHT_RECT, 0, 3, 0);
    l->edge_u = kit_v3(1, 0, 0), l->edge_v = kit_v3(0, 0, 1);
    kit_flat(&sc, -4, 4, -4, 4, 0, grey);
    kit_quad(&sc, a, b, c, d, grey);
}

static void test_thin_of_their_frame(void **state)
{
    static za_thin rec[ZA_THIN_SLOTS];
    const za_thin_set *t = &za_frame_light(0)->buf.thin;
    kit_image first = {0}, again = {0}, other = {0};
    uint32_t n;
    (void)state;
    scene_edge_on(-1.5, 3);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &first), ZA_OK);
    n = t->n;
    memcpy(rec, t->rec, sizeof rec[0] * n);
    scene_edge_on(-0.2, 1.5); /* other records */
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &other), ZA_OK);
    print_message("edge-on walls: %u and %u thin records\n", (unsigned)n, (unsigned)t->n);
    assert_true(n > 0 && t->n > 0 && (t->n != n || memcmp(t->rec, rec, sizeof rec[0] * n)));
    kit_begin_down(&sc, 64, 64, 0, 0, 6, 1.5, right_x); /* a floor under a sphere: no thin piece */
    kit_light(&sc, "key", ZA_LIGHT_SPHERE, 0, 3, 0)->radius = kit_q(0.2);
    kit_flat(&sc, -1.5, 1.5, -1.5, 1.5, 0, grey);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &other), ZA_OK);
    assert_int_equal(t->taken, 0); /* (its clear cleared the records above) */
    scene_edge_on(-1.5, 3);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &again), ZA_OK);
    assert_int_equal(t->n, n);
    assert_memory_equal(t->rec, rec, sizeof rec[0] * n);
    assert_memory_equal(again.vis[0], first.vis[0], sizeof(za_q1_15) * 64 * 64);
    kit_free(&first);
    kit_free(&again);
    kit_free(&other);
}

/* Light l's vis and lit: 0 in every row from `rows` down, and the
 * rows to clear are the frame's. */
static void check_pixels_below(int l, int rows)
{
    const za_light_obj *L = za_frame_light(l);
    long set = 0;
    for (size_t i = (size_t)rows * ZA_MAX_W; i < ZA_PIXELS; i++)
        set += L->vis[i] != 0 || L->lit[i] != 0;
    assert_int_equal(set, 0);
    assert_int_equal(L->pixel_rows, rows);
}

static void test_pixels_of_their_frame(void **state)
{
    static const za_shadow_mode modes[] = {ZA_SHADOW_SOFT, ZA_SHADOW_FOSSUM, ZA_SHADOW_REFERENCE, ZA_SHADOW_HARD};
    kit_image first = {0}, again = {0}, other = {0};
    (void)state;
    for (int m = 0; m < 4; m++) { /* the soft, fossum, depth test and alias-free passes */
        scene_small(ZA_LIGHT_SPHERE);
        assert_int_equal(kit_render(&sc, modes[m], &first), ZA_OK);
        check_pixels_below(0, 64);
        scene_wide(160);
        assert_int_equal(kit_render(&sc, modes[m], &other), ZA_OK);
        check_pixels_below(0, 160);
        scene_small(ZA_LIGHT_SPHERE);
        assert_int_equal(kit_render(&sc, modes[m], &again), ZA_OK);
        check_pixels_below(0, 64);
        assert_memory_equal(again.vis[0], first.vis[0], sizeof(za_q1_15) * 64 * 64);
        assert_memory_equal(again.rgb, first.rgb, sizeof(za_q3_13) * 3 * 64 * 64);
    }
    kit_free(&first);
    kit_free(&again);
    kit_free(&other);
}

int main(void)
{
    struct CMUnitTest tests[] = {
        cmocka_unit_test(test_layers_of_their_frame),
        cmocka_unit_test(test_pixels_of_their_frame),
        cmocka_unit_test(test_thin_of_their_frame),
    };
    return zt_run_group_tests("test_light_layers", tests);
}
