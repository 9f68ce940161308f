/* screen_walk.c - the eye's screen-sized, watertight walk and the bound
 * on its leaves (see screen_walk.h). */
#include "screen_walk.h"

/* Eye curves are halved down to ZA_LEAF_PX pixels, as the alias-free test's
 * light pieces: shadows are evaluated per pixel, not per piece, so the pieces
 * only carry coverage and depth.  A curve straight on screen and in space
 * and of nearly one depth (not foreshortened: a piece's flat triangles then
 * give its depth and its corners' normals its normal as well over 3 pixels
 * as over 2) is halved down to EYE_FLAT_PX only: about half the leaves
 * where surfaces face the eye. */
#define EYE_CURVE_Q16 ((int64_t)ZA_LEAF_PX << 16)
#define EYE_FLAT_PX 3
#define EYE_FLAT_Q16 ((int64_t)EYE_FLAT_PX << 16)
#define EYE_FLAT_DEPTH_LOG2 7 /* nearly one depth: its control points' w within 2^-7 of their least */
#define EYE_FLAT_BEND_LOG2 16 /* straight: its inner control points within 2^-16 of w of its chord */
#define EYE_BENT_Q16 ((int64_t)1 << 16) /* a bent curve: halved down to 1 pixel */
#define EYE_BENT_DEV ((int64_t)1 << 10)  /* bent: an inner point 1/64 pixel (Q16.16) off the chord */

#define ROUND_LSB (3 * ZA_SUBDIV_MAX_DEPTH) /* floor error of a point below a piece, homogeneous LSB */

static int64_t abs64(int64_t a) { return a < 0 ? -a : a; }

/* A boundary curve: x, y, w of its 4 control points. */
typedef struct {
    int32_t c[3][4];
} curve;

/* The sides in the polygon's order (P00 P03 P33 P30, as za_leaf's quad):
 * row 0 forward, column 3 forward, row 3 and column 0 backward.  Sides 0
 * and 2 run along u (halved by a split in u), 1 and 3 along v. */
static const int side_index[4][4] = {{0, 1, 2, 3}, {3, 7, 11, 15}, {15, 14, 13, 12}, {12, 8, 4, 0}};
static const int in_order[4] = {0, 1, 2, 3};

static void side_curve(const za_hpatch *p, int s, curve *e)
{
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < 4; i++)
            e->c[k][i] = p->c[k][side_index[s][i]];
}

/* Whether a curve's control points' w (so the curve's, within their hull)
 * spread over 2^-EYE_FLAT_DEPTH_LOG2 of their least. */
static int depth_spread(const int32_t *w, const int at[4])
{
    int32_t lo = za_min32(za_min32(w[at[0]], w[at[1]]), za_min32(w[at[2]], w[at[3]]));
    int32_t hi = za_max32(za_max32(w[at[0]], w[at[1]]), za_max32(w[at[2]], w[at[3]]));
    return hi - lo > lo >> EYE_FLAT_DEPTH_LOG2;
}

/* Whether a curve is not straight in space (homogeneous coordinates, so
 * neither in the eye's): an inner control point off the chord by over its
 * ends' least w / 2^EYE_FLAT_BEND_LOG2, |d x chord| against the chord's
 * largest component (within sqrt 3 of its length); coordinates below 2^29:
 * products below 2^61.  A surface bent across the curve turns its normal
 * along it, which a piece's corners' normals give only linearly. */
static int space_bent(const int32_t *const c[3], const int at[4])
{
    int64_t ch[3], cm = 0, lim = za_min64(c[2][at[0]], c[2][at[3]]) >> EYE_FLAT_BEND_LOG2;
    for (int k = 0; k < 3; k++) {
        ch[k] = (int64_t)c[k][at[3]] - c[k][at[0]];
        cm = za_max64(cm, abs64(ch[k]));
    }
    for (int i = 1; i < 3; i++) {
        int64_t d[3], cr[3];
        for (int k = 0; k < 3; k++)
            d[k] = (int64_t)c[k][at[i]] - c[k][at[0]];
        cr[0] = d[1] * ch[2] - d[2] * ch[1];
        cr[1] = d[2] * ch[0] - d[0] * ch[2];
        cr[2] = d[0] * ch[1] - d[1] * ch[0];
        if (za_max64(abs64(cr[0]), za_max64(abs64(cr[1]), abs64(cr[2]))) > lim * cm)
            return 1;
    }
    return 0;
}

/* Whether a curve at `level` halvings is halved again: its control points'
 * projected box over EYE_FLAT_Q16 either way, over EYE_CURVE_Q16 when
 * their depths spread or the curve bends in space (depth_spread,
 * space_bent), or over EYE_BENT_Q16 when
 * its inner control points stray over EYE_BENT_DEV from its chord (a
 * curve bent on screen: where it crosses a silhouette, a piece folds over
 * itself and its outline says little of what it covers), or a point not in
 * front of the near plane (it cannot be projected: pieces there are split
 * to the cap and dropped).  Symmetric in the curve's direction.  front: the
 * points are known to lie in front of the near plane (a piece of
 * stays_inside's), the test is skipped. */
static ZA_ALWAYS_INLINE int curve_splits(const za_view *v, const int32_t *const c[3], const int at[4], int level,
                                         int front)
{
    int64_t px[4], py[4], size, cx, cy, cm;
    if (level >= ZA_SUBDIV_MAX_DEPTH)
        return 0;
    for (int i = 0; i < 4 && !front; i++)
        if (c[2][at[i]] <= v->w_near)
            return 1;
    /* the ends first: the box is at least as wide as they are apart */
    za_view_project(v, c[0][at[0]], c[1][at[0]], c[2][at[0]], &px[0], &py[0]);
    za_view_project(v, c[0][at[3]], c[1][at[3]], c[2][at[3]], &px[3], &py[3]);
    if (abs64(px[3] - px[0]) > EYE_FLAT_Q16 || abs64(py[3] - py[0]) > EYE_FLAT_Q16)
        return 1;
    za_view_project(v, c[0][at[1]], c[1][at[1]], c[2][at[1]], &px[1], &py[1]);
    za_view_project(v, c[0][at[2]], c[1][at[2]], c[2][at[2]], &px[2], &py[2]);
    size = za_max64(za_max64(za_max64(px[0], px[1]), za_max64(px[2], px[3])) -
                        za_min64(za_min64(px[0], px[1]), za_min64(px[2], px[3])),
                    za_max64(za_max64(py[0], py[1]), za_max64(py[2], py[3])) -
                        za_min64(za_min64(py[0], py[1]), za_min64(py[2], py[3])));
    if (size > EYE_FLAT_Q16 || (size > EYE_CURVE_Q16 && (depth_spread(c[2], at) || space_bent(c, at))))
        return 1;
    if (size <= EYE_BENT_Q16)
        return 0;
    /* an inner point's distance from the chord line, |cross| / |chord|,
     * against the chord's larger component (within sqrt 2 of its length):
     * exact integers, the same either way along the curve (within
     * EYE_FLAT_PX pixels: cross products below 2^36) */
    cx = px[3] - px[0], cy = py[3] - py[0], cm = za_max64(abs64(cx), abs64(cy));
    for (int i = 1; i < 3; i++) {
        int64_t dx = px[i] - px[0], dy = py[i] - py[0];
        if (cm ? abs64(dx * cy - dy * cx) > EYE_BENT_DEV * cm : za_max64(abs64(dx), abs64(dy)) > EYE_BENT_DEV)
            return 1;
    }
    return 0;
}

/* All four control points the same: a pole, whose halves are that point. */
static int curve_collapsed(const int32_t *const c[3], const int at[4])
{
    for (int k = 0; k < 3; k++)
        if (c[k][at[1]] != c[k][at[0]] || c[k][at[2]] != c[k][at[0]] || c[k][at[3]] != c[k][at[0]])
            return 0;
    return 1;
}

/* The same of a curve's own copy (the halves a tessellation cuts). */
static int copy_splits(const za_view *v, const curve *e, int level)
{
    const int32_t *const c[3] = {e->c[0], e->c[1], e->c[2]};
    return curve_splits(v, c, in_order, level, 0);
}

static void split_curve(const curve *e, curve *lo, curve *hi)
{
    for (int k = 0; k < 3; k++) {
        int32_t in[16] = {0}, l[16], h[16];
        for (int i = 0; i < 4; i++)
            in[i] = e->c[k][i];
        za_split_u(in, l, h);
        for (int i = 0; i < 4; i++) {
            lo->c[k][i] = l[i];
            hi->c[k][i] = h[i];
        }
    }
}

/* Which ways a piece would split, ignoring the cap: bit 1 for u, 2 for v;
 * splits[s]: whether side s is halved (its tessellation's first step),
 * in and out: a side already known (>= 0, from the parent or a sibling
 * sharing the curve, see walk_rec) is not evaluated again; inside: the
 * piece is below a stays_inside one. */
static int wants_split(const za_view *v, const za_hpatch *p, int lu, int lv, int inside, int splits[4])
{
    const int32_t *const c[3] = {p->c[0], p->c[1], p->c[2]};
    int w = 0;
    for (int s = 0; s < 4; s++)
        if (splits[s] < 0)
            splits[s] = curve_splits(v, c, side_index[s], s & 1 ? lv : lu, inside);
    /* a = 0: the sides along u, 0 and 2; one halved, the other too or a
     * pole (asked only then) */
    for (int a = 0; a < 2; a++)
        if ((splits[a] && (splits[a + 2] || curve_collapsed(c, side_index[a + 2]))) ||
            (splits[a + 2] && curve_collapsed(c, side_index[a])))
            w |= 1 << a;
    return w;
}

/* Halve in u (way 1), v (way 2) or both (3): n children in q. */
static int split_piece(const za_hpatch *p, int way, za_hpatch q[4])
{
    if (way == 3) {
        za_split4(p, q);
        return 4;
    }
    for (int k = 0; k < 3; k++)
        (way == 1 ? za_split_u : za_split_v)(p->c[k], q[0].c[k], q[1].c[k]);
    return 2;
}

/* ------------------------------------------------------------ leaves */

typedef struct {
    const za_view *v;
    int32_t sx[ZA_LEAF_MAX_VERTS], sy[ZA_LEAF_MAX_VERTS];
    int64_t x0, x1, y0, y1; /* box of the projections, Q16.16 */
    int n, bad;             /* bad: a vertex dropped, or too many */
} outline;

/* Vertex (x, y, w) of the outline. */
static ZA_ALWAYS_INLINE void emit(outline *o, int32_t x, int32_t y, int32_t w)
{
    int64_t px, py;
    if (o->n == ZA_LEAF_MAX_VERTS || !za_piece_vertex(o->v, x, y, w, &px, &py, &o->sx[o->n], &o->sy[o->n])) {
        o->bad = 1;
        return;
    }
    o->x0 = za_min64(o->x0, px);
    o->x1 = za_max64(o->x1, px);
    o->y0 = za_min64(o->y0, py);
    o->y1 = za_max64(o->y1, py);
    o->n++;
}

/* The polyline of a curve at `level`, its last point left to the next
 * side; splits: curve_splits of it, known to the caller. */
static void tessellate(outline *o, const curve *e, int level, int splits)
{
    curve lo, hi;
    if (o->bad)
        return;
    if (!splits) {
        emit(o, e->c[0][0], e->c[1][0], e->c[2][0]);
        return;
    }
    split_curve(e, &lo, &hi);
    tessellate(o, &lo, level + 1, copy_splits(o->v, &lo, level + 1));
    tessellate(o, &hi, level + 1, copy_splits(o->v, &hi, level + 1));
}

/* A leaf; inside: below a stays_inside piece, whose corners (control
 * points inside every view plane, as subdivide.c's leaves') project onto
 * the image, none dropped: a quad (no side halved) is then cut without
 * the outline's bookkeeping. */
static void leaf(const za_view *v, const za_hpatch *p, int lu, int lv, int inside, const int splits[4],
                 za_leaf_fn fn, void *ctx, uint32_t *dropped)
{
    outline o;
    za_leaf l;
    l.hp = p;
    l.depth = za_max32(lu, lv);
    if (inside && !(splits[0] | splits[1] | splits[2] | splits[3])) {
        for (int s = 0; s < 4; s++) {
            int j = za_corner_index[s];
            int64_t px, py;
            za_piece_vertex(v, p->c[0][j], p->c[1][j], p->c[2][j], &px, &py, &l.sx[s], &l.sy[s]);
        }
        l.n = 4;
        l.px = l.sx;
        l.py = l.sy;
        fn(ctx, &l);
        return;
    }
    o.v = v;
    o.n = o.bad = 0;
    o.x0 = o.y0 = INT64_MAX;
    o.x1 = o.y1 = INT64_MIN;
    for (int s = 0; s < 4; s++) {
        int j = side_index[s][0];
        l.sx[s] = o.n; /* the corner's vertex, filled in below */
        if (!splits[s]) { /* the side is one segment from its corner */
            if (!o.bad)
                emit(&o, p->c[0][j], p->c[1][j], p->c[2][j]);
        } else {
            curve e;
            side_curve(p, s, &e);
            tessellate(&o, &e, s & 1 ? lv : lu, 1);
        }
    }
    if (o.bad) {
        ++*dropped;
        return;
    }
    if (o.x1 < 0 || o.y1 < 0 || o.x0 > ((int64_t)v->width << 16) || o.y0 > ((int64_t)v->height << 16))
        return;
    for (int s = 0; s < 4; s++) {
        int i = l.sx[s];
        l.sx[s] = o.sx[i];
        l.sy[s] = o.sy[i];
    }
    l.n = o.n;
    l.px = o.sx;
    l.py = o.sy;
    fn(ctx, &l);
}

/* ------------------------------------------------------------- walks */

/* Whether no piece below p (its hull's box lo, hi) can be culled: every
 * control point inside the view's four planes and in front of the near
 * plane by more than the midpoints' rounding below it (ROUND_LSB, each
 * coordinate) can move the planes' linear forms, so za_piece_culled holds
 * 0 for every descendant
 * and need not run.  The forms' least value over the hull's box (a linear
 * form is least at a corner); |a|, |b| <= 2^32 and coordinates <= 2^29 as
 * in za_piece_culled. */
static int inside_form(const int32_t lo[3], const int32_t hi[3], int k, int64_t a, int64_t b)
{
    int64_t least = a * (a > 0 ? lo[k] : hi[k]) + b * (b > 0 ? lo[2] : hi[2]);
    return least > (abs64(a) + abs64(b)) * ROUND_LSB;
}

static int stays_inside(const za_view *v, const int32_t lo[3], const int32_t hi[3])
{
    const int64_t f = v->focal_q16;
    int64_t right = v->cx_q16 - ((int64_t)v->width << 16), bottom = v->cy_q16 - ((int64_t)v->height << 16);
    return lo[2] > v->w_near + ROUND_LSB && inside_form(lo, hi, 0, f, v->cx_q16) &&
           inside_form(lo, hi, 0, -f, -right) && inside_form(lo, hi, 1, -f, v->cy_q16) &&
           inside_form(lo, hi, 1, f, -bottom);
}

/* ------------------------------------------------------------- memo */

/* The recorded walks, bit by bit in the walk's order (see screen_walk.h):
 * per patch a 32-bit key, then per piece a 3-bit symbol, and per leaf
 * whether a side splits (1 bit) and if so which (4 bits). */
enum { SYM_CULLED, SYM_LEAF, SYM_WAY }; /* SYM_WAY + way - 1: split that way */
#define SYM_BITS 3
#define MEMO_BITS ((size_t)ZA_WALK_MEMO_BYTES * 8)

static uint8_t memo_buf[ZA_WALK_MEMO_BYTES];
static int memo_mode;   /* ZA_WALK_MEMO_OFF, _RECORD or _REPLAY */
static size_t memo_at;  /* the next bit read or written */
static size_t memo_end; /* the bits of the whole patches recorded */
static int memo_full;   /* a patch did not fit: no more are recorded */

void za_screen_memo(int mode)
{
    memo_mode = mode;
    memo_at = 0;
    if (mode == ZA_WALK_MEMO_RECORD) {
        memo_end = 0;
        memo_full = 0;
    }
}

/* Append the n (<= 32) low bits of x; 0 (and nothing written) when they
 * do not fit.  Bit k of the stream is bit k & 7 of byte k >> 3: whole
 * bytes at a time, the partial first one merged. */
static ZA_ALWAYS_INLINE int memo_put(uint32_t x, int n)
{
    uint64_t bits;
    size_t byte;
    unsigned off;
    if (memo_full || memo_at + (size_t)n > MEMO_BITS) {
        memo_full = 1;
        return 0;
    }
    byte = memo_at >> 3;
    off = (unsigned)(memo_at & 7);
    bits = (uint64_t)(x & (n < 32 ? (1u << n) - 1u : 0xFFFFFFFFu)) << off;
    bits |= memo_buf[byte] & ((1u << off) - 1u); /* the bits already there */
    for (int k = 0; k * 8 < (int)off + n; k++)
        memo_buf[byte + (size_t)k] = (uint8_t)(bits >> (8 * k));
    memo_at += (size_t)n;
    return 1;
}

/* The next n (<= 32) bits (within the buffer whatever it holds). */
static uint32_t memo_get(int n)
{
    uint64_t bits = 0;
    size_t byte = memo_at >> 3;
    unsigned off = (unsigned)(memo_at & 7);
    if (memo_at + (size_t)n > MEMO_BITS)
        n = (int)(MEMO_BITS - memo_at);
    for (int k = 0; k * 8 < (int)off + n; k++)
        bits |= (uint64_t)memo_buf[byte + (size_t)k] << (8 * k);
    memo_at += (size_t)n;
    return (uint32_t)(bits >> off) & (n < 32 ? (1u << n) - 1u : 0xFFFFFFFFu);
}

/* A patch's key: FNV-1a over its control points and the cap, so that a
 * replay out of step with its recording is noticed (and walked instead). */
static uint32_t patch_key(const za_hpatch *p, int cap)
{
    uint32_t h = 2166136261u ^ (uint32_t)cap;
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < 16; i++)
            h = (h ^ (uint32_t)p->c[k][i]) * 16777619u;
    return h;
}

static void memo_leaf(const int splits[4])
{
    uint32_t bits = (uint32_t)(splits[0] | splits[1] << 1 | splits[2] << 2 | splits[3] << 3);
    if (memo_put(SYM_LEAF, SYM_BITS) && memo_put(bits != 0, 1) && bits)
        memo_put(bits, 4);
}

/* ------------------------------------------------------------- walks */

/* A piece at levels lu, lv; inside: no culling below (stays_inside);
 * splits: its sides' curve_splits where known, else -1, filled in (see
 * wants_split); rec: its decisions appended to the memo.  Children share
 * their parent's curves where a split leaves a side whole (the same
 * control points at the same level) and each other's on the split lines:
 * the later child takes the earlier one's answer for their common curve,
 * read in either direction. */
static void walk_rec(const za_view *v, const za_hpatch *p, int lu, int lv, int cap, int inside, int splits[4],
                     int rec, za_leaf_fn fn, void *ctx, uint32_t *dropped)
{
    za_hpatch q[4];
    int way, n, ks[4][4];
    if (!inside) {
        int32_t lo[3], hi[3]; /* the hull's box, for both tests */
        za_hull_box(p, lo, hi);
        if (za_piece_culled_box(v, p, lo, hi)) {
            if (rec)
                memo_put(SYM_CULLED, SYM_BITS);
            return;
        }
        inside = stays_inside(v, lo, hi);
    }
    way = wants_split(v, p, lu, lv, inside, splits) & ((lu < cap) | (lv < cap) << 1);
    if (!way) {
        if (rec)
            memo_leaf(splits);
        leaf(v, p, lu, lv, inside, splits, fn, ctx, dropped);
        return;
    }
    if (rec)
        memo_put((uint32_t)(SYM_WAY + way - 1), SYM_BITS);
    n = split_piece(p, way, q);
    for (int i = 0; i < 4; i++)
        ks[i][0] = ks[i][1] = ks[i][2] = ks[i][3] = -1;
    if (way == 1) { /* columns 0 and 3 stay whole */
        ks[0][3] = splits[3];
        ks[1][1] = splits[1];
    } else if (way == 2) { /* rows 0 and 3 stay whole */
        ks[0][0] = splits[0];
        ks[1][2] = splits[2];
    }
    for (int i = 0; i < n; i++) {
        if (way == 1 && i == 1)
            ks[1][3] = ks[0][1];
        if (way == 2 && i == 1)
            ks[1][0] = ks[0][2];
        if (way == 3 && i > 0) { /* q[0] | q[1] over q[2] | q[3] */
            ks[1][3] = ks[0][1];
            ks[2][0] = ks[0][2];
            ks[3][3] = ks[2][1];
            ks[3][0] = ks[1][2];
        }
        walk_rec(v, &q[i], lu + (way & 1), lv + (way >> 1), cap, inside, ks[i], rec, fn, ctx, dropped);
    }
}

/* The same walk from its recorded decisions. */
static void replay_rec(const za_view *v, const za_hpatch *p, int lu, int lv, za_leaf_fn fn, void *ctx,
                       uint32_t *dropped)
{
    za_hpatch q[4];
    int sym = (int)memo_get(SYM_BITS), way = sym - SYM_WAY + 1, n;
    if (sym == SYM_CULLED)
        return;
    if (sym == SYM_LEAF) {
        uint32_t bits = memo_get(1) ? memo_get(4) : 0;
        int splits[4] = {(int)(bits & 1u), (int)(bits >> 1 & 1u), (int)(bits >> 2 & 1u), (int)(bits >> 3 & 1u)};
        leaf(v, p, lu, lv, 0, splits, fn, ctx, dropped);
        return;
    }
    if (way < 1 || way > 3) /* not a recording: nothing more */
        return;
    n = split_piece(p, way, q);
    for (int i = 0; i < n; i++)
        replay_rec(v, &q[i], lu + (way & 1), lv + (way >> 1), fn, ctx, dropped);
}

void za_screen_walk(const za_view *v, const za_hpatch *p, int cap, za_leaf_fn fn, void *ctx, uint32_t *dropped)
{
    int splits[4] = {-1, -1, -1, -1}, rec;
    uint32_t key;
    size_t start = memo_at;
    if (cap < 0)
        return;
    cap = za_min32(cap, ZA_SUBDIV_MAX_DEPTH);
    key = memo_mode == ZA_WALK_MEMO_OFF ? 0 : patch_key(p, cap);
    if (memo_mode == ZA_WALK_MEMO_REPLAY && memo_at < memo_end) {
        if (memo_get(32) == key) {
            replay_rec(v, p, 0, 0, fn, ctx, dropped);
            return;
        }
        memo_mode = ZA_WALK_MEMO_OFF; /* out of step: walked from here on */
    }
    rec = memo_mode == ZA_WALK_MEMO_RECORD && memo_put(key, 32);
    walk_rec(v, p, 0, 0, cap, 0, splits, rec, fn, ctx, dropped);
    if (rec && !memo_full)
        memo_end = memo_at;
    else if (rec)
        memo_at = start; /* the part of a patch that did not fit */
}


/* ------------------------------------------------------------- bound */

#define BOUND_LEAVES_LOG2 6 /* refine the bound down to pieces of at most 2^6 leaves */
#define BOUND_LEVELS 8      /* or this deep */
#define SPAN_MAX ((int64_t)1 << 28)         /* a piece's projected box, 2^12 pixels (Q16.16): keeps g in 2^57 */
#define CORNER_MAX ((int64_t)1 << 36)       /* projections within 2^20 pixels (Q16.16) */


/* The levels below piece p at which its curves may still split: k[0] in u
 * (along a row), k[1] in v (see screen_walk.h); 0 when it has no bound (a
 * control point not clear of the near plane, or projected too far). */
static int split_levels(const za_view *v, const za_hpatch *p, int k[2])
{
    const int64_t tol = EYE_BENT_Q16; /* any curve may be bent */
    int64_t q[2][16], far = 0, err, dw_u = 0, dw_v = 0;
    int32_t wmin = INT32_MAX, wmax = 0;
    for (int i = 0; i < 16; i++) {
        int32_t w = p->c[2][i];
        if (w <= v->w_near + ROUND_LSB)
            return 0;
        za_view_project(v, p->c[0][i], p->c[1][i], w, &q[0][i], &q[1][i]);
        far = za_max64(far, za_max64(abs64(q[0][i] - v->cx_q16), abs64(q[1][i] - v->cy_q16)));
        wmin = za_min32(wmin, w);
        wmax = za_max32(wmax, w);
    }
    if (far > CORNER_MAX)
        return 0;
    /* a point off by ROUND_LSB in x, y and w moves (f + |p|) ROUND_LSB / w
     * on screen; twice that for a box, 1 LSB each for the truncations */
    err = 2 * (ROUND_LSB * (v->focal_q16 + far) / wmin + 1);
    if (2 * err >= tol)
        return 0;
    /* D_w along a row (u) and a column (v), the same for both axes */
    for (int m = 0; m < 4; m++)
        for (int n = 0; n < 3; n++) {
            int r = m * 4 + n, c = n * 4 + m;
            dw_u = za_max64(dw_u, abs64((int64_t)p->c[2][r + 1] - p->c[2][r]));
            dw_v = za_max64(dw_v, abs64((int64_t)p->c[2][c + 4] - p->c[2][c]));
        }
    k[0] = k[1] = 0;
    for (int a = 0; a < 2; a++) {
        int64_t lo = INT64_MAX, hi = INT64_MIN, g[16], s;
        for (int i = 0; i < 16; i++) {
            lo = za_min64(lo, q[a][i]);
            hi = za_max64(hi, q[a][i]);
        }
        s = hi - lo;
        if (s > SPAN_MAX)
            return 0;
        /* g = w (q - centre), linear in the homogeneous coordinates */
        for (int i = 0; i < 16; i++)
            g[i] = (int64_t)p->c[2][i] * (q[a][i] - (lo + s / 2));
        for (int d = 0; d < 2; d++) { /* d = 0: along a row (u), 1: along a column (v) */
            int64_t dg = 0, dw = d ? dw_v : dw_u, b;
            int r = 0;
            for (int m = 0; m < 4; m++)
                for (int n = 0; n < 3; n++) {
                    int i = d ? n * 4 + m : m * 4 + n, j = i + (d ? 4 : 1);
                    dg = za_max64(dg, abs64(g[j] - g[i]));
                }
            /* 3 (D_g + S/2 D_w) / w_min; g is off by up to w where q was truncated */
            b = 3 * ((dg + 2 * (int64_t)wmax + (s / 2 + 1) * dw) / wmin + 1);
            while (r <= ZA_SUBDIV_MAX_DEPTH && b > (tol - err) << r)
                r++;
            k[d] = za_max32(k[d], r);
        }
    }
    return 1;
}

/* What the view sees of a piece, into box: the piece itself when its
 * control points all project into the view or within ZA_LEAF_PX pixels (or
 * at the depth cap), else its quadrants that are not culled: the box is as
 * tight along the view's edges as pixel-sized pieces make it.  visible:
 * p is known not to be culled (bound_rec's piece). */
static void box_rec(const za_view *v, const za_hpatch *p, int level, int visible, za_hbox *box)
{
    const int64_t fits = (int64_t)ZA_LEAF_PX << 16;
    int64_t x0 = INT64_MAX, x1 = INT64_MIN, y0 = INT64_MAX, y1 = INT64_MIN;
    za_hpatch q[4];
    int near = 0;
    if (!visible && za_piece_culled(v, p))
        return;
    for (int i = 0; i < 16 && !near; i++) {
        int64_t px, py;
        near = p->c[2][i] <= v->w_near;
        if (near)
            break;
        za_view_project(v, p->c[0][i], p->c[1][i], p->c[2][i], &px, &py);
        x0 = za_min64(x0, px);
        x1 = za_max64(x1, px);
        y0 = za_min64(y0, py);
        y1 = za_max64(y1, py);
    }
    if (!near && ((x0 >= 0 && y0 >= 0 && x1 <= ((int64_t)v->width << 16) && y1 <= ((int64_t)v->height << 16)) ||
                  (x1 - x0 <= fits && y1 - y0 <= fits))) {
        za_hbox_add(box, p);
        return;
    }
    if (level >= ZA_SUBDIV_MAX_DEPTH) /* across the near plane at the cap: clipped */
        return;
    za_split4(p, q);
    for (int i = 0; i < 4; i++)
        box_rec(v, &q[i], level + 1, 0, box);
}

/* inside: p is below a stays_inside piece (not culled, and what the view
 * sees of it is all of it). */
static void bound_rec(const za_view *v, const za_hpatch *p, int level, int inside, za_hbox *box,
                      za_screen_bound *out)
{
    za_hpatch q[4];
    int k[2], bounded;
    if (!inside) {
        int32_t lo[3], hi[3];
        za_hull_box(p, lo, hi);
        if (za_piece_culled_box(v, p, lo, hi)) { /* a coarser leaf may still reach over it */
            for (int c = 0; c <= ZA_SUBDIV_MAX_DEPTH; c++)
                out->leaves[c]++;
            out->depth = za_max32(out->depth, level - 1);
            return;
        }
        inside = stays_inside(v, lo, hi);
    }
    bounded = split_levels(v, p, k);
    if ((!bounded || k[0] + k[1] > BOUND_LEAVES_LOG2) && level < BOUND_LEVELS) {
        za_split4(p, q);
        for (int i = 0; i < 4; i++)
            bound_rec(v, &q[i], level + 1, inside, box, out);
        return;
    }
    if (box && inside) /* every control point projects into the view: box_rec's own choice */
        za_hbox_add(box, p);
    else if (box)
        box_rec(v, p, level, 1, box); /* not culled: tested above */
    if (!bounded)
        k[0] = k[1] = ZA_SUBDIV_MAX_DEPTH;
    out->depth = za_max32(out->depth, za_min32(level + za_max32(k[0], k[1]), ZA_SUBDIV_MAX_DEPTH));
    for (int c = 0; c <= ZA_SUBDIV_MAX_DEPTH; c++) {
        int ru = c < level ? 0 : za_min32(k[0], c - level), rv = c < level ? 0 : za_min32(k[1], c - level);
        out->leaves[c] += (uint64_t)1 << (ru + rv);
    }
}

void za_screen_bound_patch(const za_view *v, const za_hpatch *p, za_hbox *box, za_screen_bound *out)
{
    out->depth = -1;
    for (int c = 0; c <= ZA_SUBDIV_MAX_DEPTH; c++)
        out->leaves[c] = 0;
    bound_rec(v, p, 0, 0, box, out);
    for (int c = 0; c <= ZA_SUBDIV_MAX_DEPTH; c++) /* at most 2^c by 2^c pieces */
        out->leaves[c] = out->depth < 0 ? 0 : za_min64(out->leaves[c], (uint64_t)1 << (2 * c));
}
