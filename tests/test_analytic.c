/* test_analytic.c - whole renders against answers computed here in double,
 * independently of the core: shading, curved geometry, coverage, depth
 * order, penumbrae.  Each case is small (at most 256 x 256) so that
 * tools/mutants.sh can run them after every deliberate bug.
 *
 *  a. Shading: a tilted plane (its du x dv facing away from the eye: the
 *     shading is two-sided) under two coloured point lights; every pixel's
 *     linear R G B against ambient kd + sum kd colour intensity cos(theta)
 *     at the point the pixel's centre sees, and vis = 1 (nothing casts a
 *     shadow).  The core shades a piece (<= 2 x 2 pixels) at its centre:
 *     the tolerance is that centre's offset times the gradient of cos.
 *  b. A B-spline patch with a warped control grid: per pixel, the surface
 *     point seen (Newton on the projected B-spline surface in double) gives
 *     the expected Z; the silhouette's exact area (the projected boundary
 *     curves, 4096 points each) against the sum of A.
 *  c. Coverage: a flat quadrilateral with slanted edges; per pixel A
 *     against the exact overlap of its projected outline with the pixel.
 *  d. Depth order: two flat patches over a floor, in both patch orders;
 *     inside, the nearest colour and depth; along the upper patch's edge,
 *     colour = c kd_upper + (1 - c) kd_lower with c its exact coverage.
 *  e. Penumbra of a rectangular light (1.5 x 0.9) at H = 5 over a floor,
 *     a blocker edge at h = 2 across either of the light's axes: the exact
 *     visible fraction of the rectangle from each floor point; mean error,
 *     RMS, and the penumbra's absolute width (from a straight-line fit of
 *     vis across it) against L h / (H - h).
 *  f. Two blockers stacked under a panel so that the upper hides the lower
 *     from the light's centre: where the lower decides, vis against the
 *     union of their exact shadows on the light (the lower layer matters).
 *  g. Hard shadows of a point light (the alias-free test, src/izb.c): a
 *     tilted parallelogram over a floor, and a wall standing on the floor
 *     (contact); the exact shadow polygon (the blocker's corners projected
 *     from the light onto the floor) against vis per floor pixel: 0 where
 *     the polygon covers the pixel, 1 where it misses it (no acne, no leak,
 *     no stairs), within 0.3 of the uncovered fraction between (2x2
 *     sub-positions: 0.25 at a straight edge), RMS 0.12.
 *  h. Soft shadow at contact: a wall standing on the floor, a rectangular
 *     light up behind it; from each floor point in front of the wall the
 *     exact visible fraction of the light (per row of the light, the
 *     segment of it the wall hides, integrated along the other axis).  At
 *     the wall's foot, where the wall hides the whole light, no pixel may
 *     see more than a tenth of it (light leaking under the wall), and the
 *     error's RMS over the floor by the wall is bounded; by the wall's
 *     ends' feet too (a known limit, kept from getting worse).
 *  i. A penumbra narrower than a pixel: a plate 0.05 above the floor, a
 *     rectangular light off to its side; its shadow's edge on the floor,
 *     0.015 wide, lies in 0.03-unit pixels clear of the plate's rim.  Per
 *     floor pixel the mean over 4 x 4 rays of the exact visible fraction;
 *     the pixels the edge crosses against it (one sample at the pixel
 *     centre gives 0 or 1: RMS over 0.3).
 *  j. A wall edge-on to a rectangular light: in the plane through its
 *     centre, so that from there the wall is a line with no area (the
 *     light buffers' thin records, src/light_thin.h); from each floor
 *     point the exact visible fraction of the light as in h, on both
 *     sides of the wall: the strip at its foot (half the light hidden)
 *     and the penumbrae beside it, RMS and worst error at the foot.
 *  k. A segment light off to the side of a wall parallel to it: the wall's
 *     top edge casts a hard edge across the segment, its ends penumbrae
 *     along it.  Per floor pixel the mean over 4 x 4 rays of the exact
 *     visible fraction of the segment (the interval of it the wall hides);
 *     the pixels clear of the edge, fully lit or fully hidden, within 0.1
 *     of it but for one in 2000, none off by 0.2 (a buffer whose axis is
 *     not square to the segment slants its rows across it: light points
 *     off its centre see the wall's rim rows away, and the lit floor past
 *     the edge darkens).
 *  l. A plate a hair (0.03) above the floor, a rectangular light behind
 *     it: seen obliquely, the plate and the floor beneath it are one
 *     layer of the eye (within its same-surface tolerance), and the
 *     floor just past the plate's rim lies in the plate's shadow.  Per
 *     pixel the mean over 8 x 8 rays (the plate, lit, where a ray meets
 *     it; else the floor's exact visible fraction); the pixels the rim
 *     crosses against it (the pixel's one surface at its centre gives 0
 *     or 1 there: RMS 0.29; the two sheets blended, shadow_pixels.c's
 *     blend_sheets, 0.032).
 *  m. A segment light across a wall's top, seen at a slant from the
 *     segment's centre: the floor's ramps on either side are the image of
 *     the wall's free top end (free_edge), against the segment's exact
 *     visible fraction: mean error within 0.002, RMS within 0.008.
 *
 * ZA_ANALYTIC_ONLY=PATTERN runs only the tests whose names match.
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

#include "scene_kit.h"

static za_scene sc;
static const double RIGHT_X[3] = {1, 0, 0}, RIGHT_Z[3] = {0, 0, 1};

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void unit3(double a[3])
{
    double n = sqrt(dot3(a, a));
    for (int k = 0; k < 3; k++)
        a[k] /= n;
}

/* Q16.16 as the scene holds it, back to double. */
static double qd(za_q16 v) { return v / 65536.0; }

/* ------------------------------------------------------------ a. shading */

#define A_W 128
#define A_TAN 0.36 /* the plane y = A_TAN x */

static void test_shading(void **state)
{
    const double kd[3] = {0.7, 0.5, 0.3};
    const double a[3] = {-2, -2 * A_TAN, -2}, b[3] = {2, 2 * A_TAN, -2}, c[3] = {-2, -2 * A_TAN, 2},
                 d[3] = {2, 2 * A_TAN, 2}; /* du = +x, dv = +z: du x dv points down, away from the eye */
    za_light *l;
    kit_image im = {0};
    kit_camera cam;
    double n[3] = {-A_TAN, 1, 0}, se = 0, mx = 0, cmin = 1, cmax = 0, vmin = 1;
    int cnt = 0;
    (void)state;
    kit_begin_down(&sc, A_W, A_W, 0.1, -0.1, 6, 1.0, RIGHT_X);
    sc.ambient = kit_v3(0.08, 0.12, 0.05);
    l = kit_light(&sc, "key", ZA_LIGHT_POINT, 1.5, 2.5, -0.8);
    l->color = kit_v3(1, 0.8, 0.6);
    l->intensity = kit_q(1.2);
    l = kit_light(&sc, "fill", ZA_LIGHT_POINT, -2.0, 1.5, 1.0);
    l->color = kit_v3(0.3, 0.5, 1.0);
    l->intensity = kit_q(0.7);
    kit_quad(&sc, a, b, c, d, kd);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    unit3(n);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            double dir[3], p[3], t;
            double want[3];
            kit_ray(&cam, x + 0.5, y + 0.5, dir);
            /* the ray meets y = A_TAN x */
            t = (A_TAN * cam.o[0] - cam.o[1]) / (dir[1] - A_TAN * dir[0]);
            for (int k = 0; k < 3; k++)
                p[k] = cam.o[k] + t * dir[k];
            want[0] = qd(sc.ambient.x) * kd[0], want[1] = qd(sc.ambient.y) * kd[1], want[2] = qd(sc.ambient.z) * kd[2];
            for (int li = 0; li < sc.n_lights; li++) {
                const za_light *L = &sc.lights[li];
                double to[3] = {qd(L->pos.x) - p[0], qd(L->pos.y) - p[1], qd(L->pos.z) - p[2]};
                double col[3] = {qd(L->color.x), qd(L->color.y), qd(L->color.z)}, cs;
                unit3(to);
                cs = fmax(dot3(n, to), 0);
                cmin = fmin(cmin, cs), cmax = fmax(cmax, cs);
                for (int k = 0; k < 3; k++)
                    want[k] += kd[k] * col[k] * qd(L->intensity) * cs;
                vmin = fmin(vmin, kit_vis(&im, li, x, y));
            }
            assert_true(kit_a(&im, x, y) == 1.0);
            assert_true(fabs(kit_z(&im, x, y) - t) < 1e-3 * t);
            for (int k = 0; k < 3; k++) {
                double e = kit_rgb(&im, x, y, k) - want[k];
                se += e * e;
                cnt++;
                if (fabs(e) > mx)
                    mx = fabs(e);
            }
        }
    printf("shading: %d pixels x 3, cos in [%.3f, %.3f]: RGB error RMS %.5f max %.5f; vis >= %.5f\n", cnt / 3,
           cmin, cmax, sqrt(se / cnt), mx, vmin);
    kit_free(&im);
    assert_true(cmax - cmin > 0.3); /* the angle really varies */
    assert_true(sqrt(se / cnt) <= 0.001);
    assert_true(mx <= 0.003);
    assert_true(vmin == 1.0);
}

/* ------------------------------------------------------------ b. B-spline */

#define B_W 256

static double bspline_grid[16][3];

static void bspline_basis(double t, double b[4], double db[4])
{
    double s = 1 - t;
    b[0] = s * s * s / 6;
    b[1] = (3 * t * t * t - 6 * t * t + 4) / 6;
    b[2] = (-3 * t * t * t + 3 * t * t + 3 * t + 1) / 6;
    b[3] = t * t * t / 6;
    db[0] = -s * s / 2;
    db[1] = (9 * t * t - 12 * t) / 6;
    db[2] = (-9 * t * t + 6 * t + 3) / 6;
    db[3] = t * t / 2;
}

/* The uniform cubic B-spline surface of the (quantised) grid at (u, v). */
static void bspline_eval(double u, double v, double p[3])
{
    double bu[4], bv[4], du[4], dv[4];
    bspline_basis(u, bu, du);
    bspline_basis(v, bv, dv);
    p[0] = p[1] = p[2] = 0;
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            for (int k = 0; k < 3; k++)
                p[k] += bv[r] * bu[c] * bspline_grid[r * 4 + c][k];
}

static void bspline_image(const kit_camera *cam, double u, double v, double q[3])
{
    double p[3];
    bspline_eval(u, v, p);
    kit_project(cam, p, &q[0], &q[1], &q[2]);
}

/* The (u, v) whose point projects to (px, py), by Newton from the nearest
 * of a 65 x 65 grid; 0 when it does not converge inside the patch. */
#define SEED_N 64
static double seed[SEED_N + 1][SEED_N + 1][2]; /* the grid's image points */

static void bspline_seeds(const kit_camera *cam)
{
    for (int i = 0; i <= SEED_N; i++)
        for (int j = 0; j <= SEED_N; j++) {
            double q[3];
            bspline_image(cam, (double)i / SEED_N, (double)j / SEED_N, q);
            seed[i][j][0] = q[0], seed[i][j][1] = q[1];
        }
}

static int bspline_seen(const kit_camera *cam, double px, double py, double *uu, double *vv)
{
    double best = 1e30, u = 0, v = 0, h = 1e-7;
    for (int i = 0; i <= SEED_N; i++)
        for (int j = 0; j <= SEED_N; j++) {
            double d = (seed[i][j][0] - px) * (seed[i][j][0] - px) + (seed[i][j][1] - py) * (seed[i][j][1] - py);
            if (d < best)
                best = d, u = (double)i / SEED_N, v = (double)j / SEED_N;
        }
    for (int it = 0; it < 30; it++) {
        double q[3], qu[3], qv[3], ex, ey, a, b, c, d, det;
        bspline_image(cam, u, v, q);
        bspline_image(cam, u + h, v, qu);
        bspline_image(cam, u, v + h, qv);
        a = (qu[0] - q[0]) / h, b = (qv[0] - q[0]) / h, c = (qu[1] - q[1]) / h, d = (qv[1] - q[1]) / h;
        ex = px - q[0], ey = py - q[1];
        det = a * d - b * c;
        if (det == 0)
            return 0;
        u += (d * ex - b * ey) / det;
        v += (a * ey - c * ex) / det;
        if (fabs(ex) + fabs(ey) < 1e-9)
            break;
    }
    *uu = u, *vv = v;
    return u >= 0 && u <= 1 && v >= 0 && v <= 1;
}

static void test_bspline(void **state)
{
    static const double height[4][4] = {
        {0.0, 0.9, 0.2, 0.7}, {0.5, -0.2, 1.1, 0.1}, {0.1, 1.0, -0.1, 0.8}, {0.7, 0.0, 0.6, 0.2}};
    const double kd[3] = {0.8, 0.8, 0.8};
    kit_image im = {0};
    kit_camera cam;
    double se = 0, mx = 0, sum_a = 0, bx[4 * 4096], by[4 * 4096], area;
    int n = 0, newton_fail = 0;
    (void)state;
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            double *p = bspline_grid[r * 4 + c];
            p[0] = -1.5 + c + 0.25 * sin(1.3 * r + 0.7 * c);
            p[1] = height[r][c];
            p[2] = -1.5 + r + 0.2 * cos(0.9 * c - 0.4 * r);
        }
    kit_begin_down(&sc, B_W, B_W, 0, 0, 5, 0.75, RIGHT_X);
    sc.ambient = kit_v3(1, 1, 1);
    kit_patch(&sc, ZA_BASIS_BSPLINE, (const double(*)[3])bspline_grid, kd);
    /* the reference uses the control points as the scene holds them */
    for (int i = 0; i < 16; i++) {
        bspline_grid[i][0] = qd(sc.patches[0].cp[i].x);
        bspline_grid[i][1] = qd(sc.patches[0].cp[i].y);
        bspline_grid[i][2] = qd(sc.patches[0].cp[i].z);
    }
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    bspline_seeds(&cam);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            double u, v, q[3], e;
            sum_a += kit_a(&im, x, y);
            if (kit_a(&im, x, y) != 1.0)
                continue;
            if (!bspline_seen(&cam, x + 0.5, y + 0.5, &u, &v)) {
                newton_fail++;
                continue;
            }
            bspline_image(&cam, u, v, q);
            e = kit_z(&im, x, y) - q[2];
            se += e * e;
            n++;
            mx = fmax(mx, fabs(e));
        }
    /* the outline: u = 0..1 at v = 0, v = 0..1 at u = 1, back at v = 1 and u = 0 */
    for (int i = 0; i < 4096; i++) {
        double t = i / 4096.0, q[3];
        const double uv[4][2] = {{t, 0}, {1, t}, {1 - t, 1}, {0, 1 - t}};
        for (int s = 0; s < 4; s++) {
            bspline_image(&cam, uv[s][0], uv[s][1], q);
            bx[s * 4096 + i] = q[0], by[s * 4096 + i] = q[1];
        }
    }
    {
        /* reorder: the four sides one after the other */
        static double ox[4 * 4096], oy[4 * 4096];
        for (int s = 0; s < 4; s++)
            for (int i = 0; i < 4096; i++)
                ox[s * 4096 + i] = bx[s * 4096 + i], oy[s * 4096 + i] = by[s * 4096 + i];
        area = fabs(kit_polygon_area(ox, oy, 4 * 4096));
    }
    printf("bspline: %d fully covered pixels (%d not found by Newton): Z error RMS %.5f max %.5f; "
           "sum of A %.2f, exact silhouette area %.2f pixels (%+.4f%%)\n",
           n, newton_fail, sqrt(se / n), mx, sum_a, area, 100 * (sum_a / area - 1));
    kit_free(&im);
    assert_true(n > B_W * B_W / 4);
    assert_int_equal(newton_fail, 0);
    assert_true(sqrt(se / n) <= 0.002);
    assert_true(mx <= 0.01);
    assert_true(fabs(sum_a / area - 1) <= 0.0005);
}

/* ------------------------------------------------------------ c. coverage */

#define C_W 96

/* the outline a b d c of a kit_quad at y = 0, projected */
static void outline(const kit_camera *cam, const double q[4][3], double *px, double *py)
{
    static const int order[4] = {0, 1, 3, 2};
    for (int i = 0; i < 4; i++) {
        double d;
        kit_project(cam, q[order[i]], &px[i], &py[i], &d);
    }
}

static void quantise(double p[3])
{
    for (int k = 0; k < 3; k++)
        p[k] = qd(kit_q(p[k]));
}

static void test_coverage(void **state)
{
    double q[4][3] = {{-0.71, 0, -0.33}, {0.62, 0, -0.58}, {-0.45, 0, 0.69}, {0.53, 0, 0.41}};
    const double kd[3] = {0.5, 0.5, 0.5};
    double px[4], py[4], sum_a = 0, se = 0, mx = 0, area;
    int partial = 0;
    kit_image im = {0};
    kit_camera cam;
    (void)state;
    for (int i = 0; i < 4; i++)
        quantise(q[i]);
    kit_begin_down(&sc, C_W, C_W, 0.013, -0.021, 3, 0.8, RIGHT_X);
    kit_quad(&sc, q[0], q[1], q[2], q[3], kd);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    outline(&cam, (const double(*)[3])q, px, py);
    area = fabs(kit_polygon_area(px, py, 4));
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            double want = kit_pixel_overlap(px, py, 4, x, y), e = kit_a(&im, x, y) - want;
            sum_a += kit_a(&im, x, y);
            partial += want > 0 && want < 1;
            se += e * e;
            mx = fmax(mx, fabs(e));
        }
    printf("coverage: %d partly covered pixels; per-pixel A error RMS %.5f max %.5f; sum of A %.3f, exact area "
           "%.3f pixels\n",
           partial, sqrt(se / (im.w * im.h)), mx, sum_a, area);
    kit_free(&im);
    assert_true(partial > 200);
    assert_true(mx <= 0.01);
    assert_true(fabs(sum_a - area) <= 0.5);
}

/* ------------------------------------------------------------ d. depth order */

#define D_W 128

typedef struct {
    double x0, x1, z0, z1, y, kd[3];
} flat;

static const flat d_floor = {-3, 3, -3, 3, 0, {0.2, 0.25, 0.9}};
static const flat d_lower = {-0.7, 0.31, -0.62, 0.43, 0.4, {0.9, 0.1, 0.15}};
static const flat d_upper = {-0.23, 0.69, -0.28, 0.71, 1.0, {0.1, 0.85, 0.2}};

static void add_flat(const flat *f) { kit_flat(&sc, f->x0, f->x1, f->z0, f->z1, f->y, f->kd); }

/* the exact coverage of pixel (x, y) by flat f */
static double flat_cover(const kit_camera *cam, const flat *f, int x, int y)
{
    double q[4][3] = {{f->x0, f->y, f->z1}, {f->x1, f->y, f->z1}, {f->x0, f->y, f->z0}, {f->x1, f->y, f->z0}};
    double px[4], py[4];
    for (int i = 0; i < 4; i++)
        quantise(q[i]);
    outline(cam, (const double(*)[3])q, px, py);
    return kit_pixel_overlap(px, py, 4, x, y);
}

static void depth_order(int reversed)
{
    kit_image im = {0};
    kit_camera cam;
    double mx_full = 0, mx_edge = 0, mx_z = 0;
    int n_full = 0, n_edge = 0;
    const flat *order[3] = {&d_floor, &d_lower, &d_upper};
    kit_begin_down(&sc, D_W, D_W, 0, 0, 4, 1.0, RIGHT_X);
    sc.ambient = kit_v3(1, 1, 1); /* no lights: colour = kd */
    for (int i = 0; i < 3; i++)
        add_flat(order[reversed ? 2 - i : i]);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            double cu = flat_cover(&cam, &d_upper, x, y), cl = flat_cover(&cam, &d_lower, x, y);
            const flat *front, *back;
            double c, p[3];
            if (cu > 0 && cl < 1)
                continue; /* three surfaces in one pixel: the eye pass keeps two */
            front = cu > 0 ? &d_upper : cl > 0 ? &d_lower : &d_floor;
            back = cu > 0 ? &d_lower : &d_floor;
            c = cu > 0 ? cu : cl > 0 ? cl : 1;
            assert_true(kit_a(&im, x, y) == 1.0);
            for (int k = 0; k < 3; k++) {
                double e = fabs(kit_rgb(&im, x, y, k) - (c * front->kd[k] + (1 - c) * back->kd[k]));
                if (c == 1)
                    mx_full = fmax(mx_full, e);
                else
                    mx_edge = fmax(mx_edge, e);
            }
            if (c == 1) {
                double t = kit_hit_y(&cam, x + 0.5, y + 0.5, front->y, p);
                mx_z = fmax(mx_z, fabs(kit_z(&im, x, y) - t));
                n_full++;
            } else {
                n_edge++;
            }
        }
    printf("depth order (%s): %d whole pixels: RGB error max %.5f, Z error max %.5f; %d edge pixels: RGB error "
           "max %.5f\n",
           reversed ? "upper first" : "floor first", n_full, mx_full, mx_z, n_edge, mx_edge);
    kit_free(&im);
    assert_true(n_edge > 300);
    assert_true(mx_full <= 0.001);
    assert_true(mx_z <= 0.002);
    assert_true(mx_edge <= 0.01);
}

static void test_depth_order(void **state)
{
    (void)state;
    depth_order(0);
    depth_order(1);
}

/* ------------------------------------------------------------ e. penumbra */

#define E_H 5.0   /* the light's height */
#define E_LX 1.5  /* its edge along x */
#define E_LZ 0.9  /* along z */
#define E_HB 2.0  /* the blocker's height */
#define E_W 200
#define E_HT 40

/* The fraction of the light [-LX/2, LX/2] x [-LZ/2, LZ/2] at height H seen
 * from floor point (X, 0, Z) past the rectangle b at height E_HB: the
 * blocker's shadow on the light's plane, seen from the point, is the
 * rectangle scaled by H / E_HB about it. */
static double rect_vis(const flat *b, double X, double Z)
{
    double k = E_H / E_HB;
    double x0 = X + (b->x0 - X) * k, x1 = X + (b->x1 - X) * k, z0 = Z + (b->z0 - Z) * k, z1 = Z + (b->z1 - Z) * k;
    double ox = fmax(0, fmin(x1, E_LX / 2) - fmax(x0, -E_LX / 2));
    double oz = fmax(0, fmin(z1, E_LZ / 2) - fmax(z0, -E_LZ / 2));
    return 1 - ox * oz / (E_LX * E_LZ);
}

/* axis 0: the blocker's edge at x = 1 (penumbra across x, the light's
 * edge_u), axis 1: at z = 0.6 (across z, edge_v) */
static void penumbra(int axis)
{
    const flat bx = {-3, 1, -2.5, 2.5, E_HB, {0.5, 0.5, 0.5}}, bz = {-2.5, 2.5, -3, 0.6, E_HB, {0.5, 0.5, 0.5}};
    const flat *b = axis ? &bz : &bx;
    const double gray[3] = {0.8, 0.8, 0.8};
    double edge = axis ? bz.z1 : bx.x1, L = axis ? E_LZ : E_LX, w = L * E_HB / (E_H - E_HB);
    double x50 = edge * E_H / (E_H - E_HB); /* the edge's shadow from the light's centre */
    double se = 0, sd = 0, mx = 0, s1 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    kit_image im = {0};
    kit_camera cam;
    za_light *l;
    /* the image spans the penumbra across its width, 0.4 units along the edge */
    kit_begin_down(&sc, E_W, E_HT, axis ? 0 : x50, axis ? x50 : 0, 7, 0.2, axis ? RIGHT_Z : RIGHT_X);
    l = kit_light(&sc, "panel", ZA_LIGHT_RECT, 0, E_H, 0);
    l->edge_u = kit_v3(E_LX, 0, 0);
    l->edge_v = kit_v3(0, 0, E_LZ);
    kit_flat(&sc, -4, 4, -4, 4, 0, gray);
    add_flat(b);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            double p[3], t = kit_hit_y(&cam, x + 0.5, y + 0.5, 0, p), want, got, s;
            if (kit_a(&im, x, y) != 1.0 || fabs(kit_z(&im, x, y) - t) > 1e-3 * t)
                continue; /* not the floor */
            want = rect_vis(b, p[0], p[2]);
            got = kit_vis(&im, 0, x, y);
            if (want <= 0.02 || want >= 0.98)
                continue;
            n++;
            se += (got - want) * (got - want);
            sd += got - want;
            mx = fmax(mx, fabs(got - want));
            if (want > 0.1 && want < 0.9) { /* the straight part: vis against position */
                s = axis ? p[2] : p[0];
                s1++, sx += s, sy += got, sxx += s * s, sxy += s * got;
            }
        }
    kit_free(&im);
    {
        double slope = (s1 * sxy - sx * sy) / (s1 * sxx - sx * sx), icpt = (sy - slope * sx) / s1;
        double width = 1 / slope, mid = (0.5 - icpt) / slope;
        printf("penumbra across %s: %d pixels, error mean %+.4f RMS %.4f max %.4f; width %.4f (exact %.4f, "
               "%+.1f%%), 50%% at %.4f (exact %.4f)\n",
               axis ? "z" : "x", n, sd / n, sqrt(se / n), mx, width, w, 100 * (width / w - 1), mid, x50);
        assert_true(n > E_W * E_HT / 4);
        assert_true(fabs(sd / n) <= 0.02);
        assert_true(sqrt(se / n) <= 0.03);
        assert_true(mx <= 0.12);
        assert_true(fabs(width / w - 1) <= 0.03);
        assert_true(fabs(mid - x50) <= 0.02 * w);
    }
}

static void test_penumbra_x(void **state)
{
    (void)state;
    penumbra(0);
}

static void test_penumbra_z(void **state)
{
    (void)state;
    penumbra(1);
}

/* Two blockers stacked under a 1.0 x 1.0 panel at H: the upper U at 3,
 * x in [-0.5, 0.5], the lower B at 1, x in [-0.97, 0.97] (both z in
 * [-1, 1]).  From the light's centre U hides B entirely (U's edge covers
 * height 1 out to 0.5 (5 - 1) / (5 - 3) = 1.0), so B lies only in the
 * lower layer of the light's buffers; from the panel's other points B's
 * edge hides more than U's for floor points short of 1.205.  The truth
 * there: the union of the two blockers' shadows on the light's plane
 * (rectangles: |U n L| + |B n L| - |U n B n L|). */
#define S_L 1.0

static double overlap1(double a0, double a1, double b0, double b1) { return fmax(0, fmin(a1, b1) - fmax(a0, b0)); }

/* a blocker's shadow on the light's plane seen from (X, 0, Z), as [x0, x1] x [z0, z1] */
static void shadow_rect(const flat *b, double X, double Z, double r[4])
{
    double k = E_H / b->y;
    r[0] = X + (b->x0 - X) * k, r[1] = X + (b->x1 - X) * k, r[2] = Z + (b->z0 - Z) * k, r[3] = Z + (b->z1 - Z) * k;
}

static double blocked(const double a[4], const double *b)
{
    double x0 = a[0], x1 = a[1], z0 = a[2], z1 = a[3];
    if (b) {
        x0 = fmax(x0, b[0]), x1 = fmin(x1, b[1]), z0 = fmax(z0, b[2]), z1 = fmin(z1, b[3]);
        if (x1 <= x0 || z1 <= z0)
            return 0;
    }
    return overlap1(x0, x1, -S_L / 2, S_L / 2) * overlap1(z0, z1, -S_L / 2, S_L / 2) / (S_L * S_L);
}

static void test_penumbra_stacked(void **state)
{
    const flat u = {-0.5, 0.5, -1, 1, 3.0, {0.5, 0.5, 0.5}}, b = {-0.97, 0.97, -1, 1, 1.0, {0.5, 0.5, 0.5}};
    const double gray[3] = {0.8, 0.8, 0.8};
    double se = 0, sd = 0, mx = 0, lead = 0;
    int n = 0;
    kit_image im = {0};
    kit_camera cam;
    za_light *l;
    (void)state;
    kit_begin_down(&sc, E_W, E_HT, 1.15, 0, 9, 0.2, RIGHT_X);
    l = kit_light(&sc, "panel", ZA_LIGHT_RECT, 0, E_H, 0);
    l->edge_u = kit_v3(S_L, 0, 0);
    l->edge_v = kit_v3(0, 0, S_L);
    kit_flat(&sc, -1.5, 2.5, -1, 1, 0, gray);
    add_flat(&u);
    add_flat(&b);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            double p[3], t = kit_hit_y(&cam, x + 0.5, y + 0.5, 0, p), ru[4], rb[4], want, upper_only, got;
            if (kit_a(&im, x, y) != 1.0 || fabs(kit_z(&im, x, y) - t) > 1e-3 * t)
                continue;
            shadow_rect(&u, p[0], p[2], ru);
            shadow_rect(&b, p[0], p[2], rb);
            upper_only = 1 - blocked(ru, NULL);
            want = upper_only - blocked(rb, NULL) + blocked(rb, ru);
            if (upper_only - want < 0.05)
                continue; /* where B hides at least 5% of the light more than U */
            got = kit_vis(&im, 0, x, y);
            n++;
            se += (got - want) * (got - want);
            sd += got - want;
            mx = fmax(mx, fabs(got - want));
            lead += upper_only - want;
        }
    kit_free(&im);
    printf("stacked: %d floor pixels where the lower blocker decides (U alone would be brighter by %.4f): "
           "error mean %+.4f RMS %.4f max %.4f\n",
           n, lead / n, sd / n, sqrt(se / n), mx);
    assert_true(n > 500);
    assert_true(lead / n > 0.1);
    assert_true(fabs(sd / n) <= 0.02);
    assert_true(sqrt(se / n) <= 0.04);
}

/* ------------------------------------------------------------ g. hard shadows */

#define G_W 160
#define G_LIGHT_X 1.1
#define G_LIGHT_Y 4.0
#define G_LIGHT_Z -0.8

/* Corner q of a blocker seen from the light, on the floor y = 0. */
static void on_floor(const double q[3], double out[3])
{
    double t = G_LIGHT_Y / (G_LIGHT_Y - q[1]);
    out[0] = G_LIGHT_X + (q[0] - G_LIGHT_X) * t;
    out[1] = 0;
    out[2] = G_LIGHT_Z + (q[2] - G_LIGHT_Z) * t;
}

typedef struct {
    int lit, dark, partial; /* floor pixels the polygon misses, covers, cuts */
    int wrong;              /* lit or dark pixels with the other answer */
    double se, worst;       /* partial pixels: squared error sum, worst error */
} g_score;

/* Blocker q (kit_quad's corners a b c d, planar) over the floor, rendered
 * with mode; every floor pixel clear of the blocker's image against the
 * exact shadow polygon. */
static void hard_shadow(const double q[4][3], za_shadow_mode mode, g_score *g)
{
    const double kd[3] = {0.6, 0.6, 0.6};
    double shadow[4][3], bx[4], by[4], sx[4], sy[4];
    kit_image im = {0};
    kit_camera cam;
    memset(g, 0, sizeof *g);
    kit_begin_down(&sc, G_W, G_W, 0.05, -0.03, 6, 1.6, RIGHT_X);
    kit_light(&sc, "key", ZA_LIGHT_POINT, G_LIGHT_X, G_LIGHT_Y, G_LIGHT_Z);
    kit_flat(&sc, -3, 3, -3, 3, 0, kd);
    kit_quad(&sc, q[0], q[1], q[2], q[3], kd);
    assert_int_equal(kit_render(&sc, mode, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    outline(&cam, q, bx, by);
    for (int i = 0; i < 4; i++)
        on_floor(q[i], shadow[i]);
    outline(&cam, (const double(*)[3])shadow, sx, sy);
    for (int y = 1; y < im.h - 1; y++)
        for (int x = 1; x < im.w - 1; x++) {
            double want, got = kit_vis(&im, 0, x, y);
            if (kit_pixel_overlap(bx, by, 4, x, y) > 0 || kit_a(&im, x, y) < 1)
                continue; /* the blocker's image */
            want = 1 - kit_pixel_overlap(sx, sy, 4, x, y);
            if (want >= 1 || want <= 0) {
                g->lit += want >= 1, g->dark += want <= 0;
                g->wrong += got != want;
                continue;
            }
            g->partial++;
            g->se += (got - want) * (got - want);
            g->worst = fmax(g->worst, fabs(got - want));
        }
    kit_free(&im);
}

static void hard_case(const char *what, const double q[4][3])
{
    g_score g, f;
    hard_shadow(q, ZA_SHADOW_SOFT, &g);
    hard_shadow(q, ZA_SHADOW_FOSSUM, &f); /* the depth map, for comparison */
    printf("hard shadow, %s: %d lit, %d dark, %d partly shadowed floor pixels; wrong lit/dark %d (depth map %d); "
           "partly: RMS %.4f max %.4f (depth map %.4f %.4f)\n",
           what, g.lit, g.dark, g.partial, g.wrong, f.wrong, sqrt(g.se / g.partial), g.worst,
           sqrt(f.se / f.partial), f.worst);
    assert_true(g.dark > 300 && g.partial > 60 && g.lit > 10000);
    assert_int_equal(g.wrong, 0);
    assert_true(g.worst <= 0.3); /* 2x2 samples of a straight edge: 0.25, a corner a little more */
    assert_true(sqrt(g.se / g.partial) <= 0.12);
}

static void test_hard_tilted(void **state)
{
    /* a parallelogram (d = b + c - a), tilted, its edges slanted */
    double q[4][3] = {{-0.55, 1.1, -0.35}, {0.2, 1.45, -0.6}, {-0.35, 0.95, 0.4}, {0, 0, 0}};
    (void)state;
    for (int k = 0; k < 3; k++)
        q[3][k] = q[1][k] + q[2][k] - q[0][k];
    for (int i = 0; i < 4; i++)
        quantise(q[i]);
    hard_case("tilted blocker", (const double(*)[3])q);
}

static void test_hard_contact(void **state)
{
    /* a wall standing on the floor, the light on one side of it */
    double q[4][3] = {{-0.9, 0, 0.35}, {0.5, 0, 0.62}, {-0.9, 0.7, 0.35}, {0.5, 0.7, 0.62}};
    (void)state;
    for (int i = 0; i < 4; i++)
        quantise(q[i]);
    hard_case("wall on the floor", (const double(*)[3])q);
}

/* ------------------------------------------------------------ h. soft contact */

#define H_X0 -0.8 /* the wall: x in [H_X0, H_X1] at z = 0, H_HW high */
#define H_X1 0.9
#define H_HW 0.7
#define H_LX 0.4 /* the light's centre (H_LX, H_LY, H_LZ), side H_LS */
#define H_LY 3.5
#define H_LZ -2.5
#define H_LS 1.0
#define H_ROWS 512 /* the light's rows along z, for the integral */
#define H_LEAK 0.1 /* the most of the light a point at the foot may see */

/* A wall x in [x0, x1] at z = 0, hw high, and a square light of side ls
 * centred at (lx, ly, lz), parallel to the floor. */
typedef struct {
    double x0, x1, hw, lx, ly, lz, ls;
} wall_light;

static const wall_light h_wall = {H_X0, H_X1, H_HW, H_LX, H_LY, H_LZ, H_LS};

/* The fraction of the light seen from floor point (X, 0, Z), Z != 0: the
 * segment from it to a light point (sx, ly, sz), sz across the wall's
 * plane, crosses z = 0 at t = Z / (Z - sz), at height t ly and x = X +
 * t (sx - X); so along each row sz of the light the wall hides sx in
 * [X + (x0 - X) / t, X + (x1 - X) / t] where t ly <= hw. */
static double wall_vis(const wall_light *w, double X, double Z)
{
    double hidden = 0;
    for (int r = 0; r < H_ROWS; r++) {
        double sz = w->lz + ((r + 0.5) / H_ROWS - 0.5) * w->ls, t = Z / (Z - sz);
        if (Z * sz >= 0 || t * w->ly > w->hw)
            continue;
        hidden += overlap1(X + (w->x0 - X) / t, X + (w->x1 - X) / t, w->lx - w->ls / 2, w->lx + w->ls / 2) / w->ls;
    }
    return 1 - hidden / H_ROWS;
}

/* The floor and wall w standing on it. */
static void floor_and_wall(const wall_light *w)
{
    const double kd[3] = {0.6, 0.6, 0.6};
    const double a[3] = {w->x0, 0, 0}, b[3] = {w->x1, 0, 0}, c[3] = {w->x0, w->hw, 0}, d[3] = {w->x1, w->hw, 0};
    kit_flat(&sc, -3, 3, -3, 3, 0, kd);
    kit_quad(&sc, a, b, c, d, kd);
}

/* The floor and wall w under its light, rendered soft from above (160 x
 * 80, 0.015 units a pixel, centred at (0.05, zc)). */
static void wall_render(const wall_light *w, double zc, kit_image *im, kit_camera *cam)
{
    za_light *l;
    kit_begin_down(&sc, 160, 80, 0.05, zc, 6, 0.6, RIGHT_X);
    l = kit_light(&sc, "key", ZA_LIGHT_RECT, w->lx, w->ly, w->lz);
    l->edge_u = kit_v3(w->ls, 0, 0);
    l->edge_v = kit_v3(0, 0, w->ls);
    floor_and_wall(w);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, im), ZA_OK);
    kit_camera_of(&sc, cam);
}

/* The floor within H_END of one of the wall's ends and of its plane,
 * where the end's penumbra narrows to the foot. */
#define H_END 0.25
static int by_an_end(const double p[3])
{
    return p[2] <= H_END && (fabs(p[0] - H_X0) <= H_END || fabs(p[0] - H_X1) <= H_END);
}

static void test_soft_contact(void **state)
{
    double se = 0, worst_foot = 0, se_end = 0, worst_end = 0;
    int n = 0, foot = 0, leaks = 0, n_end = 0, bright_end = 0;
    kit_image im = {0};
    kit_camera cam;
    (void)state;
    wall_render(&h_wall, 0.2, &im, &cam);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            double p[3], t = kit_hit_y(&cam, x + 0.5, y + 0.5, 0, p), want, got;
            if (kit_a(&im, x, y) != 1.0 || fabs(kit_z(&im, x, y) - t) > 1e-3 * t || p[2] <= 0)
                continue; /* not the floor in front of the wall (its top is seen edge-on) */
            want = wall_vis(&h_wall, p[0], p[2]);
            got = kit_vis(&im, 0, x, y);
            n++;
            se += (got - want) * (got - want);
            /* the wall's foot in its umbra, clear of its ends (their rims
             * are texel squares, a known limit) */
            if (want <= 0.02 && p[2] < 0.1 && p[0] > H_X0 + 0.03 && p[0] < H_X1 - 0.03) {
                foot++;
                leaks += got > H_LEAK;
                worst_foot = fmax(worst_foot, got);
            }
            if (by_an_end(p)) {
                n_end++;
                se_end += (got - want) * (got - want);
                bright_end += got - want > 0.1;
                worst_end = fmax(worst_end, got - want);
            }
        }
    kit_free(&im);
    printf("soft contact: %d floor pixels in front of the wall, RMS %.4f; at its foot %d in the umbra, %d see more "
           "than %.2f of the light (at most %.3f); by its ends' feet %d, RMS %.4f, %d too bright by > 0.1 (worst "
           "%.3f)\n",
           n, sqrt(se / n), foot, leaks, H_LEAK, worst_foot, n_end, sqrt(se_end / n_end), bright_end, worst_end);
    assert_true(n > 8000 && foot > 400 && n_end > 400);
    assert_int_equal(leaks, 0);
    assert_true(sqrt(se / n) <= 0.05);
    /* by the ends' feet: a free rim (the end) ends the wall's contact
     * plane short of the receiver; fitted through its staircase of texels
     * (end_rim) where that steps enough to be known better than the half
     * texel of one (at the foot that half texel holds the whole light).
     * Measured: RMS 0.0394, 9 pixels too bright by > 0.1 (worst 0.664)
     * with the plane dropped there; 0.0390, 8 (0.664) with the fitted rim.
     * The remaining error is within a pixel of an end, where this light's
     * buffer shows the ends nearly along its axes (no staircase).  The
     * plane ANDed with the end's texel edge instead gave 0.0358 here but
     * worse oracle figures (contact_segment penumbra 0.0548 -> 0.0562:
     * that rim is half a texel off, and sharp). */
    assert_true(sqrt(se_end / n_end) <= 0.0392 && bright_end <= 8 && worst_end <= 0.75);
}

/* ------------------------------------------------------------ i. a sub-pixel penumbra */

#define I_HP 0.05 /* the plate [-2, I_X1] x [-1, 1] at height I_HP */
#define I_X1 0.5
#define I_LX -2.5 /* the light's centre (I_LX, E_H, 0), edges E_LX x E_LZ */

/* The fraction of the light E_LX x E_LZ centred at (lx, E_H, lz) seen
 * from floor point (X, 0, Z) past the horizontal rectangle b (its shadow
 * on the light's plane scaled by E_H / b->y about the point). */
static double past_flat(const flat *b, double lx, double lz, double X, double Z)
{
    double k = E_H / b->y, x0 = X + (b->x0 - X) * k, x1 = X + (b->x1 - X) * k, z0 = Z + (b->z0 - Z) * k,
           z1 = Z + (b->z1 - Z) * k;
    return 1 - overlap1(x0, x1, lx - E_LX / 2, lx + E_LX / 2) * overlap1(z0, z1, lz - E_LZ / 2, lz + E_LZ / 2) /
                   (E_LX * E_LZ);
}

static double plate_vis(double X, double Z)
{
    const flat plate = {-2, I_X1, -1, 1, I_HP, {0, 0, 0}};
    return past_flat(&plate, I_LX, 0, X, Z);
}

static void test_sub_pixel_penumbra(void **state)
{
    const double kd[3] = {0.6, 0.6, 0.6};
    double se = 0;
    int n = 0;
    kit_image im = {0};
    kit_camera cam;
    za_light *l;
    (void)state;
    /* 0.6 units over 20 rows: 0.03 a pixel; the edge's shadow at x ~ 0.53 */
    kit_begin_down(&sc, 80, 20, 0.6, 0, 6, 0.3, RIGHT_X);
    l = kit_light(&sc, "panel", ZA_LIGHT_RECT, I_LX, E_H, 0);
    l->edge_u = kit_v3(E_LX, 0, 0);
    l->edge_v = kit_v3(0, 0, E_LZ);
    kit_flat(&sc, -3, 3, -3, 3, 0, kd);
    kit_flat(&sc, -2, I_X1, -1, 1, I_HP, kd);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            double want = 0, p[3];
            int floor = 1;
            for (int r = 0; r < 16 && floor; r++) {
                kit_hit_y(&cam, x + (r % 4 + 0.5) / 4, y + (r / 4 + 0.5) / 4, 0, p);
                floor = p[0] > I_X1 + 0.01; /* clear of the plate and its rim */
                want += plate_vis(p[0], p[2]) / 16;
            }
            if (!floor || want <= 0.02 || want >= 0.98)
                continue;
            n++;
            se += (kit_vis(&im, 0, x, y) - want) * (kit_vis(&im, 0, x, y) - want);
        }
    kit_free(&im);
    printf("sub-pixel penumbra: %d floor pixels the edge crosses, RMS %.4f\n", n, sqrt(se / n));
    assert_true(n >= 15);
    assert_true(sqrt(se / n) <= 0.2);
}

/* ------------------------------------------------------------ j. a wall edge-on to the light */

/* The wall in the plane z = 0 through the light's centre: from there it
 * is a line, with no area in the light's buffer. */
static const wall_light j_wall = {-0.8, 0.9, 1.5, 0.3, 3, 0, 1};
#define J_FOOT 0.1 /* floor points this near the wall's plane, clear of its ends: its foot */

static void test_soft_edge_on(void **state)
{
    double se = 0, worst_foot = 0;
    int n = 0, foot = 0;
    kit_image im = {0};
    kit_camera cam;
    (void)state;
    wall_render(&j_wall, 0.03, &im, &cam);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            double p[3], t = kit_hit_y(&cam, x + 0.5, y + 0.5, 0, p), want, got;
            if (kit_a(&im, x, y) != 1.0 || fabs(kit_z(&im, x, y) - t) > 1e-3 * t)
                continue; /* the wall, seen edge-on from above */
            want = wall_vis(&j_wall, p[0], p[2]);
            if (want >= 0.98)
                continue;
            got = kit_vis(&im, 0, x, y);
            n++;
            se += (got - want) * (got - want);
            if (fabs(p[2]) < J_FOOT && p[0] > j_wall.x0 + 0.05 && p[0] < j_wall.x1 - 0.05) {
                foot++;
                worst_foot = fmax(worst_foot, fabs(got - want));
            }
        }
    kit_free(&im);
    printf("edge-on wall: %d floor pixels in its shadow, RMS %.4f; %d at its foot, worst error %.3f\n", n,
           sqrt(se / n), foot, worst_foot);
    assert_true(n > 3000 && foot > 500);
    assert_true(sqrt(se / n) <= 0.025); /* before the thin records: 0.27, the worst at the foot 0.49 */
    assert_true(worst_foot <= 0.08);
}

/* ------------------------------------------------------------ k. a segment's hard edge */

#define J_SX0 0.6 /* the segment: x in [J_SX0, J_SX1] at height J_SY, z = J_SZ */
#define J_SX1 2.6
#define J_SY 3.5
#define J_SZ -2.5

/* The fraction of the segment seen from floor point (X, 0, Z), Z > 0: the
 * wall of h. hides, where t J_SY <= H_HW (t = Z / (Z - J_SZ)), the points
 * sx in [X + (H_X0 - X) / t, X + (H_X1 - X) / t]. */
static double segment_vis(double X, double Z)
{
    double t = Z / (Z - J_SZ);
    if (Z <= 0 || t * J_SY > H_HW)
        return 1;
    return 1 - overlap1(X + (H_X0 - X) / t, X + (H_X1 - X) / t, J_SX0, J_SX1) / (J_SX1 - J_SX0);
}

static void test_segment_square(void **state)
{
    double worst = 0;
    int n = 0, off = 0;
    kit_image im = {0};
    kit_camera cam;
    za_light *l;
    (void)state;
    kit_begin_down(&sc, 160, 120, 0.05, 0.45, 6, 0.8, RIGHT_X);
    l = kit_light(&sc, "tube", ZA_LIGHT_SEGMENT, J_SX0, J_SY, J_SZ);
    l->end = kit_v3(J_SX1, J_SY, J_SZ);
    floor_and_wall(&h_wall);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            double want = 0, p[3], got;
            int floor = kit_a(&im, x, y) == 1.0;
            for (int r = 0; r < 16 && floor; r++) {
                double t = kit_hit_y(&cam, x + (r % 4 + 0.5) / 4, y + (r / 4 + 0.5) / 4, 0, p);
                floor = p[2] > 0.02 && fabs(kit_z(&im, x, y) - t) < 1e-2 * t; /* the floor in front of the wall */
                want += segment_vis(p[0], p[2]) / 16;
            }
            if (!floor || (want > 0.02 && want < 0.98))
                continue; /* the edges' pixels */
            got = kit_vis(&im, 0, x, y);
            n++;
            off += fabs(got - want) > 0.1;
            worst = fmax(worst, fabs(got - want));
        }
    kit_free(&im);
    printf("segment square: %d floor pixels fully lit or hidden, %d off by > 0.1 (worst %.3f)\n", n, off, worst);
    /* measured: 73 off, worst 0.293 with the buffer off square (its old axis);
     * square, 2 off, worst 0.104 (the rim's texel rows) */
    assert_true(n > 10000);
    assert_true(off <= n / 2000 && worst <= 0.2);
}

/* ------------------------------------------------------------ l. a plate's rim a hair above the floor */

#define L_LZ -2.5 /* the light's centre (0, E_H, L_LZ), edges E_LX x E_LZ */
static const flat l_plate = {-1, 1, -1, 1, 0.03, {0.6, 0.6, 0.6}}; /* a hair above the floor */

static void test_plate_rim(void **state)
{
    const double kd[3] = {0.6, 0.6, 0.6}, eye[3] = {0.3, 2.4, 3.6}, look[3] = {0.2, 0, 1}, up[3] = {0, 1, 0};
    double se = 0, rms;
    int n = 0;
    kit_image im = {0};
    kit_camera cam;
    za_light *l;
    (void)state;
    kit_begin(&sc, 96, 96, eye, look, up, 12);
    l = kit_light(&sc, "panel", ZA_LIGHT_RECT, 0, E_H, L_LZ);
    l->edge_u = kit_v3(E_LX, 0, 0);
    l->edge_v = kit_v3(0, 0, E_LZ);
    kit_flat(&sc, -4, 4, -4, 4, 0, kd);
    add_flat(&l_plate);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            double want = 0, p[3];
            int on_plate = 0;
            for (int r = 0; r < 64; r++) {
                double px = x + (r % 8 + 0.5) / 8, py = y + (r / 8 + 0.5) / 8;
                kit_hit_y(&cam, px, py, l_plate.y, p);
                if (p[0] >= l_plate.x0 && p[0] <= l_plate.x1 && p[2] >= l_plate.z0 && p[2] <= l_plate.z1) {
                    on_plate++, want += 1.0 / 64; /* nothing above the plate */
                    continue;
                }
                kit_hit_y(&cam, px, py, 0, p);
                want += past_flat(&l_plate, 0, L_LZ, p[0], p[2]) / 64;
            }
            if (on_plate > 0 && on_plate < 64 && kit_a(&im, x, y) == 1.0) { /* the rim over the floor */
                double d = kit_vis(&im, 0, x, y) - want;
                se += d * d, n++;
            }
        }
    kit_free(&im);
    rms = sqrt(se / n);
    printf("plate rim: %d pixels the rim crosses, RMS %.4f\n", n, rms);
    assert_true(n >= 60 && rms <= 0.1);
}

/* ------------------------------------------------------------ m. a segment across a wall's top */

#define M_XW 0.3  /* the wall: x = M_XW, z in [-2, 2], M_HW high */
#define M_HW 1.8
#define M_SH 1.25 /* the segment: x in [-M_SH, M_SH] at height J_SY, z = 0 */

/* The fraction of the segment seen from floor point (X, 0, Z), |Z| < 1:
 * the segment and the point span a plane crossing the wall's top at
 * height M_HW, where the segment's points on the far side of the wall
 * beyond sx = M_XW + (M_XW - X) (J_SY - M_HW) / M_HW are hidden. */
static double across_vis(double X)
{
    double sx = M_XW + (M_XW - X) * (J_SY - M_HW) / M_HW;
    return 1 - (X > M_XW ? overlap1(-M_SH, sx, -M_SH, M_SH) : overlap1(sx, M_SH, -M_SH, M_SH)) / (2 * M_SH);
}

/* The wall is seen at a slant from the segment's centre: its top, the
 * free end of its texels, is nearer the light than their centres, and the
 * floor's ramp on either side is the image of that end (free_edge). */
static void test_segment_across(void **state)
{
    const double kd[3] = {0.6, 0.6, 0.6}, a[3] = {M_XW, 0, -2}, b[3] = {M_XW, 0, 2}, c[3] = {M_XW, M_HW, -2},
                 d[3] = {M_XW, M_HW, 2};
    double sd = 0, se = 0;
    int n = 0;
    kit_image im = {0};
    kit_camera cam;
    za_light *l;
    (void)state;
    kit_begin_down(&sc, 200, 80, 0.3, 0, 8, 1.6, RIGHT_X);
    l = kit_light(&sc, "tube", ZA_LIGHT_SEGMENT, -M_SH, J_SY, 0);
    l->end = kit_v3(M_SH, J_SY, 0);
    kit_flat(&sc, -4, 4, -4, 4, 0, kd);
    kit_quad(&sc, a, b, c, d, kd);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    for (int y = 0; y < im.h; y++)
        for (int x = 0; x < im.w; x++) {
            double want = 0, p[3], dv;
            int floor = kit_a(&im, x, y) == 1.0;
            for (int r = 0; r < 16 && floor; r++) {
                double t = kit_hit_y(&cam, x + (r % 4 + 0.5) / 4, y + (r / 4 + 0.5) / 4, 0, p);
                floor = fabs(p[0] - M_XW) > 0.05 && fabs(kit_z(&im, x, y) - t) < 1e-2 * t; /* the floor off the wall */
                want += across_vis(p[0]) / 16;
            }
            if (!floor || want <= 0.05 || want >= 0.95)
                continue; /* the ramps only */
            dv = kit_vis(&im, 0, x, y) - want;
            sd += dv, se += dv * dv, n++;
        }
    kit_free(&im);
    printf("segment across a wall: %d floor pixels in its ramps, mean error %+.4f, RMS %.4f\n", n, sd / n, sqrt(se / n));
    /* measured: mean +0.0048, RMS 0.0098 with the texels' centre codes (the
     * error growing from +0.003 by the wall to +0.016 at the far end); the
     * free ends' codes, -0.0006 and 0.0058 */
    assert_true(n > 4000);
    assert_true(fabs(sd / n) <= 0.002 && sqrt(se / n) <= 0.008);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shading),     cmocka_unit_test(test_bspline),    cmocka_unit_test(test_coverage),
        cmocka_unit_test(test_depth_order), cmocka_unit_test(test_penumbra_x), cmocka_unit_test(test_penumbra_z),
        cmocka_unit_test(test_penumbra_stacked), cmocka_unit_test(test_hard_tilted), cmocka_unit_test(test_hard_contact),
        cmocka_unit_test(test_soft_contact),      cmocka_unit_test(test_soft_edge_on),
        cmocka_unit_test(test_sub_pixel_penumbra), cmocka_unit_test(test_segment_square),
        cmocka_unit_test(test_plate_rim),           cmocka_unit_test(test_segment_across),
    };
    if (getenv("ZA_ANALYTIC_ONLY")) /* a test name, * and ? allowed */
        cmocka_set_test_filter(getenv("ZA_ANALYTIC_ONLY"));
    return cmocka_run_group_tests(tests, NULL, NULL);
}
