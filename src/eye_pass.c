/* eye_pass.c - the only file that writes the eye's pixels (see eye_pass.h). */
#include <string.h>

#include "coverage.h"
#include "eye_pass.h"
#include "tri.h"

#define PIX (ZA_MAX_W * ZA_MAX_H)
#define ONE15 32768
#define SAME_SURFACE_MAX ((int64_t)1 << 30)  /* cap: 1/4 of the depth range */
#define TAG_BITS ZA_TAG_BITS                 /* low bits of zf: patch tag and orientation */

uint32_t za_eye_zf[PIX];
static uint16_t eye_zb[PIX];
static uint16_t eye_tf[PIX], eye_tb[PIX]; /* each layer's same-surface tolerance: its pieces' largest, Q0.16 */
static uint16_t eye_flo[PIX], eye_fhi[PIX]; /* the front layer's depths: its pieces' corners' least and greatest, Q0.16 */
za_q1_15 za_eye_af[PIX];
static za_q1_15 eye_ab[PIX];
static za_q3_13 eye_rgb[3][PIX];
uint32_t za_eye_sd[PIX]; /* the surface at the pixel centre (formats.h) */
static uint32_t eye_sn[PIX];
uint16_t za_eye_fc[PIX]; /* 0, or when that surface is the back layer's the front's depth there (Q0.16, >= 1) */
static uint16_t eye_fo[PIX]; /* the front layer's orientations on screen (formats.h) */
static uint16_t eye_fp[PIX]; /* its first piece's patch's two sheets (formats.h) */
static int eye_w, eye_h;
/* Per row, the columns [lo, hi) the visibility pass's pieces reached (lo
 * = hi: none): outside them every buffer above is as cleared, so the
 * clear, the back sources and the resolve visit these alone. */
static int16_t span_lo[ZA_MAX_H], span_hi[ZA_MAX_H];

/* The paint's store (eye_pass.h): per kept piece STORE_HEAD words, then its
 * cells' coverage row by row (uint16: a cell of 2.0 ends the store),
 *   [0] code >> 16   [1] (code >> 8) & 0xFF | (nx - 1) << 8 | (ny - 1) << 11 | wide << 14
 *   [2] tol >> 16    [3] (tol >> 8) & 0xFF   [4] x0 + 2^15   [5] y0 + 2^15
 * (code's low byte is the tag's, zero; tol's low byte cannot change a
 * comparison with codes whose low byte is zero); store_start[p]: where
 * patch p's pieces begin. */
#define STORE_HEAD 6
#define STORE_WORDS (ZA_EYE_STORE_BYTES / 2)
#define STORE_OFFSET 32768 /* x0, y0 biased to stay unsigned */
static uint16_t store[STORE_WORDS];
static uint32_t store_start[ZA_MAX_PATCHES + 1];
static uint32_t store_len;
static int store_patches; /* patches whose start is set */
static int store_full;    /* a piece did not fit: the paint walks again */
static uint32_t store_cap = STORE_WORDS; /* words used (za_eye_store_limit) */

/* The paint's colours of the current patch at source pixels, direct-mapped
 * on 32 x 32 tiles of the image (16 KiB; a pixel on the line between two
 * large parts of the walk is met again only after the first: 16 x 16
 * tiles miss more, 64 x 64 gain little): a pixel's pieces of one patch come one
 * soon after the other, and its colour depends on the patch and the
 * source's lit values only.  Key: source pixel + 1 (0: empty), cleared
 * when the patch changes. */
#define COLOUR_TILE 32
static uint32_t colour_key[COLOUR_TILE * COLOUR_TILE];
static int32_t colour_val[COLOUR_TILE * COLOUR_TILE][3];
static int colour_patch = -1;

/* Back sources: the pixel itself, then its 8 neighbours; a front layer's
 * are looked at row by row, as borrow_silhouettes (shadow_pixels.c) takes a
 * silhouette front's, so that both agree where depths tie. */
static const int8_t back_dx[9] = {0, -1, 1, 0, 0, -1, 1, -1, 1};
static const int8_t back_dy[9] = {0, 0, 0, -1, 1, -1, -1, 1, 1};
static const uint8_t row_major[9] = {0, 5, 3, 6, 1, 2, 7, 4, 8};

/* Zero n elements of each array from element i (of arrays of element size sz). */
#define ZERO_RUN(arr, i, n) memset(&(arr)[i], 0, (size_t)(n) * sizeof(arr)[0])

void za_eye_clear(int width, int height)
{
    /* the last frame's pieces reached only its spans (the arrays start zero) */
    for (int y = 0; y < ZA_MAX_H; y++) {
        size_t i = (size_t)y * ZA_MAX_W + (size_t)span_lo[y];
        int n = span_hi[y] - span_lo[y];
        ZERO_RUN(za_eye_af, i, n);
        ZERO_RUN(eye_ab, i, n);
        ZERO_RUN(eye_rgb[0], i, n);
        ZERO_RUN(eye_rgb[1], i, n);
        ZERO_RUN(eye_rgb[2], i, n);
        ZERO_RUN(za_eye_fc, i, n);
        span_lo[y] = span_hi[y] = 0;
    }
    eye_w = width;
    eye_h = height;
    store_len = 0;
    store_patches = 0;
    store_full = 0;
    colour_patch = -1; /* a new frame's lights */
}

void za_eye_size(int *width, int *height)
{
    *width = eye_w;
    *height = eye_h;
}

void za_eye_row_span(int y, int *lo, int *hi)
{
    *lo = span_lo[y];
    *hi = span_hi[y];
}

za_q1_15 za_eye_front_coverage(int x, int y) { return za_eye_af[y * ZA_MAX_W + x]; }

/* Depth code (Q0.32 of [w_lo, w_hi]) of homogeneous w, clamped. */
static uint32_t depth_code(const za_view *v, int64_t w)
{
    int64_t t = w - v->w_lo, range = (int64_t)v->w_hi - v->w_lo;
    if (t <= 0)
        return 0;
    if (t >= range)
        return UINT32_MAX;
    return (uint32_t)(((uint64_t)t << 32) / (uint64_t)range);
}

/* A piece's depth (mean of its corners) and same-surface tolerance: how
 * much the surface's depth changes over ZA_SAME_SURFACE_PX pixels, from the
 * planes of its two triangles (exact for foreshortened pieces, whose depth
 * extent alone says little), plus a floor for numerical noise; when
 * range is not NULL its corners' least and greatest codes' upper halves;
 * and whether it is wide along its slope: its corners' depths over
 * ZA_LEAF_PX pixels of it apart (a flat piece of screen_walk.c). */
static ZA_ALWAYS_INLINE void piece_depth(const za_view *v, const za_leaf *l, uint32_t *code, uint32_t *tol,
                                         uint16_t range[2], int *wide)
{
    /* the corners P00 P03 P33 P30 (za_corner_index) */
    const int32_t w0 = l->hp->c[2][0], w1 = l->hp->c[2][3], w2 = l->hp->c[2][15], w3 = l->hp->c[2][12];
    const uint32_t c[4] = {depth_code(v, w0), depth_code(v, w1), depth_code(v, w2), depth_code(v, w3)};
    /* the codes' top 24 bits, for the slope */
    const int32_t c8[4] = {(int32_t)(c[0] >> 8), (int32_t)(c[1] >> 8), (int32_t)(c[2] >> 8), (int32_t)(c[3] >> 8)};
    uint32_t lo = c[0], hi = c[0];
    int64_t t;
    for (int i = 1; i < 4; i++) {
        lo = c[i] < lo ? c[i] : lo;
        hi = c[i] > hi ? c[i] : hi;
    }
    if (range)
        range[0] = (uint16_t)(lo >> 16), range[1] = (uint16_t)(hi >> 16);
    *code = depth_code(v, ((int64_t)w0 + w1 + w2 + w3) / 4);
    t = za_leaf_slope(l, c8);
    /* over ZA_LEAF_PX pixels of its slope, uncapped (a capped edge-on piece
     * is not a flat one); a degenerate piece covers nothing */
    *wide = t >= 0 && (int64_t)(hi - lo) > t * 256 * ZA_LEAF_PX;
    if (t >= 0)
        t = za_min64(t * 256 * ZA_SAME_SURFACE_PX, SAME_SURFACE_MAX);
    else /* both triangles degenerate: the depth extent */
        t = 2 * (int64_t)(hi - lo);
    *tol = (uint32_t)za_min64(t + ZA_SAME_SURFACE_EPS, UINT32_MAX);
}

static int near32(uint32_t a, uint32_t b, uint32_t tol) { return (a > b ? a - b : b - a) <= tol; }

/* A piece's tolerance against pixel i's front (back) layer: the larger of
 * its own and the layer's, so that a piece and a layer agree whichever came
 * first (a steep piece and a flat one at a silhouette), in both passes. */
static uint32_t front_tol(uint32_t tol, size_t i)
{
    uint32_t t = (uint32_t)eye_tf[i] << 16;
    return tol > t ? tol : t;
}
static uint16_t back_tol(uint16_t tol16, size_t i) { return tol16 > eye_tb[i] ? tol16 : eye_tb[i]; }
static uint16_t max16(uint16_t a, uint16_t b) { return a > b ? a : b; }
static uint16_t min16(uint16_t a, uint16_t b) { return a < b ? a : b; }

/* Whether a piece of tag `tag` is of another patch than pixel i's front
 * layer's first piece. */
static int other_patch(size_t i, uint32_t tag) { return (za_eye_zf[i] & ZA_TAG_PATCH) != (tag & ZA_TAG_PATCH); }

/* Whether a piece's depth code lies within pixel i's front layer's
 * front_tol, a quarter more for a piece wide along its slope (piece_depth)
 * of the layer's first piece's patch: pieces up to 3 pixels along it
 * (screen_walk.c) put the corners' means of two pieces of one surface over
 * one pixel up to 4.3 pixels of it apart, past the tolerance's 4 (another
 * patch's piece, as at a contact, keeps it). */
static int front_near(size_t i, uint32_t code, uint32_t tol, uint32_t tag, int wide)
{
    uint64_t t = front_tol(tol, i);
    uint32_t zf = za_eye_zf[i] & ~TAG_BITS;
    if (wide && !other_patch(i, tag))
        t += t >> 2;
    return (uint64_t)(code > zf ? code - zf : zf - code) <= t;
}

/* Whether a piece (depth code, tolerance tol, tol16 its upper half + 1, its
 * corners' depths range[0..1], Q0.16) joins pixel i's front layer: within
 * front_tol, and when of another patch than the layer's first piece, where
 * its depths and the layer's meet within the lesser tolerance (eye_pass.h:
 * not a surface seen past a contour, whose slivers' slope takes in
 * anything behind them). */
static int front_joins(size_t i, uint32_t code, uint32_t tol, uint16_t tol16, const uint16_t range[2], uint32_t tag,
                       int wide)
{
    int32_t gap;
    if (!front_near(i, code, tol, tag, wide))
        return 0;
    if (!other_patch(i, tag))
        return 1;
    gap = za_max32((int32_t)range[0] - eye_fhi[i], (int32_t)eye_flo[i] - range[1]);
    return gap <= (int32_t)min16(tol16, eye_tf[i]);
}

static za_q1_15 add_sat(za_q1_15 a, int32_t b)
{
    int32_t s = a + b;
    return (za_q1_15)(s > 0xFFFF ? 0xFFFF : s);
}


static uint32_t piece_tag(const za_eye_ctx *e, const za_cover *cv) { return za_tag(e->patch, cv->orient > 0); }

/* What centre_depth needs of a leaf at every pixel, set up once a leaf
 * (on its first pixel): its two triangles (P00 P03 P33, P00 P33 P30), each
 * one's doubled area's sign and its corners' 2^30 wmin / w_i (w >= wmin > 0:
 * in (0, 2^30]), and the depth code of the corners' mean. */
typedef struct {
    int ready;
    int sign[2];           /* +1, -1, or 0 for a degenerate triangle */
    int64_t wmin[2];       /* the least w of each triangle's corners */
    int64_t ratio[2][3];   /* 2^30 wmin / w per corner, in tri's order */
    uint32_t mean_code;    /* depth_code of the corners' mean w (piece_depth's code, set by the caller) */
    int32_t x0, x1, y0, y1; /* box of the outline (Q24.7, set by the caller): no centre outside it lies inside */
    int wshift[2];         /* per triangle: its doubled area >> wshift <= 2^16 */
    int tri;               /* the last centre's triangle and its corners' weights: */
    int64_t weight[3];     /* barycentric >> wshift, each <= 2^16 (the corners' mean: 2^14 each) */
    int64_t ex[5], ey[5];  /* the edges 0-2, 1-2, 0-1, 2-3, 3-0 (Q24.7 differences) */
    int64_t area[2];       /* the triangles' doubled areas (Q.14): the edges 1-2 and 2-3's values at P00 */
    int normals;           /* nc (eye space) set: 1, the piece has no normal: -1, 0 before */
    int32_t nc[4][3];      /* eye space, below 2^30 (za_shade_corner_normals) */
} centre_setup;

static const int tri[2][3] = {{0, 1, 2}, {0, 2, 3}};

/* Triangle t's part: its doubled area's sign and weight shift, its
 * corners' (w in tri's order) least w and ratios (triangle 1 after 0:
 * their shared corners' ratios are 0's when their least w is). */
static ZA_ALWAYS_INLINE void centre_setup_tri(centre_setup *cs, int t, int64_t area, int32_t wa, int32_t wb, int32_t wc)
{
    int64_t a = area < 0 ? -area : area, wmin = za_min32(wa, za_min32(wb, wc));
    cs->sign[t] = area > 0 ? 1 : area < 0 ? -1 : 0;
    /* the least shift with a >> shift <= 2^16: from a's bit length, one more
     * when a >> (length - 17) is above 2^16 */
    cs->wshift[t] = a <= (int64_t)1 << 16 ? 0 : (int)za_bit_length64((uint64_t)a) - 17;
    cs->wshift[t] += a >> cs->wshift[t] > (int64_t)1 << 16;
    cs->wmin[t] = wmin;
    if (t == 1 && wmin == cs->wmin[0]) { /* P00 and P33 as in triangle 0 */
        cs->ratio[1][0] = cs->ratio[0][0];
        cs->ratio[1][1] = cs->ratio[0][2];
    } else {
        cs->ratio[t][0] = (wmin << 30) / wa;
        cs->ratio[t][1] = (wmin << 30) / wb;
    }
    cs->ratio[t][2] = (wmin << 30) / wc;
}

static void centre_setup_leaf(const za_leaf *l, centre_setup *cs)
{
    /* the corners P00 P03 P33 P30's w; the triangles as tri[] */
    const int32_t w0 = l->hp->c[2][0], w1 = l->hp->c[2][3], w2 = l->hp->c[2][15], w3 = l->hp->c[2][12];
    static const int from[5] = {0, 1, 0, 2, 3}, to[5] = {2, 2, 1, 3, 0};
    cs->area[0] = za_edge_fn(l->sx[0], l->sy[0], l->sx[1], l->sy[1], l->sx[2], l->sy[2]);
    cs->area[1] = za_edge_fn(l->sx[0], l->sy[0], l->sx[2], l->sy[2], l->sx[3], l->sy[3]);
    centre_setup_tri(cs, 0, cs->area[0], w0, w1, w2);
    centre_setup_tri(cs, 1, cs->area[1], w0, w2, w3);
    for (int k = 0; k < 5; k++)
        cs->ex[k] = l->sx[to[k]] - l->sx[from[k]], cs->ey[k] = l->sy[to[k]] - l->sy[from[k]];
    cs->ready = 1;
}

/* Whether point (px, py) (Q24.7) lies inside the leaf's outline: the
 * crossings of the ray to its right, each edge taken half-open in y (so a
 * vertex on the ray counts once), as the coverage's fill. */
static int outline_holds(const za_leaf *l, int32_t px, int32_t py)
{
    int in = 0;
    for (int i = 0, j = l->n - 1; i < l->n; j = i++) {
        int32_t xi = l->px[i], yi = l->py[i], xj = l->px[j], yj = l->py[j];
        if ((yi > py) != (yj > py)) {
            int64_t side = za_edge_fn(xj, yj, xi, yi, px, py); /* (crossing x - px) * (yi - yj) */
            in ^= yi > yj ? side > 0 : side < 0;
        }
    }
    return in;
}

/* The piece's depth code (Q0.32) at pixel (x, y)'s centre: 1/w is affine on
 * screen across a triangle, so w = 1 / sum(weight_i / w_i), in the triangle
 * of the corners' quad that holds the centre (else the nearer one, its
 * weights clamped at 0: the triangle's nearest point, roughly).  The
 * weights are the screen barycentric ones (Q.14, scaled by twice the area),
 * oriented so that the area is >= 0; a triangle's least weight >= 0 when it
 * holds the centre.  Returns whether the centre lies inside the piece's
 * outline; *code is left alone when it does not and `always` is 0.  The
 * outline's triangles and edges lie within its box: a centre strictly
 * outside it is not inside. */
static ZA_ALWAYS_INLINE int centre_depth(const za_view *v, const za_leaf *l, centre_setup *cs, int always, int32_t x,
                                         int32_t y, uint32_t *code)
{
    int32_t px = x * ZA_SUBPX_ONE + ZA_SUBPX_ONE / 2, py = y * ZA_SUBPX_ONE + ZA_SUBPX_ONE / 2;
    int64_t dx, dy, d, a0, a1, a2, b0, b1, b2, m0, m1, e0, e1, e2, sum, s;
    const int64_t *ratio;
    int t, inside;
    if (!always && (px < cs->x0 || px > cs->x1 || py < cs->y0 || py > cs->y1))
        return 0;
    if (!cs->ready)
        centre_setup_leaf(l, cs);
    /* edge functions: of the sides 1-2, 2-0, 0-1 (triangle 0: a) and 2-3,
     * 3-0, 0-2 (triangle 1: b), the diagonal's shared with a sign; written
     * out, as everything below (a loop costs as much again).  Each from
     * P00: an edge's function is affine, so its value at P00 (0 on the
     * edges through it, a triangle's doubled area on 1-2 and 2-3) plus its
     * steps from there, the same integers as from the edge's own start;
     * corners and centres below 2^27 (Q24.7 of 2^20 pixels): products
     * below 2^56 */
    dx = px - l->sx[0], dy = py - l->sy[0];
    d = cs->ex[0] * dy - cs->ey[0] * dx;
    a0 = cs->ex[1] * dy - cs->ey[1] * dx + cs->area[0];
    a1 = -d;
    a2 = cs->ex[2] * dy - cs->ey[2] * dx;
    b0 = cs->ex[3] * dy - cs->ey[3] * dx + cs->area[1];
    b1 = cs->ex[4] * dy - cs->ey[4] * dx;
    b2 = d;
    if (cs->sign[0] < 0)
        a0 = -a0, a1 = -a1, a2 = -a2;
    if (cs->sign[1] < 0)
        b0 = -b0, b1 = -b1, b2 = -b2;
    m0 = cs->sign[0] ? za_min64(a0, za_min64(a1, a2)) : INT64_MIN;
    m1 = cs->sign[1] ? za_min64(b0, za_min64(b1, b2)) : INT64_MIN;
    t = m1 > m0;
    inside = l->n == 4 ? (t ? m1 : m0) >= 0 : outline_holds(l, px, py);
    if (!always && !inside)
        return 0;
    e0 = za_max64(t ? b0 : a0, 0), e1 = za_max64(t ? b1 : a1, 0), e2 = za_max64(t ? b2 : a2, 0);
    ratio = cs->ratio[t];
    sum = e0 + e1 + e2;
    s = e0 * ratio[0] + e1 * ratio[1] + e2 * ratio[2];
    cs->tri = t;
    if (s <= 0 || s / sum <= 0) { /* degenerate: the corners' mean */
        cs->weight[0] = cs->weight[1] = cs->weight[2] = 1 << 14;
        *code = cs->mean_code;
        return inside;
    }
    cs->weight[0] = za_min64(e0 >> cs->wshift[t], 1 << 16);
    cs->weight[1] = za_min64(e1 >> cs->wshift[t], 1 << 16);
    cs->weight[2] = za_min64(e2 >> cs->wshift[t], 1 << 16);
    /* s / sum = 2^30 wmin / w, the weights' mean of 2^30 wmin / w_i */
    *code = depth_code(v, (cs->wmin[t] << 30) / (s / sum));
    return inside;
}

/* Octahedral code of a unit normal (Q2.30): field = Q1.13 + 8192, in
 * 1..16383 (0 marks "no normal"). */
static uint32_t oct_field(int64_t a) { return (uint32_t)(za_clamp32((int32_t)a, 1 - ZA_OCT_ONE, ZA_OCT_ONE - 1) + ZA_OCT_ONE); }

static ZA_ALWAYS_INLINE uint32_t oct_encode(const za_q2_30 n[3])
{
    int64_t ax = n[0] < 0 ? -(int64_t)n[0] : n[0], ay = n[1] < 0 ? -(int64_t)n[1] : n[1];
    int64_t l1 = ax + ay + (n[2] < 0 ? -(int64_t)n[2] : n[2]), u, v;
    if (l1 == 0) /* no direction left (a corner turned to world below 1 LSB): no normal */
        return 0;
    u = za_div_round64((int64_t)n[0] * ZA_OCT_ONE, l1), v = za_div_round64((int64_t)n[1] * ZA_OCT_ONE, l1);
    if (n[2] < 0) { /* the lower half folds over the diagonals */
        int64_t fu = ZA_OCT_ONE - (v < 0 ? -v : v), fv = ZA_OCT_ONE - (u < 0 ? -u : u);
        u = n[0] < 0 ? -fu : fu;
        v = n[1] < 0 ? -fv : fv;
    }
    return oct_field(u) << 18 | oct_field(v) << 4;
}

/* The last code decoded and its normal: the shadow pass asks for one
 * pixel's surface several times (refine_edges), and neighbouring pixels
 * of one planar piece share its code. */
static uint32_t oct_last = 0; /* word >> 4 (no back source bits); 0: none */
static za_q2_30 oct_last_n[3];

/* (Inline in both callers, za_eye_surface_at and za_eye_normal: a call
 * for every surface decoded cost floating.scn 3.2 M instructions.) */
static ZA_ALWAYS_INLINE int oct_decode(uint32_t word, za_q2_30 n[3])
{
    int64_t u = (int64_t)(word >> 18) - ZA_OCT_ONE, v = (int64_t)((word >> 4) & ((1u << ZA_OCT_BITS) - 1)) - ZA_OCT_ONE;
    int64_t au = u < 0 ? -u : u, av = v < 0 ? -v : v, m[3];
    if ((word >> 18) == 0)
        return 0;
    if (word >> 4 != oct_last) {
        m[2] = ZA_OCT_ONE - au - av;
        m[0] = m[2] >= 0 ? u : (u < 0 ? -(ZA_OCT_ONE - av) : ZA_OCT_ONE - av);
        m[1] = m[2] >= 0 ? v : (v < 0 ? -(ZA_OCT_ONE - au) : ZA_OCT_ONE - au);
        za_normalize3_fast(m, oct_last_n); /* a shading normal: 2 LSB of Q2.30 is plenty; m != 0 */
        oct_last = word >> 4;
    }
    for (int k = 0; k < 3; k++)
        n[k] = oct_last_n[k];
    return 1;
}

/* The piece's normal at the last centre centre_depth saw: its corners'
 * normals (set up once a piece) with the centre's screen weights in its
 * triangle, so that it turns within the piece as the surface does (one
 * normal a piece put the terminator up to half a piece off), turned to
 * world; its octahedral code (which needs no unit vector), 0 when the piece
 * has none. */
/* A corner normal (eye space, below 2^30) turned to world: R^T c >> 30. */
static void corner_to_world(const za_view *v, const int32_t c[3], za_q2_30 n[3])
{
    for (int k = 0; k < 3; k++)
        n[k] = (za_q2_30)za_asr64((int64_t)c[0] * v->axis[0][k] + (int64_t)c[1] * v->axis[1][k] +
                                      (int64_t)c[2] * v->axis[2][k],
                                  30);
}

static ZA_ALWAYS_INLINE uint32_t centre_normal(const za_view *v, const za_leaf *l, centre_setup *cs)
{
    int64_t m[3];
    za_q2_30 n[3];
    const int32_t *c0 = cs->nc[tri[cs->tri][0]], *c1 = cs->nc[tri[cs->tri][1]], *c2 = cs->nc[tri[cs->tri][2]];
    if (!cs->normals)
        cs->normals = za_shade_corner_normals(l->hp, 0, cs->nc) ? 1 : -1;
    if (cs->normals < 0)
        return 0;
    /* m >> 18 below 2^30 (weights <= 2^16 each); about 2^27 long inside
     * the triangle (weights summing to 2^15..2^16) */
    m[0] = za_asr64(cs->weight[0] * c0[0] + cs->weight[1] * c1[0] + cs->weight[2] * c2[0], 18);
    m[1] = za_asr64(cs->weight[0] * c0[1] + cs->weight[1] * c1[1] + cs->weight[2] * c2[1], 18);
    m[2] = za_asr64(cs->weight[0] * c0[2] + cs->weight[1] * c1[2] + cs->weight[2] * c2[2], 18);
    /* to world (R^T m) */
    n[0] = (za_q2_30)za_asr64(m[0] * v->axis[0][0] + m[1] * v->axis[1][0] + m[2] * v->axis[2][0], 30);
    n[1] = (za_q2_30)za_asr64(m[0] * v->axis[0][1] + m[1] * v->axis[1][1] + m[2] * v->axis[2][1], 30);
    n[2] = (za_q2_30)za_asr64(m[0] * v->axis[0][2] + m[1] * v->axis[1][2] + m[2] * v->axis[2][2], 30);
    if (!n[0] && !n[1] && !n[2]) /* corners opposed (a fold within the piece): the first's */
        corner_to_world(v, c0, n);
    return oct_encode(n);
}

uint32_t za_eye_plane_normal(const za_view *eye, const za_hpatch *hp)
{
    int32_t nc[4][3];
    za_q2_30 n[3];
    if (!za_shade_corner_normals(hp, 1, nc))
        return 0;
    corner_to_world(eye, nc[0], n);
    return oct_encode(n);
}

/* A depth code (Q0.32) as za_eye_fc keeps it: Q0.16 rounded to nearest, at
 * least 1 (1/65536 of the range, well under a pixel's Z). */
static uint16_t fc_of(uint32_t code)
{
    return (uint16_t)za_clamp32((int32_t)((code >> 16) + (code >> 15 & 1)), 1, 0xFFFF);
}
/* za_eye_fc of pixel i when a back piece takes its record: the front's depth
 * at the centre, from the record the front layer had */
static uint16_t fc_front(size_t i) { return za_eye_back_at(i) ? za_eye_fc[i] : fc_of(za_eye_surface_code(i)); }

/* Record the piece's surface at pixel i = (x, y) as the pixel's surface:
 * its depth at the centre and its normal there; fc: 0 for a front layer's
 * piece, else the front's depth (za_eye_fc). */
static ZA_ALWAYS_INLINE void record(const za_eye_ctx *e, const za_leaf *l, centre_setup *cs, size_t i, uint32_t code,
                                    int held, uint16_t fc)
{
    /* the code truncated to 24 bits (2^-24 of the range, far under the
     * same-surface tolerance), the piece's own patch, whether it holds the
     * centre */
    za_eye_sd[i] = (code & ZA_SD_CODE) | (uint32_t)(e->patch & 0x7F) << 1 | (uint32_t)held;
    eye_sn[i] = e->plane_sn ? e->plane_sn : centre_normal(e->eye, l, cs);
    za_eye_fc[i] = fc;
}

/* eye_fo once a piece of tag `tag` and coverage cov (Q1.15) joins the
 * front layer (fo 0: the layer's first piece); rec: the pixel's surface is
 * now this piece's.  Orientation 1's coverage is kept at half (Q1.14),
 * truncated: 2^-15 a piece, far under any share it decides. */
static uint16_t fo_join(uint16_t fo, uint32_t tag, int32_t cov, int rec)
{
    uint32_t o = tag & 1u, c = (fo & ZA_FO_COVER) + (o ? (uint32_t)cov >> 1 : 0);
    return (uint16_t)((rec ? o << 15 : fo & ZA_FO_REC) | (c > ZA_FO_COVER ? ZA_FO_COVER : c));
}

/* The far side of a fold of the front layer's own patch (see eye_pass.h). */
static int fold_far_side(uint32_t zf, uint32_t tag)
{
    return (zf & TAG_BITS) == (tag ^ 1u);
}

/* eye_fp once a piece of tag `tag` and coverage cov (Q1.15) joins the
 * front layer of first tag zf: its coverage, Q1.7 rounded to nearest
 * (saturating), added to that of the first piece's orientation (low byte)
 * or the other (high byte) when of the first piece's patch. */
static uint16_t fp_join(uint16_t fp, uint32_t zf, uint32_t tag, int32_t cov)
{
    unsigned shift = ((zf ^ tag) & 1u) * 8; /* the patch's: fold_far_side */
    uint32_t c;
    if ((zf ^ tag) & ZA_TAG_PATCH)
        return fp;
    c = (fp >> shift & 0xFFu) + (((uint32_t)cov + 128) >> 8);
    return (uint16_t)((fp & ~(0xFFu << shift)) | (c > 0xFFu ? 0xFFu : c) << shift);
}

/* Keep the piece (its code without the tag, tolerance and coverage) for
 * the paint; once one does not fit, none is kept. */
static void keep(const za_eye_ctx *e, uint32_t code, uint32_t tol, int wide, const za_cover *cv)
{
    uint32_t n = STORE_HEAD + (uint32_t)(cv->nx * cv->ny), over = 0;
    uint16_t *w = store + store_len;
    if (store_full || store_len + n > store_cap || cv->x0 < -STORE_OFFSET || cv->y0 < -STORE_OFFSET ||
        cv->x0 >= STORE_OFFSET || cv->y0 >= STORE_OFFSET) {
        store_full = 1;
        return;
    }
    while (store_patches <= e->patch)
        store_start[store_patches++] = store_len;
    w[0] = (uint16_t)(code >> 16);
    w[1] = (uint16_t)((code >> 8 & 0xFFu) | (uint32_t)(cv->nx - 1) << 8 | (uint32_t)(cv->ny - 1) << 11 |
                      (uint32_t)wide << 14);
    w[2] = (uint16_t)(tol >> 16);
    w[3] = (uint16_t)(tol >> 8 & 0xFFu);
    w[4] = (uint16_t)(cv->x0 + STORE_OFFSET);
    w[5] = (uint16_t)(cv->y0 + STORE_OFFSET);
    w += STORE_HEAD;
    for (int r = 0; r < cv->ny; r++)
        for (int c = 0; c < cv->nx; c++) {
            over |= (uint32_t)cv->c[r][c];
            *w++ = (uint16_t)cv->c[r][c];
        }
    if (over > 0xFFFF) { /* a cell of 2.0 (cells are at most 2.0 = 65536) */
        store_full = 1;
        return;
    }
    store_len += n;
}

/* Row y's span grows to hold columns [lo, hi) (nothing when lo >= hi). */
static void span_add(int32_t y, int32_t lo, int32_t hi)
{
    if (lo >= hi)
        return;
    if (span_lo[y] == span_hi[y]) {
        span_lo[y] = (int16_t)lo;
        span_hi[y] = (int16_t)hi;
        return;
    }
    span_lo[y] = (int16_t)za_min32(span_lo[y], lo);
    span_hi[y] = (int16_t)za_max32(span_hi[y], hi);
}

void za_eye_visibility_leaf(void *ctx, const za_leaf *l)
{
    za_eye_ctx *e = ctx;
    za_cover cv;
    uint32_t code, tol, tag;
    uint16_t code16, tol16, range[2];
    int wide;
    centre_setup cs;
    cs.ready = cs.normals = 0;
    if (!za_cover_polygon(l->px, l->py, l->n, &cv))
        return;
    cs.x0 = cv.lo[0], cs.x1 = cv.hi[0], cs.y0 = cv.lo[1], cs.y1 = cv.hi[1];
    piece_depth(e->eye, l, &code, &tol, range, &wide);
    cs.mean_code = code;
    tag = piece_tag(e, &cv);
    code &= ~TAG_BITS;
    code16 = (uint16_t)(code >> 16);
    tol16 = (uint16_t)((tol >> 16) + 1);
    keep(e, code, tol, wide, &cv);
    e->leaves++;
    for (int r = 0; r < cv.ny; r++) {
        int32_t y = cv.y0 + r;
        if (y < 0 || y >= eye_h)
            continue;
        span_add(y, za_max32(cv.x0, 0), za_min32(cv.x0 + cv.nx, eye_w));
        for (int c = za_max32(-cv.x0, 0), end = za_min32(cv.nx, eye_w - cv.x0); c < end; c++) { /* on the image */
            int32_t x = cv.x0 + c, cov = cv.c[r][c];
            size_t i;
            uint32_t zf;
            if (cov == 0)
                continue;
            i = (size_t)y * ZA_MAX_W + (size_t)x;
            zf = za_eye_zf[i] & ~TAG_BITS;
            if (za_eye_af[i] == 0) {
                uint32_t sd;
                za_eye_zf[i] = code | tag;
                za_eye_af[i] = add_sat(0, cov);
                eye_fo[i] = fo_join(0, tag, cov, 1);
                eye_fp[i] = fp_join(0, tag, tag, cov);
                eye_tf[i] = tol16;
                eye_flo[i] = range[0], eye_fhi[i] = range[1];
                int held = centre_depth(e->eye, l, &cs, 1, x, y, &sd);
                record(e, l, &cs, i, sd, held, 0);
            } else if (front_joins(i, code, tol, tol16, range, tag, wide)) {
                uint32_t sd;
                int rec;
                za_eye_af[i] = add_sat(za_eye_af[i], cov);
                eye_fp[i] = fp_join(eye_fp[i], za_eye_zf[i], tag, cov);
                eye_tf[i] = max16(eye_tf[i], tol16);
                eye_flo[i] = min16(eye_flo[i], range[0]), eye_fhi[i] = max16(eye_fhi[i], range[1]);
                /* the piece holding the centre; where a fold puts two
                 * there, the nearer (the far side's normal is the wrong way);
                 * the fold's far side never behind a nearer piece that
                 * misses the centre (a silhouette pixel: it borrows,
                 * shadow_pixels.c) */
                rec = centre_depth(e->eye, l, &cs, 0, x, y, &sd) &&
                      (za_eye_back_at(i) || sd < za_eye_surface_code(i) || (!za_eye_held_at(i) && !fold_far_side(za_eye_zf[i], tag)));
                eye_fo[i] = fo_join(eye_fo[i], tag, cov, rec);
                if (rec)
                    record(e, l, &cs, i, sd, 1, 0);
            } else if (code < zf) { /* a nearer surface: front becomes back */
                uint32_t sd;
                eye_zb[i] = (uint16_t)(zf >> 16);
                eye_ab[i] = za_eye_af[i];
                eye_tb[i] = eye_tf[i];
                za_eye_zf[i] = code | tag;
                za_eye_af[i] = add_sat(0, cov);
                eye_fo[i] = fo_join(0, tag, cov, 1);
                eye_fp[i] = fp_join(0, tag, tag, cov);
                eye_tf[i] = tol16;
                eye_flo[i] = range[0], eye_fhi[i] = range[1];
                int held = centre_depth(e->eye, l, &cs, 1, x, y, &sd);
                if (!held && za_eye_held_at(i) && !za_eye_back_at(i))
                    za_eye_fc[i] = fc_of(sd); /* the centre still shows the old front, now the back
                                               * (of any patch: a fold's near sheet, a sliver of its
                                               * own patch nearer) */
                else
                    record(e, l, &cs, i, sd, held, 0);
            } else if (fold_far_side(za_eye_zf[i], tag)) {
                continue;
            } else if (eye_ab[i] == 0 || code16 < eye_zb[i] - back_tol(tol16, i)) {
                uint32_t sd;
                eye_zb[i] = code16;
                eye_ab[i] = add_sat(0, cov);
                eye_tb[i] = tol16;
                if ((!za_eye_held_at(i) || za_eye_back_at(i)) && other_patch(i, tag) && centre_depth(e->eye, l, &cs, 0, x, y, &sd))
                    record(e, l, &cs, i, sd, 1, fc_front(i));
            } else if (near32(code16, eye_zb[i], back_tol(tol16, i))) {
                uint32_t sd;
                eye_ab[i] = add_sat(eye_ab[i], cov);
                eye_tb[i] = max16(eye_tb[i], tol16);
                /* the centre's surface: a back piece holding it, unless the
                 * record is already a nearer one's */
                if ((!za_eye_held_at(i) || za_eye_back_at(i)) && other_patch(i, tag) &&
                    centre_depth(e->eye, l, &cs, 0, x, y, &sd) &&
                    (!za_eye_held_at(i) || sd < za_eye_surface_code(i)))
                    record(e, l, &cs, i, sd, 1, fc_front(i));
            }
        }
    }
}

/* The pixel whose surface's lit values stand for pixel i's layer that its
 * surface is not of: the back layer, or the front when the surface is the
 * back's. */
static size_t back_source(size_t i)
{
    unsigned k = eye_sn[i] & ZA_BACK_BITS;
    return (size_t)((int64_t)i + back_dx[k] + (int64_t)back_dy[k] * ZA_MAX_W);
}

/* The front layer's coverage of pixel i as the back sources and the
 * resolve weigh it, without the far side of a fold: at a contour the
 * fold's two sheets, facing opposite ways on screen, cover the same part
 * of the pixel, on the surface's side, and must not hide the back layer
 * beyond it (the teapot's outline over the floor: the body counted twice,
 * the floor's share lost).  So af less the overlap of its first piece's
 * patch's two sheets (the lesser of their coverages, eye_fp), and where
 * the pieces overlap still (af > 1) over a back layer and the surface is
 * the front's, at most the coverage of the pieces facing the way the
 * surface's piece faces (a fold across two patches; orientation 0's is af
 * less orientation 1's, unknown when af saturates). */
static int32_t front_cover(size_t i)
{
    int32_t af = za_eye_af[i], o1 = (int32_t)(eye_fo[i] & ZA_FO_COVER) * 2, cover = af;
    if (af < 0xFFFF) /* (Q1.7 to Q1.15) */
        cover = za_max32(af - za_min32(eye_fp[i] & 0xFF, eye_fp[i] >> 8) * 256, 0);
    if (af <= ONE15 || eye_ab[i] == 0 || za_eye_back_at(i))
        return cover;
    if (eye_fo[i] & ZA_FO_REC)
        return za_min32(o1, cover);
    return af < 0xFFFF ? za_min32(za_max32(af - o1, 0), cover) : cover;
}

/* The depth code of pixel i's surface's layer: the front's, or the
 * surface's own when it is the back layer's. */
static uint32_t surface_code(size_t i) { return za_eye_back_at(i) ? za_eye_surface_code(i) : za_eye_zf[i] & ~TAG_BITS; }

/* Whether pixel j's surface can stand for pixel i's front layer: a surface
 * of that layer's patch holding j's centre (as borrow_silhouettes takes). */
static int front_like(size_t j, size_t i) { return za_eye_held_at(j) && za_eye_patch_at(j) == (za_eye_zf[i] & ZA_TAG_PATCH); }

void za_eye_back_sources(void)
{
    for (int y = 0; y < eye_h; y++)
        for (int x = span_lo[y]; x < span_hi[y]; x++) { /* elsewhere nothing is seen */
            size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
            int back = za_eye_back_at(i);
            /* the layer wanted: the back, or the front when the surface is the back's */
            int32_t zl = back ? (int32_t)(za_eye_zf[i] >> 16) : eye_zb[i], best;
            unsigned pick = 0;
            eye_sn[i] &= ~ZA_BACK_BITS;
            if (eye_ab[i] == 0 || (front_cover(i) >= ONE15 && !back))
                continue;
            best = za_max32((int32_t)(surface_code(i) >> 16) - zl, zl - (int32_t)(surface_code(i) >> 16));
            for (unsigned n = 1; n < 9; n++) {
                unsigned k = back ? row_major[n] : n;
                int32_t nx = x + back_dx[k], ny = y + back_dy[k], d;
                size_t j;
                if (nx < 0 || ny < 0 || nx >= eye_w || ny >= eye_h)
                    continue;
                j = (size_t)ny * ZA_MAX_W + (size_t)nx;
                if (za_eye_af[j] == 0 || (back ? !front_like(j, i) : za_eye_back_at(j)))
                    continue;
                d = za_max32((int32_t)(surface_code(j) >> 16) - zl, zl - (int32_t)(surface_code(j) >> 16));
                if (d < best)
                    best = d, pick = k;
            }
            eye_sn[i] |= pick;
        }
}

uint32_t za_eye_front_code(int x, int y) { return surface_code((size_t)y * ZA_MAX_W + (size_t)x); }

int za_eye_in_front_layer(int x, int y, uint32_t code)
{
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
    return za_eye_af[i] > 0 && near32(code & ~TAG_BITS, za_eye_zf[i] & ~TAG_BITS, front_tol(0, i));
}

/* t (Q16.16) that moves the eye-space point e along its ray onto the
 * plane through c with eye-space normal ne (Q2.30): 1 + ne.(c - e) / ne.e,
 * clamped to [3/4, 4/3] (a plane that grazing is no better than the centre's
 * depth); the dot products on the normal's upper 16 bits. */
static int64_t onto_plane(const za_q2_30 ne[3], const za_q16 c[3], const za_q16 e[3])
{
    int64_t num = 0, den = 0;
    for (int k = 0; k < 3; k++) {
        num += (int64_t)(ne[k] >> 14) * ((int64_t)c[k] - e[k]);
        den += (int64_t)(ne[k] >> 14) * e[k];
    }
    if (den == 0)
        return ZA_Q16_ONE;
    return za_max64(za_min64(ZA_Q16_ONE + za_div_round64(num * ZA_Q16_ONE, den), 4 * ZA_Q16_ONE / 3), 3 * ZA_Q16_ONE / 4);
}

int za_eye_surface_at(const za_view *v, int x, int y, int32_t ox, int32_t oy, za_surface *s)
{
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
    za_q16 c[3], e[3];
    if (za_eye_af[i] == 0 || !oct_decode(eye_sn[i], s->n))
        return 0;
    /* the point on the pixel's ray at the recorded depth */
    c[2] = za_view_h_to_q16(v, v->w_lo + (int64_t)(((uint64_t)za_eye_surface_code(i) * (uint64_t)((int64_t)v->w_hi - v->w_lo)) >> 32));
    c[0] = (za_q16)(((int64_t)x * ZA_Q16_ONE + ZA_Q16_ONE / 2 - v->cx_q16) * c[2] / v->focal_q16);
    c[1] = (za_q16)((v->cy_q16 - ((int64_t)y * ZA_Q16_ONE + ZA_Q16_ONE / 2)) * c[2] / v->focal_q16);
    if (ox || oy) {
        /* the ray through (x + 1/2 + ox, y + 1/2 + oy) at the same depth,
         * then along it onto the surface's tangent plane */
        za_q2_30 ne[3];
        int64_t t;
        for (int k = 0; k < 3; k++)
            ne[k] = (za_q2_30)(((int64_t)v->axis[k][0] * s->n[0] + (int64_t)v->axis[k][1] * s->n[1] +
                                (int64_t)v->axis[k][2] * s->n[2]) >> 30);
        e[2] = c[2];
        e[0] = (za_q16)(((int64_t)x * ZA_Q16_ONE + ZA_Q16_ONE / 2 + ox - v->cx_q16) * c[2] / v->focal_q16);
        e[1] = (za_q16)((v->cy_q16 - ((int64_t)y * ZA_Q16_ONE + ZA_Q16_ONE / 2 + oy)) * c[2] / v->focal_q16);
        t = onto_plane(ne, c, e);
        for (int k = 0; k < 3; k++)
            c[k] = (za_q16)(((int64_t)e[k] * t) >> 16); /* truncated: well under the depth tolerance */
    }
    za_view_world_q16(v, c, &s->p);
    s->patch = (int)((za_eye_sd[i] & ZA_SD_PATCH) >> 1);
    return 1;
}

int za_eye_surface(const za_view *v, int x, int y, za_surface *s) { return za_eye_surface_at(v, x, y, 0, 0, s); }

int za_eye_normal(int x, int y, za_q2_30 n[3])
{
    size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
    return za_eye_af[i] != 0 && oct_decode(eye_sn[i], n);
}

/* The layer of pixel i that a piece of depth code (tol; code16, tol16
 * their upper halves) matches: 1 front, 2 back, 0 none. */
static inline int layer_of(size_t i, uint32_t code, uint32_t tol, uint16_t code16, uint16_t tol16, uint32_t tag,
                           int wide)
{
    /* another patch's piece that joined the front lies within its depths */
    if (za_eye_af[i] > 0 && front_near(i, code, tol, tag, wide) &&
        (!other_patch(i, tag) || (code16 >= eye_flo[i] && code16 <= eye_fhi[i])))
        return 1;
    if (eye_ab[i] > 0 && near32(code16, eye_zb[i], back_tol(tol16, i)))
        return 2;
    return 0;
}

/* The layer of each pixel of the piece's cells (nx by ny from pixel x0,
 * y0) that the piece matches, 0 off the image; returns whether any does.
 * Done before the coverage: a piece that matches no layer (hidden) costs
 * no coverage. */
static int paint_layers(int32_t x0, int32_t y0, int nx, int ny, uint32_t code, uint32_t tol, uint32_t tag, int wide,
                        uint8_t m[ZA_COVER_CELLS][ZA_COVER_CELLS])
{
    uint16_t code16 = (uint16_t)(code >> 16), tol16 = (uint16_t)((tol >> 16) + 1);
    int any = 0;
    for (int r = 0; r < ny; r++)
        for (int c = 0; c < nx; c++) {
            int32_t x = x0 + c, y = y0 + r;
            m[r][c] = 0;
            if (x < 0 || x >= eye_w || y < 0 || y >= eye_h)
                continue;
            m[r][c] = (uint8_t)layer_of((size_t)y * ZA_MAX_W + (size_t)x, code, tol, code16, tol16, tag, wide);
            any |= m[r][c];
        }
    return any;
}

static void colour_cache_for(const za_eye_ctx *e)
{
    if (e->patch != colour_patch) {
        memset(colour_key, 0, sizeof colour_key);
        colour_patch = e->patch;
    }
}

/* Add a piece's colour at pixel i, in its layer (1 front, 2 back) with
 * coverage cov; returns whether it added anything (a weight > 0). */
static ZA_ALWAYS_INLINE int paint_pixel(const za_eye_ctx *e, size_t i, int layer, int32_t cov)
{
    int32_t af = za_eye_af[i], w, *col;
    size_t src = (layer == 2) != za_eye_back_at(i) ? back_source(i) : i, slot; /* the layer's surface's pixel */
    /* (a layer's coverage of at most 1 divides by 1: no division) */
    if (layer == 1)
        w = af <= ONE15 ? cov : (int32_t)(((int64_t)cov * ONE15) / af);
    else if (af >= ONE15)
        w = 0;
    else if (eye_ab[i] <= ONE15)
        w = (int32_t)(((int64_t)cov * (ONE15 - af)) >> 15);
    else
        w = (int32_t)(((int64_t)cov * (ONE15 - af)) / eye_ab[i]);
    if (w == 0)
        return 0;
    slot = (src % COLOUR_TILE) | (src / ZA_MAX_W % COLOUR_TILE) * COLOUR_TILE;
    col = colour_val[slot];
    if (colour_key[slot] != (uint32_t)src + 1) {
        za_q1_15 lit[ZA_MAX_LIGHTS];
        for (int li = 0; li < e->n_lights; li++)
            lit[li] = e->lights[li].lit[src];
        za_shade_colour(&e->shade, lit, col);
        colour_key[slot] = (uint32_t)src + 1;
    }
    /* weight Q1.15 * value, rounded to nearest (written out: a loop costs
     * as much again) */
    eye_rgb[0][i] = add_sat(eye_rgb[0][i], (int32_t)(((int64_t)w * col[0] + (ONE15 / 2)) >> 15));
    eye_rgb[1][i] = add_sat(eye_rgb[1][i], (int32_t)(((int64_t)w * col[1] + (ONE15 / 2)) >> 15));
    eye_rgb[2][i] = add_sat(eye_rgb[2][i], (int32_t)(((int64_t)w * col[2] + (ONE15 / 2)) >> 15));
    return 1;
}

void za_eye_paint_leaf(void *ctx, const za_leaf *l)
{
    za_eye_ctx *e = ctx;
    za_cover cv;
    uint32_t code, tol;
    int32_t x0, y0;
    int nx, ny, wide, any = 0;
    uint8_t layer[ZA_COVER_CELLS][ZA_COVER_CELLS];
    colour_cache_for(e);
    piece_depth(e->eye, l, &code, &tol, NULL, &wide);
    code &= ~TAG_BITS;
    if (!za_cover_box(l->px, l->py, l->n, &x0, &y0, &nx, &ny) ||
        !paint_layers(x0, y0, nx, ny, code, tol, za_tag(e->patch, 0), wide, layer) ||
        !za_cover_polygon(l->px, l->py, l->n, &cv))
        return;
    for (int r = 0; r < cv.ny; r++)
        for (int c = 0; c < cv.nx; c++)
            if (layer[r][c] && cv.c[r][c])
                any |= paint_pixel(e, (size_t)(cv.y0 + r) * ZA_MAX_W + (size_t)(cv.x0 + c), layer[r][c], cv.c[r][c]);
    e->leaves += (uint32_t)any; /* painted pieces: those not hidden */
}

void za_eye_store_limit(uint32_t bytes) { store_cap = bytes / 2 < STORE_WORDS ? bytes / 2 : STORE_WORDS; }

int za_eye_store_held(void) { return !store_full; }

int za_eye_paint_stored(za_eye_ctx *e)
{
    const uint32_t tag = za_tag(e->patch, 0); /* the patch's, for layer_of */
    uint32_t at, end;
    if (store_full)
        return 0;
    colour_cache_for(e);
    at = e->patch < store_patches ? store_start[e->patch] : store_len;
    end = e->patch + 1 < store_patches ? store_start[e->patch + 1] : store_len;
    while (at < end) {
        const uint16_t *w = store + at;
        uint32_t code = (uint32_t)w[0] << 16 | (uint32_t)(w[1] & 0xFFu) << 8;
        uint32_t tol = (uint32_t)w[2] << 16 | (uint32_t)w[3] << 8;
        uint16_t code16 = (uint16_t)(code >> 16), tol16 = (uint16_t)((tol >> 16) + 1);
        int nx = (w[1] >> 8 & 7) + 1, ny = (w[1] >> 11 & 7) + 1, wide = w[1] >> 14 & 1, any = 0;
        int32_t x0 = (int32_t)w[4] - STORE_OFFSET, y0 = (int32_t)w[5] - STORE_OFFSET;
        /* the cells on the image: rows [r0, r1), columns [c0, c1) */
        int r0 = za_max32(-y0, 0), r1 = za_min32(ny, eye_h - y0), c0 = za_max32(-x0, 0), c1 = za_min32(nx, eye_w - x0);
        at += STORE_HEAD + (uint32_t)(nx * ny);
        w += STORE_HEAD;
        for (int r = r0; r < r1; r++) {
            const uint16_t *row = w + r * nx;
            size_t y = (size_t)(y0 + r) * ZA_MAX_W;
            for (int c = c0; c < c1; c++) {
                size_t i = y + (size_t)(x0 + c);
                int layer;
                if (row[c] == 0)
                    continue;
                layer = layer_of(i, code, tol, code16, tol16, tag, wide);
                if (layer)
                    any |= paint_pixel(e, i, layer, row[c]);
            }
        }
        e->leaves += (uint32_t)any;
    }
    return 1;
}

static za_q16 depth_q16(const za_view *v, uint64_t code)
{
    int64_t w = v->w_lo + (int64_t)((code * (uint64_t)((int64_t)v->w_hi - v->w_lo)) >> 32);
    return za_view_h_to_q16(v, w);
}

/* Row y's line promises 0 outside its span (the resolve's arrays are 0
 * there); apart, so that the resolve's loop keeps its registers. */
static void __attribute__((noinline)) row_promise(za_scanline *line, int y)
{
    int lo = span_lo[y], hi = span_hi[y];
    line->zero_left = lo < hi ? lo : eye_w;
    line->zero_right = lo < hi ? eye_w - hi : 0;
}

za_status za_eye_resolve(const za_view *eye, int n_lights, const za_light_obj *lights, za_scanline_sink sink,
                         void *ctx)
{
    static za_q3_13 r[ZA_MAX_W], g[ZA_MAX_W], b[ZA_MAX_W];
    static za_q1_15 a[ZA_MAX_W], vis[ZA_MAX_LIGHTS][ZA_MAX_W];
    static za_q16 z[ZA_MAX_W];
    za_scanline line;
    line.width = eye_w;
    line.r = r;
    line.g = g;
    line.b = b;
    line.a = a;
    line.z = z;
    line.n_vis = n_lights;
    for (int l = 0; l < ZA_MAX_LIGHTS; l++)
        line.vis[l] = vis[l];
    /* the line's arrays are zero outside [lo, hi), the last row's span (a
     * pixel where nothing is seen is 0 in every channel) */
    int lo = 0, hi = ZA_MAX_W;
    for (int y = 0; y < eye_h; y++) {
        ZERO_RUN(r, lo, hi - lo);
        ZERO_RUN(g, lo, hi - lo);
        ZERO_RUN(b, lo, hi - lo);
        ZERO_RUN(a, lo, hi - lo);
        ZERO_RUN(z, lo, hi - lo);
        for (int l = 0; l < n_lights; l++)
            ZERO_RUN(vis[l], lo, hi - lo);
        lo = span_lo[y], hi = span_hi[y];
        for (int x = lo; x < hi; x++) {
            size_t i = (size_t)y * ZA_MAX_W + (size_t)x;
            int32_t af = za_min32(za_eye_af[i], ONE15), ab = za_min32(eye_ab[i], ONE15);
            int32_t bw = (int32_t)(((int64_t)(ONE15 - af) * ab + ONE15 / 2) >> 15), alpha = af + bw;
            size_t j;
            int back;
            r[x] = eye_rgb[0][i];
            g[x] = eye_rgb[1][i];
            b[x] = eye_rgb[2][i];
            a[x] = (za_q1_15)alpha;
            if (alpha == 0) { /* both layers empty (bw = ab when af = 0) */
                z[x] = 0;
                for (int l = 0; l < n_lights; l++)
                    vis[l][x] = 0;
                continue;
            }
            /* the front surface at the centre */
            back = za_eye_back_at(i);
            z[x] = depth_q16(eye, back ? (uint64_t)za_eye_fc[i] << 16 : za_eye_surface_code(i));
            /* visibility of the surfaces seen, weighted as their colours
             * (the front's share without a fold's far side: front_cover),
             * not premultiplied; with the front layer alone (bw = 0, as
             * always when ab = 0) that weighted mean (af v + af / 2) / af
             * is v itself */
            bw = 0;
            if (ab != 0) {
                af = za_min32(front_cover(i), ONE15);
                bw = (int32_t)(((int64_t)(ONE15 - af) * ab + ONE15 / 2) >> 15), alpha = af + bw;
            }
            if (bw == 0) { /* the front's surface: pixel i's, or its back source's */
                j = back ? back_source(i) : i;
                for (int l = 0; l < n_lights; l++)
                    vis[l][x] = (za_q1_15)za_min32(lights[l].vis[j], ONE15);
                continue;
            }
            j = back_source(i);
            for (int l = 0; l < n_lights; l++) {
                size_t f = back ? j : i, b = back ? i : j;
                int64_t num = (int64_t)af * lights[l].vis[f] + (int64_t)bw * lights[l].vis[b];
                vis[l][x] = (za_q1_15)za_min64((num + alpha / 2) / alpha, ONE15);
            }
        }
        line.y = y;
        row_promise(&line, y);
        if (sink(ctx, &line))
            return ZA_ERR_SINK;
    }
    return ZA_OK;
}
