/* light_thin.c - a light buffer's thin records (see light_thin.h). */
#include "light_thin.h"

#include "formats.h"
#include "tri.h"

#define SIZE ZA_LIGHT_MAP_SIZE
#define FULL (ZA_THIN_SLOTS / 8 * 7) /* records a table takes */

/* Only a table that took records is cleared: most lights take none (a
 * static table starts empty), and then neither the clear nor
 * za_thin_finish touches its 192 KiB. */
void za_thin_clear(za_thin_set *t)
{
    if (t->taken)
        for (int i = 0; i < ZA_THIN_SLOTS; i++)
            t->rec[i].near = 0;
    t->n = t->lost = t->taken = t->unshown = 0;
}

/* Whether the layers stand for record r already: at its texel or one of
 * its eight neighbours they show its surface (its patch: there the
 * surface has area in the buffer, and its texels with their bridges,
 * soft_shadow.c, follow it more closely than the record's spine swept over
 * its depth span, which would widen its rims by up to a texel), or a
 * surface about as near as its nearest point (within a quarter of its
 * span: a box's side face edge-on beside its top), beyond which its sweep
 * hides little more. */
static int32_t record_level(int32_t near, int32_t far) { return near - (near - far) / 4; }

/* Whether the layers show, at a texel of [u0, u1] x [v0, v1], the surface
 * of `pos` (a texel and tag: its patch) or one at least as near as `level`. */
static int layers_show(const uint32_t *upper, const uint32_t *lower, int32_t u0, int32_t u1, int32_t v0, int32_t v1,
                       int32_t level, uint32_t pos)
{
    for (int32_t v = v0; v <= v1; v++)
        for (int32_t u = u0; u <= u1; u++) {
            int32_t j = v * SIZE + u;
            if (za_layer_code(upper[j]) >= level || (za_layer_code(upper[j]) != 0 && !((upper[j] ^ pos) & ZA_TAG_PATCH)) ||
                (za_layer_code(lower[j]) != 0 && !((lower[j] ^ pos) & ZA_TAG_PATCH)))
                return 1;
        }
    return 0;
}

static int near_layers(const za_thin *r, const uint32_t *upper, const uint32_t *lower)
{
    const int32_t i = (int32_t)(r->pos >> 8), x = i % SIZE, y = i / SIZE;
    return layers_show(upper, lower, za_max32(x - 1, 0), za_min32(x + 1, SIZE - 1), za_max32(y - 1, 0),
                       za_min32(y + 1, SIZE - 1), record_level(za_layer_code(r->near), za_layer_code(r->far)), r->pos);
}

/* The slot of pos (a texel and tag, formats.h): its record, or the empty
 * slot where it would go. */
static za_thin *slot(za_thin_set *t, uint32_t pos)
{
    uint32_t h = (pos * 0x9E3779B1u) >> 16 & (ZA_THIN_SLOTS - 1);
    while (t->rec[h].near != 0 && t->rec[h].pos != pos)
        h = (h + 1) & (ZA_THIN_SLOTS - 1);
    return &t->rec[h];
}

/* Record r (slot's) grows by a piece of codes [far, near] whose spine
 * crosses its texel from end a to end b (formats.h): the span grows, and
 * the spine becomes the longest of the four ends' pairs (the pieces of a
 * surface seen edge-on lie along one line).  An empty slot takes a new
 * record (its near_layers test done by the caller) while the table has
 * room. */
static void add(za_thin_set *t, za_thin *r, uint32_t pos, int32_t near, int32_t far, uint32_t a, uint32_t b)
{
    if (r->near == 0) {
        if (t->n >= FULL) {
            t->lost++;
            return;
        }
        t->n++, t->taken++;
        r->pos = pos, r->near = za_texel(near, a), r->far = za_texel(far, b);
        return;
    }
    {
        const uint32_t e[4] = {r->near & ZA_TAG_BITS, r->far & ZA_TAG_BITS, a, b};
        int best = -1, bi = 0, bj = 1;
        for (int i = 0; i < 4; i++)
            for (int j = i + 1; j < 4; j++) {
                int dx = za_thin_x(e[i]) - za_thin_x(e[j]), dy = za_thin_y(e[i]) - za_thin_y(e[j]);
                if (dx * dx + dy * dy > best)
                    best = dx * dx + dy * dy, bi = i, bj = j;
            }
        r->near = za_texel(za_max32(za_layer_code(r->near), near), e[bi]);
        r->far = za_texel(za_min32(za_layer_code(r->far), far), e[bj]);
    }
}

/* One edge i -> j of a triangle (i, j, o) of corners x, y (relative,
 * Q.7) on its normal n: the triangle projects onto [min(p, q), max(p, q)]
 * (p = n.i, q = n.o), a texel square [x0, x0 + 1] x [y0, y0 + 1] (Q.7)
 * onto n.(x0, y0) plus [sum of min(n, 0), sum of max(n, 0)]; they meet
 * when n.(x0, y0) lies in [lo, hi].  Set up once a piece, not a texel. */
typedef struct {
    int64_t nx, ny, lo, hi;
} slab;

static void slab_setup(slab *e, const int32_t *x, const int32_t *y, int i, int j, int o)
{
    int64_t p, q;
    e->nx = -(int64_t)(y[j] - y[i]), e->ny = (int64_t)(x[j] - x[i]);
    p = e->nx * x[i] + e->ny * y[i], q = e->nx * x[o] + e->ny * y[o];
    e->lo = za_min64(p, q) - (za_max64(e->nx, 0) + za_max64(e->ny, 0)) * ZA_SUBPX_ONE;
    e->hi = za_max64(p, q) - (za_min64(e->nx, 0) + za_min64(e->ny, 0)) * ZA_SUBPX_ONE;
}

/* Triangle (a, b, c)'s three slabs. */
static void tri_slabs(slab e[3], const int32_t *x, const int32_t *y, int a, int b, int c)
{
    slab_setup(&e[0], x, y, a, b, c);
    slab_setup(&e[1], x, y, b, c, a);
    slab_setup(&e[2], x, y, c, a, b);
}

/* Whether the triangle of slabs e touches the texel square at (x0, y0)
 * (Q.7): on each edge's normal their projections meet.  A degenerate
 * triangle is its segment (or point): the same test on its line's
 * normal, the boxes having been checked. */
static int touches(const slab e[3], int32_t x0, int32_t y0)
{
    for (int k = 0; k < 3; k++) {
        int64_t s = e[k].nx * x0 + e[k].ny * y0;
        if (s < e[k].lo || s > e[k].hi)
            return 0;
    }
    return 1;
}

/* Spine a -> b (Q.7, relative) clipped to the texel square [x0, x0 + 1] x
 * [y0, y0 + 1] (Q.7), its ends in *ea, *eb (formats.h); 0 when it misses
 * the square (the piece may still touch it: its other texels hold it). */
static int clip_spine(const int32_t a[2], const int32_t b[2], int32_t x0, int32_t y0, uint32_t *ea, uint32_t *eb)
{
    const int32_t lo[2] = {x0, y0};
    int64_t t0 = 0, t1 = 65536; /* along a -> b, Q16 */
    int32_t e[2][2];
    for (int k = 0; k < 2; k++) {
        int64_t d = (int64_t)b[k] - a[k], u, v;
        if (d == 0) {
            if (a[k] < lo[k] || a[k] > lo[k] + ZA_SUBPX_ONE)
                return 0;
            continue;
        }
        u = ((int64_t)lo[k] - a[k]) * 65536 / d;
        v = ((int64_t)lo[k] + ZA_SUBPX_ONE - a[k]) * 65536 / d;
        t0 = za_max64(t0, za_min64(u, v)), t1 = za_min64(t1, za_max64(u, v));
    }
    if (t0 > t1)
        return 0;
    for (int k = 0; k < 2; k++) { /* the ends in 1/15 texel of the square, rounded */
        int64_t d = (int64_t)b[k] - a[k];
        e[0][k] = (int32_t)(a[k] + za_div_round64(d * t0, 65536) - lo[k]);
        e[1][k] = (int32_t)(a[k] + za_div_round64(d * t1, 65536) - lo[k]);
    }
    for (int i = 0; i < 2; i++)
        for (int k = 0; k < 2; k++)
            e[i][k] = za_clamp32((int32_t)za_div_round64((int64_t)e[i][k] * ZA_THIN_SUB, ZA_SUBPX_ONE), 0, ZA_THIN_SUB);
    *ea = za_thin_end(e[0][0], e[0][1]);
    *eb = za_thin_end(e[1][0], e[1][1]);
    return 1;
}

/* The box of corners x, y (Q24.7): bx[0..1] across x, by[0..1] across y. */
static void corner_box(const int32_t x[4], const int32_t y[4], int32_t bx[2], int32_t by[2])
{
    /* four independent pairs, stored once (stores through bx, by may alias x, y) */
    const int32_t x0 = za_min32(za_min32(x[0], x[1]), za_min32(x[2], x[3]));
    const int32_t x1 = za_max32(za_max32(x[0], x[1]), za_max32(x[2], x[3]));
    const int32_t y0 = za_min32(za_min32(y[0], y[1]), za_min32(y[2], y[3]));
    const int32_t y1 = za_max32(za_max32(y[0], y[1]), za_max32(y[2], y[3]));
    bx[0] = x0, bx[1] = x1, by[0] = y0, by[1] = y1;
}

int za_thin_is(const int32_t x[4], const int32_t y[4])
{
    int32_t bx[2], by[2];
    int64_t a1, a2, side;
    corner_box(x, y, bx, by);
    side = za_max64((int64_t)bx[1] - bx[0], (int64_t)by[1] - by[0]);
    if (side > ZA_THIN_EXTENT * ZA_SUBPX_ONE || bx[1] < 0 || by[1] < 0 || bx[0] >= SIZE * ZA_SUBPX_ONE ||
        by[0] >= SIZE * ZA_SUBPX_ONE)
        return 0;
    /* relative to the box: small numbers */
    a1 = za_edge_fn(x[0] - bx[0], y[0] - by[0], x[1] - bx[0], y[1] - by[0], x[2] - bx[0], y[2] - by[0]);
    a2 = za_edge_fn(x[0] - bx[0], y[0] - by[0], x[2] - bx[0], y[2] - by[0], x[3] - bx[0], y[3] - by[0]);
    return (a1 < 0 ? -a1 : a1) + (a2 < 0 ? -a2 : a2) <= 2 * side * ZA_SUBPX_ONE; /* doubled areas */
}

/* A thin piece's geometry against texel squares: its two triangles'
 * slabs (unless its box is one texel wide or tall: `line`) and its spine
 * (the segment between its two corners farthest apart), relative to its
 * box's corner. */
typedef struct {
    int32_t sa[2], sb[2];
    int line;
    slab tri[2][3];
} thin_geometry;

static void thin_geometry_of(thin_geometry *g, const int32_t x[4], const int32_t y[4], const int32_t bx[2],
                             const int32_t by[2])
{
    int32_t rx[4], ry[4];
    int64_t best = -1;
    for (int i = 0; i < 4; i++) /* within ZA_THIN_EXTENT texels of the box's corner (za_thin_is) */
        rx[i] = x[i] - bx[0], ry[i] = y[i] - by[0];
    g->sa[0] = g->sa[1] = g->sb[0] = g->sb[1] = 0;
    for (int i = 0; i < 4; i++)
        for (int j = i + 1; j < 4; j++) {
            int64_t dx = rx[i] - rx[j], dy = ry[i] - ry[j];
            if (dx * dx + dy * dy > best)
                best = dx * dx + dy * dy, g->sa[0] = rx[i], g->sa[1] = ry[i], g->sb[0] = rx[j], g->sb[1] = ry[j];
        }
    /* a box one texel wide or tall: the piece (connected) touches each of its texels */
    g->line = za_asr32(bx[0], ZA_SUBPX_BITS) == za_asr32(bx[1], ZA_SUBPX_BITS) ||
              za_asr32(by[0], ZA_SUBPX_BITS) == za_asr32(by[1], ZA_SUBPX_BITS);
    if (!g->line) {
        tri_slabs(g->tri[0], rx, ry, 0, 1, 2);
        tri_slabs(g->tri[1], rx, ry, 0, 2, 3);
    }
}

void za_thin_piece(za_thin_set *t, const uint32_t *upper, const uint32_t *lower, const int32_t x[4], const int32_t y[4],
                   const int32_t z[4], uint32_t tag)
{
    int32_t bx[2], by[2], near = z[0], far = z[0], tx0, tx1, ty0, ty1;
    int ready = 0, probed, shown, settled; /* (the geometry found) */
    thin_geometry g;
    corner_box(x, y, bx, by);
    for (int i = 1; i < 4; i++)
        near = za_max32(near, z[i]), far = za_min32(far, z[i]);
    tx0 = za_max32(za_asr32(bx[0], ZA_SUBPX_BITS), 0), tx1 = za_min32(za_asr32(bx[1], ZA_SUBPX_BITS), SIZE - 1);
    ty0 = za_max32(za_asr32(by[0], ZA_SUBPX_BITS), 0), ty1 = za_min32(za_asr32(by[1], ZA_SUBPX_BITS), SIZE - 1);
    if (tx0 > tx1 || ty0 > ty1)
        return;
    /* the layers shown at a neighbour of every texel of the box (most thin
     * pieces lie beside their surface's texels): near_layers then holds
     * for every new record, and only the records already there can grow;
     * for a box of one texel, those neighbours are its own: near_layers
     * holds exactly when they show.  Looked at while pieces show, and one
     * piece in 8 of a run that does not (an edge-on wall: none does) */
    probed = t->unshown < 2 || t->unshown % 8 == 0;
    shown = probed && layers_show(upper, lower, za_max32(tx1 - 1, 0), za_min32(tx0 + 1, SIZE - 1),
                                  za_max32(ty1 - 1, 0), za_min32(ty0 + 1, SIZE - 1), record_level(near, far), tag);
    t->unshown = shown ? 0 : t->unshown + 1;
    settled = shown || (probed && tx0 == tx1 && ty0 == ty1); /* near_layers of a new record is `shown` */
    for (int32_t ty = ty0; ty <= ty1; ty++)
        for (int32_t tx = tx0; tx <= tx1; tx++) {
            int32_t ox = tx * ZA_SUBPX_ONE - bx[0], oy = ty * ZA_SUBPX_ONE - by[0]; /* the texel, relative */
            uint32_t ea, eb, pos = (uint32_t)(ty * SIZE + tx) << 8 | tag;
            za_thin *r = slot(t, pos);
            /* a new record only where the layers drawn so far do not stand
             * for it already (near_layers, and again at the end, when they
             * are whole, so that records a grazing surface would leave do
             * not fill the table: soft_tube's wall lost 44,037); the
             * geometry found for the first texel that needs it */
            if (r->near == 0) {
                const za_thin fresh = {pos, za_texel(near, 0), za_texel(far, 0)};
                if (settled ? shown : near_layers(&fresh, upper, lower))
                    continue;
            }
            if (!ready)
                thin_geometry_of(&g, x, y, bx, by), ready = 1;
            if (!g.line && !touches(g.tri[0], ox, oy) && !touches(g.tri[1], ox, oy))
                continue;
            if (clip_spine(g.sa, g.sb, ox, oy, &ea, &eb))
                add(t, r, pos, near, far, ea, eb);
        }
}

/* Sort key: tile, then texel and tag. */
static uint64_t key(const za_thin *r)
{
    uint32_t i = r->pos >> 8, x = i % SIZE, y = i / SIZE;
    return (uint64_t)((y / ZA_THIN_TILE) * ZA_THIN_TILES + x / ZA_THIN_TILE) << 32 | r->pos;
}

static void sift(za_thin *a, uint32_t i, uint32_t n)
{
    for (;;) {
        uint32_t c = 2 * i + 1;
        za_thin tmp;
        if (c >= n)
            return;
        if (c + 1 < n && key(&a[c + 1]) > key(&a[c]))
            c++;
        if (key(&a[i]) >= key(&a[c]))
            return;
        tmp = a[i], a[i] = a[c], a[c] = tmp;
        i = c;
    }
}

void za_thin_finish(za_thin_set *t, const uint32_t *upper, const uint32_t *lower)
{
    uint32_t n = 0;
    for (uint32_t i = 0; t->taken && i < ZA_THIN_SLOTS; i++) /* the records kept to the front, in slot order */
        if (t->rec[i].near != 0 && !near_layers(&t->rec[i], upper, lower))
            t->rec[n++] = t->rec[i];
    t->n = n;
    for (uint32_t i = n / 2; i-- > 0;) /* heapsort: no heap memory, the same order everywhere */
        sift(t->rec, i, n);
    for (uint32_t m = n; m > 1; m--) {
        za_thin tmp = t->rec[0];
        t->rec[0] = t->rec[m - 1], t->rec[m - 1] = tmp;
        sift(t->rec, 0, m - 1);
    }
    t->max_near = 0;
    for (int k = 0, i = 0; k < ZA_THIN_TILES * ZA_THIN_TILES; k++) {
        t->start[k] = (uint32_t)i;
        t->tile_near[k] = 0;
        for (; (uint32_t)i < n && key(&t->rec[i]) >> 32 == (uint64_t)k; i++)
            t->tile_near[k] = za_max32(t->tile_near[k], za_layer_code(t->rec[i].near));
        t->max_near = za_max32(t->max_near, t->tile_near[k]);
    }
    t->start[ZA_THIN_TILES * ZA_THIN_TILES] = n;
}
