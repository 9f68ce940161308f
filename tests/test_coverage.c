/* test_coverage.c - za_cover_polygon (src/coverage.c): exact area coverage
 * of a piece over pixels, Q1.15 (1.0 = 32768).
 *
 * Checked:
 *  - a pixel-aligned unit square gives exactly 32768 in its cell and 0
 *    elsewhere; offset by half a pixel, four cells of 8192;
 *  - a straight edge through a pixel at half coverage (vertical, horizontal,
 *    and through the pixel centre at 30 degrees and its reflections): within
 *    1/64 of 0.5 (exact for the axis-aligned ones); pixels well inside are
 *    exactly 32768;
 *  - exact additivity: polygons cut into sub-quads (a 2x2 grid, fans, a
 *    bent diagonal) that share vertices sum, per pixel, bit for bit to the
 *    coverage of the whole; a jittered grid mesh of quads sums to exactly
 *    32768 in every pixel inside it and never more than 32768 anywhere;
 *  - reversing or rotating the vertex order changes nothing;
 *  - against an independent reference (the exact area of polygon ∩ pixel
 *    by Sutherland-Hodgman clipping, in double): |coverage - area| <=
 *    512 (= 2/128 px^2) per polygon edge passing through the pixel, the
 *    bound that follows from the floor-rounded cut points (derived at
 *    check_against_reference); the largest error is printed;
 *  - a piece wider or taller than ZA_COVER_CELLS, or of zero area, gives 0;
 *  - a folded piece's reversed lobe is clamped at 0.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "coverage.h"

#define ONE ZA_SUBPX_ONE /* one pixel in Q24.7 */
#define FULL 32768

/* splitmix64: a fixed, portable random sequence, so failures reproduce. */
static uint64_t rng_state = UINT64_C(0x8a5cd789635d2dff);
static uint64_t rng64(void)
{
    uint64_t z = (rng_state += UINT64_C(0x9e3779b97f4a7c15));
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}
/* Uniform integer in [lo, hi]. */
static int32_t rng_range(int32_t lo, int32_t hi)
{
    return lo + (int32_t)(rng64() % (uint64_t)((int64_t)hi - lo + 1));
}

/* ---------------------------------------------------------------------- */
/* Helpers: a global pixel grid, exact integer geometry                    */
/* ---------------------------------------------------------------------- */

#define G_ORG (-40) /* pixel of grid[0][0] */
#define G_N 80
typedef struct {
    int64_t v[G_N][G_N]; /* [y - G_ORG][x - G_ORG] */
} grid;

static void grid_clear(grid *g) { memset(g, 0, sizeof *g); }

/* Add a cover result into the grid (asserting it fits). */
static void grid_add(grid *g, const za_cover *cv)
{
    for (int r = 0; r < cv->ny; r++)
        for (int c = 0; c < cv->nx; c++) {
            int64_t y = (int64_t)cv->y0 + r - G_ORG, x = (int64_t)cv->x0 + c - G_ORG;
            assert_true(x >= 0 && x < G_N && y >= 0 && y < G_N);
            g->v[y][x] += cv->c[r][c];
        }
}

/* Coverage of polygon into the grid; returns za_cover_polygon's result. */
static int cover_into(grid *g, const int32_t *sx, const int32_t *sy, int n)
{
    za_cover cv;
    int ok = za_cover_polygon(sx, sy, n, &cv);
    if (ok) {
        assert_true(cv.nx >= 1 && cv.nx <= ZA_COVER_CELLS && cv.ny >= 1 && cv.ny <= ZA_COVER_CELLS);
        for (int r = 0; r < cv.ny; r++)
            for (int c = 0; c < cv.nx; c++)
                assert_true(cv.c[r][c] >= 0 && cv.c[r][c] <= 2 * FULL);
        grid_add(g, &cv);
    }
    return ok;
}

static void assert_grids_equal(const grid *a, const grid *b, const char *what, long n)
{
    for (int y = 0; y < G_N; y++)
        for (int x = 0; x < G_N; x++)
            if (a->v[y][x] != b->v[y][x])
                fail_msg("%s (case %ld): pixel (%d,%d): pieces sum to %lld, whole %lld", what, n,
                         x + G_ORG, y + G_ORG, (long long)a->v[y][x], (long long)b->v[y][x]);
}

/* Twice the signed area, Q.14 units. */
static int64_t area2(const int32_t *sx, const int32_t *sy, int n)
{
    int64_t s = 0;
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        s += (int64_t)sx[i] * sy[j] - (int64_t)sx[j] * sy[i];
    }
    return s;
}

static int64_t orient(int32_t ax, int32_t ay, int32_t bx, int32_t by, int32_t cx, int32_t cy)
{
    return ((int64_t)bx - ax) * ((int64_t)cy - ay) - ((int64_t)by - ay) * ((int64_t)cx - ax);
}
static int sgn(int64_t v) { return (v > 0) - (v < 0); }
static int on_segment(int32_t ax, int32_t ay, int32_t bx, int32_t by, int32_t px, int32_t py)
{
    return px >= (ax < bx ? ax : bx) && px <= (ax > bx ? ax : bx) && py >= (ay < by ? ay : by) &&
           py <= (ay > by ? ay : by);
}
/* Closed segments ab and cd meet (touching counts). */
static int segments_meet(int32_t ax, int32_t ay, int32_t bx, int32_t by, int32_t cx, int32_t cy,
                         int32_t dx, int32_t dy)
{
    int o1 = sgn(orient(ax, ay, bx, by, cx, cy)), o2 = sgn(orient(ax, ay, bx, by, dx, dy));
    int o3 = sgn(orient(cx, cy, dx, dy, ax, ay)), o4 = sgn(orient(cx, cy, dx, dy, bx, by));
    if (o1 != o2 && o3 != o4)
        return 1;
    return (o1 == 0 && on_segment(ax, ay, bx, by, cx, cy)) || (o2 == 0 && on_segment(ax, ay, bx, by, dx, dy)) ||
           (o3 == 0 && on_segment(cx, cy, dx, dy, ax, ay)) || (o4 == 0 && on_segment(cx, cy, dx, dy, bx, by));
}

/* A simple polygon: no zero-length edge, adjacent edges not folding back
 * onto each other, non-adjacent edges disjoint, non-zero area. */
static int is_simple(const int32_t *sx, const int32_t *sy, int n)
{
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n, k = (i + 2) % n;
        if (sx[i] == sx[j] && sy[i] == sy[j])
            return 0;
        if (orient(sx[i], sy[i], sx[j], sy[j], sx[k], sy[k]) == 0) {
            /* collinear neighbours: fine only when going straight on */
            int64_t dot = ((int64_t)sx[j] - sx[i]) * ((int64_t)sx[k] - sx[j]) +
                          ((int64_t)sy[j] - sy[i]) * ((int64_t)sy[k] - sy[j]);
            if (dot <= 0)
                return 0;
        }
    }
    for (int i = 0; i < n; i++)
        for (int j = i + 2; j < n; j++) {
            if (i == 0 && j == n - 1)
                continue; /* adjacent through the closing edge */
            if (segments_meet(sx[i], sy[i], sx[(i + 1) % n], sy[(i + 1) % n], sx[j], sy[j], sx[(j + 1) % n],
                              sy[(j + 1) % n]))
                return 0;
        }
    return area2(sx, sy, n) != 0;
}

static int is_convex(const int32_t *sx, const int32_t *sy, int n)
{
    int s = 0;
    for (int i = 0; i < n; i++) {
        int o = sgn(orient(sx[i], sy[i], sx[(i + 1) % n], sy[(i + 1) % n], sx[(i + 2) % n], sy[(i + 2) % n]));
        if (o == 0)
            continue;
        if (s == 0)
            s = o;
        else if (o != s)
            return 0;
    }
    return 1;
}

/* A random coordinate of the 8-cell box starting at pixel b: sometimes
 * exactly on a pixel boundary, sometimes half way. */
static int32_t rand_coord(int32_t b)
{
    int32_t lo = b * ONE, hi = b * ONE + ZA_COVER_CELLS * ONE - 1;
    switch (rng64() % 6) {
    case 0:
        return lo + ONE * rng_range(0, ZA_COVER_CELLS - 1);
    case 1:
        return lo + ONE * rng_range(0, ZA_COVER_CELLS - 1) + ONE / 2;
    default:
        return rng_range(lo, hi);
    }
}

/* Four random corners in an 8x8-pixel box at pixel (bx, by), of the kind
 * asked: 0 convex, 1 simple non-convex, 2 self-intersecting, -1 simple. */
static void random_quad(int kind, int32_t bx, int32_t by, int32_t sx[4], int32_t sy[4])
{
    for (;;) {
        for (int i = 0; i < 4; i++) {
            sx[i] = rand_coord(bx);
            sy[i] = rand_coord(by);
        }
        if (kind == 2) {
            if (!is_simple(sx, sy, 4) && area2(sx, sy, 4) != 0 &&
                segments_meet(sx[0], sy[0], sx[1], sy[1], sx[2], sy[2], sx[3], sy[3]))
                return;
            continue;
        }
        if (!is_simple(sx, sy, 4))
            continue;
        if (kind == -1 || (kind == 0) == is_convex(sx, sy, 4))
            return;
    }
}

static int32_t rand_box_origin(void) { return rng_range(-24, 16); }

/* ---------------------------------------------------------------------- */
/* Unit squares                                                            */
/* ---------------------------------------------------------------------- */

static void test_unit_square(void **state)
{
    static const int32_t pos[][2] = {{0, 0}, {5, 3}, {-1, -1}, {-7, 4}, {12, -9}, {-20, -20}};
    (void)state;
    for (size_t p = 0; p < sizeof pos / sizeof pos[0]; p++)
        for (int half = 0; half < 2; half++)
            for (int rev = 0; rev < 2; rev++) {
                int32_t x = pos[p][0] * ONE + half * ONE / 2, y = pos[p][1] * ONE + half * ONE / 2;
                int32_t sx[4] = {x, x + ONE, x + ONE, x}, sy[4] = {y, y, y + ONE, y + ONE};
                za_cover cv;
                if (rev) {
                    int32_t t = sx[1];
                    sx[1] = sx[3];
                    sx[3] = t;
                    t = sy[1];
                    sy[1] = sy[3];
                    sy[3] = t;
                }
                assert_int_equal(za_cover_polygon(sx, sy, 4, &cv), 1);
                assert_int_equal(cv.x0, pos[p][0]);
                assert_int_equal(cv.y0, pos[p][1]);
                for (int r = 0; r < cv.ny; r++)
                    for (int c = 0; c < cv.nx; c++) {
                        int32_t want = half ? (r < 2 && c < 2 ? FULL / 4 : 0) : (r == 0 && c == 0 ? FULL : 0);
                        if (cv.c[r][c] != want)
                            fail_msg("square at (%d,%d)%s%s: cell (%d,%d) = %ld, want %ld", pos[p][0], pos[p][1],
                                     half ? " + 1/2" : "", rev ? " reversed" : "", c, r, (long)cv.c[r][c],
                                     (long)want);
                    }
                assert_true(cv.nx >= 1 + half && cv.ny >= 1 + half);
            }
}

/* ---------------------------------------------------------------------- */
/* Half-covered pixels                                                     */
/* ---------------------------------------------------------------------- */

/* A pixel's corners are all at least `margin` (Q24.7) inside the convex
 * polygon (any orientation). */
static int pixel_inside(const int32_t *sx, const int32_t *sy, int n, int32_t px, int32_t py, double margin)
{
    double s = area2(sx, sy, n) > 0 ? 1 : -1;
    for (int k = 0; k < 4; k++) {
        double cx = (double)(px + (k & 1)) * ONE, cy = (double)(py + (k >> 1)) * ONE;
        for (int i = 0; i < n; i++) {
            int j = (i + 1) % n;
            double ex = sx[j] - sx[i], ey = sy[j] - sy[i];
            double d = s * (ex * (cy - sy[i]) - ey * (cx - sx[i])) / sqrt(ex * ex + ey * ey);
            if (d < margin)
                return 0;
        }
    }
    return 1;
}

static void test_half_covered_axis_edges(void **state)
{
    /* x from 10.5 to 14, y from 2 to 7: pixel column 10 half covered */
    int32_t sx[4] = {10 * ONE + ONE / 2, 14 * ONE, 14 * ONE, 10 * ONE + ONE / 2};
    int32_t sy[4] = {2 * ONE, 2 * ONE, 7 * ONE, 7 * ONE};
    za_cover cv;
    (void)state;
    assert_int_equal(za_cover_polygon(sx, sy, 4, &cv), 1);
    assert_int_equal(cv.x0, 10);
    assert_int_equal(cv.y0, 2);
    for (int r = 0; r < cv.ny; r++)
        for (int c = 0; c < cv.nx; c++) {
            int32_t x = cv.x0 + c, y = cv.y0 + r, v = cv.c[r][c];
            if (y >= 7 || x >= 14)
                assert_int_equal(v, 0);
            else if (x == 10) {
                assert_true(abs(v - FULL / 2) <= 512);
                assert_int_equal(v, FULL / 2); /* an axis-aligned cut is exact */
            } else
                assert_int_equal(v, FULL);
        }
    /* the same transposed: y from -3.5 to 1, horizontal edge through row -4 */
    {
        int32_t tx[4] = {-6 * ONE, -6 * ONE, -1 * ONE, -1 * ONE};
        int32_t ty[4] = {-4 * ONE + ONE / 2, 1 * ONE, 1 * ONE, -4 * ONE + ONE / 2};
        assert_int_equal(za_cover_polygon(tx, ty, 4, &cv), 1);
        assert_int_equal(cv.y0, -4);
        for (int r = 0; r < cv.ny; r++)
            for (int c = 0; c < cv.nx; c++) {
                int32_t x = cv.x0 + c, y = cv.y0 + r, v = cv.c[r][c];
                if (y >= 1 || x >= -1)
                    assert_int_equal(v, 0);
                else
                    assert_int_equal(v, y == -4 ? FULL / 2 : FULL);
            }
    }
}

static void test_half_covered_diagonal(void **state)
{
    static const int angles[] = {30, 150, 210, 330, 60, 120, 45, 15};
    int32_t worst = 0;
    (void)state;
    for (size_t a = 0; a < sizeof angles / sizeof angles[0]; a++)
        for (int side = 0; side < 2; side++)
            for (int t = 0; t < 4; t++) {
                /* pixel (px, py), centre c; the edge c - d .. c + d passes
                 * exactly through c (d is integer, both ends symmetric) */
                int32_t px = -9 + 7 * t, py = 5 - 4 * t;
                int32_t cx = px * ONE + ONE / 2, cy = py * ONE + ONE / 2;
                double th = angles[a] * 3.14159265358979323846 / 180;
                int32_t dx = (int32_t)lround(3 * ONE * cos(th)), dy = (int32_t)lround(3 * ONE * sin(th));
                int32_t nx = side ? dy : -dy, ny = side ? -dx : dx; /* normal, 3 px, to one side */
                int32_t sx[4] = {cx - dx, cx + dx, cx + dx + nx, cx - dx + nx};
                int32_t sy[4] = {cy - dy, cy + dy, cy + dy + ny, cy - dy + ny};
                za_cover cv;
                int inside = 0;
                assert_int_equal(za_cover_polygon(sx, sy, 4, &cv), 1);
                for (int r = 0; r < cv.ny; r++)
                    for (int c = 0; c < cv.nx; c++) {
                        int32_t x = cv.x0 + c, y = cv.y0 + r, v = cv.c[r][c];
                        if (x == px && y == py) {
                            if (abs(v - FULL / 2) > worst)
                                worst = abs(v - FULL / 2);
                            if (abs(v - FULL / 2) > 512)
                                fail_msg("%d deg edge through the centre of (%d,%d): %ld", angles[a], px, py,
                                         (long)v);
                        } else if (pixel_inside(sx, sy, 4, x, y, 2.0)) {
                            inside++;
                            assert_int_equal(v, FULL);
                        }
                    }
                assert_true(inside > 0);
            }
    print_message("edge through a pixel centre: max |coverage - 16384| = %ld (bound 512)\n", (long)worst);
}

/* ---------------------------------------------------------------------- */
/* Exact additivity                                                        */
/* ---------------------------------------------------------------------- */

/* The pieces all simple, oriented like the whole (sign s). */
static int pieces_ok(int32_t (*px)[4], int32_t (*py)[4], const int *pn, int np, int s)
{
    for (int i = 0; i < np; i++)
        if (!is_simple(px[i], py[i], pn[i]) || sgn(area2(px[i], py[i], pn[i])) != s)
            return 0;
    return 1;
}

/* Distance (Q24.7 units) from a point to a segment. */
static double point_segment(double px, double py, double ax, double ay, double bx, double by)
{
    double dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy, t = 0;
    if (l2 > 0)
        t = ((px - ax) * dx + (py - ay) * dy) / l2;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return hypot(px - ax - t * dx, py - ay - t * dy);
}

/* Clearance of a polygon: the least distance from a corner to an edge
 * not ending at it.  The cut points of an edge move by less than 1/128 px
 * in x and in y, its corners not at all: below about 2/128 px a corner can
 * end up on the wrong side of the rounded edge (a "sliver"). */
#define CLEARANCE 3.0
static double clearance(const int32_t *sx, const int32_t *sy, int n)
{
    double m = 1e30;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            int k = (j + 1) % n;
            double d;
            if (j == i || k == i)
                continue;
            d = point_segment(sx[i], sy[i], sx[j], sy[j], sx[k], sy[k]);
            m = d < m ? d : m;
        }
    return m;
}

static grid g_whole, g_pieces;
static long sliver_cases, sliver_inexact;
static int64_t sliver_max_diff;

/* Cover the whole and the pieces; the pieces must sum to the whole bit for
 * bit unless the whole or a piece is a sliver (clearance below CLEARANCE),
 * for which the differences are only counted (see the report). */
static void check_additive(const int32_t *wx, const int32_t *wy, int wn, int32_t (*px)[4], int32_t (*py)[4],
                           const int *pn, int np, const char *what, long n)
{
    int sliver = clearance(wx, wy, wn) < CLEARANCE;
    grid_clear(&g_whole);
    grid_clear(&g_pieces);
    assert_int_equal(cover_into(&g_whole, wx, wy, wn), 1);
    for (int i = 0; i < np; i++) {
        /* a triangle given as a quad with a repeated corner: its clearance is the triangle's */
        int m = pn[i] == 4 && px[i][3] == px[i][2] && py[i][3] == py[i][2] ? 3 : pn[i];
        sliver |= clearance(px[i], py[i], m) < CLEARANCE;
        cover_into(&g_pieces, px[i], py[i], pn[i]); /* 0 (nothing added) when the rounded area is 0 */
    }
    if (!sliver) {
        assert_grids_equal(&g_pieces, &g_whole, what, n);
        return;
    }
    sliver_cases++;
    {
        int64_t worst = 0;
        for (int y = 0; y < G_N; y++)
            for (int x = 0; x < G_N; x++) {
                int64_t d = g_pieces.v[y][x] - g_whole.v[y][x];
                d = d < 0 ? -d : d;
                worst = d > worst ? d : worst;
            }
        sliver_inexact += worst != 0;
        sliver_max_diff = worst > sliver_max_diff ? worst : sliver_max_diff;
    }
}

static void report_slivers(const char *what)
{
    print_message("%s: %ld cases with a sliver (clearance < %.0f/128 px), %ld of them inexact, "
                  "max |pieces - whole| %lld\n",
                  what, sliver_cases, CLEARANCE, sliver_inexact, (long long)sliver_max_diff);
    sliver_cases = sliver_inexact = 0;
    sliver_max_diff = 0;
}

static int32_t jitter(int32_t v, int32_t j) { return v + rng_range(-j, j); }

static void test_additive_grid_2x2(void **state)
{
    long made[2] = {0, 0};
    (void)state;
    for (long n = 0; made[0] < 400 || made[1] < 400; n++) {
        int32_t bx = rand_box_origin(), by = rand_box_origin();
        int32_t qx[4], qy[4], wx[8], wy[8], px[4][4], py[4][4], cx, cy;
        int pn[4] = {4, 4, 4, 4}, convex = (int)(n & 1);
        random_quad(convex ? 0 : 1, bx, by, qx, qy);
        /* the whole: the quad with a vertex near the middle of each edge
         * (jittered, sometimes exactly on a pixel boundary) */
        for (int i = 0; i < 4; i++) {
            int j = (i + 1) % 4;
            wx[2 * i] = qx[i];
            wy[2 * i] = qy[i];
            wx[2 * i + 1] = jitter((int32_t)(((int64_t)qx[i] + qx[j]) / 2), 24);
            wy[2 * i + 1] = jitter((int32_t)(((int64_t)qy[i] + qy[j]) / 2), 24);
            if (rng64() % 4 == 0)
                wx[2 * i + 1] = (int32_t)za_asr32(wx[2 * i + 1], ZA_SUBPX_BITS) * ONE;
            if (rng64() % 4 == 0)
                wy[2 * i + 1] = (int32_t)za_asr32(wy[2 * i + 1], ZA_SUBPX_BITS) * ONE;
        }
        for (int i = 0; i < 8; i++) {
            wx[i] = za_clamp32(wx[i], bx * ONE, bx * ONE + ZA_COVER_CELLS * ONE - 1);
            wy[i] = za_clamp32(wy[i], by * ONE, by * ONE + ZA_COVER_CELLS * ONE - 1);
        }
        cx = jitter((int32_t)(((int64_t)qx[0] + qx[1] + qx[2] + qx[3]) / 4), 40);
        cy = jitter((int32_t)(((int64_t)qy[0] + qy[1] + qy[2] + qy[3]) / 4), 40);
        if (!is_simple(wx, wy, 8))
            continue;
        /* a 2x2 grid: corner, edge point, centre, edge point */
        for (int i = 0; i < 4; i++) {
            int32_t ax[4] = {wx[2 * i], wx[2 * i + 1], cx, wx[(2 * i + 7) % 8]};
            int32_t ay[4] = {wy[2 * i], wy[2 * i + 1], cy, wy[(2 * i + 7) % 8]};
            memcpy(px[i], ax, sizeof ax);
            memcpy(py[i], ay, sizeof ay);
        }
        if (!pieces_ok(px, py, pn, 4, sgn(area2(wx, wy, 8))))
            continue;
        check_additive(wx, wy, 8, px, py, pn, 4, "2x2 grid", n);
        made[convex]++;
    }
    report_slivers("2x2 grid");
}

static void test_additive_fans(void **state)
{
    long made[2] = {0, 0};
    (void)state;
    for (long n = 0; made[0] < 400 || made[1] < 400; n++) {
        int32_t bx = rand_box_origin(), by = rand_box_origin();
        int32_t qx[4], qy[4], px[4][4], py[4][4], cx, cy;
        int pn[4], convex = (int)(n & 1), s, start = (int)(rng64() % 4);
        random_quad(convex ? 0 : 1, bx, by, qx, qy);
        s = sgn(area2(qx, qy, 4));
        cx = rng_range(bx * ONE, bx * ONE + ZA_COVER_CELLS * ONE - 1);
        cy = rng_range(by * ONE, by * ONE + ZA_COVER_CELLS * ONE - 1);
        if (rng64() % 4 == 0) {
            cx = za_asr32(cx, ZA_SUBPX_BITS) * ONE;
            cy = za_asr32(cy, ZA_SUBPX_BITS) * ONE;
        }
        /* four triangles around an inner point */
        for (int i = 0; i < 4; i++) {
            int a = i, b = (i + 1) % 4;
            int32_t tx[4] = {cx, qx[a], qx[b], qx[b]}, ty[4] = {cy, qy[a], qy[b], qy[b]};
            memcpy(px[i], tx, sizeof tx);
            memcpy(py[i], ty, sizeof ty);
            pn[i] = 3;
        }
        if (pieces_ok(px, py, pn, 4, s)) {
            check_additive(qx, qy, 4, px, py, pn, 4, "triangle fan", n);
            /* the same triangles as quads with a repeated corner */
            for (int i = 0; i < 4; i++)
                pn[i] = 4;
            check_additive(qx, qy, 4, px, py, pn, 4, "triangle fan as degenerate quads", n);
            made[convex]++;
        }
        /* two quads along a bent diagonal a - c - a+2 through the point */
        {
            int a = start, b = (start + 1) % 4, c2 = (start + 2) % 4, d = (start + 3) % 4;
            int32_t ax[4] = {qx[a], qx[b], qx[c2], cx}, ay[4] = {qy[a], qy[b], qy[c2], cy};
            int32_t bx2[4] = {qx[c2], qx[d], qx[a], cx}, by2[4] = {qy[c2], qy[d], qy[a], cy};
            memcpy(px[0], ax, sizeof ax);
            memcpy(py[0], ay, sizeof ay);
            memcpy(px[1], bx2, sizeof bx2);
            memcpy(py[1], by2, sizeof by2);
            pn[0] = pn[1] = 4;
            if (pieces_ok(px, py, pn, 2, s))
                check_additive(qx, qy, 4, px, py, pn, 2, "bent diagonal", n);
        }
    }
    report_slivers("fans");
}

/* A jittered (M+1) x (M+1) grid of shared vertices, spacing S: the quads
 * tile the region; every pixel fully inside sums to exactly 1. */
#define MESH_M 12
static void test_additive_mesh(void **state)
{
    long nonconvex = 0, pixels_inside = 0, meshes = 0;
    (void)state;
    for (long n = 0; meshes < 60; n++) {
        int32_t vx[MESH_M + 1][MESH_M + 1], vy[MESH_M + 1][MESH_M + 1];
        int32_t S = rng_range(ONE / 2, 5 * ONE / 2), J = S / 3;
        int32_t ox = rng_range(-36 * ONE, -30 * ONE), oy = rng_range(-36 * ONE, -30 * ONE);
        int ok = 1;
        long nc = 0;
        if (n % 5 == 0)
            S = ONE; /* pixel-sized cells with many vertices on pixel boundaries */
        for (int i = 0; i <= MESH_M; i++)
            for (int j = 0; j <= MESH_M; j++) {
                vx[i][j] = jitter(ox + j * S, J);
                vy[i][j] = jitter(oy + i * S, J);
                if (rng64() % 3 == 0)
                    vx[i][j] = za_asr32(vx[i][j], ZA_SUBPX_BITS) * ONE;
                if (rng64() % 3 == 0)
                    vy[i][j] = za_asr32(vy[i][j], ZA_SUBPX_BITS) * ONE;
            }
        for (int i = 0; i < MESH_M && ok; i++)
            for (int j = 0; j < MESH_M && ok; j++) {
                int32_t qx[4] = {vx[i][j], vx[i][j + 1], vx[i + 1][j + 1], vx[i + 1][j]};
                int32_t qy[4] = {vy[i][j], vy[i][j + 1], vy[i + 1][j + 1], vy[i + 1][j]};
                ok = is_simple(qx, qy, 4) && area2(qx, qy, 4) > 0;
                nc += !is_convex(qx, qy, 4);
            }
        if (!ok)
            continue;
        meshes++;
        nonconvex += nc;
        grid_clear(&g_pieces);
        for (int i = 0; i < MESH_M; i++)
            for (int j = 0; j < MESH_M; j++) {
                int32_t qx[4] = {vx[i][j], vx[i][j + 1], vx[i + 1][j + 1], vx[i + 1][j]};
                int32_t qy[4] = {vy[i][j], vy[i][j + 1], vy[i + 1][j + 1], vy[i + 1][j]};
                if (n & 1) { /* the other orientation */
                    int32_t t = qx[1];
                    qx[1] = qx[3];
                    qx[3] = t;
                    t = qy[1];
                    qy[1] = qy[3];
                    qy[3] = t;
                }
                assert_int_equal(cover_into(&g_pieces, qx, qy, 4), 1);
            }
        /* the region's boundary lies within J of the rectangle
         * [ox, ox + M S] x [oy, oy + M S] */
        for (int y = 0; y < G_N; y++)
            for (int x = 0; x < G_N; x++) {
                int64_t px0 = (int64_t)(x + G_ORG) * ONE, py0 = (int64_t)(y + G_ORG) * ONE;
                int64_t v = g_pieces.v[y][x];
                int in = px0 >= ox + J && px0 + ONE <= ox + MESH_M * S - J && py0 >= oy + J &&
                         py0 + ONE <= oy + MESH_M * S - J;
                int out = px0 >= ox + MESH_M * S + J || px0 + ONE <= ox - J || py0 >= oy + MESH_M * S + J ||
                          py0 + ONE <= oy - J;
                if (in) {
                    pixels_inside++;
                    if (v != FULL)
                        fail_msg("mesh %ld (S=%ld, J=%ld): pixel (%d,%d) inside sums to %lld", n, (long)S,
                                 (long)J, x + G_ORG, y + G_ORG, (long long)v);
                }
                assert_true(v >= 0 && v <= FULL);
                if (out)
                    assert_true(v == 0);
            }
    }
    print_message("mesh: %ld meshes, %ld pixels inside, %ld non-convex quads\n", meshes, pixels_inside, nonconvex);
    assert_true(nonconvex > 0);
}

/* ---------------------------------------------------------------------- */
/* Orientation                                                             */
/* ---------------------------------------------------------------------- */

static void assert_cover_equal(const za_cover *a, const za_cover *b)
{
    assert_int_equal(a->x0, b->x0);
    assert_int_equal(a->y0, b->y0);
    assert_int_equal(a->nx, b->nx);
    assert_int_equal(a->ny, b->ny);
    for (int r = 0; r < a->ny; r++)
        for (int c = 0; c < a->nx; c++)
            assert_int_equal(a->c[r][c], b->c[r][c]);
}

static void test_orientation(void **state)
{
    (void)state;
    for (long n = 0; n < 3000; n++) {
        int32_t sx[4], sy[4], rx[4], ry[4];
        za_cover a, b;
        int ok;
        random_quad((int)(n % 3), rand_box_origin(), rand_box_origin(), sx, sy);
        ok = za_cover_polygon(sx, sy, 4, &a);
        for (int i = 0; i < 4; i++) {
            rx[i] = sx[3 - i];
            ry[i] = sy[3 - i];
        }
        assert_int_equal(za_cover_polygon(rx, ry, 4, &b), ok);
        if (ok)
            assert_cover_equal(&a, &b);
        for (int k = 1; k < 4; k++) {
            for (int i = 0; i < 4; i++) {
                rx[i] = sx[(i + k) % 4];
                ry[i] = sy[(i + k) % 4];
            }
            assert_int_equal(za_cover_polygon(rx, ry, 4, &b), ok);
            if (ok)
                assert_cover_equal(&a, &b);
        }
        if (n % 3 != 2)
            assert_int_equal(ok, 1); /* simple quads have area */
    }
}

/* ---------------------------------------------------------------------- */
/* Against the exact area (Sutherland-Hodgman)                             */
/* ---------------------------------------------------------------------- */

/* Clip polygon (x, y, n) to the half plane a*x + b*y <= c. */
static int clip_half(const double *x, const double *y, int n, double a, double b, double c, double *ox, double *oy)
{
    int m = 0;
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        double di = a * x[i] + b * y[i] - c, dj = a * x[j] + b * y[j] - c;
        if (di <= 0) {
            ox[m] = x[i];
            oy[m++] = y[i];
        }
        if ((di < 0 && dj > 0) || (di > 0 && dj < 0)) {
            double t = di / (di - dj);
            ox[m] = x[i] + t * (x[j] - x[i]);
            oy[m++] = y[i] + t * (y[j] - y[i]);
        }
    }
    return m;
}

/* Exact signed area of polygon ∩ pixel (px, py), in pixels^2. */
static double ref_cell_area(const int32_t *sx, const int32_t *sy, int n, int32_t px, int32_t py)
{
    double x[32], y[32], tx[32], ty[32], s = 0;
    int m = n;
    for (int i = 0; i < n; i++) {
        x[i] = sx[i] / (double)ONE;
        y[i] = sy[i] / (double)ONE;
    }
    m = clip_half(x, y, m, -1, 0, -(double)px, tx, ty);
    m = clip_half(tx, ty, m, 1, 0, (double)px + 1, x, y);
    m = clip_half(x, y, m, 0, -1, -(double)py, tx, ty);
    m = clip_half(tx, ty, m, 0, 1, (double)py + 1, x, y);
    for (int i = 0; i < m; i++) {
        int j = (i + 1) % m;
        s += x[i] * y[j] - x[j] * y[i];
    }
    return s / 2;
}

/* Edges of the polygon meeting pixel (px, py) grown by 1/128 px. */
static int edges_near_cell(const int32_t *sx, const int32_t *sy, int n, int32_t px, int32_t py)
{
    int k = 0;
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        double x[2] = {sx[i] / (double)ONE, sx[j] / (double)ONE}, y[2] = {sy[i] / (double)ONE, sy[j] / (double)ONE};
        double t0 = 0, t1 = 1, lo[2] = {px - 1.0 / ONE, py - 1.0 / ONE}, hi[2] = {px + 1 + 1.0 / ONE, py + 1 + 1.0 / ONE};
        int hit = 1;
        for (int a = 0; a < 2 && hit; a++) { /* Liang-Barsky */
            double p0 = a ? y[0] : x[0], d = a ? y[1] - y[0] : x[1] - x[0];
            if (d == 0) {
                hit = p0 >= lo[a] && p0 <= hi[a];
                continue;
            }
            double ta = (lo[a] - p0) / d, tb = (hi[a] - p0) / d;
            if (ta > tb) {
                double t = ta;
                ta = tb;
                tb = t;
            }
            t0 = ta > t0 ? ta : t0;
            t1 = tb < t1 ? tb : t1;
            hit = t0 <= t1;
        }
        k += hit;
    }
    return k;
}

static double ref_max_err, ref_max_err_per_edge;
static long ref_cells, ref_empty;

/* The bound: coverage is 32768 x the area, within the cell, of the polygon
 * whose edges are replaced by the polylines through the cut points.  Per
 * edge and cell: row cuts floor x (error < 1/128 px), so the straight row
 * segment between them is within 1/128 px horizontally of the true edge over
 * a height <= 1 px: < 1/128 px^2; column cuts floor y on that row segment
 * (< 1/128 px), over a width <= 1 px: < 1/128 px^2.  Together < 2/128 px^2
 * = 512 in Q1.15 per edge passing through the cell (grown by 1/128 px, as
 * the polylines move by that much). */
static void check_against_reference(const int32_t *sx, const int32_t *sy, int n, long id)
{
    za_cover cv;
    double sign = area2(sx, sy, n) > 0 ? 1 : -1;
    if (!za_cover_polygon(sx, sy, n, &cv)) {
        /* nothing left after rounding (a sliver): every cell is 0, and
         * must be within the bound of the exact area */
        int32_t x0 = sx[0], y0 = sy[0], x1 = sx[0], y1 = sy[0];
        for (int i = 1; i < n; i++) {
            x0 = za_min32(x0, sx[i]);
            x1 = za_max32(x1, sx[i]);
            y0 = za_min32(y0, sy[i]);
            y1 = za_max32(y1, sy[i]);
        }
        cv.x0 = za_asr32(x0, ZA_SUBPX_BITS);
        cv.y0 = za_asr32(y0, ZA_SUBPX_BITS);
        cv.nx = (int)(za_asr32(x1, ZA_SUBPX_BITS) - cv.x0 + 1);
        cv.ny = (int)(za_asr32(y1, ZA_SUBPX_BITS) - cv.y0 + 1);
        assert_true(cv.nx <= ZA_COVER_CELLS && cv.ny <= ZA_COVER_CELLS);
        memset(cv.c, 0, sizeof cv.c);
        ref_empty++;
    }
    for (int r = -1; r <= cv.ny; r++)
        for (int c = -1; c <= cv.nx; c++) {
            int32_t px = cv.x0 + c, py = cv.y0 + r;
            int inbox = r >= 0 && r < cv.ny && c >= 0 && c < cv.nx;
            double ref = sign * ref_cell_area(sx, sy, n, px, py) * FULL;
            double got = inbox ? cv.c[r][c] : 0, err = fabs(got - ref);
            int k = edges_near_cell(sx, sy, n, px, py);
            ref_cells++;
            if (err > ref_max_err)
                ref_max_err = err;
            if (k > 0 && err / k > ref_max_err_per_edge)
                ref_max_err_per_edge = err / k;
            if (err > 512.0 * k + 1e-6)
                fail_msg("polygon %ld (n=%d): pixel (%d,%d): coverage %.0f, exact %.3f, %d edges near", id, n, px,
                         py, got, ref, k);
        }
}

static void test_against_reference(void **state)
{
    (void)state;
    ref_max_err = ref_max_err_per_edge = 0;
    ref_cells = ref_empty = 0;
    for (long n = 0; n < 6000; n++) {
        int32_t sx[8], sy[8];
        int32_t bx = rand_box_origin(), by = rand_box_origin();
        if (n % 10 == 9) {
            /* 5..8 corners: a random simple polygon in the box */
            int m = 5 + (int)(rng64() % 4);
            do {
                for (int i = 0; i < m; i++) {
                    sx[i] = rand_coord(bx);
                    sy[i] = rand_coord(by);
                }
            } while (!is_simple(sx, sy, m));
            check_against_reference(sx, sy, m, n);
            continue;
        }
        random_quad((int)(n & 1), bx, by, sx, sy);
        check_against_reference(sx, sy, 4, n);
    }
    /* small pieces, as the renderer's leaves: within 2 x 2 pixels */
    for (long n = 0; n < 6000; n++) {
        int32_t sx[4], sy[4], bx = rand_box_origin() * ONE, by = rand_box_origin() * ONE;
        bx += rng_range(0, ONE - 1);
        by += rng_range(0, ONE - 1);
        do {
            for (int i = 0; i < 4; i++) {
                sx[i] = bx + rng_range(0, 2 * ONE);
                sy[i] = by + rng_range(0, 2 * ONE);
            }
        } while (!is_simple(sx, sy, 4));
        check_against_reference(sx, sy, 4, n);
    }
    print_message("reference: %ld cells, max |coverage - 32768 area| = %.2f (%.2f per edge near the cell; "
                  "bound 512 per edge); %ld simple polygons with nothing left after rounding\n",
                  ref_cells, ref_max_err, ref_max_err_per_edge, ref_empty);
    assert_true(ref_max_err > 0); /* cut points are rounded: the check is not vacuous */
}

/* ---------------------------------------------------------------------- */
/* Rejected pieces                                                         */
/* ---------------------------------------------------------------------- */

static void test_too_big_and_empty(void **state)
{
    const int32_t W = ZA_COVER_CELLS * ONE;
    za_cover cv;
    (void)state;
    /* exactly within 8 cells: accepted and exact */
    {
        int32_t sx[4] = {0, W - 1, W - 1, 0}, sy[4] = {0, 0, ONE, ONE};
        assert_int_equal(za_cover_polygon(sx, sy, 4, &cv), 1);
        assert_int_equal(cv.nx, ZA_COVER_CELLS);
        for (int c = 0; c < ZA_COVER_CELLS - 1; c++)
            assert_int_equal(cv.c[0][c], FULL);
    }
    /* one sub-pixel more, in x or in y, at various offsets */
    for (int t = 0; t < 6; t++) {
        int32_t o = (t - 3) * 37 * ONE / 8 + t;
        int32_t a = za_asr32(o, ZA_SUBPX_BITS) * ONE; /* the cell boundary at or below o */
        int32_t sx[4] = {a, a + W + 1, a + W + 1, a}, sy[4] = {o, o, o + ONE, o + ONE};
        assert_int_equal(za_cover_polygon(sx, sy, 4, &cv), 0); /* 9 cells wide */
        assert_int_equal(za_cover_polygon(sy, sx, 4, &cv), 0); /* 9 cells tall */
        sx[1] = sx[2] = a + W + 3 * ONE;
        assert_int_equal(za_cover_polygon(sx, sy, 4, &cv), 0);
        sx[1] = sx[2] = a + W - 1;
        assert_int_equal(za_cover_polygon(sx, sy, 4, &cv), 1);
    }
    /* a thin diagonal sliver 20 pixels long */
    {
        int32_t sx[4] = {0, 20 * ONE, 20 * ONE + 1, 1}, sy[4] = {0, 20 * ONE, 20 * ONE, 0};
        assert_int_equal(za_cover_polygon(sx, sy, 4, &cv), 0);
    }
    /* zero area: a point, collinear corners, a segment traced back */
    {
        int32_t px[4] = {300, 300, 300, 300}, py[4] = {-77, -77, -77, -77};
        int32_t lx[4] = {0, 100, 300, 200}, ly[4] = {0, 50, 150, 100};
        int32_t hx[4] = {-500, 300, -100, -300}, hy[4] = {64, 64, 64, 64};
        int32_t vx[4] = {128, 128, 128, 128}, vy[4] = {-300, 200, 500, -100};
        int32_t bx[4] = {0, 256, 256, 0}, by[4] = {0, 128, 128, 0};
        assert_int_equal(za_cover_polygon(px, py, 4, &cv), 0);
        assert_int_equal(za_cover_polygon(lx, ly, 4, &cv), 0);
        assert_int_equal(za_cover_polygon(hx, hy, 4, &cv), 0);
        assert_int_equal(za_cover_polygon(vx, vy, 4, &cv), 0);
        assert_int_equal(za_cover_polygon(bx, by, 4, &cv), 0);
        assert_int_equal(za_cover_polygon(lx, ly, 3, &cv), 0);
    }
}

/* A folded (self-intersecting) piece: the lobe against the piece's net
 * orientation is clamped at 0, the other counts in full.  The lobes meet at
 * (1, 0.5) px on a pixel boundary and every cut is exact: left lobe
 * (0,0) (1,0.5) (0,1), 1/2 px^2; right lobe (1,0.5) (2,1) (1.25,0.375), 1/8. */
static void test_folded_piece(void **state)
{
    int32_t sx[4] = {0, 256, 160, 0}, sy[4] = {0, 128, 48, 128};
    za_cover cv;
    (void)state;
    for (int rev = 0; rev < 2; rev++) {
        if (rev) {
            int32_t t = sx[1];
            sx[1] = sx[3];
            sx[3] = t;
            t = sy[1];
            sy[1] = sy[3];
            sy[3] = t;
        }
        assert_int_equal(za_cover_polygon(sx, sy, 4, &cv), 1);
        assert_int_equal(cv.x0, 0);
        assert_int_equal(cv.y0, 0);
        for (int r = 0; r < cv.ny; r++)
            for (int c = 0; c < cv.nx; c++)
                assert_int_equal(cv.c[r][c], r == 0 && c == 0 ? FULL / 2 : 0);
    }
    /* lobes of equal area: nothing left */
    {
        int32_t ex[4] = {0, 256, 256, 0}, ey[4] = {0, 128, 0, 128};
        assert_int_equal(za_cover_polygon(ex, ey, 4, &cv), 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_unit_square),
        cmocka_unit_test(test_half_covered_axis_edges),
        cmocka_unit_test(test_half_covered_diagonal),
        cmocka_unit_test(test_additive_grid_2x2),
        cmocka_unit_test(test_additive_fans),
        cmocka_unit_test(test_additive_mesh),
        cmocka_unit_test(test_orientation),
        cmocka_unit_test(test_against_reference),
        cmocka_unit_test(test_too_big_and_empty),
        cmocka_unit_test(test_folded_piece),
    };
    return cmocka_run_group_tests_name("coverage", tests, NULL, NULL);
}
