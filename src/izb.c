/* izb.c - the alias-free hard shadow test (see izb.h). */
#include <string.h>

#include "izb.h"
#include "subdivide.h"
#include "tri.h"

/* A receiver's position: Q.(POS_FRAC) light texels, x << 16 | y. */
#if ZA_IZB_VIEW <= 512
#define POS_FRAC 7
#elif ZA_IZB_VIEW <= 1024
#define POS_FRAC 6
#elif ZA_IZB_VIEW <= 2048
#define POS_FRAC 5
#else
#define POS_FRAC 4
#endif
#define POS_UP (ZA_SUBPX_BITS - POS_FRAC) /* to the pieces' Q.7 */

#ifndef ZA_IZB_CELL_BITS
#define ZA_IZB_CELL_BITS 0 /* cells of 2^bits x 2^bits texels */
#endif
#define GRID (ZA_IZB_VIEW >> ZA_IZB_CELL_BITS)          /* cells per side */
#define CELL_SHIFT (ZA_SUBPX_BITS + ZA_IZB_CELL_BITS) /* Q.7 light texels to cells */
#define SHADOWED 1u                               /* lower[j]: code << 8 | patch << 1 | shadowed */

#if ZA_CODE_MAX != 0xFFFFFF
#error "cell_min holds 3-byte codes, ZA_CODE_MAX all of their bits"
#endif
/* Per cell the end of its receivers in `order` (after binning) and the
 * least code of those not shadowed yet (ZA_CODE_MAX when none: kept by
 * shadow_receiver), per slot a receiver index; 3 bytes each (indices <
 * 2^24). */
static uint8_t cell_end[3 * GRID * GRID + 1], cell_min[3 * GRID * GRID + 1]; /* + 1: get3's 4-byte read */
static uint8_t order[3 * ZA_IZB_SLOTS + 1];
/* The list being walked: its receivers, and the rows of cells that hold
 * them (kept as they are added): bin sets up only those (and the cell
 * before them, the start of the first), and the readers clamp to them. */
static uint32_t n_rcv;
static int32_t rows_lo, rows_hi;

/* Element i, little-endian; on a little-endian target one 4-byte load
 * (memcpy: any alignment) of which the upper byte is dropped. */
static uint32_t get3(const uint8_t *a, uint32_t i)
{
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    uint32_t v;
    memcpy(&v, a + 3 * (size_t)i, sizeof v);
    return v & 0xFFFFFF;
#else
    return (uint32_t)a[3 * i] | (uint32_t)a[3 * i + 1] << 8 | (uint32_t)a[3 * i + 2] << 16;
#endif
}

static void put3(uint8_t *a, uint32_t i, uint32_t v)
{
    a[3 * i] = (uint8_t)v, a[3 * i + 1] = (uint8_t)(v >> 8), a[3 * i + 2] = (uint8_t)(v >> 16);
}

/* Per patch tag (7 bits), whether every patch of that tag is planar. */
static uint8_t tag_planar[128];

#define PLANAR_LSB 4
int za_patch_planar(const za_patch *pt)
{
    const za_vec3 *c = pt->cp;
    int64_t u[3] = {(int64_t)c[3].x - c[0].x, (int64_t)c[3].y - c[0].y, (int64_t)c[3].z - c[0].z};
    int64_t v[3] = {(int64_t)c[12].x - c[0].x, (int64_t)c[12].y - c[0].y, (int64_t)c[12].z - c[0].z};
    int64_t n[3];
    za_q2_30 nn[3];
    unsigned sh = za_fit_shift3(u, v, 30);
    for (int k = 0; k < 3; k++)
        u[k] = za_asr64(u[k], sh), v[k] = za_asr64(v[k], sh);
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    if (!za_normalize3(n, nn))
        return 0;
    for (int i = 0; i < 16; i++) {
        /* offsets (< 2^32) / 4 times a Q2.30 unit: the distance in Q16 << 28 */
        int64_t d = za_asr64((int64_t)c[i].x - c[0].x, 2) * nn[0] + za_asr64((int64_t)c[i].y - c[0].y, 2) * nn[1] +
                    za_asr64((int64_t)c[i].z - c[0].z, 2) * nn[2];
        if ((d < 0 ? -d : d) > ((int64_t)PLANAR_LSB << 28))
            return 0;
    }
    return 1;
}

void za_izb_begin(za_izb_list *r, const za_scene *s)
{
    r->n = 0;
    r->rows_lo = GRID, r->rows_hi = -1;
    for (int t = 0; t < 128; t++)
        tag_planar[t] = 1;
    for (int p = 0; p < s->n_patches; p++)
        if (!za_patch_planar(&s->patches[p]))
            tag_planar[p & 0x7F] = 0;
}

uint32_t za_izb_room(const za_izb_list *r) { return ZA_IZB_SLOTS - r->n; }

void za_izb_add(za_izb_list *r, za_light_buf *b, const za_vec3 *p, int patch, za_q2_30 cos_nl, za_bias_mode bias,
                uint16_t note)
{
    const za_view *v = &b->view;
    uint32_t j = r->n++;
    za_q16 e[3];
    int64_t px, py, lim = (int64_t)ZA_IZB_VIEW << POS_FRAC;
    za_view_eye_q16(v, p, e);
    if (j == 0) /* a batch starts: its receivers fill the layers from the front */
        za_shadow_layers_used(b);
    b->cover[0][j] = (uint8_t)note, b->cover[1][j] = (uint8_t)(note >> 8);
    b->lower[j] = 0; /* not binned: outside the light's image, lit */
    if (e[2] <= 0)
        return;
    /* Q16.16 texels, rounded to nearest Q.POS_FRAC */
    px = v->cx_q16 + v->focal_q16 * e[0] / e[2];
    py = v->cy_q16 - v->focal_q16 * e[1] / e[2];
    px = za_asr64(px + ((int64_t)1 << (15 - POS_FRAC)), 16 - POS_FRAC);
    py = za_asr64(py + ((int64_t)1 << (15 - POS_FRAC)), 16 - POS_FRAC);
    if (px < 0 || py < 0 || px >= lim || py >= lim)
        return;
    b->upper[j] = (uint32_t)px << 16 | (uint32_t)py;
    r->rows_lo = za_min32(r->rows_lo, (int32_t)(py >> (POS_FRAC + ZA_IZB_CELL_BITS)));
    r->rows_hi = za_max32(r->rows_hi, (int32_t)(py >> (POS_FRAC + ZA_IZB_CELL_BITS)));
    b->lower[j] = za_texel(za_shadow_code(b, (int64_t)e[2] - za_shadow_bias(b, e[2], cos_nl, bias) /
                                                                 (tag_planar[patch & 0x7F] ? ZA_IZB_BIAS_DIV_PLANAR
                                                                                           : ZA_IZB_BIAS_DIV)),
                           (uint32_t)(patch & 0x7F) << 1);
}

int za_izb_shadowed(const za_light_buf *b, uint32_t j) { return (b->lower[j] & SHADOWED) != 0; }

uint16_t za_izb_note(const za_light_buf *b, uint32_t j) { return (uint16_t)(b->cover[0][j] | b->cover[1][j] << 8); }

/* The cell of a receiver's position. */
static uint32_t cell_of(uint32_t pos)
{
    return ((pos & 0xFFFF) >> (POS_FRAC + ZA_IZB_CELL_BITS)) * GRID + (pos >> 16 >> (POS_FRAC + ZA_IZB_CELL_BITS));
}


/* Counting sort of the binned receivers by cell. */
static void bin(const za_light_buf *b)
{
    uint32_t sum = 0, c0, c1;
    if (rows_lo > rows_hi)
        return;
    c0 = (uint32_t)rows_lo * GRID, c1 = (uint32_t)(rows_hi + 1) * GRID;
    memset(cell_end + 3 * (c0 ? c0 - 1 : 0), 0, 3 * (size_t)(c1 - c0 + (c0 ? 1 : 0)));
    memset(cell_min + 3 * c0, 0xFF, 3 * (size_t)(c1 - c0)); /* ZA_CODE_MAX in every cell */
    for (uint32_t j = 0; j < n_rcv; j++)
        if (b->lower[j]) {
            uint32_t c = cell_of(b->upper[j]);
            put3(cell_end, c, get3(cell_end, c) + 1);
            if ((uint32_t)za_layer_code(b->lower[j]) < get3(cell_min, c))
                put3(cell_min, c, (uint32_t)za_layer_code(b->lower[j]));
        }
    for (uint32_t c = c0; c < c1; c++) { /* each cell's start */
        uint32_t k = get3(cell_end, c);
        put3(cell_end, c, sum);
        sum += k;
    }
    for (uint32_t j = 0; j < n_rcv; j++)
        if (b->lower[j]) {
            uint32_t c = cell_of(b->upper[j]), k = get3(cell_end, c);
            put3(order, k, j);
            put3(cell_end, c, k + 1); /* now the cell's end */
        }
}

/* The cells of box lo_x, hi_x, lo_y, hi_y (Q.7 light texels) that may
 * hold receivers: columns cell[0]..cell[1], rows cell[2]..cell[3]; 0 when
 * none. */
static int box_cells(const int32_t box[4], int32_t cell[4])
{
    cell[0] = za_max32(za_asr32(box[0], CELL_SHIFT), 0);
    cell[1] = za_min32(za_asr32(box[1], CELL_SHIFT), GRID - 1);
    cell[2] = za_max32(za_asr32(box[2], CELL_SHIFT), rows_lo);
    cell[3] = za_min32(za_asr32(box[3], CELL_SHIFT), rows_hi);
    return cell[0] <= cell[1] && cell[2] <= cell[3];
}

/* The receivers of row cy's cells cell[0]..cell[1]: order[*k .. *end). */
static void row_receivers(const int32_t cell[4], int32_t cy, uint32_t *k, uint32_t *end)
{
    uint32_t first = (uint32_t)cy * GRID + (uint32_t)cell[0];
    *k = first ? get3(cell_end, first - 1) : 0;
    *end = get3(cell_end, first + (uint32_t)(cell[1] - cell[0]));
}

/* plane_clears costs a fraction of the walk it may save, but on a curved
 * patch over its own receivers it seldom clears: per patch tag and node
 * size (up to SPLIT_EXTENT, up to 4 times that, larger) it is tried while
 * at least 1 in CLEAR_RATE of its tries clear (the first CLEAR_TRIES
 * always), and past that at every CLEAR_RATE-th node, so that a change
 * along the walk is seen.  Skipping it changes no result, only the work
 * (floating.scn: 1 % of its tries on the spheres' small nodes clear, 78 %
 * on testbed's floor). */
#define CLEAR_TRIES 16
#define CLEAR_RATE 8
#define CLEAR_SIZES 3
typedef struct {
    uint32_t tries, hits, skips;
} clear_record;

typedef struct {
    za_light_buf *b;
    clear_record clear[CLEAR_SIZES][128];
    int patch;        /* the piece's patch, 7 bits */
    uint32_t leaves;
    int lazy;         /* the patch's cap is a guess (b->lazy) short of ZA_SUBDIV_MAX_DEPTH */
    uint32_t open;    /* pieces that guess left open: the walk stops */
} walk_ctx;

/* How far (homogeneous w) the piece may stray from its two triangles: its
 * control points from the bilinear patch of its corners (the surface lies
 * within their hull, and a bilinear net gives the bilinear patch), plus the
 * twist between the triangles and that patch (at its centre). */
static int64_t flatness_w(const int32_t w[16])
{
    int64_t dev = 0, twist = (int64_t)w[0] + w[15] - w[3] - w[12];
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            int64_t bl = (int64_t)(3 - r) * (3 - c) * w[0] + (int64_t)(3 - r) * c * w[3] +
                         (int64_t)r * c * w[15] + (int64_t)r * (3 - c) * w[12];
            int64_t d = 9 * (int64_t)w[r * 4 + c] - bl;
            dev = za_max64(dev, d < 0 ? -d : d);
        }
    return (dev + 8) / 9 + ((twist < 0 ? -twist : twist) + 3) / 4; /* rounded up */
}

/* A triangle (i0, i1, i2) set up once for its receivers, in coordinates
 * relative to corner i0 (dx, dy, Q.7): e1 = ax1 dy - ay1 dx and
 * e2 = ax2 dy - ay2 dx are za_edge_fn's edges (i2, i0) and (i0, i1), and
 * e0 = area - e1 - e2 (the three sum to the doubled area), so the plane's
 * numerator e0 z0 + e1 z1 + e2 z2 is area z0 + e1 dz1 + e2 dz2: the same
 * integers as evaluating all three edges, with 4 products instead of 6. */
typedef struct {
    int64_t area;         /* doubled, Q.14, > 0; 0: the triangle is not tested */
    int32_t x0, y0;       /* corner i0, Q.7 */
    int32_t box[4];       /* lo_x, hi_x, lo_y, hi_y, Q.7 */
    int64_t ax1, ay1, ax2, ay2;
    int32_t z0, dz1, dz2; /* codes: z[i0], z[i1] - z0, z[i2] - z0 */
} tri_test;

/* Pieces wider or taller than this (Q.7: 2048 texels) are not tested, as
 * shadow_pass.c does not draw them: below it, |edge values| < 2^37 in the
 * box; inside (e1, e2 in [0, area]) e1 dz1 + e2 dz2 < 2 * 2^37 * 2^25. */
#define EXTENT_MAX ((int32_t)1 << 18)

static void tri_prep(tri_test *t, const int32_t *x, const int32_t *y, const int32_t *z, int i0, int i1, int i2)
{
    /* positive, so inside is e >= 0 on every edge */
    t->area = za_tri_setup(x, y, i0, &i1, &i2, EXTENT_MAX, t->box);
    t->x0 = x[i0], t->y0 = y[i0];
    t->ax1 = (int64_t)x[i0] - x[i2], t->ay1 = (int64_t)y[i0] - y[i2];
    t->ax2 = (int64_t)x[i1] - x[i0], t->ay2 = (int64_t)y[i1] - y[i0];
    t->z0 = z[i0], t->dz1 = z[i1] - z[i0], t->dz2 = z[i2] - z[i0];
}

/* Whether receiver (px, py) lies inside t (edges inclusive) and its plane
 * there is nearer than code `lim` (the receiver's plus its tolerance). */
static inline int tri_hides(const tri_test *t, int32_t px, int32_t py, int64_t lim)
{
    int64_t dx, dy, e1, e2;
    if (!t->area || px < t->box[0] || px > t->box[1] || py < t->box[2] || py > t->box[3])
        return 0;
    dx = px - t->x0, dy = py - t->y0;
    e1 = t->ax1 * dy - t->ay1 * dx;
    e2 = t->ax2 * dy - t->ay2 * dx;
    if (e1 < 0 || e2 < 0 || e1 + e2 > t->area)
        return 0;
    /* the plane's code here, (e0 z0 + e1 z1 + e2 z2) / area, above lim */
    return e1 * t->dz1 + e2 * t->dz2 > (lim - t->z0) * t->area;
}

/* Receiver j (code word lw) shadowed.  When it held its cell's least code
 * the cell's is found again among those left, so that box_may_hide drops
 * the pieces and branches over shadowed receivers only (a second blocker
 * behind the first): a result is final once set (teapot.scn 27 M
 * instructions fewer in the walks, floating.scn 4 M more). */
static void shadow_receiver(za_light_buf *b, uint32_t j, uint32_t lw)
{
    uint32_t c = cell_of(b->upper[j]), least = ZA_CODE_MAX;
    b->lower[j] = lw | SHADOWED;
    if ((uint32_t)za_layer_code(lw) != get3(cell_min, c))
        return;
    for (uint32_t k = c ? get3(cell_end, c - 1) : 0, end = get3(cell_end, c); k < end; k++) {
        uint32_t l = b->lower[get3(order, k)];
        if (!(l & SHADOWED) && (uint32_t)za_layer_code(l) < least)
            least = (uint32_t)za_layer_code(l);
    }
    put3(cell_min, c, least);
}

/* The least tolerance of a piece (see piece_prep). */
#define TOL_MIN 16

/* A piece's triangles and tolerances (tol[own patch], codes), set up when a
 * receiver first needs them; wmin its corners' least w. */
typedef struct {
    tri_test t[2];
    int32_t tol[2];
} piece_test;

static void piece_prep(const walk_ctx *c, const za_leaf *l, int64_t wmin, piece_test *pt)
{
    int32_t z[4];
    int64_t flat = flatness_w(l->hp->c[2]);
    za_q16 zn = za_view_h_to_q16(&c->b->view, wmin);
    za_shadow_corner_codes(c->b, l, z);
    /* each >= TOL_MIN: codes fall as depth grows */
    pt->tol[0] = za_shadow_code(c->b, zn) - za_shadow_code(c->b, (int64_t)za_view_h_to_q16(&c->b->view, wmin + flat)) +
                 TOL_MIN;
    pt->tol[1] = za_shadow_code(c->b, zn) -
                 za_shadow_code(c->b, (int64_t)za_view_h_to_q16(&c->b->view, wmin + 2 * flat)) + TOL_MIN;
    tri_prep(&pt->t[0], l->sx, l->sy, z, 0, 1, 2);
    tri_prep(&pt->t[1], l->sx, l->sy, z, 0, 2, 3);
}

/* Every unshadowed receiver in the cells of piece l's box (Q.7) that a
 * triangle of it hides by more than its tolerance.  The plane lies within
 * its corners' codes (zmax the largest, at wmin): a receiver at or above
 * zmax - TOL_MIN is not hidden, decided before its position is read, and
 * the piece is set up only for a receiver left in its box (a third of
 * teapot.scn's pieces have none).  The cells of one row are consecutive in
 * `order`. */
static void test_piece(walk_ctx *c, const za_leaf *l, int64_t wmin, const int32_t box[4], int32_t zmax)
{
    za_light_buf *b = c->b;
    piece_test pt;
    int32_t cell[4];
    int ready = 0;
    if (!box_cells(box, cell))
        return;
    for (int32_t cy = cell[2]; cy <= cell[3]; cy++) {
        uint32_t k, end;
        for (row_receivers(cell, cy, &k, &end); k < end; k++) {
            uint32_t j = get3(order, k), lw = b->lower[j], pos;
            int64_t lim;
            int32_t px, py;
            if ((lw & SHADOWED) || za_layer_code(lw) + TOL_MIN >= zmax)
                continue;
            pos = b->upper[j];
            px = (int32_t)(pos >> 16) << POS_UP, py = (int32_t)(pos & 0xFFFF) << POS_UP;
            if (px < box[0] || px > box[1] || py < box[2] || py > box[3])
                continue; /* in the cells, outside both triangles' boxes */
            if (!ready)
                piece_prep(c, l, wmin, &pt), ready = 1;
            lim = (int64_t)za_layer_code(lw) + pt.tol[(int)((lw >> 1) & 0x7F) == c->patch];
            if (lim < zmax && (tri_hides(&pt.t[0], px, py, lim) || tri_hides(&pt.t[1], px, py, lim)))
                shadow_receiver(b, j, lw);
        }
    }
}

/* Whether a piece within box lo_x, hi_x, lo_y, hi_y (Q.7 light texels),
 * no code of it above zmax, may hide a receiver not shadowed yet: one in
 * a cell of the box whose code plus the least tolerance lies below zmax
 * (test_piece rejects the others). */
static int box_may_hide(const int32_t box[4], int32_t zmax)
{
    int32_t cell[4];
    if (!box_cells(box, cell))
        return 0;
    for (int32_t cy = cell[2]; cy <= cell[3]; cy++)
        for (int32_t cx = cell[0]; cx <= cell[1]; cx++)
            if ((int32_t)get3(cell_min, (uint32_t)cy * GRID + (uint32_t)cx) + TOL_MIN < zmax)
                return 1;
    return 0;
}

static void izb_leaf(void *ctx, const za_leaf *l)
{
    walk_ctx *c = ctx;
    int32_t box[4], zmax;
    int64_t wmin = za_min64(za_min64(l->hp->c[2][0], l->hp->c[2][3]), za_min64(l->hp->c[2][12], l->hp->c[2][15]));
    c->leaves++;
    box[0] = za_min32(za_min32(l->sx[0], l->sx[1]), za_min32(l->sx[2], l->sx[3]));
    box[1] = za_max32(za_max32(l->sx[0], l->sx[1]), za_max32(l->sx[2], l->sx[3]));
    box[2] = za_min32(za_min32(l->sy[0], l->sy[1]), za_min32(l->sy[2], l->sy[3]));
    box[3] = za_max32(za_max32(l->sy[0], l->sy[1]), za_max32(l->sy[2], l->sy[3]));
    /* the corners' largest code, the nearest's: codes fall as w grows */
    zmax = za_shadow_code(c->b, za_view_h_to_q16(&c->b->view, wmin));
    /* most pieces lie over no receiver, or behind them */
    if (box_may_hide(box, zmax))
        test_piece(c, l, wmin, box, zmax);
}

/* Nodes whose light-image box is wider or taller than this (Q.7: 4
 * texels) are split here, so that a branch over no receiver, or cleared
 * by the plane bound, is dropped before the walk sets up its pieces;
 * smaller ones go to the walk whole (8 texels: testbed 31 % more
 * instructions in the walk, 2 texels: 14 % more). */
#define SPLIT_EXTENT ((int32_t)4 << ZA_SUBPX_BITS)

/* A box (Q.7 light texels) holding the corners of every piece the adaptive
 * walk of a node down `levels` more levels would give, from its hull's box
 * (lo32, hi32: za_hull_box): each level's midpoints floor at most 3 LSB
 * below the exact ones (subdivide.h), which lie in the hull of its control
 * points, and the largest code they may have
 * (*zmax, from the least w); 0 when a piece there could be dropped
 * (behind w_near or beyond 2^36 Q16.16: no bound, and the walk's count of
 * dropped pieces is kept) or f x / w could overflow. */
#define CORNER_MAX ((int64_t)1 << 36)
static int node_box(const za_light_buf *b, const int32_t lo32[3], const int32_t hi32[3], int levels, int32_t box[4],
                    int32_t *zmax)
{
    const za_view *v = &b->view;
    int64_t lo[3], hi[3], f = v->focal_q16, q[4];
    for (int k = 0; k < 3; k++) {
        lo[k] = (int64_t)lo32[k] - 3 * levels;
        hi[k] = hi32[k];
    }
    if (lo[2] <= v->w_near || lo[2] <= 0)
        return 0;
    *zmax = za_shadow_code(b, za_view_h_to_q16(v, lo[2])); /* codes fall as w grows */
    /* x / w over the box: [xlo / (xlo >= 0 ? whi : wlo), xhi / (xhi >= 0 ? wlo : whi)];
     * truncating divisions are monotonic, so these bound za_view_project's */
    q[0] = v->cx_q16 + f * lo[0] / (lo[0] >= 0 ? hi[2] : lo[2]);
    q[1] = v->cx_q16 + f * hi[0] / (hi[0] >= 0 ? lo[2] : hi[2]);
    q[2] = v->cy_q16 - f * hi[1] / (hi[1] >= 0 ? lo[2] : hi[2]);
    q[3] = v->cy_q16 - f * lo[1] / (lo[1] >= 0 ? hi[2] : lo[2]);
    for (int i = 0; i < 4; i++) {
        if (q[i] < -CORNER_MAX || q[i] > CORNER_MAX)
            return 0;
        /* Q16.16 -> Q.7, one LSB wider than the corners' rounding */
        box[i] = (int32_t)za_asr64(q[i], 16 - ZA_SUBPX_BITS) + (i & 1 ? 1 : -1);
    }
    return 1;
}

/* The slack the bound of plane_clears allows (see there), from a node's
 * hull box lo, hi and the levels below it; 0 when it does not apply (too
 * near the eye of the light for the shifts to be small). */
#define SLACK_POS_MAX 1024
static int clear_slack(const za_light_buf *b, const int32_t lo[3], const int32_t hi[3], int levels, int64_t *pos,
                       int64_t *code)
{
    int64_t l3 = 3 * (int64_t)levels, wlo = (int64_t)lo[2] - l3, zlo, zhi, big, r, a;
    if (wlo < ((int64_t)1 << 16))
        return 0;
    big = za_max64(za_max64(-(int64_t)lo[0], hi[0]), za_max64(-(int64_t)lo[1], hi[1]));
    /* |x'/w' - x/w| <= 3L (|x| / w + 1) / w' for x' in [x - 3L, x], w' in [w - 3L, w] */
    r = big / wlo + 2;
    a = b->view.focal_q16 * l3 / wlo + 1;
    *pos = (a * r >> (16 - ZA_SUBPX_BITS)) + 3; /* + the corners' and vertices' rounding, Q.7 */
    if (*pos > SLACK_POS_MAX)
        return 0;
    /* codes fall as w grows, fastest at the least w.  With E the exact
     * code (affine in 1 / w), e = 1/2 + MAX / (inv_near - inv_far) (a's
     * truncation, the code's rounding) and D = code(zlo - 1) -
     * code(zhi + 1): E changes by at most D + 2e over [wlo, lo[2]] (the
     * floor shifts), a computed code strays from E by at most D + 3e (its
     * q16 rounding too): a vertex's by D + 3e, a corner's by 2D + 5e */
    zlo = za_view_h_to_q16(&b->view, wlo);
    zhi = za_view_h_to_q16(&b->view, lo[2]);
    *code = 3 * ((int64_t)za_shadow_code(b, zlo - 1) - za_shadow_code(b, zhi + 1)) +
            8 * (ZA_CODE_MAX / (b->inv_near - b->inv_far) + 1);
    return *code <= ZA_CODE_MAX;
}

/* Whether no piece the walk of p (hull box lo, hi; bounded, within box, Q.7) down `levels`
 * more levels gives can hide a receiver of the cells of box.  The map
 * (x, y, w) -> (x / w, y / w, 1 / w) is projective, so the surface's image
 * in (light x, light y, code) lies in the hull of its control points'
 * images (codes are affine in 1 / w), below a plane through three of them
 * raised to the highest of the 16; a piece's corners lie there within the
 * split's and the rounding's slack, and so does its triangles' plane,
 * which hides a receiver only above its code + TOL_MIN.  Skipping the
 * branch then changes no receiver: the same results. */
#define CHORD_GAP 1 /* codes */
#define CLEAR_EXTENT ((int32_t)1 << 14) /* Q.7: 128 texels, the products below 2^57 */
static int plane_clears(const walk_ctx *c, const za_hpatch *p, const int32_t lo[3], const int32_t hi[3], int levels,
                        const int32_t box[4])
{
    const za_light_buf *b = c->b;
    int64_t X[16], Y[16], C[16], nx, ny, nz, top = INT64_MIN, ps, cs, cn, cf;
    int chord;
    int32_t cell[4];
    if (box[1] - box[0] > CLEAR_EXTENT || box[3] - box[2] > CLEAR_EXTENT)
        return 0;
    if (!box_cells(box, cell))
        return 1;
    if (!clear_slack(b, lo, hi, levels, &ps, &cs))
        return 0;
    /* the code is a convex function of w (alpha / w + beta): below its
     * chord over [wlo, whi], which bounds every vertex's from above
     * (truncation towards zero of a non-positive quotient: rounded up),
     * by at most (cn - cf) (whi - wlo) / (4 wlo); the codes themselves
     * where that is more than CHORD_GAP */
    cn = za_shadow_code(b, za_view_h_to_q16(&b->view, lo[2]));
    cf = za_shadow_code(b, za_view_h_to_q16(&b->view, hi[2]));
    if (cf <= 1 || cn >= ZA_CODE_MAX)
        return 0; /* clamped (monotonic in w: none between): not affine */
    chord = (cn - cf) * ((int64_t)hi[2] - lo[2]) <= za_max64(CHORD_GAP, cs) * 4 * (int64_t)lo[2];
    for (int i = 0; i < 16; i++) {
        int64_t px, py;
        za_view_project(&b->view, p->c[0][i], p->c[1][i], p->c[2][i], &px, &py);
        X[i] = za_round_shift64(px, 16 - ZA_SUBPX_BITS);
        Y[i] = za_round_shift64(py, 16 - ZA_SUBPX_BITS);
        C[i] = !chord            ? za_shadow_code(b, za_view_h_to_q16(&b->view, p->c[2][i]))
               : hi[2] > lo[2] ? cn + (cf - cn) * ((int64_t)p->c[2][i] - lo[2]) / ((int64_t)hi[2] - lo[2])
                               : cn;
    }
    /* the plane through P00, P03, P30: normal (nx, ny, nz), nz > 0 */
    {
        int64_t ux = X[3] - X[0], uy = Y[3] - Y[0], uc = C[3] - C[0];
        int64_t vx = X[12] - X[0], vy = Y[12] - Y[0], vc = C[12] - C[0];
        nx = uy * vc - uc * vy;
        ny = uc * vx - ux * vc;
        nz = ux * vy - uy * vx;
    }
    if (nz == 0)
        return 0;
    if (nz < 0)
        nx = -nx, ny = -ny, nz = -nz;
    for (int i = 0; i < 16; i++)
        top = za_max64(top, nx * (X[i] - X[0]) + ny * (Y[i] - Y[0]) + nz * (C[i] - C[0]));
    top += ((nx < 0 ? -nx : nx) + (ny < 0 ? -ny : ny)) * ps + nz * cs;
    for (int32_t cy = cell[2]; cy <= cell[3]; cy++) {
        uint32_t k, end;
        for (row_receivers(cell, cy, &k, &end); k < end; k++) {
            uint32_t j = get3(order, k), lw = b->lower[j], pos;
            int64_t rx, ry;
            if (lw & SHADOWED)
                continue;
            pos = b->upper[j];
            rx = (int64_t)(pos >> 16) << POS_UP, ry = (int64_t)(pos & 0xFFFF) << POS_UP;
            if (nx * (rx - X[0]) + ny * (ry - Y[0]) + nz * ((int64_t)za_layer_code(lw) + TOL_MIN - C[0]) < top)
                return 0;
        }
    }
    return 1;
}

/* plane_clears where its record says it pays (see clear_record). */
static int cleared(walk_ctx *c, const za_hpatch *p, const int32_t lo[3], const int32_t hi[3], int levels,
                   const int32_t box[4])
{
    int32_t ext = za_max32(box[1] - box[0], box[3] - box[2]);
    clear_record *r = &c->clear[ext <= SPLIT_EXTENT ? 0 : ext <= 4 * SPLIT_EXTENT ? 1 : 2][c->patch];
    if (r->tries >= CLEAR_TRIES && r->hits * CLEAR_RATE < r->tries && ++r->skips % CLEAR_RATE)
        return 0;
    r->tries++;
    if (!plane_clears(c, p, lo, hi, levels, box))
        return 0;
    r->hits++;
    return 1;
}

/* za_subdiv_walk_adaptive of p down to `cap` levels, the same pieces
 * (bit for bit: the same splits), less the branches over no receiver. */
static void walk_node(walk_ctx *c, const za_view *v, const za_hpatch *p, int cap, int depth, uint32_t *dropped)
{
    /* bounds for every level left to the deepest, not to the cap: the same
     * branches kept whatever the frame's budget */
    int32_t box[4], zmax, left = ZA_SUBDIV_MAX_DEPTH - depth, lo[3], hi[3];
    int bounded;
    za_sizing z;
    if (c->open)
        return;
    za_hull_box(p, lo, hi); /* for both bounds */
    bounded = node_box(c->b, lo, hi, left, box, &zmax);
    if (bounded && (!box_may_hide(box, zmax) || cleared(c, p, lo, hi, left, box)))
        return;
    if (cap > 0 && (!bounded || box[1] - box[0] > SPLIT_EXTENT || box[3] - box[2] > SPLIT_EXTENT)) {
        za_sizing sz;
        za_subdiv_size(v, p, 0, NULL, &sz); /* open: the walk splits p (it is big or straddles w_near) */
        if (sz.open) {
            za_hpatch q[4];
            za_split4(p, q);
            for (int i = 0; i < 4; i++)
                walk_node(c, v, &q[i], cap - 1, depth + 1, dropped);
            return;
        }
    }
    za_subdiv_walk_px(v, p, cap, ZA_LEAF_PX, izb_leaf, c, dropped, NULL, &z); /* za_subdiv_walk_adaptive's */
    c->open += c->lazy ? z.open : 0;
}

static void walk_patches(walk_ctx *c, const za_scene *s, za_stats *stats)
{
    za_light_buf *b = c->b;
    for (int p = 0; p < s->n_patches && !c->open; p++) {
        za_hpatch hp;
        za_view_patch(&b->view, &s->patches[p], &hp);
        c->patch = p & 0x7F;
        c->lazy = b->lazy && b->cap[p] < ZA_SUBDIV_MAX_DEPTH;
        if (b->cap[p] >= 0)
            walk_node(c, &b->view, &hp, za_min32(b->cap[p], ZA_SUBDIV_MAX_DEPTH), 0, &stats->dropped);
    }
}

void za_izb_run(const za_izb_list *r, za_light_buf *b, const za_scene *s, za_stats *stats)
{
    walk_ctx c;
    n_rcv = r->n, rows_lo = r->rows_lo, rows_hi = r->rows_hi;
    bin(b);
    memset(&c, 0, sizeof c);
    c.b = b;
    walk_patches(&c, s, stats);
    if (c.open) { /* a guessed cap cut a piece short: the sized plan's walk, from the start */
        za_shadow_plan_exact(b, s, stats);
        stats->leaves_planned += b->planned;
        for (uint32_t j = 0; j < n_rcv; j++)
            b->lower[j] &= ~SHADOWED;
        bin(b); /* the cells' least codes again */
        c.open = 0;
        walk_patches(&c, s, stats);
    }
    stats->leaves_light += c.leaves;
    stats->leaves_walked += c.leaves;
}
