/* test_budget.c - bounded work: the frame's leaf budget (ZA_MAX_LEAVES).
 *
 *  - The eye's bound (za_screen_bound_patch) against the walk it bounds
 *    (za_screen_walk, every cap): the walk's leaves never exceed it, and at
 *    the depth it asks the walk is the unlimited one, leaf for leaf.  The
 *    planner (za_plan_depths): with room for the bounds, every depth is the
 *    one asked; with less, the planned leaves fit and bound the leaves the
 *    walk gives, the patches that asked less keep their depth, the others
 *    stop at the deepest level that fits, never deeper for less.  Below one
 *    leaf a patch: ZA_ERR_BUDGET.
 *  - The worst scenes built here, rendered: 512 copies of the grazing floor
 *    (12 x 12, eye 0.05 above, looking along it), patches through the eye,
 *    behind it and across the near plane, degenerate patches (all control
 *    points equal, collinear, huge coordinates at the parser's Q16.16 limit,
 *    tiny ones), alone and 512 at a time: each finishes with every leaf it
 *    cut counted (leaves_walked) within the planned bound, and that within
 *    the budget; the ones that would exceed it report the first coarser
 *    patch, whose line is its line in the scene text.  (At 2^21 the
 *    floors' pieces are all over 8x8 pixels: the eye draws none of them.)
 *  - An area light's drawn buffer (pieces within ZA_DRAWN_PIECE_TEXELS):
 *    under budgets from 2^22 down to 4096, the leaves its draw cuts are
 *    exactly those its plan counted, where the plan binds too.
 *  - Shipped scenes are unaffected: the default budget gives the same
 *    scanlines, bit for bit, and the same leaf counts as an unlimited one
 *    (2^31), nothing coarser; the zalpha binary (ZALPHA_BIN) prints the same
 *    counts with --stats, and on 512 grazing floors (128x128) the warning
 *    FILE:LINE: warning: leaf budget ... on stderr, exit 0.
 *
 * No wall-clock time is measured: the bound is on counted leaves.
 * Environment: ZALPHA_BIN (default build/zalpha), ZALPHA_SCENES ("scenes").
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "budget.h"
#include "light.h"
#include "screen_walk.h"
#include "scene_file.h"
#include "select.h"
#include "zalpha.h"

#define TEXT_MAX (1u << 20)
#define FLOOR_LINE 5 /* the first patch's line in scene_text() */

static za_scene scene;
static char text[TEXT_MAX];
static size_t text_len;

static void put(const char *fmt, ...)
{
    va_list ap;
    int n;
    va_start(ap, fmt);
    n = vsnprintf(text + text_len, TEXT_MAX - text_len, fmt, ap);
    va_end(ap);
    assert_true(n >= 0 && (size_t)n < TEXT_MAX - text_len);
    text_len += (size_t)n;
}

/* A scene's first four lines; patches follow from FLOOR_LINE on. */
static void scene_text(int size, const char *eye, const char *look)
{
    text_len = 0;
    put("size %d %d\ncamera eye %s look %s up 0 1 0 fov 60\nambient 0.1 0.1 0.1\nlight key point 3 8 2\n", size,
        size, eye, look);
}

/* A Bezier patch whose control point (r, c) is f(r, c). */
typedef void (*point_fn)(int r, int c, double p[3]);

static void put_patch(point_fn f)
{
    put("patch bezier\n");
    for (int r = 0; r < 4; r++) {
        for (int c = 0; c < 4; c++) {
            double p[3];
            f(r, c, p);
            put("%s%.5f %.5f %.5f", c ? "  " : "", p[0], p[1], p[2]);
        }
        put("\n");
    }
}

static void parse(void)
{
    int line = 0;
    assert_int_equal(za_scene_parse(text, text_len, &scene, &line), ZA_OK);
}

/* The grazing floor: 12 x 12 at y = 0, seen from 0.05 above its edge. */
#define GRAZE_EYE "0 0.05 6", "0 0.05 -6"
static void floor_pt(int r, int c, double p[3]) { p[0] = -6 + 4 * c, p[1] = 0, p[2] = -6 + 4 * r; }
/* A small square far away, asking a shallow depth. */
static void far_pt(int r, int c, double p[3]) { p[0] = -0.3 + 0.2 * c, p[1] = 1, p[2] = -20 + 0.2 * r; }
/* Through the eye: a vertical wall containing the eye point, seen edge-on,
 * and a half cylinder of radius 1 around the eye. */
static void wall_pt(int r, int c, double p[3]) { p[0] = 0, p[1] = -2 + 4.0 * r / 3 + 0.05, p[2] = -6 + 4 * c + 6; }
static void around_pt(int r, int c, double p[3])
{
    static const double x[4] = {-1, -1, 1, 1}, z[4] = {0, -1.33, -1.33, 0};
    p[0] = x[c], p[1] = 0.05 - 1 + 2.0 * r / 3, p[2] = 6 + z[c];
}
/* Behind the eye, and across the near plane (from behind to in front). */
static void behind_pt(int r, int c, double p[3]) { p[0] = -1 + c, p[1] = -1 + r, p[2] = 8; }
static void across_pt(int r, int c, double p[3]) { p[0] = -1 + c * 2.0 / 3, p[1] = 0.05 - 0.5 + r / 3.0, p[2] = 7 - 2 * r; }
/* Degenerate: all control points equal; collinear; huge; tiny. */
static void same_pt(int r, int c, double p[3]) { (void)r, (void)c, p[0] = 0.5, p[1] = 0.2, p[2] = 0; }
static void line_pt(int r, int c, double p[3]) { p[0] = -3 + (r * 4 + c) * 0.4, p[1] = 0.01 * (r * 4 + c), p[2] = 0; }
static void huge_pt(int r, int c, double p[3])
{
    p[0] = r < 2 ? -32767.99998 : 32767.99998, p[1] = c & 1 ? 32767.99998 : -32767.99998;
    p[2] = c < 2 ? -32767.99998 : 32767.99998;
}
static void tiny_pt(int r, int c, double p[3]) { p[0] = 0.00002 * c, p[1] = 0.00002 * r, p[2] = 0.00002 * ((r + c) & 1); }


/* ------------------------------------------------------------- planner */

typedef struct {
    uint64_t n, h; /* leaves, and a hash of their outlines */
} leaf_count;

static void count_leaf(void *ctx, const za_leaf *l)
{
    leaf_count *c = ctx;
    c->n++;
    for (int i = 0; i < l->n; i++)
        c->h = ((c->h ^ (uint32_t)l->px[i]) * 1099511628211u ^ (uint32_t)l->py[i]) * 1099511628211u;
}

/* za_screen_walk of patch p with cap `cap`: its leaves, dropped ones
 * included (what an eye pass cuts, off-screen leaves aside). */
static leaf_count walk_patch(const za_view *v, int p, int cap)
{
    leaf_count c = {0, 14695981039346656037u};
    uint32_t dropped = 0;
    za_hpatch hp;
    za_view_patch(v, &scene.patches[p], &hp);
    za_screen_walk(v, &hp, cap, count_leaf, &c, &dropped);
    c.n += dropped;
    return c;
}

static uint64_t walked(const za_view *v, const int8_t *depth)
{
    uint64_t n = 0;
    for (int p = 0; p < scene.n_patches; p++)
        n += walk_patch(v, p, depth[p]).n;
    return n;
}

/* The bounds against the walks they bound: for every cap, the walk's leaves
 * are within the bound; at the depth asked the walk is the unlimited one,
 * leaf for leaf. */
static void check_bounds(const za_view *v, za_screen_bound *b)
{
    for (int p = 0; p < scene.n_patches; p++) {
        za_hpatch hp;
        leaf_count all;
        za_view_patch(v, &scene.patches[p], &hp);
        za_screen_bound_patch(v, &hp, NULL, &b[p]);
        all = walk_patch(v, p, ZA_SUBDIV_MAX_DEPTH);
        for (int c = 0; c <= ZA_SUBDIV_MAX_DEPTH; c++) {
            leaf_count w = walk_patch(v, p, c);
            assert_true(w.n <= b[p].leaves[c]);
            if (c >= b[p].depth)
                assert_true(w.n == all.n && w.h == all.h);
        }
        print_message("patch %d: depth asked %d, bound %llu, leaves %llu\n", p, b[p].depth,
                      (unsigned long long)b[p].leaves[za_max32(b[p].depth, 0)], (unsigned long long)all.n);
    }
}

static void test_planner(void **state)
{
    za_view v;
    int8_t depth[ZA_MAX_PATCHES];
    za_screen_bound b[3];
    uint64_t full = 0, allow;
    int last_cut = ZA_SUBDIV_MAX_DEPTH;
    za_plan pl;
    (void)state;
    scene_text(512, GRAZE_EYE);
    put_patch(floor_pt);
    put_patch(far_pt);
    put_patch(floor_pt);
    parse();
    assert_int_equal(za_view_camera(&v, &scene), ZA_OK);
    check_bounds(&v, b);
    for (int p = 0; p < scene.n_patches; p++)
        full += b[p].leaves[b[p].depth];
    assert_true(b[1].depth >= 1 && b[1].depth <= 6);
    /* room for the bounds: the depths asked */
    assert_int_equal(za_plan_depths(&v, &scene, full, depth, NULL, &pl), ZA_OK);
    assert_int_equal(pl.coarser, 0);
    for (int p = 0; p < scene.n_patches; p++)
        assert_int_equal(depth[p], b[p].depth);
    assert_true(pl.leaves == full);
    assert_true(walked(&v, depth) <= pl.leaves);
    print_message("planner: bound %llu, walked %llu\n", (unsigned long long)full,
                  (unsigned long long)walked(&v, depth));
    /* less: the floors stop at the deepest level whose bound fits, never
     * deeper for less; the small square keeps its depth while it can */
    for (allow = full - 1; allow >= 3; allow = allow / 3) {
        int cut;
        uint32_t deeper = 0;
        uint64_t next = 0;
        assert_int_equal(za_plan_depths(&v, &scene, allow, depth, NULL, &pl), ZA_OK);
        assert_int_equal(pl.first, 0);
        cut = pl.depth;
        for (int p = 0; p < scene.n_patches; p++) {
            deeper += b[p].depth > cut;
            assert_int_equal(depth[p], b[p].depth > cut ? cut : b[p].depth);
            next += b[p].leaves[b[p].depth > cut ? cut + 1 : b[p].depth];
        }
        assert_int_equal(pl.coarser, deeper);
        assert_true(walked(&v, depth) <= pl.leaves);
        assert_true(pl.leaves <= allow);
        assert_true(next > allow); /* one level deeper would not fit */
        assert_true(cut <= last_cut);
        last_cut = cut;
    }
    assert_int_equal(za_plan_depths(&v, &scene, 2, depth, NULL, &pl), ZA_ERR_BUDGET);
}

/* ------------------------------------------------------------ renders */

/* Render the parsed scene; check the counts against the budget. */
static za_status render_counted(uint32_t budget, za_stats *st)
{
    za_options o;
    za_status s;
    za_options_default(&o);
    o.max_leaves = budget;
    s = za_render(&scene, &o, NULL, NULL, st);
    if (s != ZA_OK)
        return s;
    assert_true(st->budget == budget);
    assert_true(st->leaves_walked <= st->leaves_planned);
    assert_true(st->leaves_planned <= budget);
    assert_true(st->leaves_light + st->leaves_eye + st->dropped <= st->leaves_walked);
    if (st->coarser) {
        assert_true(st->coarser_patch >= 0 && st->coarser_patch < scene.n_patches);
        assert_true(st->coarser_depth >= 0 && st->coarser_depth < ZA_SUBDIV_MAX_DEPTH);
    }
    return s;
}

static void test_grazing_512(void **state)
{
    za_stats st;
    (void)state;
    scene_text(512, GRAZE_EYE);
    for (int i = 0; i < ZA_MAX_PATCHES; i++)
        put_patch(floor_pt);
    parse();
    assert_int_equal(render_counted(1u << 21, &st), ZA_OK);
    print_message("512 grazing floors, budget 2^21: planned %llu, walked %llu (light %lu, eye pass %lu, dropped %lu), "
                  "%lu coarser, eye depth %d\n",
                  (unsigned long long)st.leaves_planned, (unsigned long long)st.leaves_walked,
                  (unsigned long)st.leaves_light, (unsigned long)st.leaves_eye, (unsigned long)st.dropped,
                  (unsigned long)st.coarser, st.coarser_depth);
    assert_true(st.coarser >= ZA_MAX_PATCHES); /* every floor, in the eye */
    assert_int_equal(st.coarser_patch, 0);
    assert_int_equal(st.coarser_light, -1);
    assert_int_equal(scene.patches[st.coarser_patch].line, FLOOR_LINE);
}

/* Each shape alone and 512 copies, within a small budget and the default. */
static void shapes(point_fn f, const char *name)
{
    static const uint32_t budgets[2] = {1u << 18, ZA_MAX_LEAVES};
    for (int copies = 1; copies <= ZA_MAX_PATCHES; copies += ZA_MAX_PATCHES - 1)
        for (int b = 0; b < 2; b++) {
            za_stats st;
            za_status s;
            if (copies > 1 && b == 1)
                continue; /* 512 at the default: the README's worst-case figure, not a unit test */
            scene_text(64, GRAZE_EYE);
            for (int i = 0; i < copies; i++)
                put_patch(f);
            parse();
            s = render_counted(budgets[b], &st);
            print_message("%-7s x%3d, budget %8lu: %s, planned %llu, walked %llu, coarser %lu\n", name, copies,
                          (unsigned long)budgets[b], za_status_message(s), (unsigned long long)st.leaves_planned,
                          (unsigned long long)st.leaves_walked, (unsigned long)st.coarser);
            /* too large for the formats is a clear error, anything else renders */
            assert_true(s == ZA_OK || (s == ZA_ERR_SCENE_RANGE && f == huge_pt));
        }
}

static void test_through_eye(void **state)
{
    (void)state;
    shapes(wall_pt, "wall");
    shapes(around_pt, "around");
    shapes(behind_pt, "behind");
    shapes(across_pt, "across");
}

static void test_degenerate(void **state)
{
    (void)state;
    shapes(same_pt, "same");
    shapes(line_pt, "line");
    shapes(huge_pt, "huge");
    shapes(tiny_pt, "tiny");
}

static void test_below_one_leaf(void **state)
{
    za_stats st;
    (void)state;
    scene_text(64, GRAZE_EYE);
    for (int i = 0; i < 100; i++)
        put_patch(far_pt);
    parse();
    assert_int_equal(render_counted(300, &st), ZA_ERR_BUDGET); /* 2 eye passes + a light: 300 leaves */
    assert_int_equal(render_counted(1000, &st), ZA_OK);
}

/* ------------------------------------------------ shipped scenes, binary */

typedef struct {
    uint64_t h;
} hash_ctx;

static void fnv(hash_ctx *c, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++)
        c->h = (c->h ^ b[i]) * 1099511628211u;
}

static int hash_sink(void *ctx, const za_scanline *l)
{
    size_t w = (size_t)l->width;
    fnv(ctx, l->r, w * sizeof *l->r);
    fnv(ctx, l->g, w * sizeof *l->g);
    fnv(ctx, l->b, w * sizeof *l->b);
    fnv(ctx, l->a, w * sizeof *l->a);
    fnv(ctx, l->z, w * sizeof *l->z);
    for (int k = 0; k < l->n_vis; k++)
        fnv(ctx, l->vis[k], w * sizeof *l->vis[k]);
    return 0;
}

static const char *env_or(const char *name, const char *def)
{
    const char *v = getenv(name);
    return v && *v ? v : def;
}

/* Run the binary with args; its stderr into err (NUL-terminated). */
static int run_binary(const char *args, char *err, size_t len)
{
    char cmd[8192];
    FILE *f;
    size_t n;
    int rc;
    snprintf(cmd, sizeof cmd, "%s %s 2>&1 >/dev/null", env_or("ZALPHA_BIN", "build/zalpha"), args);
    f = popen(cmd, "r");
    assert_non_null(f);
    n = fread(err, 1, len - 1, f);
    err[n] = 0;
    rc = pclose(f);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static unsigned long stat_of(const char *line, const char *key)
{
    const char *p = strstr(line, key);
    assert_non_null(p);
    return strtoul(p + strlen(key), NULL, 10);
}

static void test_shipped_unaffected(void **state)
{
    static const char *names[] = {"testbed", "teapot"};
    (void)state;
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        char path[4096], args[8192], err[4096];
        za_stats st[2];
        hash_ctx h[2];
        snprintf(path, sizeof path, "%s/%s.scn", env_or("ZALPHA_SCENES", "scenes"), names[i]);
        assert_int_equal(scene_file_load(path, &scene), 0);
        for (int k = 0; k < 2; k++) {
            h[k].h = 14695981039346656037u;
            assert_int_equal(render_counted(k ? 2147483648u : ZA_MAX_LEAVES, &st[k]), ZA_OK);
            assert_int_equal(za_resolve(hash_sink, &h[k]), ZA_OK);
        }
        print_message("%s: planned %llu of %lu, light %lu, eye %lu, hash %016llx\n", names[i],
                      (unsigned long long)st[0].leaves_planned, (unsigned long)st[0].budget,
                      (unsigned long)st[0].leaves_light, (unsigned long)st[0].leaves_eye,
                      (unsigned long long)h[0].h);
        assert_int_equal(st[0].coarser, 0);
        assert_int_equal(st[1].coarser, 0);
        assert_true(h[0].h == h[1].h);
        assert_int_equal(st[0].leaves_light, st[1].leaves_light);
        assert_int_equal(st[0].leaves_eye, st[1].leaves_eye);
        assert_true(st[0].leaves_walked == st[1].leaves_walked);
        assert_int_equal(st[0].max_depth, st[1].max_depth);
        /* the binary: the same counts, nothing coarser, no warning */
        {
            char dir[] = "/tmp/test_budget.XXXXXX";
            assert_non_null(mkdtemp(dir));
            snprintf(args, sizeof args, "render %s -o %s/out.exr --quiet --stats", path, dir);
            assert_int_equal(run_binary(args, err, sizeof err), 0);
            snprintf(args, sizeof args, "%s/out.exr", dir);
            unlink(args);
            rmdir(dir);
        }
        assert_null(strstr(err, "warning"));
        assert_int_equal(stat_of(err, "leaves_light="), st[0].leaves_light);
        assert_int_equal(stat_of(err, "leaves_eye="), st[0].leaves_eye);
        assert_int_equal(stat_of(err, "coarser="), 0);
    }
}

/* An area light's buffer, drawn with pieces within ZA_DRAWN_PIECE_TEXELS:
 * under every budget from the unlimited one down to a few leaves a patch,
 * the leaves its draw cuts (and drops) are exactly those its plan counted,
 * also where the plan binds and goes on level by level (za_plan_light)
 * instead of drawing as it sizes; a plan and a draw of different pieces
 * would part here. */
static void bump_pt(int r, int c, double p[3])
{
    p[0] = -2 + 4.0 * c / 3, p[2] = -2 + 4.0 * r / 3, p[1] = (r == 1 || r == 2) && (c == 1 || c == 2) ? 2.5 : 0;
}
static void test_area_light_plan(void **state)
{
    uint32_t budget = 1u << 22;
    int bound = 0;
    (void)state;
    text_len = 0;
    put("size 64 64\ncamera eye 0 5 6 look 0 0 0 up 0 1 0 fov 50\nambient 0.1 0.1 0.1\n"
        "light key sphere 1 3 0.5 radius 0.4\n");
    put_patch(bump_pt);
    put_patch(floor_pt);
    parse();
    for (; budget >= 4096; budget /= 2) {
        za_stats st;
        const za_light_buf *b = &za_frame_light(0)->buf;
        assert_int_equal(render_counted(budget, &st), ZA_OK);
        assert_int_equal(b->piece_px, ZA_DRAWN_PIECE_TEXELS);
        print_message("budget %lu: light planned %llu, cut %lu, dropped %lu, coarser light %d\n", (unsigned long)budget,
                      (unsigned long long)b->planned, (unsigned long)st.leaves_light, (unsigned long)st.dropped,
                      st.coarser_light);
        assert_true((uint64_t)st.leaves_light + st.dropped == b->planned);
        bound |= st.coarser_light == 0;
    }
    assert_true(bound); /* some budget bound the light's plan */
}

static void test_binary_warning(void **state)
{
    char dir[] = "/tmp/test_budget.XXXXXX", scn[4200], out[4200], args[9000], err[4096], want[4400];
    FILE *f;
    (void)state;
    assert_non_null(mkdtemp(dir));
    snprintf(scn, sizeof scn, "%s/floor.scn", dir);
    snprintf(out, sizeof out, "%s/floor.exr", dir);
    scene_text(128, GRAZE_EYE); /* 512 floors: their eye bound exceeds the default budget */
    for (int i = 0; i < ZA_MAX_PATCHES; i++)
        put_patch(floor_pt);
    f = fopen(scn, "w");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, text_len, f), text_len);
    assert_int_equal(fclose(f), 0);
    snprintf(args, sizeof args, "render %s -o %s --quiet --stats", scn, out);
    assert_int_equal(run_binary(args, err, sizeof err), 0);
    print_message("%s", err);
    snprintf(want, sizeof want, "%s:%d: warning: leaf budget (%lu a frame): patch 0 split to depth ", scn,
             FLOOR_LINE, (unsigned long)ZA_MAX_LEAVES);
    assert_non_null(strstr(err, want));
    assert_true(stat_of(err, want) < ZA_SUBDIV_MAX_DEPTH);
    assert_non_null(strstr(strstr(err, want), " in the eye"));
    assert_true(stat_of(err, "leaves_planned=") <= ZA_MAX_LEAVES);
    assert_true(stat_of(err, "leaves_walked=") <= stat_of(err, "leaves_planned="));
    assert_int_equal(access(out, F_OK), 0); /* a coarser image is still an image */
    unlink(out);
    unlink(scn);
    rmdir(dir);
}

int main(void)
{
    struct CMUnitTest tests[] = {
        cmocka_unit_test(test_planner),
        cmocka_unit_test(test_grazing_512),
        cmocka_unit_test(test_through_eye),
        cmocka_unit_test(test_degenerate),
        cmocka_unit_test(test_below_one_leaf),
        cmocka_unit_test(test_shipped_unaffected),
        cmocka_unit_test(test_area_light_plan),
        cmocka_unit_test(test_binary_warning),
    };
    return zt_run_group_tests("test_budget", tests);
}
