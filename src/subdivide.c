/* subdivide.c - the Catmull split and the walk down to pixel-sized pieces. */
#include "subdivide.h"

/* floor((a + b) / 2) for |a|, |b| <= 2^29 (the sum fits int32): with
 * GCC's sign-extending >> (za_asr32) a vector add and shift. */
static inline int32_t mid(int32_t a, int32_t b)
{
    return za_asr32(a + b, 1);
}

/* de Casteljau at t = 1/2 on four points p[0], p[s], p[2s], p[3s]. */
static inline void split_curve(const int32_t *p, int s, int32_t *lo, int32_t *hi)
{
    int32_t ab = mid(p[0], p[s]), bc = mid(p[s], p[2 * s]), cd = mid(p[2 * s], p[3 * s]);
    int32_t abc = mid(ab, bc), bcd = mid(bc, cd), m = mid(abc, bcd);
    lo[0] = p[0];
    lo[s] = ab;
    lo[2 * s] = abc;
    lo[3 * s] = m;
    hi[0] = m;
    hi[s] = bcd;
    hi[2 * s] = cd;
    hi[3 * s] = p[3 * s];
}

/* Rows at u = 1/2, columns at v = 1/2; inlined into za_split4, where the
 * four curves of a split become vector adds and shifts. */
static inline void split_rows(const int32_t in[16], int32_t lo[16], int32_t hi[16])
{
    for (int r = 0; r < 4; r++)
        split_curve(in + 4 * r, 1, lo + 4 * r, hi + 4 * r);
}

static inline void split_columns(const int32_t in[16], int32_t lo[16], int32_t hi[16])
{
    for (int c = 0; c < 4; c++)
        split_curve(in + c, 4, lo + c, hi + c);
}

void za_split_u(const int32_t in[16], int32_t lo[16], int32_t hi[16]) { split_rows(in, lo, hi); }

void za_split_v(const int32_t in[16], int32_t lo[16], int32_t hi[16]) { split_columns(in, lo, hi); }

void za_split4(const za_hpatch *p, za_hpatch q[4])
{
    for (int k = 0; k < 3; k++) {
        int32_t ul[16], uh[16];
        split_rows(p->c[k], ul, uh);
        split_columns(ul, q[0].c[k], q[2].c[k]);
        split_columns(uh, q[1].c[k], q[3].c[k]);
    }
}

enum { NODE_CULL, NODE_STRADDLE, NODE_BIG, NODE_FITS };

/* The box of the 16 control points' homogeneous coordinates: four lanes
 * of four points each first (vector min / max where the target has them),
 * then the least of those lanes and of their complements (~x reverses the
 * order without overflow: the greatest is ~ the least ~x), paired so one
 * vector min serves both. */
static inline void lanes(const int32_t *c, int32_t l[4], int32_t h[4])
{
    for (int j = 0; j < 4; j++) {
        l[j] = za_min32(za_min32(c[j], c[4 + j]), za_min32(c[8 + j], c[12 + j]));
        h[j] = ~za_max32(za_max32(c[j], c[4 + j]), za_max32(c[8 + j], c[12 + j]));
    }
}

/* m = (min(x0, x2), min(y0, y2), min(x1, x3), min(y1, y3)): the lanes
 * of x and of y halved together in one vector min. */
static inline void pair_min(const int32_t x[4], const int32_t y[4], int32_t m[4])
{
    int32_t a[4], b[4];
    a[0] = x[0], a[1] = y[0], a[2] = x[1], a[3] = y[1];
    b[0] = x[2], b[1] = y[2], b[2] = x[3], b[3] = y[3];
    for (int j = 0; j < 4; j++)
        m[j] = za_min32(a[j], b[j]);
}

void za_hull_box(const za_hpatch *p, int32_t lo[3], int32_t hi[3])
{
    for (int k = 0; k < 3; k++) {
        int32_t l[4], h[4], m[4];
        lanes(p->c[k], l, h);
        pair_min(l, h, m);
        lo[k] = za_min32(m[0], m[2]);
        hi[k] = ~za_min32(m[1], m[3]);
    }
}

/* Four quadrants' boxes: the lanes of two quadrants halved together, then
 * four quadrants' halves together, where four za_hull_box calls would each
 * reduce one alone. */
void za_hull_box4(const za_hpatch q[4], int32_t lo[4][3], int32_t hi[4][3])
{
    for (int k = 0; k < 3; k++) {
        int32_t l0[4], h0[4], l1[4], h1[4], l2[4], h2[4], l3[4], h3[4], m01[4], m23[4], n01[4], n23[4];
        lanes(q[0].c[k], l0, h0);
        lanes(q[1].c[k], l1, h1);
        lanes(q[2].c[k], l2, h2);
        lanes(q[3].c[k], l3, h3);
        pair_min(l0, l1, m01);
        pair_min(l2, l3, m23);
        pair_min(h0, h1, n01);
        pair_min(h2, h3, n23);
        for (int i = 0; i < 2; i++) {
            lo[i][k] = za_min32(m01[i], m01[i + 2]);
            lo[i + 2][k] = za_min32(m23[i], m23[i + 2]);
            hi[i][k] = ~za_min32(n01[i], n01[i + 2]);
            hi[i + 2][k] = ~za_min32(n23[i], n23[i + 2]);
        }
    }
}

/* What a node's box has shown of its descendants: a plane (or the near
 * plane) with the whole box inside shows it for every descendant, whose
 * control points lie in that box (each is a floored midpoint of the
 * node's: never below their least nor above their greatest). */
enum { IN_LEFT = 1, IN_RIGHT = 2, IN_TOP = 4, IN_BOTTOM = 8, IN_FRONT = 16, IN_ALL = 31 };

/* Whether every control point has a * c[k] + b * w < 0: decided by the
 * box when the form's extremes over it (a linear form is extreme at a
 * corner) agree, else point by point; its least >= 0 sets `bit` in *in.
 * |a|, |b| <= 2^32 (the focal length, principal point and image size,
 * Q16.16 pixels) and coordinates <= 2^29 keep every sum below 2^62. */
static inline int all_negative(const za_hpatch *p, const int32_t lo[3], const int32_t hi[3], int k, int64_t a,
                               int64_t b, int bit, int *in)
{
    if (*in & bit)
        return 0;
    /* the least first: most pieces lie inside every plane */
    if (a * (a > 0 ? lo[k] : hi[k]) + b * (b > 0 ? lo[2] : hi[2]) >= 0) {
        *in |= bit;
        return 0;
    }
    if (a * (a > 0 ? hi[k] : lo[k]) + b * (b > 0 ? hi[2] : lo[2]) < 0)
        return 1;
    for (int i = 0; i < 16; i++)
        if (a * p->c[k][i] + b * p->c[2][i] >= 0)
            return 0;
    return 1;
}

/* The indices of the least and the greatest of c[i] / w[i] over the 16
 * control points, every w[i] > 0, without dividing: a / b < c / d exactly
 * when a d < c b, and |c[i]|, w[i] <= 2^29 keep each product below 2^58. */
static void ratio_extremes(const int32_t *c, const int32_t *w, int *lo, int *hi)
{
    int l = 0, h = 0;
    for (int i = 1; i < 16; i++) {
        if ((int64_t)c[i] * w[l] < (int64_t)c[l] * w[i])
            l = i;
        if ((int64_t)c[i] * w[h] > (int64_t)c[h] * w[i])
            h = i;
    }
    *lo = l;
    *hi = h;
}

/* The width (k = 0) or height (k = 1) of the 16 projections, Q16.16
 * pixels, exactly as za_view_project gives them: px = cx + f x / w and
 * py = cy - f y / w (truncating divisions) are monotonic in x / w and y / w,
 * so they are extreme where the ratios are: two divisions, not 16. */
static int64_t proj_extent(const za_view *v, const za_hpatch *p, int k)
{
    int l, h;
    ratio_extremes(p->c[k], p->c[2], &l, &h);
    return v->focal_q16 * p->c[k][h] / p->c[2][h] - v->focal_q16 * p->c[k][l] / p->c[2][l];
}

/* Bounds on that extent from the box (wlo > 0): every x / w lies within
 * [xlo / (xlo >= 0 ? whi : wlo), xhi / (xhi >= 0 ? wlo : whi)], so this
 * is at least the exact extent; and the four corners (on the surface,
 * among the 16) give at most it. */
static int64_t box_extent(const za_view *v, const int32_t lo[3], const int32_t hi[3], int k)
{
    int64_t f = v->focal_q16;
    return f * hi[k] / (hi[k] >= 0 ? lo[2] : hi[2]) - f * lo[k] / (lo[k] >= 0 ? hi[2] : lo[2]);
}
static int64_t corner_extent(const za_view *v, const za_hpatch *p, int k)
{
    int64_t lo = INT64_MAX, hi = INT64_MIN;
    for (int i = 0; i < 4; i++) {
        int j = za_corner_index[i];
        int64_t q = v->focal_q16 * p->c[k][j] / p->c[2][j];
        lo = za_min64(lo, q);
        hi = za_max64(hi, q);
    }
    return hi - lo;
}

/* Whether the hull lies outside the view (box lo, hi of its points), *in
 * what its ancestors' boxes showed (grown by what this one shows).
 * Clip-space culling: the planes px = 0, px = width, py = 0, py = height
 * are linear in (x, y, w), so when every control point is outside one of
 * them the whole hull is, whatever the sign of w. */
static int outside(const za_view *v, const za_hpatch *p, const int32_t lo[3], const int32_t hi[3], int *in)
{
    const int64_t f = v->focal_q16;
    int64_t right = v->cx_q16 - ((int64_t)v->width << 16), bottom = v->cy_q16 - ((int64_t)v->height << 16);
    return (!(*in & IN_FRONT) && hi[2] <= v->w_near) || all_negative(p, lo, hi, 0, f, v->cx_q16, IN_LEFT, in) ||
           all_negative(p, lo, hi, 0, -f, -right, IN_RIGHT, in) ||
           all_negative(p, lo, hi, 1, -f, v->cy_q16, IN_TOP, in) ||
           all_negative(p, lo, hi, 1, f, -bottom, IN_BOTTOM, in);
}

/* Classify by the convex hull of the control points (any piece lies inside
 * the hull of its control points, in homogeneous space as in the image).
 * Decisions are those of projecting all 16 points, bit for bit; the box of
 * the points settles most nodes with a handful of products and divisions,
 * and its ancestors' (*in, as outside) most of the culling.  *ext, when
 * the node is found BIG in front: the corners' extent that showed it, or
 * one at most `fits` (proj_extent's). */
static int classify(const za_view *v, const za_hpatch *p, const int32_t lo[3], const int32_t hi[3], int64_t fits,
                    int *in, int64_t *ext)
{
    if (*in != IN_ALL && outside(v, p, lo, hi, in)) /* (inside every plane: most nodes) */
        return NODE_CULL;
    if (!(*in & IN_FRONT)) {
        if (lo[2] <= v->w_near)
            return NODE_STRADDLE;
        *in |= IN_FRONT;
    }
    if (box_extent(v, lo, hi, 0) <= fits && box_extent(v, lo, hi, 1) <= fits)
        return NODE_FITS;
    if ((*ext = corner_extent(v, p, 0)) > fits || (*ext = corner_extent(v, p, 1)) > fits)
        return NODE_BIG;
    return proj_extent(v, p, 0) <= fits && proj_extent(v, p, 1) <= fits ? NODE_FITS : NODE_BIG;
}

int za_subdiv_depth_guess(const za_view *v, const za_hpatch *p, int piece_px)
{
    int32_t lo[3], hi[3];
    int in = 0, d = 0;
    int64_t e, fits = (int64_t)piece_px << 16;
    za_hull_box(p, lo, hi);
    if (outside(v, p, lo, hi, &in))
        return 0;
    if (lo[2] <= v->w_near)
        return ZA_SUBDIV_MAX_DEPTH;
    for (e = za_max64(box_extent(v, lo, hi, 0), box_extent(v, lo, hi, 1)); e > fits && d < ZA_SUBDIV_MAX_DEPTH; e >>= 1)
        d++;
    return d;
}

void za_hbox_clear(za_hbox *b)
{
    for (int k = 0; k < 3; k++) {
        b->lo[k] = INT32_MAX;
        b->hi[k] = INT32_MIN;
    }
    b->empty = 1;
}

void za_hbox_merge(za_hbox *b, const za_hbox *o)
{
    if (!b || o->empty)
        return;
    for (int k = 0; k < 3; k++) {
        b->lo[k] = za_min32(b->lo[k], o->lo[k]);
        b->hi[k] = za_max32(b->hi[k], o->hi[k]);
    }
    b->empty = 0;
}

void za_hbox_add(za_hbox *b, const za_hpatch *p)
{
    if (!b)
        return;
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < 16; i++) {
            b->lo[k] = za_min32(b->lo[k], p->c[k][i]);
            b->hi[k] = za_max32(b->hi[k], p->c[k][i]);
        }
    b->empty = 0;
}

const int za_corner_index[4] = {0, 3, 15, 12};

int za_piece_culled_box(const za_view *v, const za_hpatch *p, const int32_t lo[3], const int32_t hi[3])
{
    int in = 0;
    return outside(v, p, lo, hi, &in);
}

int za_piece_culled(const za_view *v, const za_hpatch *p)
{
    int32_t lo[3], hi[3];
    za_hull_box(p, lo, hi);
    return za_piece_culled_box(v, p, lo, hi);
}

#define SUBPX_HALF ((int64_t)1 << (15 - ZA_SUBPX_BITS)) /* half a Q24.7 unit in Q16.16 */

/* A leaf's corners, cut and passed to fn.  `in` == IN_ALL: its hull lies
 * in front of the near plane and inside the four planes px = 0, px =
 * width, py = 0, py = height (outside), so each corner, a control point,
 * projects inside the image (px = cx + f x / w with f x + cx w >= 0
 * truncates to >= 0, and likewise at the other planes): none is dropped
 * and none lies off the image, untested. */
static void leaf(const za_view *v, const za_hpatch *p, int d, int in, za_leaf_fn fn, void *ctx,
                 uint32_t *dropped)
{
    za_leaf l;
    int64_t x0 = INT64_MAX, x1 = INT64_MIN, y0 = INT64_MAX, y1 = INT64_MIN;
    for (int i = 0; i < 4 && in == IN_ALL; i++) {
        int j = za_corner_index[i];
        int64_t px, py;
        za_view_project(v, p->c[0][j], p->c[1][j], p->c[2][j], &px, &py);
        /* za_to_subpx of px, py >= 0: no sign to test */
        l.sx[i] = (int32_t)((px + SUBPX_HALF) >> (16 - ZA_SUBPX_BITS));
        l.sy[i] = (int32_t)((py + SUBPX_HALF) >> (16 - ZA_SUBPX_BITS));
    }
    for (int i = 0; i < 4 && in != IN_ALL; i++) {
        int j = za_corner_index[i];
        int64_t px, py;
        if (!za_piece_vertex(v, p->c[0][j], p->c[1][j], p->c[2][j], &px, &py, &l.sx[i], &l.sy[i])) {
            ++*dropped;
            return;
        }
        x0 = za_min64(x0, px);
        x1 = za_max64(x1, px);
        y0 = za_min64(y0, py);
        y1 = za_max64(y1, py);
    }
    if (in != IN_ALL && (x1 < 0 || y1 < 0 || x0 > ((int64_t)v->width << 16) || y0 > ((int64_t)v->height << 16)))
        return;
    l.hp = p;
    l.depth = d;
    l.n = 4;
    l.px = l.sx;
    l.py = l.sy;
    fn(ctx, &l);
}

/* One walk for sizing and for cutting: terminal nodes are those that fit
 * and those at the cap; each is counted as a leaf (out) and, when fn is
 * not NULL, cut (see za_sizing). */
typedef struct {
    const za_view *v;
    int cap;
    int64_t fits; /* a piece's largest width and height, Q16.16 pixels */
    za_leaf_fn fn;
    void *ctx;
    uint32_t *dropped;
    za_hbox *box;
    za_sizing *out;
} walk;

/* Where a node inside the view is more than this many times too big by
 * its corners, its quadrants (about half as big) are tried by their
 * corners before their boxes are found (walk_corners): most are big, and
 * their boxes are not needed. */
#define CORNERS_FIRST 2

static void walk_rec(const walk *w, const za_hpatch *p, const int32_t lo[3], const int32_t hi[3], int d, int in);

/* p (depth d, `in`, found big by its corners' extent ext) split, its
 * quadrants walked. */
static ZA_ALWAYS_INLINE void split(const walk *w, const za_hpatch *p, int d, int in, int64_t ext);

/* A quadrant inside the view (IN_ALL) below the cap: split when its
 * corners show it big, with no box found; else walked by its box (the
 * box's extent is at least the exact one, the corners' at most: the two
 * never disagree, so their order is free). */
static void walk_corners(const walk *w, const za_hpatch *p, int d)
{
    int64_t ext;
    int32_t lo[3], hi[3];
    if (d < w->cap && ((ext = corner_extent(w->v, p, 0)) > w->fits || (ext = corner_extent(w->v, p, 1)) > w->fits)) {
        split(w, p, d, IN_ALL, ext);
        return;
    }
    za_hull_box(p, lo, hi);
    walk_rec(w, p, lo, hi, d, IN_ALL);
}

static ZA_ALWAYS_INLINE void split(const walk *w, const za_hpatch *p, int d, int in, int64_t ext)
{
    za_hpatch q[4];
    int32_t lo4[4][3], hi4[4][3];
    za_split4(p, q);
    if (in == IN_ALL && ext > CORNERS_FIRST * w->fits) {
        for (int i = 0; i < 4; i++)
            walk_corners(w, &q[i], d + 1);
        return;
    }
    za_hull_box4(q, lo4, hi4);
    for (int i = 0; i < 4; i++)
        walk_rec(w, &q[i], lo4[i], hi4[i], d + 1, in);
}

/* p's box in lo, hi (za_hull_box). */
static void walk_rec(const walk *w, const za_hpatch *p, const int32_t lo[3], const int32_t hi[3], int d, int in)
{
    int64_t ext = 0;
    int k = classify(w->v, p, lo, hi, w->fits, &in, &ext);
    if (k == NODE_CULL)
        return;
    if (k == NODE_FITS || d == w->cap) {
        za_sizing *out = w->out;
        if (w->fn)
            leaf(w->v, p, d, in, w->fn, w->ctx, w->dropped);
        out->leaves++;
        if (k == NODE_STRADDLE) { /* at the cap clipped, else it would split on */
            out->open += d < ZA_SUBDIV_MAX_DEPTH;
            return;
        }
        out->open += k == NODE_BIG && d < ZA_SUBDIV_MAX_DEPTH;
        za_hbox_add(w->box, p);
        out->depth = za_max32(out->depth, d);
        return;
    }
    split(w, p, d, in, ext);
}

void za_subdiv_walk_px(const za_view *v, const za_hpatch *p, int cap, int piece_px, za_leaf_fn fn, void *ctx,
                       uint32_t *dropped, za_hbox *box, za_sizing *out)
{
    walk w;
    w.v = v;
    w.cap = za_min32(cap, ZA_SUBDIV_MAX_DEPTH);
    w.fits = (int64_t)piece_px << 16;
    w.fn = fn;
    w.ctx = ctx;
    w.dropped = dropped;
    w.box = box;
    w.out = out;
    out->depth = -1;
    out->leaves = 0;
    out->open = 0;
    if (cap >= 0) {
        int32_t lo[3], hi[3];
        za_hull_box(p, lo, hi);
        walk_rec(&w, p, lo, hi, 0, 0);
    }
}

void za_subdiv_size(const za_view *v, const za_hpatch *p, int limit, za_hbox *box, za_sizing *out)
{
    za_subdiv_walk_px(v, p, limit, ZA_LEAF_PX, NULL, NULL, NULL, box, out);
}

void za_subdiv_walk_adaptive(const za_view *v, const za_hpatch *p, int cap, za_leaf_fn fn, void *ctx,
                             uint32_t *dropped)
{
    za_sizing z;
    za_subdiv_walk_px(v, p, cap, ZA_LEAF_PX, fn, ctx, dropped, NULL, &z);
}

static int64_t plane_slope(const za_leaf *l, const int32_t *z, int i, int j, int k)
{
    int64_t ax = l->sx[j] - l->sx[i], ay = l->sy[j] - l->sy[i], az = (int64_t)z[j] - z[i];
    int64_t bx = l->sx[k] - l->sx[i], by = l->sy[k] - l->sy[i], bz = (int64_t)z[k] - z[i];
    int64_t nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
    if (nz == 0)
        return -1;
    nx = nx < 0 ? -nx : nx;
    ny = ny < 0 ? -ny : ny;
    nz = nz < 0 ? -nz : nz;
    /* corners are Q.7: per pixel is ZA_SUBPX_ONE times per unit */
    return (nx + ny) * ZA_SUBPX_ONE / nz;
}

int64_t za_leaf_slope(const za_leaf *l, const int32_t z[4])
{
    return za_max64(plane_slope(l, z, 0, 1, 2), plane_slope(l, z, 0, 2, 3));
}
