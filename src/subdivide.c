/* subdivide.c - the Catmull split and the walk down to pixel-sized pieces. */
#include "subdivide.h"

/* floor((a + b) / 2); |a|, |b| <= 2^29 so the sum cannot overflow. */
static inline int32_t mid(int32_t a, int32_t b) { return za_asr32(a + b, 1); }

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

void za_split_u(const int32_t in[16], int32_t lo[16], int32_t hi[16])
{
    for (int r = 0; r < 4; r++)
        split_curve(in + 4 * r, 1, lo + 4 * r, hi + 4 * r);
}

void za_split_v(const int32_t in[16], int32_t lo[16], int32_t hi[16])
{
    for (int c = 0; c < 4; c++)
        split_curve(in + c, 4, lo + c, hi + c);
}

void za_split4(const za_hpatch *p, za_hpatch q[4])
{
    for (int k = 0; k < 3; k++) {
        int32_t ul[16], uh[16];
        za_split_u(p->c[k], ul, uh);
        za_split_v(ul, q[0].c[k], q[2].c[k]);
        za_split_v(uh, q[1].c[k], q[3].c[k]);
    }
}

enum { NODE_CULL, NODE_STRADDLE, NODE_BIG, NODE_FITS };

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

/* Classify by the convex hull of the control points (any piece lies inside
 * the hull of its control points, in homogeneous space as in the image). */
static int classify(const za_view *v, const za_hpatch *p)
{
    int64_t f = v->focal_q16, dx, dy;
    int64_t right = v->cx_q16 - ((int64_t)v->width << 16), bottom = v->cy_q16 - ((int64_t)v->height << 16);
    int behind = 0, out_l = 0, out_r = 0, out_t = 0, out_b = 0;
    int lx, hx, ly, hy;
    const int32_t *w = p->c[2];
    /* Clip-space culling: the planes px = 0, px = width, py = 0, py = height
     * are linear in (x, y, w), so when every control point is outside one of
     * them the whole hull is, whatever the sign of w. */
    for (int i = 0; i < 16; i++) {
        int64_t fx = f * p->c[0][i], fy = f * p->c[1][i];
        behind += w[i] <= v->w_near;
        out_l += fx + v->cx_q16 * w[i] < 0;
        out_r += fx + right * w[i] > 0;
        out_t += v->cy_q16 * w[i] - fy < 0;
        out_b += bottom * w[i] - fy > 0;
    }
    if (behind == 16 || out_l == 16 || out_r == 16 || out_t == 16 || out_b == 16)
        return NODE_CULL;
    if (behind)
        return NODE_STRADDLE;
    /* The projected box's size: za_view_project's px = cx + f x / w and
     * py = cy - f y / w (truncating divisions, monotonic in x / w and y / w)
     * are extreme where the ratios are, so four divisions give the width
     * and height of the 16 projections bit for bit. */
    ratio_extremes(p->c[0], w, &lx, &hx);
    ratio_extremes(p->c[1], w, &ly, &hy);
    dx = f * p->c[0][hx] / w[hx] - f * p->c[0][lx] / w[lx];
    dy = f * p->c[1][hy] / w[hy] - f * p->c[1][ly] / w[ly];
    if (dx <= ((int64_t)ZA_LEAF_PX << 16) && dy <= ((int64_t)ZA_LEAF_PX << 16))
        return NODE_FITS;
    return NODE_BIG;
}

void za_hbox_clear(za_hbox *b)
{
    for (int k = 0; k < 3; k++) {
        b->lo[k] = INT32_MAX;
        b->hi[k] = INT32_MIN;
    }
    b->empty = 1;
}

static void hbox_add(za_hbox *b, const za_hpatch *p)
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

static int depth_rec(const za_view *v, const za_hpatch *p, int d, za_hbox *box)
{
    za_hpatch q[4];
    int best = -1, k = classify(v, p);
    if (k == NODE_CULL)
        return -1;
    if (k == NODE_FITS || (k == NODE_BIG && d == ZA_SUBDIV_MAX_DEPTH)) {
        hbox_add(box, p);
        return d;
    }
    if (d == ZA_SUBDIV_MAX_DEPTH) /* straddling the near plane: clipped */
        return -1;
    za_split4(p, q);
    for (int i = 0; i < 4; i++) {
        int c = depth_rec(v, &q[i], d + 1, box);
        if (c > best)
            best = c;
    }
    return best;
}

int za_subdiv_depth(const za_view *v, const za_hpatch *p, za_hbox *box)
{
    return depth_rec(v, p, 0, box);
}

/* corners beyond 2^20 pixels (Q16.16) would not fit Q24.7 arithmetic */
#define CORNER_MAX ((int64_t)1 << 36)

const int za_corner_index[4] = {0, 3, 15, 12};

static void leaf(const za_view *v, const za_hpatch *p, int d, za_leaf_fn fn, void *ctx,
                 uint32_t *dropped)
{
    za_leaf l;
    int64_t x0 = INT64_MAX, x1 = INT64_MIN, y0 = INT64_MAX, y1 = INT64_MIN;
    for (int i = 0; i < 4; i++) {
        int j = za_corner_index[i];
        int64_t px, py;
        if (p->c[2][j] <= v->w_near) {
            ++*dropped;
            return;
        }
        za_view_project(v, p->c[0][j], p->c[1][j], p->c[2][j], &px, &py);
        if (px < x0)
            x0 = px;
        if (px > x1)
            x1 = px;
        if (py < y0)
            y0 = py;
        if (py > y1)
            y1 = py;
        if (px < -CORNER_MAX || px > CORNER_MAX || py < -CORNER_MAX || py > CORNER_MAX) {
            ++*dropped;
            return;
        }
        /* Q16.16 -> Q24.7, rounded to nearest */
        l.sx[i] = (int32_t)za_round_shift64(px, 16 - ZA_SUBPX_BITS);
        l.sy[i] = (int32_t)za_round_shift64(py, 16 - ZA_SUBPX_BITS);
    }
    if (x1 < 0 || y1 < 0 || x0 > ((int64_t)v->width << 16) || y0 > ((int64_t)v->height << 16))
        return;
    l.hp = p;
    l.depth = d;
    fn(ctx, &l);
}

static void walk_rec(const za_view *v, const za_hpatch *p, int d, int depth, za_leaf_fn fn,
                     void *ctx, uint32_t *dropped)
{
    za_hpatch q[4];
    if (d == depth) {
        leaf(v, p, d, fn, ctx, dropped);
        return;
    }
    if (classify(v, p) == NODE_CULL)
        return;
    za_split4(p, q);
    for (int i = 0; i < 4; i++)
        walk_rec(v, &q[i], d + 1, depth, fn, ctx, dropped);
}

void za_subdiv_walk(const za_view *v, const za_hpatch *p, int depth, za_leaf_fn fn, void *ctx,
                    uint32_t *dropped)
{
    if (depth >= 0)
        walk_rec(v, p, 0, depth, fn, ctx, dropped);
}

static void adaptive_rec(const za_view *v, const za_hpatch *p, int d, za_leaf_fn fn, void *ctx,
                         uint32_t *dropped)
{
    za_hpatch q[4];
    int k = classify(v, p);
    if (k == NODE_CULL)
        return;
    if (k == NODE_FITS || d == ZA_SUBDIV_MAX_DEPTH) {
        leaf(v, p, d, fn, ctx, dropped);
        return;
    }
    za_split4(p, q);
    for (int i = 0; i < 4; i++)
        adaptive_rec(v, &q[i], d + 1, fn, ctx, dropped);
}

void za_subdiv_walk_adaptive(const za_view *v, const za_hpatch *p, za_leaf_fn fn, void *ctx,
                             uint32_t *dropped)
{
    adaptive_rec(v, p, 0, fn, ctx, dropped);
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
