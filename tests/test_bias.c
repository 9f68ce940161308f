/* test_bias.c - the shadow bias, measured on a scene built for it against a
 * ray-cast ground truth (Fossum TR-86-23, sections 1.1-1.2: no
 * self-shadowing near the terminator, and no loss of the shadow a nearby
 * object casts).
 *
 * The scene (scene units; every control point is exact in Q16.16, so the
 * truth sees the very surfaces the renderer is given):
 *   - a floor, y = 0 over [-9, 9]^2 (one bilinear patch), lit at 23 to 67
 *     degrees from its normal;
 *   - a dome, the paraboloid y = 2.25 - 0.25 r^2 about (-4, 0, 3): one
 *     bicubic patch over the square of half-side 3, exact (its height is a
 *     quadratic in u plus a quadratic in v); it meets the floor on the circle
 *     r = 3 and the square's corners run under the floor.  Its normals lean
 *     up to 56 degrees, so the light meets it at every angle from about 0 to
 *     90 degrees (its terminator);
 *   - a box, 1.5 on each side, standing on the floor at x in [2, 3.5],
 *     z in [-4, -2.5] (five bilinear patches, no bottom), faces lit at 37 to
 *     79 degrees;
 *   - a card, a single patch of no thickness standing on the floor at
 *     x = 4.5, z in [0, 3], 1.5 high, lit at 39 degrees: behind it the floor's
 *     depth from the light starts equal to the card's, so its contact shadow
 *     is the one a bias can eat (behind the box the light's buffer holds the
 *     box's front, 1.5 away);
 *   - one point light at (-14, 12, -8); the camera at (6, 12, 15), 50 degrees,
 *     512 x 512, sees the dome's lit side and terminator, the near floor at
 *     up to 67 degrees, and the shadowed sides of the box and the card.
 *
 * The truth, per pixel, in double: the surface the eye ray through the pixel
 * centre hits first, its exact normal (turned to the eye, as the renderer's
 * two-sided shading does), cos(theta) = N.L, and whether the segment to the
 * light is blocked by another object (each object is convex: it cannot
 * shadow its own points that face the light).  A pixel is "clean" when
 *   - every sample of a 5 x 5 grid over +-1.5 pixels sees the same surface in
 *     the same lit state (a piece reaching the pixel has its centre within
 *     1.5 pixels: no silhouette, seam or shadow edge mixes in), and the next
 *     surface behind each sample is more than twice the eye pass's
 *     same-surface tolerance away (see compute_truth);
 *   - the rays from the light through a 5 x 5 grid over +-1.5 light texels
 *     around the point land on the same surface in the same lit state (or
 *     past its silhouette on something farther): no shadow edge within the
 *     2 x 2 texels the percentage-closer test reads,
 * so the figures measure the bias, not the resolution of edges.  The eye
 * pass takes a piece for the surface already in a pixel when their depths
 * differ by no more than the piece's own tolerance (its depth slope over 4
 * pixels, capped at 1/4 of the range, + 1/4096 of the range); a hidden
 * surface seen nearly edge-on has a large one and blends into the visible
 * surface in front of it (the "Known limit" in src/eye_pass.h).  With the
 * dome's corners running under the floor, that happens on the floor just
 * outside the dome's base, 5 to 11 pixels from it, where the dome beneath
 * is met at a grazing angle: such pixels resolve to vis 0.5 (half floor, lit,
 * half dome, in the floor's shadow), which is not self-shadowing.  So the
 * depth test above takes the larger of the two surfaces' tolerances.
 *
 * Measured from the resolved vis channel, on clean pixels of coverage 1:
 *   acne:    truly lit pixels facing the light, cos(theta) > 0.1 (theta <
 *            84.3 degrees, inside the tan cut-off of 86.4), with vis < 0.5
 *            (and, for the record, with vis < 0.9);
 *   hidden-surface blend (printed): the same count on the pixels only the
 *            hidden surface's tolerance excludes (clean by every other
 *            test), out of the truly lit facing ones among them: the eye
 *            pass's blend, plus any acne of the mode there;
 *   contact: of the floor pixels truly shadowed by the box, or by the card,
 *            within 0.75 (half their height) of the base, the fraction with
 *            vis < 0.5;
 * and, with the shadow test itself on exact floor points, without
 * exclusions, the lit gap between the card's (the box's) base and the
 * rendered shadow, in scene units and in light texels ("peter-panning").
 *
 * Asserted: tan has no acne, keeps >= 90% of both contact shadows and leaves
 * a gap of at most 1.5 light texels (what the exclusion around the card's
 * base, where the floor's truth changes, leaves out hides nothing else);
 * const shows acne or keeps less contact shadow, and still shows acne at
 * theta > 70 degrees (the exclusions do not blind the measure); what the
 * hidden surface's tolerance alone excludes is under 2% of the clean lit
 * facing pixels.  All figures are printed.
 * ZA_BIAS_DUMP=DIR writes DIR/bias_truth.ppm (lit white, shadowed grey,
 * excluded purple, excluded by the hidden surface's tolerance alone orange,
 * contact bands blue) and DIR/bias_{tan,const}_{rgb,vis}.ppm (vis: acne red,
 * hidden-surface blend magenta, contact shadow kept blue, lost yellow).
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

#include "light.h"
#include "zalpha.h"

#define W 512
#define H 512
#define Q(x) ((za_q16)floor((x) * 65536.0 + 0.5)) /* nearest: the thirds come out exact */

/* ------------------------------------------------------------ the scene */

#define FLOOR_HALF 9.0
#define DOME_X (-4.0)
#define DOME_Z 3.0
#define DOME_HALF 3.0 /* half-side of the patch's square */
#define DOME_H 2.25
#define DOME_A 0.25 /* y = DOME_H - DOME_A r^2: meets the floor at r = 3 */
#define BOX_X0 2.0
#define BOX_Z0 (-4.0)
#define BOX_S 1.5 /* side and height */
#define CARD_X 4.5 /* a card standing on the floor: x = 4.5, z in [0, 3], y in [0, 1.5] */
#define CARD_Z0 0.0
#define CARD_Z1 3.0
#define CARD_H 1.5
#define LIGHT_X (-14.0)
#define LIGHT_Y 12.0
#define LIGHT_Z (-8.0)

#define COS_FACING 0.1     /* acne counts only where N.L > this */
#define CONTACT_BAND 0.75 /* half the box's and the card's height */
#define CONTACT_KEEP 0.90  /* asserted for tan */
#define VIS_HALF 16384     /* vis < 0.5 is "shadowed" */
#define BLEND_EXCL_MAX 0.02 /* of the clean lit facing pixels */

static za_scene sc;

static za_vec3 v3(double x, double y, double z)
{
    za_vec3 v = {Q(x), Q(y), Q(z)};
    return v;
}

/* A flat patch: the bilinear map of four corners, as a bicubic Bezier
 * (control points at thirds).  a at (u, v) = (0, 0), b at (1, 0), c at
 * (0, 1), d at (1, 1). */
static void add_quad(const double a[3], const double b[3], const double c[3], const double d[3])
{
    za_patch *p = &sc.patches[sc.n_patches++];
    p->basis = ZA_BASIS_BEZIER;
    p->kd = v3(0.8, 0.8, 0.8);
    for (int r = 0; r < 4; r++)
        for (int col = 0; col < 4; col++) {
            double u = col / 3.0, v = r / 3.0, q[3];
            for (int k = 0; k < 3; k++)
                q[k] = (1 - u) * (1 - v) * a[k] + u * (1 - v) * b[k] + (1 - u) * v * c[k] + u * v * d[k];
            p->cp[r * 4 + col] = v3(q[0], q[1], q[2]);
        }
}

static void build_scene(void)
{
    static const double sq[4] = {-1, -1.0 / 3, 1.0 / 3, 1}; /* x(u) / half at the controls */
    /* Bezier control values of s(u)^2, s = 2u - 1: the quadratic's are
     * (1, -1, 1), degree-elevated (1, -1/3, -1/3, 1). */
    static const double sq2[4] = {1, -1.0 / 3, -1.0 / 3, 1};
    const double F = FLOOR_HALF, x0 = BOX_X0, x1 = BOX_X0 + BOX_S, z0 = BOX_Z0, z1 = BOX_Z0 + BOX_S,
                 h = BOX_S;
    za_patch *dome;
    memset(&sc, 0, sizeof sc);
    sc.width = W;
    sc.height = H;
    sc.has_camera = 1;
    sc.eye = v3(6, 12, 15);
    sc.look = v3(-1, 0, -1);
    sc.up = v3(0, 1, 0);
    sc.fov_deg = Q(50);
    sc.ambient = v3(0.05, 0.05, 0.05);
    sc.n_lights = 1;
    strcpy(sc.lights[0].name, "key");
    sc.lights[0].kind = ZA_LIGHT_POINT;
    sc.lights[0].pos = v3(LIGHT_X, LIGHT_Y, LIGHT_Z);
    sc.lights[0].color = v3(1, 1, 1);
    sc.lights[0].intensity = Q(1);

    {
        const double a[3] = {-F, 0, -F}, b[3] = {F, 0, -F}, c[3] = {-F, 0, F}, d[3] = {F, 0, F};
        add_quad(a, b, c, d);
    }
    dome = &sc.patches[sc.n_patches++];
    dome->basis = ZA_BASIS_BEZIER;
    dome->kd = v3(0.8, 0.8, 0.8);
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            double hs = DOME_HALF * DOME_HALF * DOME_A;
            dome->cp[r * 4 + c] = v3(DOME_X + DOME_HALF * sq[c], DOME_H - hs * (sq2[c] + sq2[r]),
                                     DOME_Z + DOME_HALF * sq[r]);
        }
    {
        const double a[3] = {CARD_X, 0, CARD_Z0}, b[3] = {CARD_X, 0, CARD_Z1}, c[3] = {CARD_X, CARD_H, CARD_Z0},
                     d[3] = {CARD_X, CARD_H, CARD_Z1};
        add_quad(a, b, c, d);
    }
    { /* the box: top, -x, +x, -z, +z */
        const double t00[3] = {x0, h, z0}, t10[3] = {x1, h, z0}, t01[3] = {x0, h, z1}, t11[3] = {x1, h, z1};
        const double b00[3] = {x0, 0, z0}, b10[3] = {x1, 0, z0}, b01[3] = {x0, 0, z1}, b11[3] = {x1, 0, z1};
        add_quad(t00, t10, t01, t11);
        add_quad(b00, b01, t00, t01);
        add_quad(b10, b11, t10, t11);
        add_quad(b00, b10, t00, t10);
        add_quad(b01, b11, t01, t11);
    }
}

/* ------------------------------------------------------------ the truth */

enum { OBJ_NONE = -1, OBJ_FLOOR, OBJ_DOME, OBJ_CARD, OBJ_BOX, N_OBJ };
/* Surfaces: 0 floor, 1 dome, 2 card, 3..7 box top, -x, +x, -z, +z. */
#define SURF_NONE (-1)
#define SURF_BOX 3
#define SURF_OBJ(s) ((s) >= SURF_BOX ? OBJ_BOX : (s))

typedef struct {
    double x, y, z;
} dvec;

static dvec dv(double x, double y, double z)
{
    dvec r = {x, y, z};
    return r;
}
static dvec add(dvec a, dvec b) { return dv(a.x + b.x, a.y + b.y, a.z + b.z); }
static dvec sub(dvec a, dvec b) { return dv(a.x - b.x, a.y - b.y, a.z - b.z); }
static dvec scl(dvec a, double s) { return dv(a.x * s, a.y * s, a.z * s); }
static double dot(dvec a, dvec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static dvec crs(dvec a, dvec b)
{
    return dv(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static dvec unit(dvec a) { return scl(a, 1 / sqrt(dot(a, a))); }

static const dvec light = {LIGHT_X, LIGHT_Y, LIGHT_Z};

/* First hit of o + t d with t in (tmin, tmax) on object obj; returns t or
 * -1, and the surface. */
static double hit_obj(int obj, dvec o, dvec d, double tmin, double tmax, int *surf)
{
    if (obj == OBJ_FLOOR) {
        double t;
        dvec p;
        if (d.y == 0)
            return -1;
        t = -o.y / d.y;
        p = add(o, scl(d, t));
        if (t <= tmin || t >= tmax || fabs(p.x) > FLOOR_HALF || fabs(p.z) > FLOOR_HALF)
            return -1;
        *surf = 0;
        return t;
    }
    if (obj == OBJ_DOME) {
        /* y - H + A((x - X)^2 + (z - Z)^2) = 0 */
        double ox = o.x - DOME_X, oz = o.z - DOME_Z;
        double qa = DOME_A * (d.x * d.x + d.z * d.z);
        double qb = d.y + 2 * DOME_A * (ox * d.x + oz * d.z);
        double qc = o.y - DOME_H + DOME_A * (ox * ox + oz * oz);
        double ts[2];
        int n = 0;
        if (qa < 1e-15) {
            if (qb != 0)
                ts[n++] = -qc / qb;
        } else {
            double disc = qb * qb - 4 * qa * qc;
            if (disc >= 0) {
                double sq = sqrt(disc);
                /* stable roots */
                double qq = -0.5 * (qb + (qb >= 0 ? sq : -sq));
                double r0 = qq / qa, r1 = qq != 0 ? qc / qq : r0;
                ts[n++] = r0 < r1 ? r0 : r1;
                ts[n++] = r0 < r1 ? r1 : r0;
            }
        }
        for (int i = 0; i < n; i++) {
            dvec p = add(o, scl(d, ts[i]));
            if (ts[i] > tmin && ts[i] < tmax && fabs(p.x - DOME_X) <= DOME_HALF &&
                fabs(p.z - DOME_Z) <= DOME_HALF) {
                *surf = 1;
                return ts[i];
            }
        }
        return -1;
    }
    if (obj == OBJ_CARD) {
        double t;
        dvec p;
        if (d.x == 0)
            return -1;
        t = (CARD_X - o.x) / d.x;
        p = add(o, scl(d, t));
        if (t <= tmin || t >= tmax || p.y < 0 || p.y > CARD_H || p.z < CARD_Z0 || p.z > CARD_Z1)
            return -1;
        *surf = 2;
        return t;
    }
    { /* box [x0, x1] x [0, h] x [z0, z1], entered through a side or the top
       * (or, for a ray starting inside, left through one) */
        double lo[3] = {BOX_X0, 0, BOX_Z0}, hi[3] = {BOX_X0 + BOX_S, BOX_S, BOX_Z0 + BOX_S};
        double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z}, t0 = -1e300, t1 = 1e300;
        int axis = -1, neg = 0, axis1 = -1, pos1 = 0;
        static const int face[3][2] = {{4, 5}, {-1, 3}, {6, 7}}; /* [axis][entered at hi?] */
        for (int k = 0; k < 3; k++) {
            double a, b;
            if (dd[k] == 0) {
                if (oo[k] < lo[k] || oo[k] > hi[k])
                    return -1;
                continue;
            }
            a = (lo[k] - oo[k]) / dd[k];
            b = (hi[k] - oo[k]) / dd[k];
            if (a > b) {
                double t = a;
                a = b;
                b = t;
            }
            if (a > t0) {
                t0 = a;
                axis = k;
                neg = dd[k] < 0; /* entering through the hi face */
            }
            if (b < t1) {
                t1 = b;
                axis1 = k;
                pos1 = dd[k] > 0; /* leaving through the hi face */
            }
        }
        if (axis < 0 || t0 > t1)
            return -1;
        if (t0 <= tmin) {
            if (t1 <= tmin || t1 >= tmax || face[axis1][pos1] < 0)
                return -1;
            *surf = face[axis1][pos1];
            return t1;
        }
        if (t0 >= tmax)
            return -1;
        if (face[axis][neg] < 0)
            return -1; /* through the (absent) bottom */
        *surf = face[axis][neg];
        return t0;
    }
}

static double hit_any(dvec o, dvec d, double tmin, double tmax, int skip_obj, int *surf)
{
    double best = -1;
    *surf = SURF_NONE;
    for (int obj = 0; obj < N_OBJ; obj++) {
        int s;
        double t;
        if (obj == skip_obj)
            continue;
        t = hit_obj(obj, o, d, tmin, tmax, &s);
        if (t > 0 && (best < 0 || t < best)) {
            best = t;
            *surf = s;
        }
    }
    return best;
}

static dvec eye_pos;

/* Unit normal of surface s at p, turned towards the eye as the renderer's
 * two-sided shading does (only the card is ever seen from both sides). */
static dvec normal_at(int s, dvec p)
{
    dvec n;
    switch (s) {
    case 0: n = dv(0, 1, 0); break;
    case 1: n = unit(dv(2 * DOME_A * (p.x - DOME_X), 1, 2 * DOME_A * (p.z - DOME_Z))); break;
    case 2: n = dv(1, 0, 0); break;
    case 3: n = dv(0, 1, 0); break;
    case 4: n = dv(-1, 0, 0); break;
    case 5: n = dv(1, 0, 0); break;
    case 6: n = dv(0, 0, -1); break;
    default: n = dv(0, 0, 1); break;
    }
    return dot(n, sub(eye_pos, p)) < 0 ? scl(n, -1) : n;
}

static double cos_nl(int s, dvec p) { return dot(normal_at(s, p), unit(sub(light, p))); }

/* Lit state of p on surface s: faces the light and no other object blocks
 * the segment; *blocker gets the blocking object. */
static int lit_at(int s, dvec p, int *blocker)
{
    int bs;
    double t;
    *blocker = OBJ_NONE;
    if (cos_nl(s, p) <= 0)
        return 0;
    t = hit_any(p, sub(light, p), 1e-9, 1 - 1e-9, SURF_OBJ(s), &bs);
    if (t > 0) {
        *blocker = SURF_OBJ(bs);
        return 0;
    }
    return 1;
}

typedef struct {
    dvec eye, right, up, fwd;
    double focal;
} dcam;

static dcam cam;

static void cam_setup(void)
{
    dvec e = dv(sc.eye.x / 65536.0, sc.eye.y / 65536.0, sc.eye.z / 65536.0);
    dvec l = dv(sc.look.x / 65536.0, sc.look.y / 65536.0, sc.look.z / 65536.0);
    dvec u = dv(sc.up.x / 65536.0, sc.up.y / 65536.0, sc.up.z / 65536.0);
    cam.eye = e;
    eye_pos = e;
    cam.fwd = unit(sub(l, e));
    cam.right = unit(crs(cam.fwd, u));
    cam.up = crs(cam.right, cam.fwd);
    cam.focal = (H / 2.0) / tan(sc.fov_deg / 65536.0 / 2 * 3.14159265358979323846 / 180);
}

/* Depth slope on screen, |dw/dx| + |dw/dy| per pixel, of the tangent plane
 * of surface s at p = eye + t d (t: depth along the view axis); capped at
 * 1e300 when the ray grazes it. */
static double depth_slope(int s, dvec p, dvec d, double t)
{
    dvec n = normal_at(s, p);
    double nd = fabs(dot(n, d)), g = t * (fabs(dot(n, cam.right)) + fabs(dot(n, cam.up))) / cam.focal;
    return g < 1e300 * nd ? g / nd : 1e300;
}

/* The surface seen at image position (px, py) (pixel units, centres at
 * +0.5), its point and lit state; depth (along the view axis) of the first
 * and of the next surface behind it (1e300 when none), and that next
 * surface's depth slope (depth_slope; 0 when none). */
static int trace_eye(double px, double py, dvec *p, int *lit, int *blocker, double *z1, double *z2, double *g2)
{
    dvec d = add(cam.fwd, add(scl(cam.right, (px - W / 2.0) / cam.focal), scl(cam.up, -(py - H / 2.0) / cam.focal)));
    int s, s2;
    double t = hit_any(cam.eye, d, 1e-9, 1e300, OBJ_NONE, &s), t2;
    if (t < 0)
        return SURF_NONE;
    *p = add(cam.eye, scl(d, t));
    *lit = lit_at(s, *p, blocker);
    *z1 = t; /* d has unit length along the view axis */
    t2 = hit_any(cam.eye, d, t * (1 + 1e-9) + 1e-9, 1e300, OBJ_NONE, &s2);
    *z2 = t2 < 0 ? 1e300 : t2;
    *g2 = t2 < 0 ? 0 : depth_slope(s2, add(cam.eye, scl(d, t2)), d, t2);
    return s;
}

/* The eye view's depth range, as the renderer fits it (control points). */
static double eye_depth_range(void)
{
    double lo = 1e300, hi = -1e300;
    for (int i = 0; i < sc.n_patches; i++)
        for (int k = 0; k < 16; k++) {
            const za_vec3 *c = &sc.patches[i].cp[k];
            double w = dot(sub(dv(c->x / 65536.0, c->y / 65536.0, c->z / 65536.0), cam.eye), cam.fwd);
            lo = w < lo ? w : lo;
            hi = w > hi ? w : hi;
        }
    return hi - lo;
}

/* The light's view, as the renderer fitted it (for the texel size). */
static dvec lax[3];
static double lfocal;

static void light_setup(void)
{
    const za_view *v = &za_frame_light(0)->buf.view;
    for (int i = 0; i < 3; i++)
        lax[i] = dv(v->axis[i][0] / 1073741824.0, v->axis[i][1] / 1073741824.0, v->axis[i][2] / 1073741824.0);
    lfocal = (double)v->focal_q16 / 65536.0;
}

/* Same state as p (surface s, lit) for the light rays through +-1.5 texels
 * around p: each lands on surface s (the floor, the dome, the card: the
 * first hit of that object from the light; a box face: its plane within the
 * face) in the same lit state. */
static int light_stable(int s, dvec p, int lit)
{
    double w = dot(sub(p, light), lax[2]), tex = w / lfocal;
    for (int j = -2; j <= 2; j++)
        for (int i = -2; i <= 2; i++) {
            dvec q = add(p, add(scl(lax[0], 0.75 * i * tex), scl(lax[1], 0.75 * j * tex)));
            dvec d = sub(q, light);
            int hs, b;
            double t;
            if (s >= SURF_BOX) {
                dvec n = normal_at(s, p), r;
                double den = dot(n, d);
                t = den != 0 ? dot(n, sub(p, light)) / den : -1;
                r = add(light, scl(d, t));
                if (t < 0 || r.x < BOX_X0 - 1e-9 || r.x > BOX_X0 + BOX_S + 1e-9 || r.y < -1e-9 ||
                    r.y > BOX_S + 1e-9 || r.z < BOX_Z0 - 1e-9 || r.z > BOX_Z0 + BOX_S + 1e-9)
                    t = -1;
                hs = s;
            } else {
                t = hit_obj(s, light, d, 1e-9, 1e300, &hs);
            }
            if (t < 0) {
                /* off the surface (past its silhouette from the light):
                 * harmless unless what the texel sees is nearer the light */
                int os;
                double to = hit_any(light, d, 1e-9, 1e300, OBJ_NONE, &os);
                if (to > 0 && dot(scl(d, to), lax[2]) < w)
                    return 0;
                continue;
            }
            if (lit_at(hs, add(light, scl(d, t)), &b) != lit)
                return 0;
        }
    return 1;
}

/* Per pixel. */
enum { CLS_OUT = 0, CLS_LIT, CLS_SHADOW };
enum { CONTACT_NONE = 0, CONTACT_BOX, CONTACT_CARD, N_CONTACT };
static signed char t_surf[H][W];
static unsigned char t_clean[H][W], t_state[H][W], t_facing[H][W], t_contact[H][W];
static unsigned char t_blend[H][W]; /* clean but for the hidden surface's tolerance */
static float t_cos[H][W], t_dist[H][W]; /* dist: floor pixels, to the blocker's base */

/* Horizontal distance from floor point p to the base of object obj (the
 * box's footprint, the card's bottom edge). */
static double base_dist(int obj, dvec p)
{
    double dx, dz;
    if (obj == OBJ_BOX) {
        dx = p.x < BOX_X0 ? BOX_X0 - p.x : p.x > BOX_X0 + BOX_S ? p.x - BOX_X0 - BOX_S : 0;
        dz = p.z < BOX_Z0 ? BOX_Z0 - p.z : p.z > BOX_Z0 + BOX_S ? p.z - BOX_Z0 - BOX_S : 0;
    } else {
        dx = p.x - CARD_X;
        dz = p.z < CARD_Z0 ? CARD_Z0 - p.z : p.z > CARD_Z1 ? p.z - CARD_Z1 : 0;
    }
    return sqrt(dx * dx + dz * dz);
}

static void compute_truth(void)
{
    double range;
    cam_setup();
    light_setup();
    range = eye_depth_range();
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            dvec p, q;
            double z[5][5], z2[5][5], g2[5][5], tol, gx, gy;
            int lit, blocker, s = trace_eye(x + 0.5, y + 0.5, &p, &lit, &blocker, &z[2][2], &z2[2][2], &g2[2][2]);
            int clean = s != SURF_NONE, hidden = 0;
            t_surf[y][x] = (signed char)s;
            t_clean[y][x] = 0;
            t_blend[y][x] = 0;
            t_contact[y][x] = 0;
            if (s == SURF_NONE)
                continue;
            for (int j = -2; j <= 2 && clean; j++)
                for (int i = -2; i <= 2 && clean; i++) {
                    int l2, b2;
                    if (trace_eye(x + 0.5 + 0.75 * i, y + 0.5 + 0.75 * j, &q, &l2, &b2, &z[j + 2][i + 2],
                                  &z2[j + 2][i + 2], &g2[j + 2][i + 2]) != s ||
                        l2 != lit)
                        clean = 0;
                }
            if (clean) {
                /* The eye pass takes a piece within its same-surface
                 * tolerance (its depth slope over 4 pixels, capped at 1/4 of
                 * the range, + 1/4096 of the range) of a pixel's surface for
                 * that surface: a hidden surface that close behind (at a
                 * shared edge, or met at a grazing angle) mixes into the
                 * pixel.  Such pixels measure the eye pass, not the bias:
                 * twice the seen surface's tolerance, and twice the hidden
                 * one's, must separate the two (hidden: only the latter
                 * fails). */
                gx = fabs(z[2][3] - z[2][1]) / 1.5;
                gy = fabs(z[3][2] - z[1][2]) / 1.5;
                tol = 2 * (4 * (gx + gy) + range / 4096);
                for (int j = 0; j < 5; j++)
                    for (int i = 0; i < 5; i++) {
                        double g = 4 * g2[j][i] < range / 4 ? 4 * g2[j][i] : range / 4;
                        if (z2[j][i] - z[j][i] <= tol)
                            clean = 0;
                        else if (z2[j][i] - z[j][i] <= 2 * (g + range / 4096))
                            hidden = 1;
                    }
            }
            t_cos[y][x] = (float)cos_nl(s, p);
            t_state[y][x] = lit ? CLS_LIT : CLS_SHADOW;
            t_facing[y][x] = t_cos[y][x] > COS_FACING;
            if (clean && t_cos[y][x] > 0)
                clean = light_stable(s, p, lit);
            t_blend[y][x] = (unsigned char)(clean && hidden);
            clean = clean && !hidden;
            t_clean[y][x] = (unsigned char)clean;
            t_dist[y][x] = -1;
            if (s == 0 && !lit && (blocker == OBJ_BOX || blocker == OBJ_CARD)) {
                t_dist[y][x] = (float)base_dist(blocker, p);
                if (clean && t_dist[y][x] < CONTACT_BAND)
                    t_contact[y][x] = blocker == OBJ_BOX ? CONTACT_BOX : CONTACT_CARD;
            }
        }
}

/* ------------------------------------------------------------ rendering */

static za_q1_15 r_a[H][W], r_vis[H][W];
static za_q3_13 r_rgb[H][W][3];

static int sink(void *ctx, const za_scanline *l)
{
    (void)ctx;
    for (int x = 0; x < l->width; x++) {
        r_a[l->y][x] = l->a[x];
        r_vis[l->y][x] = l->vis[0][x];
        r_rgb[l->y][x][0] = l->r[x];
        r_rgb[l->y][x][1] = l->g[x];
        r_rgb[l->y][x][2] = l->b[x];
    }
    return 0;
}

static void render(za_bias_mode mode)
{
    za_options o;
    za_options_default(&o);
    o.shadow = ZA_SHADOW_FOSSUM; /* a point light's depth map and its bias */
    o.bias = mode;
    assert_int_equal(za_render(&sc, &o, NULL, NULL, NULL), ZA_OK);
    assert_int_equal(za_resolve(sink, NULL), ZA_OK);
}

typedef struct {
    int lit_n, acne, acne_grazing;          /* clean lit facing pixels; acne; acne at theta > 70 deg */
    int darkened;                           /* of those, vis < 0.9: partial self-shadowing */
    int shadow_n, shadow_kept;              /* clean truly shadowed pixels (facing or not) */
    int contact_n[N_CONTACT], contact_kept[N_CONTACT];
    double acne_min_theta;                  /* smallest theta with acne, degrees */
    double lost_max[N_CONTACT];             /* farthest lost contact pixel from the base */
    double lit_min_vis;                     /* lowest vis on a clean lit facing pixel */
    int blend_n, blend;                     /* lit facing pixels t_blend excludes; of those, vis < 0.5 */
} figures;

static figures measure(void)
{
    figures f;
    memset(&f, 0, sizeof f);
    f.acne_min_theta = 90;
    f.lit_min_vis = 1;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int shadowed = r_vis[y][x] < VIS_HALF;
            if (t_blend[y][x] && r_a[y][x] == ZA_Q1_15_ONE && t_state[y][x] == CLS_LIT && t_facing[y][x]) {
                f.blend_n++;
                f.blend += shadowed;
            }
            if (!t_clean[y][x] || r_a[y][x] != ZA_Q1_15_ONE)
                continue;
            if (t_state[y][x] == CLS_LIT && t_facing[y][x]) {
                double th = acos(t_cos[y][x]) * 180 / 3.14159265358979323846;
                f.lit_n++;
                if (r_vis[y][x] / 32768.0 < f.lit_min_vis)
                    f.lit_min_vis = r_vis[y][x] / 32768.0;
                f.darkened += r_vis[y][x] < 29491; /* 0.9 */
                if (shadowed) {
                    f.acne++;
                    f.acne_grazing += th > 70;
                    if (th < f.acne_min_theta)
                        f.acne_min_theta = th;
                }
            }
            if (t_state[y][x] == CLS_SHADOW) {
                f.shadow_n++;
                f.shadow_kept += shadowed;
            }
            if (t_contact[y][x]) {
                int c = t_contact[y][x];
                f.contact_n[c]++;
                f.contact_kept[c] += shadowed;
                if (!shadowed && t_dist[y][x] > f.lost_max[c])
                    f.lost_max[c] = t_dist[y][x];
            }
        }
    return f;
}

static double pct(int a, int b) { return b ? 100.0 * a / b : 0.0; }

static void print_figures(const char *name, const figures *f)
{
    static const char *what[N_CONTACT] = {"", "box", "card"};
    printf("bias %-5s: acne %d of %d clean lit pixels facing the light (%d at theta > 70 deg, first at %.1f deg; "
           "%d with vis < 0.9; lowest vis %.3f); shadow kept %d of %d (%.1f%%)\n",
           name, f->acne, f->lit_n, f->acne_grazing, f->acne ? f->acne_min_theta : 0.0, f->darkened, f->lit_min_vis,
           f->shadow_kept, f->shadow_n, pct(f->shadow_kept, f->shadow_n));
    printf("bias %-5s: hidden-surface blend (excluded above): vis < 0.5 on %d of the %d truly lit pixels facing "
           "the light where a hidden surface lies within its own tolerance (%.1f%%)\n",
           name, f->blend, f->blend_n, pct(f->blend, f->blend_n));
    for (int c = CONTACT_BOX; c < N_CONTACT; c++)
        printf("bias %-5s: contact shadow of the %-4s kept %d of %d (%.1f%%), lost up to %.3f from the base\n", name,
               what[c], f->contact_kept[c], f->contact_n[c], pct(f->contact_kept[c], f->contact_n[c]),
               f->lost_max[c]);
}

/* ------------------------------------------------------------ the probe */

/* The lit gap a bias leaves at a contact line, probed with the shadow test
 * itself on exact floor points (no eye pass, no exclusions): from the base
 * point b away from the light (horizontally), the distance to the first
 * sample with vis < 0.5, in scene units (the whole truly shadowed run when
 * none is); *tex gets the same gap in texels of the light's image. */
static double probe_gap(dvec b, za_bias_mode mode, double *tex)
{
    dvec n = unit(dv(b.x - light.x, 0, b.z - light.z));
    double gap = 0;
    for (double d = 0.001; d < 4; d += 0.002) {
        dvec q = add(b, scl(n, d));
        za_vec3 p = v3(q.x, q.y, q.z);
        double c = unit(sub(light, q)).y;
        int blocker;
        gap = d - 0.001;
        if (lit_at(0, q, &blocker) || za_shadow_test(&za_frame_light(0)->buf, &p, (za_q2_30)(c * 1073741824.0), mode) < VIS_HALF)
            break;
    }
    {
        dvec q = add(b, scl(n, gap)), e0 = sub(b, light), e1 = sub(q, light);
        double x0 = dot(e0, lax[0]) / dot(e0, lax[2]), y0 = dot(e0, lax[1]) / dot(e0, lax[2]);
        double x1 = dot(e1, lax[0]) / dot(e1, lax[2]), y1 = dot(e1, lax[1]) / dot(e1, lax[2]);
        *tex = lfocal * sqrt((x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0));
    }
    return gap;
}

typedef struct {
    double units, texels;
} gap;

/* The widest gap from three points along the card's base, and from the
 * middles of the box's two shadowed sides (+x and +z). */
static gap probe_card(za_bias_mode mode)
{
    gap g = {0, 0};
    for (int i = 1; i <= 3; i++) {
        double t, u = probe_gap(dv(CARD_X, 0, CARD_Z0 + (CARD_Z1 - CARD_Z0) * i / 4), mode, &t);
        if (t >= g.texels)
            g.units = u, g.texels = t;
    }
    return g;
}

static gap probe_box(za_bias_mode mode)
{
    gap g = {0, 0};
    for (int i = 0; i < 2; i++) {
        double t, u = probe_gap(i ? dv(BOX_X0 + BOX_S / 2, 0, BOX_Z0 + BOX_S) : dv(BOX_X0 + BOX_S, 0, BOX_Z0 + BOX_S / 2),
                                mode, &t);
        if (t >= g.texels)
            g.units = u, g.texels = t;
    }
    return g;
}

/* ------------------------------------------------------------ pictures */

static void dump(const char *name)
{
    const char *dir = getenv("ZA_BIAS_DUMP");
    char path[512];
    FILE *f;
    if (!dir)
        return;
    snprintf(path, sizeof path, "%s/bias_%s_rgb.ppm", dir, name);
    if ((f = fopen(path, "wb")) != NULL) {
        fprintf(f, "P6 %d %d 255\n", W, H);
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++)
                for (int k = 0; k < 3; k++) {
                    double v = r_rgb[y][x][k] / 8192.0;
                    v = v <= 0 ? 0 : v >= 1 ? 1 : pow(v, 1 / 2.2);
                    fputc((int)(v * 255 + 0.5), f);
                }
        fclose(f);
    }
    /* vis in grey; acne in red, lost contact shadow in yellow, kept in blue */
    snprintf(path, sizeof path, "%s/bias_%s_vis.ppm", dir, name);
    if ((f = fopen(path, "wb")) != NULL) {
        fprintf(f, "P6 %d %d 255\n", W, H);
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                int g = (r_vis[y][x] * 255 + 16384) / 32768, c[3] = {g, g, g};
                int ok = t_clean[y][x] && r_a[y][x] == ZA_Q1_15_ONE, sh = r_vis[y][x] < VIS_HALF;
                if (ok && t_state[y][x] == CLS_LIT && t_facing[y][x] && sh)
                    c[0] = 255, c[1] = 0, c[2] = 0;
                else if (t_blend[y][x] && r_a[y][x] == ZA_Q1_15_ONE && t_state[y][x] == CLS_LIT &&
                         t_facing[y][x] && sh)
                    c[0] = 255, c[1] = 0, c[2] = 255;
                else if (ok && t_contact[y][x])
                    c[0] = sh ? 0 : 255, c[1] = sh ? 0 : 255, c[2] = sh ? 255 : 0;
                for (int k = 0; k < 3; k++)
                    fputc(c[k], f);
            }
        fclose(f);
    }
}

static void dump_truth(void)
{
    const char *dir = getenv("ZA_BIAS_DUMP");
    char path[512];
    FILE *f;
    if (!dir)
        return;
    /* lit white, shadowed dark grey, excluded (not clean) purple (orange when
     * only the hidden surface's tolerance excludes it), contact band blue */
    snprintf(path, sizeof path, "%s/bias_truth.ppm", dir);
    if ((f = fopen(path, "wb")) == NULL)
        return;
    fprintf(f, "P6 %d %d 255\n", W, H);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            int c[3] = {0, 0, 0};
            if (t_surf[y][x] != SURF_NONE) {
                if (t_blend[y][x])
                    c[0] = 230, c[1] = 130, c[2] = 30;
                else if (!t_clean[y][x])
                    c[0] = 120, c[1] = 40, c[2] = 120;
                else if (t_contact[y][x])
                    c[0] = 40, c[1] = 80, c[2] = 255;
                else if (t_state[y][x] == CLS_LIT)
                    c[0] = c[1] = c[2] = t_facing[y][x] ? 230 : 150;
                else
                    c[0] = c[1] = c[2] = 60;
            }
            for (int k = 0; k < 3; k++)
                fputc(c[k], f);
        }
    fclose(f);
}

/* ------------------------------------------------------------ the tests */

static figures fig_tan, fig_const;
static gap card_tan, card_const, box_tan, box_const;

/* Render both modes once; the truth needs the light's view, so it follows
 * the first render.  (The light's depth buffer does not depend on the bias
 * mode, so the probes may run after either render.) */
static void measure_both(void)
{
    static int done;
    if (done)
        return;
    build_scene();
    render(ZA_BIAS_TAN);
    compute_truth();
    dump_truth();
    fig_tan = measure();
    dump("tan");
    card_tan = probe_card(ZA_BIAS_TAN);
    box_tan = probe_box(ZA_BIAS_TAN);
    render(ZA_BIAS_CONST);
    fig_const = measure();
    dump("const");
    card_const = probe_card(ZA_BIAS_CONST);
    box_const = probe_box(ZA_BIAS_CONST);
    done = 1;
}

static void print_gaps(const char *name, const gap *card, const gap *box)
{
    printf("bias %-5s: probed lit gap at the base (no exclusions): card %.3f units = %.2f light texels, "
           "box %.3f units = %.2f light texels\n",
           name, card->units, card->texels, box->units, box->texels);
}

static void test_scene_is_sensible(void **state)
{
    int n_facing = 0, n_grazing = 0, n_contact[N_CONTACT] = {0, 0, 0};
    double max_theta = 0;
    (void)state;
    measure_both();
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            n_contact[t_contact[y][x]]++;
            if (!t_clean[y][x] || t_state[y][x] != CLS_LIT || !t_facing[y][x])
                continue;
            double th = acos(t_cos[y][x]) * 180 / 3.14159265358979323846;
            n_facing++;
            n_grazing += th > 75;
            if (th > max_theta)
                max_theta = th;
        }
    printf("scene: %d clean lit pixels facing the light, %d at theta > 75 deg (max %.1f); contact bands: "
           "box %d, card %d pixels; light texel %.4f units per unit of depth\n",
           n_facing, n_grazing, max_theta, n_contact[CONTACT_BOX], n_contact[CONTACT_CARD], 1 / lfocal);
    /* the scene exercises what it is built for */
    assert_true(n_facing > 20000);
    assert_true(n_grazing > 200);
    assert_true(max_theta > 80);
    assert_true(n_contact[CONTACT_BOX] > 200);
    assert_true(n_contact[CONTACT_CARD] > 200);
}

static void test_tan(void **state)
{
    (void)state;
    measure_both();
    print_figures("tan", &fig_tan);
    print_gaps("tan", &card_tan, &box_tan);
    assert_int_equal(fig_tan.acne, 0);
    /* the hidden surfaces' exclusion leaves the measure nearly whole */
    assert_true(fig_tan.blend_n < BLEND_EXCL_MAX * fig_tan.lit_n);
    for (int c = CONTACT_BOX; c < N_CONTACT; c++)
        assert_true(fig_tan.contact_kept[c] >= CONTACT_KEEP * fig_tan.contact_n[c]);
    /* what the band leaves out as edge resolution (1.5 light texels around
     * the card's base, where the truth changes) hides no more than that */
    assert_true(card_tan.texels <= 1.5);
    assert_true(box_tan.texels <= 1.5);
}

static void test_const(void **state)
{
    (void)state;
    measure_both();
    print_figures("const", &fig_const);
    print_gaps("const", &card_const, &box_const);
    assert_true(fig_const.acne > 0 ||
                fig_const.contact_kept[CONTACT_BOX] < CONTACT_KEEP * fig_const.contact_n[CONTACT_BOX] ||
                fig_const.contact_kept[CONTACT_CARD] < CONTACT_KEEP * fig_const.contact_n[CONTACT_CARD]);
    /* the exclusions leave the grazing acne of a constant bias in sight */
    assert_true(fig_const.acne_grazing > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_scene_is_sensible),
        cmocka_unit_test(test_tan),
        cmocka_unit_test(test_const),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
