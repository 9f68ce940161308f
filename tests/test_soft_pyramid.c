/* test_soft_pyramid.c - the soft pass's shortcuts against the full work.
 *
 * The mask's depth pyramid (soft_shadow.c) skips only what holds no
 * blocker: on random receivers over and around blockers lit by a
 * rectangle, a sphere and a segment, the search through the pyramid gives
 * the same visibility and the same aim, bit for bit, as the search from
 * the tiles without its upper levels (za_soft_state.flat).  The receivers
 * must include fully lit, fully hidden and penumbra ones, so every kind of
 * decision is compared.
 *
 * The adaptive pass (soft_pixels.c) takes a pixel as fully lit or fully
 * hidden from its evaluated neighbours: every pixel it left at 0 or 1 is
 * evaluated again here with the mask, and (but for shadows narrower than
 * the grid, soft_pixels.h) gives the same.
 *
 * Squares taken whole agree with every texel by itself within an eighth of
 * the light, over the whole scene and at the wall's foot, where another
 * patch blocks only within the bias.  (These receivers do not tell the
 * cell rule's c0_own + plane from a plain c0: with either, the foot's
 * squares agree exactly under the rectangle.)
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "light.h"
#include "scene_kit.h"
#include "select.h"
#include "soft_pixels.h"
#include "view.h"

#define RECEIVERS 6000

static za_scene sc;
static za_light_obj L; /* a copy of the frame's light, searched both ways */

static uint32_t rng = 12345u;
static double uniform(double lo, double hi)
{
    rng ^= rng << 13, rng ^= rng >> 17, rng ^= rng << 5; /* xorshift32 */
    return lo + (hi - lo) * (rng / 4294967296.0);
}

/* A floor, a panel 1.5 above it, a smaller one at 2.6 and a vertical wall,
 * under light kind k at height 4. */
static void build(za_light_kind k)
{
    const double right[3] = {1, 0, 0}, kd[3] = {0.8, 0.8, 0.8};
    const double wa[3] = {1.6, 0, -1}, wb[3] = {1.6, 0, 1}, wc[3] = {1.6, 1.2, -1}, wd[3] = {1.6, 1.2, 1};
    za_light *l;
    kit_begin_down(&sc, 128, 128, 0, 0, 10, 3, right);
    l = kit_light(&sc, "key", k, k == ZA_LIGHT_SEGMENT ? -0.6 : 0, 4, 0);
    if (k == ZA_LIGHT_RECT) {
        l->pos = kit_v3(-0.5, 4, -0.5);
        l->edge_u = kit_v3(1, 0, 0);
        l->edge_v = kit_v3(0, 0, 1);
    } else if (k == ZA_LIGHT_SPHERE) {
        l->radius = kit_q(0.5);
    } else {
        l->end = kit_v3(0.6, 4, 0);
    }
    kit_flat(&sc, -3, 3, -3, 3, 0, kd);          /* patch 0 */
    kit_flat(&sc, -1, 1, -1, 1, 1.5, kd);        /* patch 1 */
    kit_flat(&sc, -1.8, -1.2, 0.6, 1.4, 2.6, kd); /* patch 2 */
    kit_quad(&sc, wa, wb, wc, wd, kd);          /* patch 3 */
}

/* coarse = 0: the pyramid against the tiles, bit for bit; coarse = 1:
 * squares taken whole (block_cell, block_quad) against every blocker texel
 * by itself (za_soft_state.fine), within a few mask samples, the shortcut
 * taken (fewer texels examined). */
static void pyramid_agrees(za_light_kind k, const char *name, int coarse, int contact)
{
    kit_image im = {0};
    int lit = 0, hidden = 0, part = 0, worst = 0;
    long long sum = 0;
    uint64_t tx_whole = 0, tx_fine = 0;
    build(k);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_free(&im);
    L = *za_frame_light(0);
    assert_int_equal(L.method, ZA_METHOD_SOFT);
    for (int i = 0; i < RECEIVERS; i++) {
        /* two in three on the floor under the blockers, the rest anywhere
         * below the light with any normal that faces up */
        int on_floor = contact || i % 3 != 2, patch = on_floor ? 0 : (int)uniform(0, 5);
        double p[3] = {contact ? uniform(1.3, 1.9) : uniform(-2.2, 2.2), on_floor ? 0 : uniform(0, 3),
                       contact ? uniform(-0.9, 0.9) : uniform(-2.2, 2.2)};
        double n[3] = {on_floor ? 0 : uniform(-1, 1), 1, on_floor ? 0 : uniform(-1, 1)}, len, d[3], dl, c;
        za_vec3 wp = {kit_q(p[0]), kit_q(p[1]), kit_q(p[2])}, aim_p, aim_f;
        za_q2_30 nq[3], cq;
        za_q1_15 vp, vf;
        len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int j = 0; j < 3; j++)
            nq[j] = (za_q2_30)floor(n[j] / len * 1073741824.0 + 0.5);
        d[0] = L.centre.x / 65536.0 - p[0], d[1] = L.centre.y / 65536.0 - p[1], d[2] = L.centre.z / 65536.0 - p[2];
        dl = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        c = (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / (len * dl);
        cq = (za_q2_30)(fmax(c, 1.0 / 64) * 1073741824.0);
        aim_p = aim_f = L.centre;
        L.soft.flat = L.soft.fine = 0;
        tx_whole -= L.soft.texels;
        vp = za_soft_test(&L.buf, &L.soft, patch, &wp, nq, cq, ZA_BIAS_TAN, &aim_p);
        tx_whole += L.soft.texels;
        if (coarse)
            L.soft.fine = 1;
        else
            L.soft.flat = 1;
        tx_fine -= L.soft.texels;
        vf = za_soft_test(&L.buf, &L.soft, patch, &wp, nq, cq, ZA_BIAS_TAN, &aim_f);
        tx_fine += L.soft.texels;
        L.soft.fine = 0;
        lit += vp == ZA_Q1_15_ONE, hidden += vp == 0, part += vp > 0 && vp < ZA_Q1_15_ONE;
        if (coarse) {
            int e = vp > vf ? vp - vf : vf - vp;
            worst = e > worst ? e : worst;
            sum += e;
            continue;
        }
        if (vp != vf || memcmp(&aim_p, &aim_f, sizeof aim_p) != 0)
            printf("%s: receiver %d at (%.3f %.3f %.3f) patch %d: pyramid %d, tiles %d\n", name, i, p[0], p[1], p[2],
                   patch, vp, vf);
        assert_int_equal(vp, vf);
        assert_memory_equal(&aim_p, &aim_f, sizeof aim_p);
    }
    if (coarse) {
        printf("%s: squares whole against texel by texel: worst %d, mean %.1f (Q1.15), texels %llu against %llu\n",
               name, worst, (double)sum / RECEIVERS, (unsigned long long)tx_whole, (unsigned long long)tx_fine);
        /* a bound's excess is at most a mask cell at a square's edge: within
         * an eighth of the light, a quarter of a sample on average */
        assert_true(worst <= ZA_Q1_15_ONE / 8);
        assert_true(sum <= (long long)RECEIVERS * ZA_Q1_15_ONE / 1024);
        assert_true(tx_whole < tx_fine);
        return;
    }
    printf("%s: %d receivers, pyramid = tiles on all: %d fully lit, %d fully hidden, %d penumbra\n", name, RECEIVERS,
           lit, hidden, part);
    assert_true(lit >= RECEIVERS / 20);
    assert_true(hidden >= RECEIVERS / 20);
    assert_true(part >= RECEIVERS / 20);
}

/* Whether pixel i's evaluation differs from a 4-neighbour's of the same
 * patch by more than half the light: a shadow's edge narrower than a
 * pixel, which the pass takes at 2x2 sub-positions (their mean is not
 * the centre's; test_analytic's sub-pixel penumbra checks it). */
static int at_sharp_edge(const int32_t *ev, int x, int y, int w, int h)
{
    static const int dx[4] = {-1, 1, 0, 0}, dy[4] = {0, 0, -1, 1};
    int32_t v = ev[(size_t)y * ZA_MAX_W + (size_t)x];
    for (int k = 0; k < 4; k++) {
        int nx = x + dx[k], ny = y + dy[k];
        int32_t u;
        if (nx < 0 || ny < 0 || nx >= w || ny >= h || za_eye_patch_tag(nx, ny) != za_eye_patch_tag(x, y))
            continue;
        u = ev[(size_t)ny * ZA_MAX_W + (size_t)nx];
        if (u >= 0 && (u > v ? u - v : v - u) > ZA_Q1_15_ONE / 2)
            return 1;
    }
    return 0;
}

/* Every pixel of the frame evaluated with the mask (from a copy of the
 * light, so that the frame's values stay as they were): those the
 * adaptive pass left fully lit or fully hidden, and its penumbra pixels
 * (interpolated within ZA_SOFT_SPREAD or evaluated, then smoothed by the
 * 3x3 tent: against one unsmoothed evaluation they differ by the mask's
 * noise too), but for those at an edge narrower than a pixel. */
static void screen_agrees(za_light_kind k, const char *name)
{
    static int32_t ev[ZA_PIXELS]; /* each pixel's evaluation, -1 where nothing is seen */
    kit_image im = {0};
    za_view eye;
    const za_light_obj *frame;
    int w, h, n = 0, lit = 0, hidden = 0, off = 0, np = 0, offp = 0, sharp = 0;
    double sq = 0;
    build(k);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_free(&im);
    frame = za_frame_light(0);
    L = *frame;
    assert_int_equal(za_view_camera(&eye, &sc), ZA_OK);
    za_eye_size(&w, &h);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            za_surface sf;
            za_q1_15 vis, litv;
            ev[(size_t)y * ZA_MAX_W + (size_t)x] = -1;
            if (!za_eye_surface(&eye, x, y, &sf))
                continue;
            za_soft_pixel(&L, &sf, &frame->centre, ZA_BIAS_TAN, &vis, &litv, NULL);
            ev[(size_t)y * ZA_MAX_W + (size_t)x] = vis;
        }
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            za_q1_15 v = frame->vis[(size_t)y * ZA_MAX_W + (size_t)x];
            int32_t vis = ev[(size_t)y * ZA_MAX_W + (size_t)x];
            if (vis < 0)
                continue;
            if (at_sharp_edge(ev, x, y, w, h)) {
                sharp++;
                continue;
            }
            if (v != 0 && v != ZA_Q1_15_ONE) {
                double e = (double)(vis - v) / ZA_Q1_15_ONE;
                np++;
                sq += e * e;
                offp += fabs(e) > 0.25;
                continue;
            }
            n++;
            lit += v == ZA_Q1_15_ONE, hidden += v == 0;
            off += (vis > v ? vis - v : v - vis) > ZA_Q1_15_ONE / 4;
        }
    printf("%s: %d pixels left fully lit (%d) or hidden (%d) by the adaptive pass, %d of them off by > 1/4 "
           "evaluated with the mask\n",
           name, n, lit, hidden, off);
    assert_true(lit >= w * h / 10);
    assert_true(hidden >= w * h / 50);
    assert_true(off <= n / 500);
    printf("%s: %d penumbra pixels against the mask: RMS %.4f, %d off by > 1/4 (%d at sharp edges left out)\n",
           name, np, np ? sqrt(sq / np) : 0.0, offp, sharp);
    assert_true(np >= w * h / 50);
    /* measured: rect 0.0144, segment 0.0368 (its 64 samples along, no Hammersley set) */
    assert_true(sqrt(sq / np) <= 1.0 / 16);
    assert_true(offp <= np / 500);
}

static void test_screen_rect(void **state)
{
    (void)state;
    screen_agrees(ZA_LIGHT_RECT, "screen rect");
}

static void test_screen_segment(void **state)
{
    (void)state;
    screen_agrees(ZA_LIGHT_SEGMENT, "screen segment");
}

static void test_rect(void **state)
{
    (void)state;
    pyramid_agrees(ZA_LIGHT_RECT, "rect", 0, 0);
}

static void test_sphere(void **state)
{
    (void)state;
    pyramid_agrees(ZA_LIGHT_SPHERE, "sphere", 0, 0);
}

static void test_segment(void **state)
{
    (void)state;
    pyramid_agrees(ZA_LIGHT_SEGMENT, "segment", 0, 0);
}

static void test_whole_rect(void **state)
{
    (void)state;
    pyramid_agrees(ZA_LIGHT_RECT, "whole rect", 1, 0);
}

static void test_whole_sphere(void **state)
{
    (void)state;
    pyramid_agrees(ZA_LIGHT_SPHERE, "whole sphere", 1, 0);
}

static void test_whole_segment(void **state)
{
    (void)state;
    pyramid_agrees(ZA_LIGHT_SEGMENT, "whole segment", 1, 0);
}

/* Squares taken whole at the wall's foot, where another patch's texels
 * block only within the bias (is_blocker's margin and interior rule),
 * against every texel by itself. */
static void test_whole_contact_rect(void **state)
{
    (void)state;
    pyramid_agrees(ZA_LIGHT_RECT, "whole rect at contact", 1, 1);
}

static void test_whole_contact_segment(void **state)
{
    (void)state;
    pyramid_agrees(ZA_LIGHT_SEGMENT, "whole segment at contact", 1, 1);
}

int main(void)
{
    struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rect),
        cmocka_unit_test(test_sphere),
        cmocka_unit_test(test_segment),
        cmocka_unit_test(test_whole_rect),
        cmocka_unit_test(test_whole_sphere),
        cmocka_unit_test(test_whole_segment),
        cmocka_unit_test(test_whole_contact_rect),
        cmocka_unit_test(test_whole_contact_segment),
        cmocka_unit_test(test_screen_rect),
        cmocka_unit_test(test_screen_segment),
    };
    return zt_run_group_tests("test_soft_pyramid", tests);
}
