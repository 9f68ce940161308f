/* test_silhouette.c - no acne at silhouettes: a closed box on a floor, a
 * light behind it and above, the eye in front and above, so that the box's
 * far top edge is seen against the floor behind it, both fully lit, while
 * the box's hidden back face (its normal turned towards the eye faces away
 * from the light) and its front face (facing away from the light) meet the
 * top at its edges.  The answer is computed here in double, independently
 * of the core: per pixel 4 x 4 rays find the nearest face; a pixel is truly
 * lit when every ray's point sees every sample of the light (in front of
 * its tangent plane, no box face between) with N.L > 0.1 towards the
 * light's centre.  Each such pixel must have vis >= 0.5 (what make
 * oracle-check counts as acne otherwise) and none below 0.7, for a point
 * light (the alias-free test) and for a sphere, a rectangle and a segment
 * (the soft mask); the far edge's pixels, where the rays meet both the top
 * and the floor, must be among them.
 *
 * A sliver beside a contour: seen from above, a plate's edge over a floor
 * its own shadow darkens, the plate shadowed by a bar out of view but for
 * a band along the edge narrower than the edge pixels' half (from 0.55 to
 * 0.9 of the row, centres dark).  Every pixel's centre and 4-neighbours'
 * centres are then dark, yet each edge pixel is a third lit: the floor
 * beyond is another surface and says nothing of the plate.  The edge
 * pixels' vis must be within SLIVER_ERR of the answer (SLIVER_SUB rows of
 * rays a pixel, in double): vis 0 (an error of 0.35, every one off) when a
 * dark pixel beside another surface was not taken as an edge.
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

#define W 160
#define SUB 4 /* rays per pixel side */
#define ACNE_NDL 0.1
#define ACNE_VIS 0.5
#define WORST_VIS 0.7
#define CREASE_ERR 0.15 /* mean |vis error| at the box's front top edge */
#define PI 3.14159265358979323846

/* binary fractions, exact in Q16.16 */
#define BX0 0.625
#define BX1 1.625
#define BZ0 -0.5
#define BZ1 0.5
#define BH 0.75
static const double LIGHT_C[3] = {1, 4, -3};

typedef struct {
    double o[3], e1[3], e2[3], n[3]; /* o + s e1 + t e2, s, t in [0, 1]; unit normal */
} face;

enum { FLOOR, TOP, FRONT, BACK, LEFT, RIGHT, N_FACES };
static face faces[N_FACES];
static za_scene sc;

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void set_face(face *f, const double o[3], const double e1[3], const double e2[3])
{
    double l;
    for (int k = 0; k < 3; k++)
        f->o[k] = o[k], f->e1[k] = e1[k], f->e2[k] = e2[k];
    f->n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    f->n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    f->n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    l = sqrt(dot3(f->n, f->n));
    for (int k = 0; k < 3; k++)
        f->n[k] /= l;
}

/* The face as a patch: corners o, o + e1, o + e2, o + e1 + e2. */
static void add_face(const face *f, const double kd[3])
{
    double a[3], b[3], c[3], d[3];
    for (int k = 0; k < 3; k++) {
        a[k] = f->o[k];
        b[k] = f->o[k] + f->e1[k];
        c[k] = f->o[k] + f->e2[k];
        d[k] = f->o[k] + f->e1[k] + f->e2[k];
    }
    kit_quad(&sc, a, b, c, d, kd);
}

/* Parameter t in (lo, hi) where p + t d meets face f inside, else -1. */
static double hit(const face *f, const double p[3], const double d[3], double lo, double hi)
{
    double den = dot3(f->n, d), q[3], r[3], t, s, u;
    if (fabs(den) < 1e-12)
        return -1;
    for (int k = 0; k < 3; k++)
        r[k] = f->o[k] - p[k];
    t = dot3(f->n, r) / den;
    if (t <= lo || t >= hi)
        return -1;
    for (int k = 0; k < 3; k++)
        q[k] = p[k] + t * d[k] - f->o[k];
    s = dot3(q, f->e1) / dot3(f->e1, f->e1);
    u = dot3(q, f->e2) / dot3(f->e2, f->e2);
    return s >= 0 && s <= 1 && u >= 0 && u <= 1 ? t : -1;
}

/* The light's samples (at most 17 x 17) as seen from p. */
static int light_samples(const za_light *l, const double p[3], double s[][3])
{
    const double c[3] = {LIGHT_C[0], LIGHT_C[1], LIGHT_C[2]};
    int n = 0;
    if (l->kind == ZA_LIGHT_POINT) {
        memcpy(s[n++], c, sizeof c);
    } else if (l->kind == ZA_LIGHT_RECT) {
        const double eu[3] = {l->edge_u.x / 65536.0, l->edge_u.y / 65536.0, l->edge_u.z / 65536.0};
        const double ev[3] = {l->edge_v.x / 65536.0, l->edge_v.y / 65536.0, l->edge_v.z / 65536.0};
        for (int i = 0; i <= 16; i++)
            for (int j = 0; j <= 16; j++, n++)
                for (int k = 0; k < 3; k++)
                    s[n][k] = c[k] + (i / 16.0 - 0.5) * eu[k] + (j / 16.0 - 0.5) * ev[k];
    } else if (l->kind == ZA_LIGHT_SEGMENT) {
        const double a[3] = {l->pos.x / 65536.0, l->pos.y / 65536.0, l->pos.z / 65536.0};
        const double b[3] = {l->end.x / 65536.0, l->end.y / 65536.0, l->end.z / 65536.0};
        for (int i = 0; i <= 64; i++, n++)
            for (int k = 0; k < 3; k++)
                s[n][k] = a[k] + (b[k] - a[k]) * i / 64.0;
    } else { /* sphere: the disc of its radius facing p, its rim and rings */
        double r = l->radius / 65536.0, w[3], u[3], v[3], len;
        for (int k = 0; k < 3; k++)
            w[k] = p[k] - c[k];
        u[0] = w[1], u[1] = -w[0], u[2] = 0; /* w is never vertical here */
        v[0] = w[1] * u[2] - w[2] * u[1], v[1] = w[2] * u[0] - w[0] * u[2], v[2] = w[0] * u[1] - w[1] * u[0];
        len = sqrt(dot3(u, u));
        for (int k = 0; k < 3; k++)
            u[k] /= len;
        len = sqrt(dot3(v, v));
        for (int k = 0; k < 3; k++)
            v[k] /= len;
        memcpy(s[n++], c, sizeof c);
        for (int ring = 1; ring <= 4; ring++)
            for (int a = 0; a < 32; a++, n++)
                for (int k = 0; k < 3; k++)
                    s[n][k] = c[k] + r * ring / 4 * (cos(a * PI / 16) * u[k] + sin(a * PI / 16) * v[k]);
    }
    return n;
}

/* Whether point p on face f (its normal turned towards the eye, n) sees
 * all of light l, facing its centre by more than ACNE_NDL. */
static int fully_lit(const za_light *l, const double p[3], const double n[3])
{
    static double s[17 * 17][3];
    double d[3], len;
    int ns = light_samples(l, p, s);
    for (int k = 0; k < 3; k++)
        d[k] = LIGHT_C[k] - p[k];
    len = sqrt(dot3(d, d));
    if (dot3(n, d) / len <= ACNE_NDL)
        return 0;
    for (int j = 0; j < ns; j++) {
        for (int k = 0; k < 3; k++)
            d[k] = s[j][k] - p[k];
        if (dot3(n, d) <= 0)
            return 0;
        for (int f = TOP; f < N_FACES; f++)
            if (hit(&faces[f], p, d, 1e-9, 1) > 0)
                return 0;
    }
    return 1;
}

/* The part of light l that point p (normal n, towards the eye) sees: its
 * samples in front of p's tangent plane with no box face between. */
static double ray_vis(const za_light *l, const double p[3], const double n[3])
{
    static double s[17 * 17][3];
    double d[3];
    int ns = light_samples(l, p, s), seen = 0;
    for (int j = 0; j < ns; j++) {
        int open = 1;
        for (int k = 0; k < 3; k++)
            d[k] = s[j][k] - p[k];
        for (int f = TOP; f < N_FACES && open; f++)
            open = hit(&faces[f], p, d, 1e-9, 1) < 0;
        seen += open && dot3(n, d) > 0;
    }
    return (double)seen / ns;
}

/* The face ray r (of SUB x SUB) of pixel (x, y) meets first, and its
 * point and normal (turned towards the eye); -1 for none. */
static int ray_face(const kit_camera *cam, int x, int y, int r, double p[3], double n[3])
{
    double d[3], best = 1e30;
    int bf = -1;
    kit_ray(cam, x + (r % SUB + 0.5) / SUB, y + (r / SUB + 0.5) / SUB, d);
    for (int f = 0; f < N_FACES; f++) {
        double t = hit(&faces[f], cam->o, d, 1e-9, 1e30);
        if (t > 0 && t < best)
            best = t, bf = f;
    }
    if (bf >= 0)
        for (int k = 0; k < 3; k++)
            p[k] = cam->o[k] + best * d[k], n[k] = dot3(faces[bf].n, d) < 0 ? faces[bf].n[k] : -faces[bf].n[k];
    return bf;
}

/* The box's front top edge, where the lit top meets the front face that
 * faces away from the light within a pixel: the mean over each such
 * pixel's rays of what their points see of the light, against the image's
 * vis (a pixel's one surface alone would give 0 or 1). */
static double crease_error(const za_light *l, const kit_camera *cam, const kit_image *im, int *n)
{
    double sum = 0;
    *n = 0;
    for (int y = 0; y < W; y++)
        for (int x = 0; x < W; x++) {
            double t = 0, p[SUB * SUB][3], nr[SUB * SUB][3];
            int seen = 0;
            for (int r = 0; r < SUB * SUB; r++) {
                int f = ray_face(cam, x, y, r, p[r], nr[r]);
                seen |= f < 0 ? 1 << N_FACES : 1 << f;
            }
            if (seen != (1 << TOP | 1 << FRONT))
                continue;
            for (int r = 0; r < SUB * SUB; r++)
                t += ray_vis(l, p[r], nr[r]) / (SUB * SUB);
            sum += fabs(kit_vis(im, 0, x, y) - t);
            ++*n;
        }
    return *n ? sum / *n : 0;
}

typedef struct {
    int lit;  /* truly lit pixels */
    int edge; /* of them, those whose rays meet both the top and the floor */
    int acne; /* truly lit pixels with vis < ACNE_VIS */
    int edge_acne;
    double worst; /* the lowest vis of a truly lit pixel */
} score;

static void check_light(za_light_kind kind, const char *what)
{
    const double eye[3] = {0.3, 4.25, 5.5}, look[3] = {1.125, 0.375, 0}, up[3] = {0, 1, 0};
    const double grey[3] = {0.7, 0.7, 0.7}, blue[3] = {0.4, 0.55, 0.8};
    const double o_floor[3] = {-4, 0, 4}, x8[3] = {8, 0, 0}, zm8[3] = {0, 0, -8};
    const double o_top[3] = {BX0, BH, BZ1}, xb[3] = {BX1 - BX0, 0, 0}, zmb[3] = {0, 0, BZ0 - BZ1};
    const double o_front[3] = {BX0, 0, BZ1}, yb[3] = {0, BH, 0}, o_back[3] = {BX1, 0, BZ0}, xmb[3] = {BX0 - BX1, 0, 0};
    const double o_left[3] = {BX0, 0, BZ0}, zb[3] = {0, 0, BZ1 - BZ0}, o_right[3] = {BX1, 0, BZ1};
    kit_camera cam;
    kit_image im = {0};
    za_light *l;
    score g = {0, 0, 0, 0, 1};
    double crease;
    int n_crease;
    kit_begin(&sc, W, W, eye, look, up, 30);
    l = kit_light(&sc, "key", kind, LIGHT_C[0], LIGHT_C[1], LIGHT_C[2]);
    if (kind == ZA_LIGHT_RECT) {
        l->edge_u = kit_v3(1.25, 0, 0);
        l->edge_v = kit_v3(0, 0, 1.25);
    } else if (kind == ZA_LIGHT_SPHERE) {
        l->radius = kit_q(0.5);
    } else if (kind == ZA_LIGHT_SEGMENT) {
        l->pos = kit_v3(-0.5, 4, -3);
        l->end = kit_v3(2.5, 4, -3);
    }
    set_face(&faces[FLOOR], o_floor, x8, zm8);
    set_face(&faces[TOP], o_top, xb, zmb);
    set_face(&faces[FRONT], o_front, xb, yb);
    set_face(&faces[BACK], o_back, xmb, yb);
    set_face(&faces[LEFT], o_left, zb, yb);
    set_face(&faces[RIGHT], o_right, zmb, yb);
    /* the top last: where the hidden back face meets it, the back face's
     * pieces reach the edge pixels first */
    add_face(&faces[FLOOR], grey);
    for (int f = FRONT; f < N_FACES; f++)
        add_face(&faces[f], blue);
    add_face(&faces[TOP], blue);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    kit_camera_of(&sc, &cam);
    for (int y = 0; y < W; y++)
        for (int x = 0; x < W; x++) {
            int lit = 1, seen = 0;
            double v = kit_vis(&im, 0, x, y);
            for (int r = 0; r < SUB * SUB && lit; r++) {
                double p[3], n[3];
                int bf = ray_face(&cam, x, y, r, p, n);
                if (bf < 0) {
                    lit = 0;
                    break;
                }
                lit = fully_lit(l, p, n);
                seen |= 1 << bf;
            }
            if (!lit)
                continue;
            g.lit++;
            g.edge += seen == (1 << TOP | 1 << FLOOR);
            g.worst = fmin(g.worst, v);
            if (v < ACNE_VIS) {
                g.acne++;
                g.edge_acne += seen == (1 << TOP | 1 << FLOOR);
                printf("  %s: acne at (%d, %d): vis %.3f\n", what, x, y, v);
            }
        }
    crease = crease_error(l, &cam, &im, &n_crease);
    kit_free(&im);
    printf("%s: the front top edge's %d pixels: vis off by %.3f on average\n", what, n_crease, crease);
    printf("%s: %d truly lit pixels (%d on the top's far edge over the floor), %d with vis < %.1f (%d on that "
           "edge), lowest vis %.3f\n",
           what, g.lit, g.edge, g.acne, ACNE_VIS, g.edge_acne, g.worst);
    assert_true(g.lit > 10000 && g.edge >= 40);
    assert_int_equal(g.acne, 0);
    /* nor half dark: at worst one of the hard test's 2x2 sub-positions, or
     * the soft mask's rounding (a box top seen with its side face's patch
     * as its own came to 0.5) */
    assert_true(g.worst >= WORST_VIS);
    assert_true(n_crease >= 30);
    /* an area light's soft pass (2x2 sub-positions: 0.31 with the pixel's
     * one surface); the point light's alias-free test is not held to it */
    assert_true(kind == ZA_LIGHT_POINT || crease <= CREASE_ERR);
}

#define SLIVER_SUB 32  /* rows of rays a pixel */
#define SLIVER_ERR 0.2 /* the largest |vis error| of an edge pixel */
#define SLIVER_ROW 100 /* the edge pixels' row */
static void test_sliver(void **state)
{
    const double right[3] = {1, 0, 0}, grey[3] = {0.7, 0.7, 0.7}, blue[3] = {0.4, 0.55, 0.8};
    const double o_floor[3] = {-4, 0, 4}, x10[3] = {10, 0, 0}, zm8[3] = {0, 0, -8}, x8[3] = {8, 0, 0};
    const double yb = 2, k = (LIGHT_C[1] - 0.5) / (LIGHT_C[1] - yb); /* the bar's shadow on the plate, scaled */
    const int occ[2] = {TOP, FRONT};
    double p_edge[3], p_shadow[3], worst = 0;
    kit_camera cam;
    kit_image im = {0};
    int n = 0;
    (void)state;
    kit_begin_down(&sc, W, W, 1, 0, 6, 1, right);
    kit_light(&sc, "key", ZA_LIGHT_POINT, LIGHT_C[0], LIGHT_C[1], LIGHT_C[2]);
    kit_camera_of(&sc, &cam);
    /* image rows run along +z: the plate ends at 0.9 of row SLIVER_ROW, the
     * bar's shadow at 0.55 of it */
    kit_hit_y(&cam, W / 2, SLIVER_ROW + 0.9, 0.5, p_edge);
    kit_hit_y(&cam, W / 2, SLIVER_ROW + 0.55, 0.5, p_shadow);
    {
        const double o_plate[3] = {-3, 0.5, p_edge[2]}, zp[3] = {0, 0, -1 - p_edge[2]};
        const double zb = LIGHT_C[2] + (p_shadow[2] - LIGHT_C[2]) / k;
        const double o_bar[3] = {-3, yb, zb}, zr[3] = {0, 0, -2.8 - zb};
        set_face(&faces[FLOOR], o_floor, x10, zm8);
        set_face(&faces[TOP], o_plate, x8, zp);
        set_face(&faces[FRONT], o_bar, x8, zr);
    }
    add_face(&faces[FLOOR], grey);
    add_face(&faces[TOP], blue);
    add_face(&faces[FRONT], blue);
    assert_int_equal(kit_render(&sc, ZA_SHADOW_SOFT, &im), ZA_OK);
    for (int x = 0; x < W; x++) {
        double t = 0;
        for (int r = 0; r < SLIVER_SUB; r++) {
            double d[3], p[3], lt[3], best = 1e30;
            int bf = -1, open = 1;
            kit_ray(&cam, x + 0.5, SLIVER_ROW + (r + 0.5) / SLIVER_SUB, d);
            for (int f = 0; f < 3; f++) {
                int fi = f ? occ[f - 1] : FLOOR;
                double h = hit(&faces[fi], cam.o, d, 1e-9, 1e30);
                if (h > 0 && h < best)
                    best = h, bf = fi;
            }
            assert_true(bf >= 0);
            for (int j = 0; j < 3; j++)
                p[j] = cam.o[j] + best * d[j], lt[j] = LIGHT_C[j] - p[j];
            for (int f = 0; f < 2 && open; f++)
                open = occ[f] == bf || hit(&faces[occ[f]], p, lt, 1e-9, 1) < 0;
            t += (double)open / SLIVER_SUB; /* every face faces the light */
        }
        assert_true(t > 0.3 && t < 0.4); /* the band, as built */
        worst = fmax(worst, fabs(kit_vis(&im, 0, x, SLIVER_ROW) - t));
        n++;
    }
    kit_free(&im);
    printf("sliver: %d edge pixels, |vis error| at most %.3f\n", n, worst);
    assert_true(worst <= SLIVER_ERR);
}

typedef struct {
    za_light_kind kind;
    const char *what;
} light_case;

static void test_light(void **state)
{
    const light_case *c = *state;
    check_light(c->kind, c->what);
}

int main(void)
{
    static light_case cases[] = {
        {ZA_LIGHT_POINT, "point"}, {ZA_LIGHT_SPHERE, "sphere"}, {ZA_LIGHT_RECT, "rect"}, {ZA_LIGHT_SEGMENT, "segment"}};
    const struct CMUnitTest tests[] = {
        {"point", test_light, NULL, NULL, &cases[0]},
        {"sphere", test_light, NULL, NULL, &cases[1]},
        {"rect", test_light, NULL, NULL, &cases[2]},
        {"segment", test_light, NULL, NULL, &cases[3]},
        cmocka_unit_test(test_sliver),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
