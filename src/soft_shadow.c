/* soft_shadow.c - soft shadows from the two-layer light buffers (see soft_shadow.h). */
#include "soft_shadow.h"
#include <string.h>

#define N ZA_SOFT_N     /* light samples per axis (256 along a segment) */
#define HALF_TEXEL ZA_TEXEL_HALF
#define TEXEL ZA_TEXEL_ONE
#define SEG_N 64        /* a segment's samples along it ... */
#define SEG_ROWS 4      /* ... times rows across it */
#define SEG_BAND 128    /* half-width of those rows, Q.8 texels */
#define FINE (N * N)    /* a disc's or a rectangle's fine columns (rows) of the light: one sample each */
#define HALF_Q24 ((int64_t)1 << 24) /* half the light, in half fine columns Q16.16 (behind_plane, the aim) */

/* The 4-bit reversal: the sample of cell (c, r) of a disc or a rectangle
 * lies in fine column 16 c + (rev4[r] ^ hx) and fine row 16 r + (rev4[c] ^
 * hy) (r along the buffer's y): the 256-point Hammersley set, a (0, 8, 2)-net
 * in base 2, digitally shifted per receiver by (hx, hy).  Each of the 256
 * fine columns and rows holds one sample, so an edge parallel to an axis
 * hides 1/256 of the light per fine column instead of 1/16 per column. */
static const uint8_t rev4[N] = {0, 8, 4, 12, 2, 10, 6, 14, 1, 9, 5, 13, 3, 11, 7, 15};

/* mul_shr (below) where a product would not fit: its low bits dropped first. */
static int64_t mul_shr_wide(int64_t a, int64_t b, int n)
{
    while (a >= ((int64_t)1 << 31) && n > 0) {
        a >>= 1;
        n--;
    }
    while (b >= ((int64_t)1 << 31) && n > 0) {
        b >>= 1;
        n--;
    }
    if (a >= ((int64_t)1 << 31) || b >= ((int64_t)1 << 31))
        return INT64_MAX / 4;
    return (a * b) >> n;
}

/* a * b >> n for a, b >= 0, dropping low bits first where the product
 * would not fit; saturates.  Inline: the common case, both under 2^31. */
static inline int64_t mul_shr(int64_t a, int64_t b, int n)
{
    if (a < ((int64_t)1 << 31) && b < ((int64_t)1 << 31))
        return (a * b) >> n;
    return mul_shr_wide(a, b, n);
}

/* Per byte value of a 16-bit mask row (its bits i = 0..7, or 8..15 of the
 * row): how many bits are set (bits 0-7 of the entry), and how many of
 * those i have bit 2, bit 1, bit 0 set (bits 8-15, 16-23, 24-31): the
 * entries of N rows' low (or high) bytes summed do not carry (each field
 * at most 8 N = 128). */
#define IDX(i) (1u | ((i) >> 2 & 1u) << 8 | ((i) >> 1 & 1u) << 16 | ((i) & 1u) << 24)
#define BITS1(b) b, b + IDX(0)
#define BITS2(b) BITS1(b), BITS1(b + IDX(1))
#define BITS3(b) BITS2(b), BITS2(b + IDX(2))
#define BITS4(b) BITS3(b), BITS3(b + IDX(3))
#define BITS5(b) BITS4(b), BITS4(b + IDX(4))
#define BITS6(b) BITS5(b), BITS5(b + IDX(5))
#define BITS7(b) BITS6(b), BITS6(b + IDX(6))
static const uint32_t bits8[256] = {BITS7(0u), BITS7(IDX(7))};

/* The samples u[m] of the rows m of a mask (buffer y downwards, so light
 * row r = N - 1 - m) of a disc or a rectangle under digital shift (hx,
 * hy), or of a segment's words m: how many, and the sums of their X and Y
 * without the per-receiver shifts jx, jy (in behind_plane's units; the
 * shifts add seen * jx, seen * jy).  Additive over disjoint samples, so
 * the sums of the samples seen are those of the whole light less those of
 * the samples hidden.  The sums are linear in each row's count and in its
 * counts of the column indices' bits: those summed over the rows first. */
static int mask_sums(int segment, int hx, int hy, const uint16_t u[N], int64_t *sa, int64_t *sb)
{
    uint32_t lo = 0, hi = 0; /* the rows' bits8 entries of their low bytes, of their high ones */
    int64_t wa = 0, wb = 0;  /* the rows' counts weighted by their X, Y terms */
    int n = 0, p[4], index_sum;
    int64_t ty = 0;
    for (int m = 0; m < N; m++) {
        if (!u[m])
            continue; /* (a lit receiver's rows, mostly) */
        const uint32_t l = bits8[u[m] & 0xFFu], h = bits8[u[m] >> 8 & 0xFFu];
        const int nm = (int)((l & 0xFFu) + (h & 0xFFu)), r = N - 1 - m;
        lo += l, hi += h, n += nm;
        if (segment) { /* word m: samples 16 (m & 3) + c (row m / 4) */
            wa += (int64_t)nm * (32 * (m & 3) + 1 - SEG_N);
        } else {
            wa += (int64_t)nm * (rev4[r] ^ hx);
            wb += (int64_t)nm * r;
        }
    }
    /* p[k]: the samples whose column has bit 3 - k set (bit 3: the high bytes') */
    p[0] = (int)(hi & 0xFFu);
    for (int k = 1; k < 4; k++)
        p[k] = (int)((lo >> 8 * k & 0xFFu) + (hi >> 8 * k & 0xFFu));
    index_sum = 8 * p[0] + 4 * p[1] + 2 * p[2] + p[3];
    if (segment) {
        *sa = wa * 65536 + (int64_t)index_sum * 2 * 65536, *sb = 0;
        return n;
    }
    /* bit k of column c's fine row (rev4[c] ^ hy) is bit 3 - k of c, flipped by bit k of hy */
    for (int k = 0; k < 4; k++)
        ty += (int64_t)(hy >> k & 1 ? n - p[k] : p[k]) << k;
    *sa = (wa << 17) + (int64_t)n * 65536 + ((int64_t)index_sum << 21);
    *sb = (wb << 21) + (int64_t)n * 65536 + (ty << 17);
    return n;
}

/* The bound of a square that holds nothing yet, for merge_bound to grow. */
static const za_soft_bound bound_empty = {0, 0, ZA_CODE_MAX};

/* Texels a and b merged (a bound's layer): the nearer code, and in the tag
 * the patch of every non-empty texel when one patch holds them all, else 1. */
static uint32_t merge_texel(uint32_t a, uint32_t b)
{
    int32_t ca = za_layer_code(a), cb = za_layer_code(b);
    uint32_t tag = a & ZA_TAG_BITS;
    if (cb != 0)
        tag = ca == 0 ? (b & ZA_TAG_BITS) : tag == (b & ZA_TAG_BITS) ? tag : 1u;
    return za_texel(za_max32(ca, cb), tag);
}

/* Grow bound d by bound t (formats of za_soft_bound). */
static void merge_bound(za_soft_bound *d, const za_soft_bound *t)
{
    d->up = merge_texel(d->up, t->up);
    d->far = za_min32(d->far, t->far);
    d->lo = merge_texel(d->lo, t->lo);
}

/* Level k of the pyramid (ZA_SOFT_NODES(k) nodes a row). */
static za_soft_bound *level(za_soft_state *sl, int k)
{
    za_soft_bound *levels[ZA_SOFT_LEVELS] = {sl->cell, sl->tile, sl->sq64, sl->sq256};
    return levels[k];
}

/* Texel (x, y) of a layer, 0 (empty) outside the buffer. */
static uint32_t texel_at(const uint32_t *layer, int x, int y)
{
    return x < 0 || y < 0 || x >= ZA_LIGHT_SIZE || y >= ZA_LIGHT_SIZE ? 0 : layer[y * ZA_LIGHT_SIZE + x];
}

/* A solid's rim found sub-texel: the upper texel (x, y) of surface `tag`
 * whose neighbour outwards (ux, uy) shows another, but whose neighbour
 * inwards shows it too, over the solid's other face meeting it at the rim
 * (a box's top and its far side, seen from the light past its edge): that
 * face in the lower layer at the two texels inwards, of another patch.
 * Both are planes in codes (1/z is affine over the buffer on a plane),
 * stepping ga and gb a texel outwards, and the rim is where they meet:
 * at s texels out of the texel's centre, a0 + ga s = b1 + gb (s + 1).
 * Returns s (Q.8 texels) when the rim lies between the texel's centre and
 * the next (the texel's centre is inside, the next one's is not); else
 * HALF_TEXEL, the square's edge (a free rim, a thin surface, planes that
 * do not meet there). */
static int64_t rim_offset(const za_light_buf *b, int x, int y, int ux, int uy, uint32_t tag)
{
    uint32_t a0, a1, b1, b2, bt;
    int64_t ga, gb, d, s;
    /* inside its surface (the texel outwards shows it too), the common case: no rim, and no other texel read */
    if ((texel_at(b->upper, x + ux, y + uy) & ZA_TAG_BITS) == tag)
        return HALF_TEXEL;
    a0 = texel_at(b->upper, x, y), a1 = texel_at(b->upper, x - ux, y - uy);
    b1 = texel_at(b->lower, x - ux, y - uy), b2 = texel_at(b->lower, x - 2 * ux, y - 2 * uy), bt = b1 & ZA_TAG_BITS;
    if ((a1 & ZA_TAG_BITS) != tag || za_layer_code(b1) == 0 || za_layer_code(b2) == 0 || (b2 & ZA_TAG_BITS) != bt ||
        ((bt ^ tag) & ZA_TAG_PATCH) == 0)
        return HALF_TEXEL;
    ga = (int64_t)za_layer_code(a0) - za_layer_code(a1);
    gb = (int64_t)za_layer_code(b1) - za_layer_code(b2);
    d = (int64_t)za_layer_code(a0) - za_layer_code(b1) - gb; /* a - b at the texel's centre, > 0: a in front */
    if (d <= 0 || gb - ga <= 0 || d > gb - ga)
        return HALF_TEXEL;
    s = d * TEXEL / (gb - ga); /* in [0, TEXEL]: d <= gb - ga */
    return s;
}

/* Whether texel (x, y)'s upper surface has a rim there that rim_offset
 * finds sub-texel, along either axis. */
static int has_rim(const za_light_buf *b, int x, int y)
{
    const uint32_t *up = &b->upper[y * ZA_LIGHT_SIZE + x];
    uint32_t tag = *up & ZA_TAG_BITS;
    static const int ux[4] = {-1, 1, 0, 0}, uy[4] = {0, 0, -1, 1};
    if (za_layer_code(*up) == 0)
        return 0;
    /* its four neighbours show it too (inside its surface, the common
     * case): rim_offset's first test for each, at once */
    if (x > 0 && y > 0 && x + 1 < ZA_LIGHT_SIZE && y + 1 < ZA_LIGHT_SIZE &&
        ((up[-1] ^ tag) & ZA_TAG_BITS) == 0 && ((up[1] ^ tag) & ZA_TAG_BITS) == 0 &&
        ((up[-ZA_LIGHT_SIZE] ^ tag) & ZA_TAG_BITS) == 0 && ((up[ZA_LIGHT_SIZE] ^ tag) & ZA_TAG_BITS) == 0)
        return 0;
    for (int k = 0; k < 4; k++)
        if (rim_offset(b, x, y, ux[k], uy[k], tag) != HALF_TEXEL)
            return 1;
    return 0;
}

/* rims' and tile_rims' bits: RIM_FOUND, a rim rim_offset finds in it;
 * RIM_OPEN, it is not ringed by its patch (block_upper reads its texels),
 * found only where block_upper asks, in a square whose every upper texel
 * shows one patch (whole). */
#define RIM_FOUND 1u
#define RIM_OPEN 2u

/* Whether the upper texels around the square of `size` at texel (gx, gy)
 * all show patch `tag` (patch bits; the buffer's edge counts as it): a
 * square at its surface's rim is not taken whole (block_upper), since there
 * its bound's excess, up to a mask cell, is the penumbra's error itself
 * (its texels and quarters, EDGE_SPREAD, instead; oracle, penumbra RMSE:
 * contact_rect 0.0481 -> 0.0464, soft_panel 0.0141 -> 0.0138,
 * test_soft_tube 0.0227 -> 0.0218; test_soft_panel 0.0193 -> 0.0196).
 * Found once a light (za_soft_setup: RIM_OPEN), not per receiver. */
static int ringed(const za_light_buf *b, int gx, int gy, int size, uint32_t tag)
{
    /* the ring's columns [x0, x1] within the buffer, its rows likewise */
    const int x0 = za_max32(gx - 1, 0), x1 = za_min32(gx + size, ZA_LIGHT_SIZE - 1);
    for (int y = za_max32(gy - 1, 0); y <= za_min32(gy + size, ZA_LIGHT_SIZE - 1); y++) {
        const uint32_t *row = &b->upper[y * ZA_LIGHT_SIZE];
        if (y == gy - 1 || y == gy + size) { /* its top or bottom row */
            for (int x = x0; x <= x1; x++)
                if ((row[x] & ZA_TAG_PATCH) != tag)
                    return 0;
        } else if ((gx > 0 && (row[gx - 1] & ZA_TAG_PATCH) != tag) ||
                   (gx + size < ZA_LIGHT_SIZE && (row[gx + size] & ZA_TAG_PATCH) != tag)) {
            return 0;
        }
    }
    return 1;
}

/* Add cell (c, r) (of row m = N - 1 - r) to the disc's shapes under the
 * digital shifts (hx, hy) that keep its sample: its fine cell's centre is
 * inside (rev4; doubled: 2 X + 1 - 256 in [-255, 255]), its two squares
 * found once a shift along each axis. */
static void disc_column(za_soft_state *sl, int c, int r)
{
    int a2[N], b2[N];
    for (int h = 0; h < N; h++) {
        const int a = 32 * c + 2 * (rev4[r] ^ h) + 1 - FINE, bb = 32 * r + 2 * (rev4[c] ^ h) + 1 - FINE;
        a2[h] = a * a, b2[h] = bb * bb;
    }
    for (int hy = 0; hy < N; hy++)
        for (int hx = 0; hx < N; hx++)
            if (a2[hx] + b2[hy] <= FINE * FINE)
                sl->shape[hy * N + hx][N - 1 - r] |= (uint16_t)(1u << c);
}

/* Whether a disc keeps the sample of cell (c, r) under every shift (1),
 * none (0) or some (-1): the nearest and farthest of the doubled centres
 * 32 c + 1 - 256 .. + 30 it can take, along each axis. */
static int disc_cell(int c, int r)
{
    const int a0 = 32 * c + 1 - FINE, b0 = 32 * r + 1 - FINE;
    const int a_far = za_max32(a0 < 0 ? -a0 : a0, a0 + 30 < 0 ? -(a0 + 30) : a0 + 30);
    const int b_far = za_max32(b0 < 0 ? -b0 : b0, b0 + 30 < 0 ? -(b0 + 30) : b0 + 30);
    const int a_near = a0 + 30 < 0 ? -(a0 + 30) : a0 > 0 ? a0 : 0, b_near = b0 + 30 < 0 ? -(b0 + 30) : b0 > 0 ? b0 : 0;
    if (a_far * a_far + b_far * b_far <= FINE * FINE)
        return 1;
    return a_near * a_near + b_near * b_near > FINE * FINE ? 0 : -1;
}

/* The merged tag of a layer's texels (merge_texel) from the AND and the
 * OR of its non-empty ones and its nearest code: 0 when all are empty,
 * their patch when one holds them all, else 1. */
static uint32_t merged_tag(uint32_t all, uint32_t any, int32_t code)
{
    return code == 0 ? 0u : ((all ^ any) & ZA_TAG_PATCH) == 0 ? all & ZA_TAG_PATCH : 1u;
}

/* Whether the upper texels beside the cell at texel (x0, y0) (above,
 * below, left and right of it, its corners not) are all inside the buffer
 * and show the tag `tag` (all its bits). */
static int sides_show(const za_light_buf *b, int x0, int y0, uint32_t tag)
{
    const uint32_t *up = &b->upper[y0 * ZA_LIGHT_SIZE + x0];
    uint32_t diff = 0;
    if (x0 == 0 || y0 == 0 || x0 + ZA_SOFT_CELL >= ZA_LIGHT_SIZE || y0 + ZA_SOFT_CELL >= ZA_LIGHT_SIZE)
        return 0;
    for (int k = 0; k < ZA_SOFT_CELL; k++)
        diff |= (up[k - ZA_LIGHT_SIZE] ^ tag) | (up[k + ZA_SOFT_CELL * ZA_LIGHT_SIZE] ^ tag) |
                (up[k * ZA_LIGHT_SIZE - 1] ^ tag) | (up[k * ZA_LIGHT_SIZE + ZA_SOFT_CELL] ^ tag);
    return (diff & ZA_TAG_BITS) == 0;
}

/* The bound of the cell at texel (x0, y0), inside the buffer: merge_bound
 * over its texels' patch bits (merge_texel's tags at once, merged_tag);
 * returns whether one of its texels has a rim (has_rim).  None has where
 * every upper texel of it and beside it shows one tag (the common case,
 * has_rim's first tests for all at once). */
static int cell_bound(const za_light_buf *b, int x0, int y0, za_soft_bound *d)
{
    uint32_t up_all = ~0u, up_any = 0, lo_all = ~0u, lo_any = 0;
    int32_t up = 0, lo = 0, far = ZA_CODE_MAX;
    for (int y = y0; y < y0 + ZA_SOFT_CELL; y++) {
        const uint32_t *ur = &b->upper[y * ZA_LIGHT_SIZE], *lr = &b->lower[y * ZA_LIGHT_SIZE];
        for (int x = x0; x < x0 + ZA_SOFT_CELL; x++) {
            const int32_t cu = za_layer_code(ur[x]), cl = za_layer_code(lr[x]);
            if (cu != 0)
                up_all &= ur[x], up_any |= ur[x];
            if (cl != 0)
                lo_all &= lr[x], lo_any |= lr[x];
            up = za_max32(up, cu), lo = za_max32(lo, cl), far = za_min32(far, cu);
        }
    }
    d->up = za_texel(up, merged_tag(up_all, up_any, up));
    d->lo = za_texel(lo, merged_tag(lo_all, lo_any, lo));
    d->far = far;
    if (far > 0 && ((up_all ^ up_any) & ZA_TAG_BITS) == 0 && sides_show(b, x0, y0, up_all & ZA_TAG_BITS))
        return 0;
    for (int y = y0; y < y0 + ZA_SOFT_CELL; y++)
        for (int x = x0; x < x0 + ZA_SOFT_CELL; x++)
            if (has_rim(b, x, y))
                return 1;
    return 0;
}

/* Whether every upper texel of a square bounded by bd shows one patch:
 * where block_upper may take it whole, and reads its ring (RIM_OPEN). */
static int whole(const za_soft_bound *bd) { return bd->far > 0 && (bd->up & ZA_TAG_BITS) != 1u; }

int za_soft_setup(const za_light_buf *b, za_soft_state *sl, za_light_kind kind, int64_t hx_q16, int64_t hy_q16,
                  za_shadow_mode mode)
{
    int64_t f8 = b->view.focal_q16 >> 8;
    sl->active = kind != ZA_LIGHT_POINT && (hx_q16 > 0 || hy_q16 > 0) &&
                 (mode == ZA_SHADOW_SOFT || mode == ZA_SHADOW_FOSSUM);
    if (!sl->active)
        return 0;
    sl->mode = mode;
    sl->kind = kind;
    sl->flat = 0;
    sl->fine = 0;
    sl->receivers = 0;
    sl->texels = 0;
    sl->hx_q16 = hx_q16;
    sl->hy_q16 = kind == ZA_LIGHT_SEGMENT ? 0 : hy_q16;
    sl->fx_q8 = mul_shr(f8, hx_q16, 16);
    sl->fy_q8 = kind == ZA_LIGHT_SEGMENT ? 0 : mul_shr(f8, hy_q16, 16);
    sl->da_q16 = ((b->inv_near - b->inv_far) << 16) / ZA_CODE_MAX;
    for (int hy = 0; hy < N; hy++) {
        sl->fine_ge[hy][N] = 0;
        for (int f = N - 1; f >= 0; f--) /* cell column rev4[f ^ hy] has its sample in fine row f */
            sl->fine_ge[hy][f] = (uint16_t)(sl->fine_ge[hy][f + 1] | 1u << rev4[f ^ hy]);
    }
    for (int m = 0; m < N; m++) {
        const int r = N - 1 - m;
        uint32_t all = 0, some = 0; /* the cells of row m kept under every shift, under some */
        for (int c = 0; c < N; c++) {
            int k = kind == ZA_LIGHT_SPHERE ? disc_cell(c, r) : 1;
            all |= (k > 0 ? 1u : 0u) << c, some |= (k < 0 ? 1u : 0u) << c;
        }
        for (int h = 0; h < N * N; h++)
            sl->shape[h][m] = (uint16_t)all;
        for (int c = 0; c < N; c++)
            if (some >> c & 1)
                disc_column(sl, c, r);
    }
    for (int h = 0; h < N * N; h++) /* a segment's shape is whole */
        sl->n_shape[h] = (int16_t)mask_sums(kind == ZA_LIGHT_SEGMENT, h % N, h / N, sl->shape[h], &sl->full_sa[h],
                                            &sl->full_sb[h]);
    sl->max_code = 0;
    for (int t = 0; t < ZA_SOFT_TILES * ZA_SOFT_TILES; t++)
        sl->tile_rims[t] = 0;
    for (int c = 0; c < ZA_SOFT_CELLS * ZA_SOFT_CELLS; c++) {
        int x0 = (c % ZA_SOFT_CELLS) * ZA_SOFT_CELL, y0 = (c / ZA_SOFT_CELLS) * ZA_SOFT_CELL;
        za_soft_bound *d = &sl->cell[c];
        *d = bound_empty;
        sl->rims[c] = 0;
        if (x0 > b->drawn_box[1] || x0 + ZA_SOFT_CELL <= b->drawn_box[0] || y0 > b->drawn_box[3] ||
            y0 + ZA_SOFT_CELL <= b->drawn_box[2])
            continue; /* empty texels only */
        sl->rims[c] = cell_bound(b, x0, y0, d) ? RIM_FOUND : 0u;
        sl->tile_rims[y0 / ZA_SOFT_TILE * ZA_SOFT_TILES + x0 / ZA_SOFT_TILE] |= sl->rims[c]; /* a rim in the tile */
        if (whole(d) && !ringed(b, x0, y0, ZA_SOFT_CELL, d->up & ZA_TAG_BITS))
            sl->rims[c] |= RIM_OPEN;
    }
    for (int k = 1; k < ZA_SOFT_LEVELS; k++) {
        const int n = ZA_SOFT_NODES(k), nc = ZA_SOFT_NODES(k - 1);
        const za_soft_bound *child = level(sl, k - 1);
        for (int t = 0; t < n * n; t++) {
            za_soft_bound *d = &level(sl, k)[t];
            *d = bound_empty;
            for (int y = 4 * (t / n); y < za_min32(4 * (t / n) + 4, nc); y++)
                for (int x = 4 * (t % n); x < za_min32(4 * (t % n) + 4, nc); x++)
                    merge_bound(d, &child[y * nc + x]);
            if (k == ZA_SOFT_LEVELS - 1)
                sl->max_code = za_max32(sl->max_code, za_layer_code(d->up));
        }
    }
    for (int t = 0; t < ZA_SOFT_TILES * ZA_SOFT_TILES; t++) {
        const int gx = (t % ZA_SOFT_TILES) * ZA_SOFT_TILE, gy = (t / ZA_SOFT_TILES) * ZA_SOFT_TILE;
        /* a tile whose ring misses the drawn box is empty and ringed by empty texels */
        if (gx + ZA_SOFT_TILE < b->drawn_box[0] || gx - 1 > b->drawn_box[1] || gy + ZA_SOFT_TILE < b->drawn_box[2] ||
            gy - 1 > b->drawn_box[3])
            continue;
        if (whole(&sl->tile[t]) && !ringed(b, gx, gy, ZA_SOFT_TILE, sl->tile[t].up & ZA_TAG_BITS))
            sl->tile_rims[t] |= RIM_OPEN;
    }
    return 1;
}

/* The light's half-size in texels (Q.8) at a blocker dc codes nearer than the receiver. */
static int64_t scale_x(const za_soft_state *sl, int64_t dc) { return mul_shr(dc * sl->da_q16 >> 16, sl->fx_q8, 32); }
static int64_t scale_y(const za_soft_state *sl, int64_t dc) { return mul_shr(dc * sl->da_q16 >> 16, sl->fy_q8, 32); }

/* Both (scale_x, scale_y), their common product once. */
static inline void scale_xy(const za_soft_state *sl, int64_t dc, int64_t *sx, int64_t *sy)
{
    int64_t a = dc * sl->da_q16 >> 16;
    *sx = mul_shr(a, sl->fx_q8, 32), *sy = mul_shr(a, sl->fy_q8, 32);
}

/* A boundary e (Q.8 texels from the receiver) on the light, as a fraction
 * of its half extent, Q16.16; s > 0. */
static int64_t on_light(int64_t e, int64_t s) { return (e * 65536) / s; }

/* Sample index range [lo, hi] of light coordinates [a0, a1] (Q16.16). */
/* Samples i of n sit at (2i + 1 - n + j) / n, j in [-1, 1) a per-receiver
 * shift of the grid (Q16.16) that dithers the steps of 1/n between
 * neighbouring receivers into noise (a disc or a rectangle: n = FINE, i a
 * fine column or row, rev4). */
static void sample_range(int64_t a0, int64_t a1, int n, int64_t j, int *lo, int *hi)
{
    int64_t t0 = (int64_t)n * a0 + (int64_t)(n - 1) * 65536 - j, t1 = (int64_t)n * a1 + (int64_t)(n - 1) * 65536 - j;
    int64_t i0 = -za_asr64(-t0, 17), i1 = za_asr64(t1, 17); /* ceil, floor of t / 2^17 */
    *lo = (int)za_max64(i0, 0);
    *hi = (int)za_min64(i1, n - 1);
}

/* A fraction over p > 0 as its floor quotient q and remainder r, 0 <= r < p. */
typedef struct {
    int64_t q, r;
} plane_frac;

typedef struct {
    const za_light_buf *b;
    za_soft_state *sl; /* its counts grow */
    int64_t pos_x, pos_y; /* receiver, Q.8 texels */
    int32_t cr, c0, c1;   /* receiver code; blocker threshold c0 (+ c1 * distance on its own patch) */
    int32_t c0_own;       /* with the plane: own-patch texels' threshold (c0 is then other patches') */
    uint32_t patch_tag;   /* the receiver's patch, as in the layers' tags (orientation bit clear) */
    int has_plane;        /* texels against the tangent plane instead of c1: */
    int64_t pnx, pny, pq; /* plane code at offset (dx, dy) Q.8 = cr + (pnx dx - pny dy) / pq */
    int64_t pp;           /* with the plane and pq != 0: |pq|, else 0; the fraction's steps over it a texel right, down (plane_row_step) */
    plane_frac step_x, step_y;
    int64_t jx, jy;       /* the sample grid's shift, Q16.16 in [-1, 1) (see sample_range) */
    int hx, hy;           /* a disc's or a rectangle's digital shift (rev4) */
    const uint16_t *shape; /* the samples of the light (rows of the mask), n_shape of them */
    int n_shape;
    int side, side_y;     /* texels a block read as one (scan: bounded work), 1 1 but for wide searches */
    int windows;          /* own_window may apply: a mask (not a segment's) read texel by texel (scan) */
} receiver;

/* The receiver's tangent plane over texels, in steps of one texel: its
 * offset trunc((pnx dx - pny dy) / pq) kept as the same fraction over p =
 * |pq| > 0 (plane_frac), so a step adds instead of dividing. */
static plane_frac plane_frac_of(int64_t m, int64_t p)
{
    plane_frac f;
    f.q = za_div_floor64(m, p);
    f.r = m - f.q * p;
    return f;
}

/* The fraction at texel offset (dx, dy), Q.8. */
static plane_frac plane_row_start(const receiver *rc, int64_t dx, int64_t dy)
{
    const int64_t sg = rc->pq > 0 ? 1 : -1;
    return plane_frac_of(sg * (rc->pnx * dx - rc->pny * dy), rc->pp);
}

/* *f one step on (step_x or step_y). */
static void plane_row_step(plane_frac *f, plane_frac step, int64_t p)
{
    f->q += step.q;
    f->r += step.r;
    if (f->r >= p)
        f->r -= p, f->q++;
}

/* A plane offset in codes, clamped to +-ZA_CODE_MAX. */
static int64_t plane_clamp(int64_t off) { return za_max64(za_min64(off, ZA_CODE_MAX), -ZA_CODE_MAX); }

/* The receiver's tangent plane at texel offset (dx, dy), Q.8, as codes
 * nearer than the receiver (rc->pq != 0). */
static int64_t plane_at(const receiver *rc, int64_t dx, int64_t dy)
{
    return plane_clamp((rc->pnx * dx - rc->pny * dy) / rc->pq);
}

/* Whether the texel at centre offset (dx, dy), Q.8, is inside the surface
 * `tag` shows: its four neighbours show it too (in either layer). */
static int interior(const receiver *rc, int64_t dx, int64_t dy, uint32_t tag)
{
    static const int nx[4] = {-1, 1, 0, 0}, ny[4] = {0, 0, -1, 1};
    int x = (int)za_asr64(rc->pos_x + dx, 8), y = (int)za_asr64(rc->pos_y + dy, 8);
    for (int k = 0; k < 4; k++) {
        int u = x + nx[k], v = y + ny[k];
        if (u < 0 || v < 0 || u >= ZA_LIGHT_SIZE || v >= ZA_LIGHT_SIZE ||
            ((rc->b->upper[v * ZA_LIGHT_SIZE + u] ^ tag) & ZA_TAG_PATCH &&
             (rc->b->lower[v * ZA_LIGHT_SIZE + u] ^ tag) & ZA_TAG_PATCH))
            return 0;
    }
    return 1;
}

/* is_blocker (below) with the plane (rc->pq != 0) at pl codes there. */
static ZA_ALWAYS_INLINE int blocker_at(const receiver *rc, uint32_t t, int64_t dx, int64_t dy, int64_t pl)
{
    int32_t c = za_layer_code(t);
    if (c > rc->c0_own + pl)
        return 1;
    return (t & ZA_TAG_PATCH) != rc->patch_tag && c > rc->c0 + za_max64(pl, 0) && interior(rc, dx, dy, t);
}

/* A layer texel (at centre offset dx, dy, Q.8; distance d texels) that may
 * hide part of the light from the receiver.  With the tangent plane (soft):
 * a texel behind the plane can hide only what the plane hides already, so
 * every texel must be nearer than the plane by the bias (c0_own), as on the
 * receiver's own patch (a smooth surface does not shadow itself).  Another
 * patch's texel within that bias still blocks when nearer than the plane and
 * the receiver by K0 texels (c0, the depths' sampling) and inside its
 * surface: a blocker touching the receiver (a wall's foot on the floor)
 * blocks from half a texel above the contact; at a blocker's rim the texel
 * square overstates the surface by up to half a texel, which so near the
 * receiver is the whole light.  Without the plane (fossum), other patches'
 * texels by the bias alone, own patch's by its slope over d. */
static ZA_ALWAYS_INLINE int is_blocker(const receiver *rc, uint32_t t, int64_t dx, int64_t dy, int d)
{
    int32_t c = za_layer_code(t);
    int own = (t & ZA_TAG_PATCH) == rc->patch_tag;
    if (rc->pp != 0) /* (the plane, pq != 0) */
        return blocker_at(rc, t, dx, dy, plane_at(rc, dx, dy));
    if (!rc->has_plane)
        return own ? c > rc->c0 + rc->c1 * d : c > rc->c0;
    return own ? 0 : c > rc->c0_own; /* the plane passes through the light */
}

/* Whether a blocker's neighbouring texel t of the same surface (offset dx,
 * dy, Q.8; distance d) carries the blocker's image on: a blocker itself, or,
 * of another patch than the receiver's, any texel in front of the tangent
 * plane and nearer than the receiver (no margin).  That surface goes on
 * towards the receiver's depth, where its image on the light grows without
 * bound: a wall standing on the floor, seen from the floor by its foot,
 * hides the light down to the contact, however close to it the texel's
 * depth is. */
static ZA_ALWAYS_INLINE int carries(const receiver *rc, uint32_t t, int64_t dx, int64_t dy, int d)
{
    int32_t c = za_layer_code(t);
    int64_t pl;
    if (rc->pp == 0) /* (no plane, or pq == 0) */
        return is_blocker(rc, t, dx, dy, d);
    /* is_blocker's tests with the plane, found once: another patch's
     * texel nearer than the receiver's own code (no margin) carries; the
     * margin's test could add nothing, its code c0 (biased) never below cr */
    pl = plane_at(rc, dx, dy);
    if (c > rc->c0_own + pl)
        return 1;
    if ((t & ZA_TAG_PATCH) == rc->patch_tag)
        return 0;
    return c > rc->cr + za_max64(pl, 0);
}

/* The texel a block of rc->side x rc->side_y texels is read by (at + half
 * its sides), and its centre's offset from the receiver (Q.8). */
typedef struct {
    int x, y;
    int64_t dx, dy;
} block_texel;

static block_texel block_texel_at(const receiver *rc, int x, int y)
{
    block_texel t;
    t.x = x + (rc->side >> 1), t.y = y + (rc->side_y >> 1); /* (sides >= 1) */
    t.dx = (int64_t)t.x * TEXEL + HALF_TEXEL - rc->pos_x, t.dy = (int64_t)t.y * TEXEL + HALF_TEXEL - rc->pos_y;
    return t;
}

/* The code of the texel in the layer tagged like `tag` at the block (ux,
 * uy) blocks from the one read by bt that carries a blocker's image
 * (carries), or 0; d is the block's distance (for the threshold). */
static ZA_ALWAYS_INLINE int32_t blocker_code(const receiver *rc, const block_texel *bt, int ux, int uy, int d,
                                             uint32_t tag)
{
    const int x = bt->x + ux * rc->side, y = bt->y + uy * rc->side_y;
    uint32_t up, lo;
    int64_t dx, dy;
    if ((unsigned)x >= ZA_LIGHT_SIZE || (unsigned)y >= ZA_LIGHT_SIZE)
        return 0;
    up = rc->b->upper[y * ZA_LIGHT_SIZE + x], lo = rc->b->lower[y * ZA_LIGHT_SIZE + x];
    if ((up & ZA_TAG_BITS) != tag && (lo & ZA_TAG_BITS) != tag)
        return 0;
    dx = bt->dx + (int64_t)ux * rc->side * TEXEL, dy = bt->dy + (int64_t)uy * rc->side_y * TEXEL;
    for (int k = 0; k < 2; k++) {
        const uint32_t t = k ? lo : up;
        if ((t & ZA_TAG_BITS) == tag && carries(rc, t, dx, dy, d))
            return za_layer_code(t);
    }
    return 0;
}

/* Widen [*lo, *hi] (a blocker's image on the light, one axis) to the image
 * of a neighbouring blocker's centre (code nb, offset e from the receiver):
 * one surface spans the texels between, whose image lies between the two
 * centres' images (nearer texels have larger images, so on a surface seen
 * edge-on the order of the images can even flip). */
static void bridge(const za_soft_state *sl, const receiver *rc, int32_t nb, int64_t e, int axis, int64_t *lo,
                   int64_t *hi)
{
    int64_t sn, a;
    if (!nb)
        return;
    sn = axis ? scale_y(sl, nb - rc->cr) : scale_x(sl, nb - rc->cr);
    if (sn <= 0)
        return;
    a = on_light(e, sn);
    *lo = za_min64(*lo, a);
    *hi = za_max64(*hi, a);
}

/* Widen [*lo, *hi] to the image of a single texel's edge e (Q.8 from the
 * receiver, the far side from its centre ec) at its surface's free end
 * along this axis (no neighbour outwards carries it: nout 0), at the code
 * extrapolated there from its centre cb and its neighbour inwards nin
 * (1/z is affine on a plane): a surface seen at a slant from the light (a
 * wall's top from above) is nearer the light at the edge than at the
 * centre, and the centre's code shrinks the image by that half texel's
 * share of the depth gap, more the farther the receiver (test_soft_tube's
 * floor, 2.5 % of the ramp).  Only towards the light: a receding edge keeps
 * its centre's image. */
static void free_edge(const za_soft_state *sl, const receiver *rc, int32_t cb, int32_t nin, int32_t nout, int64_t ec,
                      int64_t e, int axis, int64_t *lo, int64_t *hi)
{
    int64_t ce;
    if (nout || !nin || nin >= cb)
        return;
    ce = za_min64(cb + ((int64_t)cb - nin) * (e > ec ? e - ec : ec - e) / TEXEL, ZA_CODE_MAX);
    bridge(sl, rc, (int32_t)ce, e, axis, lo, hi);
}

/* The samples of mask row r (light row N - 1 - r) in fine columns [k0,
 * k1] and fine rows [l0, l1] (rev4): columns c with k0 <= 16 c + s <= k1,
 * s its column shift; at the first and last row, only the columns whose
 * fine row is in range. */
static uint32_t row_bits(const receiver *rc, int r, int k0, int k1, int l0, int l1)
{
    const uint16_t *ge = rc->sl->fine_ge[rc->hy];
    int s = rev4[r] ^ rc->hx, lo = (k0 - s + 15) >> 4, hi = ((k1 - s + 16) >> 4) - 1; /* ceil, floor; >= 0 */
    uint32_t bits;
    if (lo > hi)
        return 0;
    bits = (2u << hi) - (1u << lo);
    if (r == l0 >> 4)
        bits &= ge[l0 & 15];
    if (r == l1 >> 4)
        bits &= ~(uint32_t)ge[(l1 & 15) + 1];
    return bits;
}

/* OR the samples in fine columns [k0, k1] and fine rows [l0, l1] (rev4),
 * widened by one each side, into a 16x16 mask (buffer y grows downwards,
 * light samples upwards: rows flip; row_bits above).  The widening closes the
 * gaps of a few fine columns between the images of neighbouring blocker
 * squares at different depths, through which the fine pattern leaks light
 * into umbrae as faint streaks (soft_sphere's sheet); it costs an edge
 * 1/256 of the light (oracle, penumbra RMSE: soft_panel 0.0133 -> 0.0141,
 * soft_sphere 0.0109 -> 0.0116, testbed_soft 0.1009 -> 0.0976). */
static void or_rect(const receiver *rc, uint16_t *mask, int k0, int k1, int l0, int l1)
{
    if (k0 > k1 || l0 > l1)
        return;
    k0 = za_max32(k0 - 1, 0), k1 = za_min32(k1 + 1, FINE - 1), l0 = za_max32(l0 - 1, 0), l1 = za_min32(l1 + 1, FINE - 1);
    for (int r = l0 >> 4; r <= l1 >> 4; r++)
        mask[N - 1 - r] |= (uint16_t)row_bits(rc, r, k0, k1, l0, l1);
}

/* Whether a rectangle of or_rect's in fine rows [l0, l1] may set a sample
 * of the light not set yet: a mask row it reaches (widened by one) holds
 * one. */
static int rows_open(const receiver *rc, const uint16_t *mask, int l0, int l1)
{
    if (l0 > l1)
        return 0;
    l0 = za_max32(l0 - 1, 0) >> 4, l1 = za_min32(l1 + 1, FINE - 1) >> 4;
    for (int r = l0; r <= l1; r++)
        if ((mask[N - 1 - r] & rc->shape[N - 1 - r]) != rc->shape[N - 1 - r])
            return 1;
    return 0;
}

/* The same in fine columns [k0, k1]: a mask column it reaches (the
 * columns c with a sample in them, 16 c <= k <= 16 c + 15) holds one.
 * Four mask rows a word (memcpy: any alignment), folded: no branch per row. */
static int cols_open(const receiver *rc, const uint16_t *mask, int k0, int k1)
{
    uint64_t open = 0;
    uint32_t want;
    if (k0 > k1)
        return 0;
    k0 = za_max32(k0 - 1, 0) >> 4, k1 = za_min32(k1 + 1, FINE - 1) >> 4;
    want = (2u << k1) - (1u << k0);
    for (int m = 0; m < N; m += 4) {
        uint64_t s, v;
        memcpy(&s, rc->shape + m, sizeof s), memcpy(&v, mask + m, sizeof v);
        open |= s & ~v;
    }
    open |= open >> 32, open |= open >> 16;
    return ((uint32_t)open & want) != 0;
}

/* OR the samples [c0, c1] of a segment's mask into the rows whose offset
 * across it lies within [ey0, ey1] (Q.8 texels): SEG_ROWS rows of SEG_N
 * samples, 4 words a row, across the segment within +-SEG_BAND of the
 * receiver's row, a filter over the texel rows like the hard test's
 * bilinear one. */
static void or_segment(uint16_t *mask, int c0, int c1, int64_t ey0, int64_t ey1)
{
    uint64_t bits;
    if (c0 > c1)
        return;
    bits = (c1 - c0 == SEG_N - 1 ? ~(uint64_t)0 : (((uint64_t)1 << (c1 - c0 + 1)) - 1)) << c0;
    for (int r = 0; r < SEG_ROWS; r++) {
        int64_t o = (int64_t)(2 * r + 1 - SEG_ROWS) * SEG_BAND / SEG_ROWS;
        if (o < ey0 || o > ey1)
            continue;
        for (int w = 0; w < 4; w++)
            mask[4 * r + w] |= (uint16_t)(bits >> (16 * w));
    }
}

/* Whether a segment's mask has a sample not set yet in a row whose offset
 * lies within [ey0, ey1] (or_segment's rows). */
static int segment_open(const uint16_t *mask, int64_t ey0, int64_t ey1)
{
    for (int r = 0; r < SEG_ROWS; r++) {
        int64_t o = (int64_t)(2 * r + 1 - SEG_ROWS) * SEG_BAND / SEG_ROWS;
        if (o >= ey0 && o <= ey1 && (mask[4 * r] & mask[4 * r + 1] & mask[4 * r + 2] & mask[4 * r + 3]) != 0xFFFFu)
            return 1;
    }
    return 0;
}

/* Half the side (Q.8 texels) of the square of area cover / 255 texels. */
static int64_t covered_half(int cover) { return (int64_t)za_isqrt64((uint64_t)cover * 16384 / 255); }

/* The rim marks (RIM_FOUND, RIM_OPEN) of the cell holding texel (x, y),
 * inside the buffer (unsigned: the quotients without a sign's fix-up). */
static uint8_t cell_rims(const za_soft_state *sl, int x, int y)
{
    return sl->rims[(unsigned)y / ZA_SOFT_CELL * ZA_SOFT_CELLS + (unsigned)x / ZA_SOFT_CELL];
}

/* The block of rc->side x rc->side_y texels from texel (x, y), its texel
 * `texel` (at + half the sides) a blocker, as one rectangle: its image ORed
 * into the mask, bridged to the neighbouring blocks' of the same patch. */
static void block_soft(const receiver *rc, int x, int y, int d, uint32_t texel, int cover, uint16_t *mask)
{
    const int side = rc->side, side_y = rc->side_y;
    const za_soft_state *sl = rc->sl;
    int32_t cb = za_layer_code(texel);
    uint32_t tag = texel & ZA_TAG_BITS;
    int64_t sx, sy;
    int64_t ex0 = (int64_t)x * TEXEL - rc->pos_x, ey0 = (int64_t)y * TEXEL - rc->pos_y;
    int64_t ex1 = ex0 + side * TEXEL, ey1 = ey0 + side_y * TEXEL;
    int c_lo, c_hi, r_lo, r_hi, cb_lo, cb_hi, rb_lo, rb_hi;
    scale_xy(sl, cb - rc->cr, &sx, &sy);
    if (cover < 255) {
        /* six-buffer variant: a partly covered texel blocks a square of its
         * covered area about its centre, and shares no edges */
        int64_t h = covered_half(cover);
        ex0 += side * (HALF_TEXEL - h), ex1 -= side * (HALF_TEXEL - h);
        ey0 += side_y * (HALF_TEXEL - h), ey1 -= side_y * (HALF_TEXEL - h);
        tag = 0x100u; /* matches no neighbour */
    }
    int rim_y0 = 0, rim_y1 = 0; /* a solid's rim across a segment, found sub-texel */
    if (side == 1 && side_y == 1 && cover == 255 && cell_rims(sl, x, y) & RIM_FOUND) {
        int64_t r;
        ex0 += HALF_TEXEL - rim_offset(rc->b, x, y, -1, 0, tag);
        ex1 -= HALF_TEXEL - rim_offset(rc->b, x, y, 1, 0, tag);
        r = rim_offset(rc->b, x, y, 0, -1, tag);
        ey0 += HALF_TEXEL - r, rim_y0 = r != HALF_TEXEL;
        r = rim_offset(rc->b, x, y, 0, 1, tag);
        ey1 -= HALF_TEXEL - r, rim_y1 = r != HALF_TEXEL;
    }
    /* a square whose image misses the light along one axis may still
     * reach it through its bridges along that axis (drawn with its image
     * along the other); missing along both, nothing is drawn */
    if (sx <= 0 || (sl->kind == ZA_LIGHT_SEGMENT ? ey0 > SEG_BAND || ey1 < -SEG_BAND
                                                  : sy <= 0 || ((ex0 > sx || ex1 < -sx) && (ey0 > sy || ey1 < -sy))))
        return;
    if (sl->kind == ZA_LIGHT_SEGMENT) {
        /* the rows (or_segment) reach on to the centre of a neighbouring row's texel of
         * the same surface that carries the image (carries): a wall's
         * foot, where its rim texel is too near the receiver to block;
         * where every row it may reach is full, nothing to do */
        int64_t lo = on_light(ex0, sx), hi = on_light(ex1, sx), cx = (ex0 + ex1) / 2, cy = (ey0 + ey1) / 2;
        block_texel bt;
        if (!segment_open(mask, za_min64(ey0, cy - side_y * TEXEL) - (rim_y0 ? 2 * SEG_BAND : 0),
                          za_max64(ey1, cy + side_y * TEXEL) + (rim_y1 ? 2 * SEG_BAND : 0)))
            return; /* (the rows it may reach: its bridges' and a rim's widening below too) */
        bt = block_texel_at(rc, x, y);
        {
            int32_t nl = blocker_code(rc, &bt, -1, 0, d, tag), nr = blocker_code(rc, &bt, 1, 0, d, tag);
            bridge(sl, rc, nl, cx - side * TEXEL, 0, &lo, &hi);
            bridge(sl, rc, nr, cx + side * TEXEL, 0, &lo, &hi);
            if (side == 1 && cover == 255) {
                const int64_t tc = (int64_t)x * TEXEL + HALF_TEXEL - rc->pos_x; /* the texel's centre */
                free_edge(sl, rc, cb, nl, nr, tc, ex1, 0, &lo, &hi);
                free_edge(sl, rc, cb, nr, nl, tc, ex0, 0, &lo, &hi);
            }
        }
        sample_range(lo, hi, SEG_N, rc->jx, &cb_lo, &cb_hi);
        if (blocker_code(rc, &bt, 0, -1, d, tag))
            ey0 = za_min64(ey0, cy - side_y * TEXEL);
        if (blocker_code(rc, &bt, 0, 1, d, tag))
            ey1 = za_max64(ey1, cy + side_y * TEXEL);
        /* a rim found sub-texel needs no filter across: all rows or none */
        if (rim_y0)
            ey0 += ey0 <= 0 ? -2 * SEG_BAND : 2 * SEG_BAND;
        if (rim_y1)
            ey1 += ey1 >= 0 ? 2 * SEG_BAND : -2 * SEG_BAND;
        or_segment(mask, cb_lo, cb_hi, ey0, ey1);
        return;
    }
    /* the square's image bridged along x and along y separately (not
     * their product, which would fill the corners); each holds the
     * square's own image (the bridges only widen [lo, hi], and sample_range
     * and or_rect are monotonic), which needs no rectangle of its own.
     * The bridged one along x lies in the square's rows, the one along y
     * in its columns: where those hold no sample not set yet (an umbra's
     * blockers, mostly), its bridges need not be found.  The columns are
     * tested once the one along x is drawn, which holds the square's image
     * too: the test sees those samples set. */
    {
        int64_t xlo = on_light(ex0, sx), xhi = on_light(ex1, sx), ylo = on_light(ey0, sy), yhi = on_light(ey1, sy);
        int64_t cx = (ex0 + ex1) / 2, cy = (ey0 + ey1) / 2;
        const block_texel bt = block_texel_at(rc, x, y);
        int along_x, along_y;
        sample_range(xlo, xhi, FINE, rc->jx, &c_lo, &c_hi);
        sample_range(ylo, yhi, FINE, rc->jy, &r_lo, &r_hi);
        along_x = rows_open(rc, mask, r_lo, r_hi);
        if (along_x) {
            bridge(sl, rc, blocker_code(rc, &bt, -1, 0, d, tag), cx - side * TEXEL, 0, &xlo, &xhi);
            bridge(sl, rc, blocker_code(rc, &bt, 1, 0, d, tag), cx + side * TEXEL, 0, &xlo, &xhi);
            sample_range(xlo, xhi, FINE, rc->jx, &cb_lo, &cb_hi);
            or_rect(rc, mask, cb_lo, cb_hi, r_lo, r_hi);
        }
        along_y = cols_open(rc, mask, c_lo, c_hi);
        if (along_y) {
            bridge(sl, rc, blocker_code(rc, &bt, 0, -1, d, tag), cy - side_y * TEXEL, 1, &ylo, &yhi);
            bridge(sl, rc, blocker_code(rc, &bt, 0, 1, d, tag), cy + side_y * TEXEL, 1, &ylo, &yhi);
            sample_range(ylo, yhi, FINE, rc->jy, &rb_lo, &rb_hi);
            or_rect(rc, mask, c_lo, c_hi, rb_lo, rb_hi);
        }
    }
}

/* Overlap of [e0, e1] with [-s, s], Q.8. */
static int64_t overlap(int64_t e0, int64_t e1, int64_t s)
{
    int64_t lo = za_max64(e0, -s), hi = za_min64(e1, s);
    return hi > lo ? hi - lo : 0;
}

typedef struct {
    int64_t n_q16;  /* summed overlap, texels Q.16 */
    int64_t cw_q16; /* overlap-weighted codes */
} fossum_sum;

/* The report's accumulation: the fraction of a blocker square inside the
 * light's image. */
static void block_fossum(const receiver *rc, int x, int y, uint32_t texel, int cover, fossum_sum *f)
{
    const za_soft_state *sl = rc->sl;
    int32_t cb = za_layer_code(texel);
    int64_t dc = cb - rc->cr, sx = scale_x(sl, dc), sy = scale_y(sl, dc);
    int64_t ex0 = (int64_t)x * TEXEL - rc->pos_x, ey0 = (int64_t)y * TEXEL - rc->pos_y, ox, oy, w;
    if (sl->kind == ZA_LIGHT_SPHERE) { /* the disc as the square of equal area */
        sx = sx * 227 / 256;
        sy = sx;
    }
    ox = overlap(ex0, ex0 + rc->side * TEXEL, sx);
    oy = sl->kind == ZA_LIGHT_SEGMENT ? overlap(ey0, ey0 + rc->side_y * TEXEL, SEG_BAND)
                                      : overlap(ey0, ey0 + rc->side_y * TEXEL, sy);
    w = ox * oy * cover / 255; /* Q.16; cover < 255 only in the six-buffer variant */
    f->n_q16 += w;
    f->cw_q16 += w * (cb - rc->cr) >> 8;
}

/* Whether every sample of the light is hidden already. */
static int mask_full(const receiver *rc, const uint16_t *mask)
{
    for (int r = 0; r < N; r++)
        if ((mask[r] & rc->shape[r]) != rc->shape[r])
            return 0;
    return 1;
}

/* The receiver's tangent plane (plane_at, rc->pq != 0) at the centre of
 * the corner texel of the square of `size` texels at texel (x0, y0) where
 * it is least (most = 0) or most (most = 1): the plane's offset is
 * monotonic in (pnx ox - pny oy) / pq, and so is its truncation. */
static ZA_ALWAYS_INLINE int64_t plane_corner(const receiver *rc, int x0, int y0, int size, int most)
{
    int64_t s = rc->pq > 0 ? 1 : -1, ox = (int64_t)x0 * TEXEL + HALF_TEXEL - rc->pos_x,
            oy = (int64_t)y0 * TEXEL + HALF_TEXEL - rc->pos_y;
    if ((s * rc->pnx > 0) == most && rc->pnx != 0)
        ox += (size - 1) * TEXEL;
    if ((s * rc->pny < 0) == most && rc->pny != 0)
        oy += (size - 1) * TEXEL;
    return plane_at(rc, ox, oy);
}

/* Whether a layer of the square of `size` texels at texel (x0, y0) (its
 * bound's texel t, formats of za_soft_bound) may hold a texel is_blocker
 * accepts: nearer than c0 (as may_block's first test), and nearer than the
 * plane where it is least by the bias (c0_own), or, with another patch in
 * it, by c0. */
static inline int layer_may_block(const receiver *rc, uint32_t t, int x0, int y0, int size)
{
    int32_t c = za_layer_code(t);
    int other = (t & ZA_TAG_BITS) != rc->patch_tag;
    int64_t pl;
    if (c <= rc->c0)
        return 0;
    if (rc->pp == 0) /* no plane, or pq == 0 */
        return !rc->has_plane || (other && c > rc->c0_own);
    pl = plane_corner(rc, x0, y0, size, 0);
    return c > rc->c0_own + pl || (other && c > rc->c0 + za_max64(pl, 0));
}

/* Whether the square of `size` texels at texel (x0, y0), bounded by bd, may
 * hold a blocker of the receiver (layer_may_block, either layer) whose
 * light image reaches the receiver.  Exact: a square it rejects holds no
 * texel is_blocker accepts. */
static ZA_ALWAYS_INLINE int may_block(const receiver *rc, const za_soft_bound *bd, int x0, int y0, int size)
{
    const za_soft_state *sl = rc->sl;
    int32_t cu = za_layer_code(bd->up);
    int64_t gx0 = (int64_t)x0 * TEXEL, gy0 = (int64_t)y0 * TEXEL, rx, ry, dx, dy;
    if (cu <= rc->c0)
        return 0; /* the lower layer is never nearer than the upper */
    /* the square's nearest blocker's light image (first: no division) */
    scale_xy(sl, cu - rc->cr, &rx, &ry);
    rx += TEXEL;
    ry = (sl->kind == ZA_LIGHT_SEGMENT ? 0 : ry) + TEXEL;
    dx = za_max64(za_max64(gx0 - rc->pos_x, rc->pos_x - (gx0 + size * TEXEL)), 0);
    dy = za_max64(za_max64(gy0 - rc->pos_y, rc->pos_y - (gy0 + size * TEXEL)), 0);
    return dx <= rx && dy <= ry &&
           (layer_may_block(rc, bd->up, x0, y0, size) || layer_may_block(rc, bd->lo, x0, y0, size));
}

#define COARSE_SPREAD (2 * 65536 / N) /* a mask cell, in the light's half extents (Q16.16) */
/* at a blocker's edge the bound's excess is the shadow's error itself:
 * there a quarter of a mask cell */
#define EDGE_SPREAD (COARSE_SPREAD / 4)

/* The square of `size` texels at texel (gx, gy) whose texels all block
 * (of one patch, not the receiver's; codes cn nearest, cf farthest) as one
 * square blocker: the union of its texels' images, bounded by the images
 * of its edges at its nearest and farthest depth, when those differ by
 * less than a mask cell (Guennebaud et al.'s coarser blockers where their
 * images are small; the bound adds at most that much at the edges).
 * Returns 1 when the square was taken so, 0 when its texels must be
 * visited. */
/* The part inside the light, [-1, 1] (Q16.16, where every sample lies),
 * of the span between an edge's images a0 and a1: beyond the light the
 * bound's excess hides no sample. */
static int64_t edge_spread(int64_t a0, int64_t a1)
{
    a0 = za_max64(za_min64(a0, 65536), -65536), a1 = za_max64(za_min64(a1, 65536), -65536);
    return a0 > a1 ? a0 - a1 : a1 - a0;
}

static int block_square(const receiver *rc, int32_t cn, int32_t cf, int gx, int gy, int size, int64_t spread,
                        uint16_t *mask)
{
    const za_soft_state *sl = rc->sl;
    int64_t sn_x, sf_x, sn_y = 0, sf_y = 0, ex0, ex1, ey0, ey1, a0, a1, b0, b1, lo, hi;
    int c_lo, c_hi, r_lo, r_hi;
    sn_x = scale_x(sl, cn - rc->cr);
    sf_x = scale_x(sl, cf - rc->cr);
    if (sf_x <= 0)
        return 0;
    ex0 = (int64_t)gx * TEXEL - rc->pos_x, ex1 = ex0 + size * TEXEL;
    ey0 = (int64_t)gy * TEXEL - rc->pos_y, ey1 = ey0 + size * TEXEL;
    a0 = on_light(ex0, sn_x), a1 = on_light(ex0, sf_x), b0 = on_light(ex1, sn_x), b1 = on_light(ex1, sf_x);
    if (za_max64(edge_spread(a0, a1), edge_spread(b0, b1)) > spread)
        return 0;
    lo = za_min64(a0, a1), hi = za_max64(b0, b1);
    rc->sl->texels += 2;
    rc->sl->seen_code = za_min32(rc->sl->seen_code, cf);
    if (sl->kind == ZA_LIGHT_SEGMENT) {
        if (lo > 65536 || hi < -65536 || ey0 > SEG_BAND || ey1 < -SEG_BAND)
            return 1;
        sample_range(lo, hi, SEG_N, rc->jx, &c_lo, &c_hi);
        or_segment(mask, c_lo, c_hi, ey0, ey1);
        return 1;
    }
    sn_y = scale_y(sl, cn - rc->cr);
    sf_y = scale_y(sl, cf - rc->cr);
    if (sf_y <= 0)
        return 0;
    a0 = on_light(ey0, sn_y), a1 = on_light(ey0, sf_y), b0 = on_light(ey1, sn_y), b1 = on_light(ey1, sf_y);
    if (za_max64(edge_spread(a0, a1), edge_spread(b0, b1)) > spread)
        return 0;
    sample_range(lo, hi, FINE, rc->jx, &c_lo, &c_hi);
    sample_range(za_min64(a0, a1), za_max64(b0, b1), FINE, rc->jy, &r_lo, &r_hi);
    or_rect(rc, mask, c_lo, c_hi, r_lo, r_hi);
    return 1;
}

/* The upper layer of a square of `size` texels at texel (gx, gy), bounded
 * by bd (a cell or a tile), whose upper texels all block, as one square
 * blocker (block_square, within `spread`).  Every upper texel is of one
 * other patch than the receiver's and nearer than the tangent plane where
 * it is most by the bias (c0_own), so is_blocker accepts each; those it
 * accepts only by the K0 margin (c0, inside their surface) are left to the
 * texels.  Returns 1 when it was taken so. */
static int block_upper(const receiver *rc, const za_soft_bound *bd, int gx, int gy, int size, int64_t spread,
                       uint16_t *mask)
{
    uint32_t tag = bd->up & ZA_TAG_BITS;
    if (rc->sl->fine || !rc->has_plane || rc->b->has_cover || tag == rc->patch_tag || !whole(bd) ||
        bd->far <= rc->c0_own + (rc->pq == 0 ? 0 : plane_corner(rc, gx, gy, size, 1)) ||
        (size == ZA_SOFT_CELL ? cell_rims(rc->sl, gx, gy)
                              : rc->sl->tile_rims[gy / ZA_SOFT_TILE * ZA_SOFT_TILES + gx / ZA_SOFT_TILE]))
        return 0; /* a rim in it, or not ringed by its patch */
    return block_square(rc, za_layer_code(bd->up), bd->far, gx, gy, size, spread, mask);
}

/* The same for a square whose lower layer holds no blocker
 * (layer_may_block): the whole square as one blocker. */
static int block_cell(const receiver *rc, const za_soft_bound *bd, int gx, int gy, int size, uint16_t *mask)
{
    return !layer_may_block(rc, bd->lo, gx, gy, size) && block_upper(rc, bd, gx, gy, size, COARSE_SPREAD, mask);
}

/* The 2x2 texels at (gx, gy), inside the buffer, of a cell whose lower
 * layer holds no blocker, as one square blocker (block_square) when their
 * upper texels are all of one other patch and each a blocker (is_blocker):
 * a cell that only partly blocks (a blocker's edge) taken a quarter at a
 * time.  Returns 1 when so. */
static int block_quad(const receiver *rc, int gx, int gy, uint16_t *mask)
{
    const uint32_t *up = rc->b->upper;
    uint32_t tag = up[gy * ZA_LIGHT_SIZE + gx] & ZA_TAG_PATCH;
    int32_t cn = 0, cf = ZA_CODE_MAX;
    if (tag == rc->patch_tag || cell_rims(rc->sl, gx, gy) & RIM_FOUND)
        return 0;
    for (int k = 0; k < 4; k++) {
        int x = gx + (k & 1), y = gy + (k >> 1);
        uint32_t t = up[y * ZA_LIGHT_SIZE + x];
        int32_t c = za_layer_code(t);
        /* d unused: the receiver has its plane (scan_cell) */
        if ((t & ZA_TAG_PATCH) != tag || c == 0 ||
            !is_blocker(rc, t, (int64_t)x * TEXEL + HALF_TEXEL - rc->pos_x, (int64_t)y * TEXEL + HALF_TEXEL - rc->pos_y,
                        0))
            return 0;
        cn = za_max32(cn, c), cf = za_min32(cf, c);
    }
    rc->sl->texels += 4;
    return block_square(rc, cn, cf, gx, gy, 2, EDGE_SPREAD, mask);
}

/* The blocks of rc->side x rc->side_y texels starting in [x0, x1] x
 * [y0, y1], on the grid from (x0, y0), each by its texel at + half the
 * sides (sides 1: every texel), of the layers in `which` (bit 0 the
 * upper, bit 1 the lower); returns whether one blocked.  A row is read
 * SCAN_RUN blocks at a time: first the texels that may block (with the
 * plane stepped, those above the code no blocker there exceeds; else
 * all), then those, in the same order, by is_blocker's whole test: the
 * first loop stays short, and no test depends on the mask. */
#define SCAN_RUN 32
static int scan_layers(const receiver *rc, int x0, int x1, int y0, int y1, unsigned which, uint16_t *mask, fossum_sum *f)
{
    /* the plane stepped along the row where every texel is read */
    const int step = rc->side == 1 && rc->pp != 0;
    const int k0 = which & 1u ? 0 : 1, k1 = which & 2u ? 1 : 0; /* the layers read */
    const int64_t cmin = za_min64(rc->c0_own, rc->c0); /* (the prefilter's) */
    int hit = 0;
    plane_frac down = {0, 0}; /* the plane at the row's first texel, stepped down the rows (side 1) */
    if (x0 > x1 || y0 > y1)
        return 0;
    if (step)
        down = plane_row_start(rc, (int64_t)x0 * TEXEL + HALF_TEXEL - rc->pos_x,
                               (int64_t)y0 * TEXEL + HALF_TEXEL - rc->pos_y);
    for (int y = y0; y <= y1; y += rc->side_y) {
        const int sy = za_min32(y + rc->side_y / 2, ZA_LIGHT_SIZE - 1);
        const int64_t dy = (int64_t)sy * TEXEL + HALF_TEXEL - rc->pos_y;
        const uint32_t *rows[2] = {&rc->b->upper[sy * ZA_LIGHT_SIZE], &rc->b->lower[sy * ZA_LIGHT_SIZE]};
        plane_frac pr = down;
        if (step)
            plane_row_step(&down, rc->step_y, rc->pp);
        for (int x = x0; x <= x1;) {
            struct {
                int x, k;
                int64_t pl; /* the plane's offset there, when stepped */
            } run[2 * SCAN_RUN];
            int n = 0;
            if (step) { /* (side 1: texel x itself) */
                for (const int xe = za_min32(x + SCAN_RUN - 1, x1); x <= xe; x++) {
                    /* a code no blocker there exceeds (blocker_at): the
                     * lesser threshold plus the plane's floor quotient,
                     * unclamped, at most blocker_at's least code with its
                     * offset (plane_at's truncation, clamped), as the test
                     * is monotonic, or above every code (from ZA_CODE_MAX
                     * up, c0 and c0_own >= 1); the offset itself (pl) only
                     * for the texels kept */
                    const int64_t none = cmin + pr.q;
                    const int in0 = k0 == 0 && za_layer_code(rows[0][x]) > none,
                              in1 = k1 == 1 && za_layer_code(rows[1][x]) > none;
                    if (in0 | in1) {
                        const int64_t pl = plane_clamp(pr.q + (pr.q < 0 && pr.r != 0));
                        if (in0) /* (the layers in order) */
                            run[n].x = x, run[n].k = 0, run[n].pl = pl, n++;
                        if (in1)
                            run[n].x = x, run[n].k = 1, run[n].pl = pl, n++;
                    }
                    plane_row_step(&pr, rc->step_x, rc->pp);
                }
            } else {
                for (int b = 0; b < SCAN_RUN && x <= x1; b++, x += rc->side)
                    for (int k = k0; k <= k1; k++)
                        run[n].x = x, run[n].k = k, run[n].pl = 0, n++;
            }
            for (int i = 0; i < n; i++) {
                const int bx = run[i].x, k = run[i].k, sx = za_min32(bx + rc->side / 2, ZA_LIGHT_SIZE - 1);
                const uint32_t t = rows[k][sx];
                const int64_t dx = (int64_t)sx * TEXEL + HALF_TEXEL - rc->pos_x;
                /* the distance in texels, for the threshold without the plane (is_blocker) */
                const int d = rc->has_plane ? 0
                                            : za_max32(za_max32(sx - (int)(rc->pos_x >> 8), (int)(rc->pos_x >> 8) - sx),
                                                       za_max32(sy - (int)(rc->pos_y >> 8), (int)(rc->pos_y >> 8) - sy));
                int cover;
                if (step ? !blocker_at(rc, t, dx, dy, run[i].pl) : !is_blocker(rc, t, dx, dy, d))
                    continue;
                cover = rc->b->has_cover ? rc->b->cover[k][sy * ZA_LIGHT_SIZE + sx] : 255;
                hit = 1;
                if ((t & ZA_TAG_PATCH) != rc->patch_tag) /* a smooth surface's own blockers stay near it */
                    rc->sl->seen_code = za_min32(rc->sl->seen_code, za_layer_code(t));
                if (mask)
                    block_soft(rc, bx, y, d, t, cover, mask);
                else
                    block_fossum(rc, bx, y, t, cover, f);
            }
        }
    }
    rc->sl->texels += 2 * (uint64_t)((x1 - x0) / rc->side + 1) * (uint64_t)((y1 - y0) / rc->side_y + 1);
    return hit;
}

/* A cell's window (own_window): the texel columns [xa, xb] whose texels'
 * images may reach the light along x, the rows [ya, yb] along y. */
typedef struct {
    int xa, xb, ya, yb;
} reach_window;

/* The texels [*a, *b] (one axis) whose squares, widened by half a texel
 * each side (a rim's most, block_soft), reach [-s, s] about the receiver
 * at pos (Q.8): t T - pos - T/2 <= s and (t + 1) T - pos + T/2 >= -s.
 * Clamped to the buffer (+-1) while still 64-bit. */
static void reach_span(int64_t s, int64_t pos, int *a, int *b)
{
    int64_t lo = -za_asr64(s + HALF_TEXEL + TEXEL - pos, 8), hi = za_asr64(s + HALF_TEXEL + pos, 8);
    *a = (int)za_max64(za_min64(lo, ZA_LIGHT_SIZE), -1), *b = (int)za_max64(za_min64(hi, ZA_LIGHT_SIZE), -1);
}

/* The window of a cell bounded by bd whose texels are all of the
 * receiver's own patch (either layer), where rc->windows (a soft mask's
 * texel by texel; not a segment's, whose rows are another test): a texel that draws
 * nothing has no other effect (its code is not seen: seen_code is other
 * patches'), so scan_layers need not read it.  NULL where none. */
static const reach_window *own_window(const receiver *rc, const za_soft_bound *bd, int gx, int gy, reach_window *w)
{
    int64_t sx, sy;
    if (!rc->windows || (bd->up & ZA_TAG_BITS) != rc->patch_tag ||
        (za_layer_code(bd->lo) != 0 && (bd->lo & ZA_TAG_BITS) != rc->patch_tag))
        return NULL;
    /* the light's half-sizes at the cell's nearest code, in which its every
     * texel's image lies (a nearer code has the larger image) */
    scale_xy(rc->sl, za_layer_code(bd->up) - rc->cr, &sx, &sy);
    if (sx <= 0 || sy <= 0) { /* block_soft draws none of its texels */
        w->xa = gx + 1, w->xb = gx, w->ya = gy + 1, w->yb = gy;
    } else {
        /* its first column's (row's) square widened as by reach_span */
        int64_t ex0 = (int64_t)gx * TEXEL - rc->pos_x - HALF_TEXEL, ey0 = (int64_t)gy * TEXEL - rc->pos_y - HALF_TEXEL;
        if ((ex0 + (ZA_SOFT_CELL - 1) * TEXEL <= sx && ex0 + 2 * TEXEL >= -sx) ||
            (ey0 + (ZA_SOFT_CELL - 1) * TEXEL <= sy && ey0 + 2 * TEXEL >= -sy))
            return NULL; /* every column reaches the light along x, or every row along y: nothing left out */
        reach_span(sx, rc->pos_x, &w->xa, &w->xb);
        reach_span(sy, rc->pos_y, &w->ya, &w->yb);
    }
    /* nor an empty texel (code 0, patch 0: another's, seen) a blocker there */
    return rc->c0_own + (rc->pq == 0 ? 0 : plane_corner(rc, gx, gy, ZA_SOFT_CELL, 0)) >= 0 ? w : NULL;
}

/* scan_layers over [x0, x1] x [y0, y1] within window w: the rows that
 * may reach the light along y whole, the others in its columns only.  The
 * final mask does not depend on the order of the blockers (each ORs its
 * own image; block_soft skips only what is set already). */
static int scan_window(const receiver *rc, int x0, int x1, int y0, int y1, unsigned which, const reach_window *w,
                       uint16_t *mask)
{
    const int a = za_max32(x0, w->xa), b = za_min32(x1, w->xb), r0 = za_max32(y0, w->ya), r1 = za_min32(y1, w->yb);
    int hit;
    if (r0 > r1)
        return a <= b && scan_layers(rc, a, b, y0, y1, which, mask, NULL);
    hit = scan_layers(rc, x0, x1, r0, r1, which, mask, NULL);
    if (a <= b) {
        hit |= scan_layers(rc, a, b, y0, r0 - 1, which, mask, NULL);
        hit |= scan_layers(rc, a, b, r1 + 1, y1, which, mask, NULL);
    }
    return hit;
}

/* The cell at texel (gx, gy), bounded by bd, within the search square
 * [x0, x1] x [y0, y1], texel by texel, but with a mask a quarter at a time where it is
 * whole in the square and one blocker (block_quad); returns whether one
 * blocked.  `lower`: whether its lower layer may hold a blocker
 * (layer_may_block); else only its upper one does (may_block): the layers
 * that cannot are not read. */
static int scan_cell(const receiver *rc, const za_soft_bound *bd, int lower, int gx, int gy, int x0, int x1, int y0,
                     int y1, uint16_t *mask, fossum_sum *f)
{
    int done = 0; /* bit 2 (qy / 2) + qx / 2: the quarter at (gx + qx, gy + qy) taken whole */
    const unsigned which = !lower ? 1u : layer_may_block(rc, bd->up, gx, gy, ZA_SOFT_CELL) ? 3u : 2u;
    reach_window w;
    /* not in a cell of the receiver's own patch alone: no quarter of it is another's */
    if (mask && !rc->sl->fine && rc->has_plane && !rc->b->has_cover && (bd->up & ZA_TAG_BITS) != rc->patch_tag && !lower)
        for (int q = 0; q < 4; q++) {
            int qx = gx + 2 * (q & 1), qy = gy + (q & 2);
            if (qx >= x0 && qx + 1 <= x1 && qy >= y0 && qy + 1 <= y1 && block_quad(rc, qx, qy, mask))
                done |= 1 << q;
        }
    if (!done) { /* the whole cell in one pass: the plane stepped along its rows */
        x0 = za_max32(x0, gx), x1 = za_min32(x1, gx + ZA_SOFT_CELL - 1);
        y0 = za_max32(y0, gy), y1 = za_min32(y1, gy + ZA_SOFT_CELL - 1);
        return own_window(rc, bd, gx, gy, &w) ? scan_window(rc, x0, x1, y0, y1, which, &w, mask)
                                                    : scan_layers(rc, x0, x1, y0, y1, which, mask, f);
    }
    for (int q = 0; q < 4; q++) {
        int qx = gx + 2 * (q & 1), qy = gy + (q & 2);
        if (!(done >> q & 1))
            scan_layers(rc, za_max32(x0, qx), za_min32(x1, qx + 1), za_max32(y0, qy), za_min32(y1, qy + 1), which,
                        mask, f);
    }
    return 1;
}

/* The tile (tx, ty), which may hold a blocker: its blocks (a wide search)
 * or its cells, then their texels; returns 1 when the mask is full. */
static int scan_tile(const receiver *rc, int tx, int ty, int x0, int x1, int y0, int y1, uint16_t *mask, fossum_sum *f)
{
    const za_soft_state *sl = rc->sl;
    const int per = ZA_SOFT_TILE / ZA_SOFT_CELL;
    if (mask && block_cell(rc, &sl->tile[ty * ZA_SOFT_TILES + tx], tx * ZA_SOFT_TILE, ty * ZA_SOFT_TILE, ZA_SOFT_TILE,
                           mask))
        return mask_full(rc, mask);
    if (rc->side > 1) {
        /* blocks of side texels on a grid from (x0, y0), one texel each:
         * the first block starting in the tile, and on */
        int gx = za_max32(x0, tx * ZA_SOFT_TILE), gy = za_max32(y0, ty * ZA_SOFT_TILE);
        gx = x0 + (gx - x0 + rc->side - 1) / rc->side * rc->side;
        gy = y0 + (gy - y0 + rc->side_y - 1) / rc->side_y * rc->side_y;
        return scan_layers(rc, gx, za_min32(x1, tx * ZA_SOFT_TILE + ZA_SOFT_TILE - 1), gy,
                           za_min32(y1, ty * ZA_SOFT_TILE + ZA_SOFT_TILE - 1), 3u, mask, f) &&
               mask && mask_full(rc, mask);
    }
    const int cx0 = za_max32(tx * per, x0 / ZA_SOFT_CELL), cx1 = za_min32(tx * per + per - 1, x1 / ZA_SOFT_CELL);
    const int cy0 = za_max32(ty * per, y0 / ZA_SOFT_CELL), cy1 = za_min32(ty * per + per - 1, y1 / ZA_SOFT_CELL);
    for (int cy = cy0; cy <= cy1; cy++)
        for (int cx = cx0; cx <= cx1; cx++) {
            int gx = cx * ZA_SOFT_CELL, gy = cy * ZA_SOFT_CELL;
            const za_soft_bound *bd = &sl->cell[cy * ZA_SOFT_CELLS + cx];
            int lower;
            if (!may_block(rc, bd, gx, gy, ZA_SOFT_CELL))
                continue;
            lower = layer_may_block(rc, bd->lo, gx, gy, ZA_SOFT_CELL);
            /* the cell as one blocker (block_cell); or where a closed
             * surface's far side under its near one blocks too, the near
             * one's as one blocker within half that spread and the far
             * one's texels by themselves (oracle, before -> after, penumbra
             * RMSE: soft_sphere 0.0115 -> 0.0117, soft_tube 0.0135 ->
             * 0.0137, test_soft_sphere 0.0197 -> 0.0198; the soft pass's
             * instructions: soft_sphere -39 %, stacked -48 %) */
            if (mask && block_upper(rc, bd, gx, gy, ZA_SOFT_CELL, lower ? COARSE_SPREAD / 2 : COARSE_SPREAD, mask)) {
                if ((!lower || scan_layers(rc, za_max32(x0, gx), za_min32(x1, gx + ZA_SOFT_CELL - 1), za_max32(y0, gy),
                                           za_min32(y1, gy + ZA_SOFT_CELL - 1), 2u, mask, f)) &&
                    mask_full(rc, mask))
                    return 1;
                continue;
            }
            if (scan_cell(rc, bd, lower, gx, gy, x0, x1, y0, y1, mask, f) && mask && mask_full(rc, mask))
                return 1;
        }
    return 0;
}

/* The nodes of level k (>= 1) of the pyramid inside [nx0, nx1] x [ny0,
 * ny1] and the search square [x0, x1] x [y0, y1]: each that may hold a
 * blocker, down to its tiles.  may_block is exact and a node's bound holds
 * its children's, so a node it rejects has no child it would accept: the
 * same tiles are scanned as by a flat walk over them.  Returns 1 when the
 * mask is full. */
static int descend(const receiver *rc, int k, int nx0, int nx1, int ny0, int ny1, int x0, int x1, int y0, int y1,
                   uint16_t *mask, fossum_sum *f)
{
    const int size = 4 << (2 * k), n = ZA_SOFT_NODES(k);
    const za_soft_bound *nodes = level(rc->sl, k);
    nx0 = za_max32(nx0, x0 / size), nx1 = za_min32(za_min32(nx1, x1 / size), n - 1);
    ny0 = za_max32(ny0, y0 / size), ny1 = za_min32(za_min32(ny1, y1 / size), n - 1);
    for (int ny = ny0; ny <= ny1; ny++)
        for (int nx = nx0; nx <= nx1; nx++) {
            if (!may_block(rc, &nodes[ny * n + nx], nx * size, ny * size, size))
                continue;
            if (k == 1 ? scan_tile(rc, nx, ny, x0, x1, y0, y1, mask, f)
                       : descend(rc, k - 1, 4 * nx, 4 * nx + 3, 4 * ny, 4 * ny + 3, x0, x1, y0, y1, mask, f))
                return 1;
        }
    return 0;
}

/* The texel (column or row) of light position q (Q.8 texels), clamped to
 * [lo, hi] while still 64-bit, so that a reach far outside the buffer does
 * not wrap in the conversion to int (bounds beyond the buffer by a whole
 * buffer: every result the callers test is the unclamped one). */
static int texel_of(int64_t q, int lo, int hi)
{
    return (int)za_min64(za_max64(za_asr64(q, 8), lo), hi);
}

/* Visit every blocker texel of both layers that can reach the light,
 * through the depth pyramid (its nodes, tiles, then cells); stop when the
 * mask is full. */
static void scan(receiver *rc, uint16_t *mask, fossum_sum *f)
{
    const za_soft_state *sl = rc->sl;
    int32_t cmax = sl->max_code;
    int64_t rx, ry;
    int x0, x1, y0, y1;
    rc->sl->receivers++;
    if (cmax <= rc->c0 || (mask && mask_full(rc, mask)))
        return;
    rx = scale_x(sl, cmax - rc->cr) + TEXEL;
    ry = (sl->kind == ZA_LIGHT_SEGMENT ? 0 : scale_y(sl, cmax - rc->cr)) + TEXEL;
    x0 = texel_of(rc->pos_x - rx, 0, ZA_LIGHT_SIZE);
    x1 = texel_of(rc->pos_x + rx, -ZA_LIGHT_SIZE, ZA_LIGHT_SIZE - 1);
    y0 = texel_of(rc->pos_y - ry, 0, ZA_LIGHT_SIZE);
    y1 = texel_of(rc->pos_y + ry, -ZA_LIGHT_SIZE, ZA_LIGHT_SIZE - 1);
    if (x0 > x1 || y0 > y1)
        return;
    /* a segment's search is one row: at most 2 ZA_LIGHT_SIZE layer texels */
    rc->side = rc->side_y =
        sl->kind == ZA_LIGHT_SEGMENT ? 1 : (int)((za_max64(rx, ry) >> 8) + ZA_SOFT_R_MAX - 1) / ZA_SOFT_R_MAX;
    rc->windows = mask && sl->kind != ZA_LIGHT_SEGMENT && rc->side == 1;
    {
        const int top = sl->flat ? 1 : ZA_SOFT_LEVELS - 1, n = ZA_SOFT_NODES(top);
        descend(rc, top, 0, n - 1, 0, n - 1, x0, x1, y0, y1, mask, f);
    }
}

/* Receiver set-up: position, code, and the blocker threshold (the hard
 * bias, growing with the distance in texels along the receiver's slope). */
static void receiver_at(receiver *rc, const za_light_buf *b, za_soft_state *sl, int patch, int64_t pos_x, int64_t pos_y, int64_t z_q16,
                        int64_t bias, int64_t slope)
{
    rc->patch_tag = za_tag(patch, 0);
    rc->b = b;
    rc->side = rc->side_y = 1;
    rc->windows = 0;
    rc->sl = sl;
    rc->pos_x = pos_x;
    rc->pos_y = pos_y;
    rc->cr = za_shadow_code(rc->b, z_q16);
    rc->c0 = za_shadow_code(rc->b, z_q16 - bias);
    rc->c1 = za_max32(za_shadow_code(rc->b, z_q16 - bias - slope) - rc->c0, 0);
    rc->has_plane = 0;
    rc->pp = 0;
    {
        /* a hash of the receiver's position in the buffer (Q.8): the same
         * point gets the same shift on every run and every machine */
        uint32_t h = (uint32_t)pos_x * 0x9E3779B1u ^ (uint32_t)pos_y * 0x85EBCA77u;
        h ^= h >> 15;
        h *= 0x2C1B3C6Du;
        h ^= h >> 13;
        rc->jx = (int64_t)(h & 0x1FFFF) - 65536;
        rc->jy = (int64_t)((h >> 15) & 0x1FFFF) - 65536;
        h *= 0x9E3779B1u;
        rc->hx = (int)(h >> 28), rc->hy = (int)(h >> 24 & 15);
    }
    {
        static const uint16_t whole[N] = {0xFFFFu, 0xFFFFu, 0xFFFFu, 0xFFFFu, 0xFFFFu, 0xFFFFu, 0xFFFFu, 0xFFFFu,
                                          0xFFFFu, 0xFFFFu, 0xFFFFu, 0xFFFFu, 0xFFFFu, 0xFFFFu, 0xFFFFu, 0xFFFFu};
        int seg = sl->kind == ZA_LIGHT_SEGMENT;
        rc->shape = seg ? whole : sl->shape[rc->hy * N + rc->hx];
        rc->n_shape = seg ? N * N : sl->n_shape[rc->hy * N + rc->hx];
    }
}

/* The receiver's tangent plane (normal nl in the light's frame, Q2.30, at
 * light-space point e, Q16.16) as codes over texel offsets: along the
 * plane, 1/w = 1/w_r + (n_x dx - n_y dy) / (focal k) with k = n . e, so
 * code - cr = (n_x dx - n_y dy) 2^42 / (focal k da) in these units.
 * pq below is 2^8 times that (shift 22 where 30 gives the formula): the
 * plane's slope is 1/256 of the tangent plane's, so the tests against it
 * are, in effect, against the receiver's depth plus the bias.  Measured
 * with the formula's slope: testbed_soft's green penumbra RMSE 0.103 ->
 * 0.168 (0.145 with a K0 margin on its own patch), since near a terminator
 * the tangent plane's code slope (15 M codes a texel there) is far steeper
 * than the surface's within a texel; kept until a margin that knows the
 * curvature replaces the bias. */
static void receiver_plane(receiver *rc, const int64_t nl[3], const za_q16 e[3])
{
    int64_t k = za_asr64(nl[0] * e[0] + nl[1] * e[1] + nl[2] * e[2], 30); /* Q16.16 */
    int64_t den = (rc->b->view.focal_q16 >> 8) * ((k < 0 ? -k : k) >> 4);
    rc->has_plane = 1;
    rc->c0_own = rc->c0;
    rc->c0 = za_shadow_code(rc->b, e[2] - za_shadow_bias(rc->b, e[2], ZA_Q2_30_ONE, ZA_BIAS_TAN));
    rc->pnx = nl[0];
    rc->pny = nl[1];
    rc->pq = mul_shr(den, rc->sl->da_q16, 22);
    if (k < 0)
        rc->pq = -rc->pq;
    if (rc->pq != 0) { /* the steps of scan_layers' rows and columns, found once */
        const int64_t sg = rc->pq > 0 ? 1 : -1;
        rc->pp = sg * rc->pq;
        rc->step_x = plane_frac_of(sg * rc->pnx * TEXEL, rc->pp);
        rc->step_y = plane_frac_of(-sg * rc->pny * TEXEL, rc->pp);
    }
}

/* The samples c in [0, n) with a + s c <= 0, as bits (n <= 64). */
static uint64_t at_or_below(int64_t a, int64_t s, int n)
{
    uint64_t all = n == 64 ? ~(uint64_t)0 : (((uint64_t)1 << n) - 1);
    int64_t c;
    if (s == 0)
        return a <= 0 ? all : 0;
    if (s > 0) {
        if (a > 0)
            return 0;
        c = -a / s; /* the last sample kept: floor, both >= 0 */
        return c >= n - 1 ? all : (((uint64_t)1 << (c + 1)) - 1);
    }
    if (a <= 0)
        return all;
    c = (a - s - 1) / -s; /* the first sample kept: ceil */
    return c > n - 1 ? 0 : all & ~(((uint64_t)1 << c) - 1);
}

/* Mark the light samples behind the receiver's tangent plane: the surface
 * itself hides them (near a terminator, or a wall edge-on to the light).
 * k0 + k1 a + k2 b > 0 keeps sample (a, b) of the light; Q16.16.  Along a
 * row the test is linear in the column: one range a row. */
static void behind_plane(const receiver *rc, int64_t k0, int64_t k1, int64_t k2, uint16_t *mask)
{
    const za_soft_state *sl = rc->sl;
    if (k0 > (k1 < 0 ? -k1 : k1) + (k2 < 0 ? -k2 : k2))
        return; /* the whole light is in front */
    if (sl->kind == ZA_LIGHT_SEGMENT) {
        uint64_t bits = at_or_below(k0 * SEG_N * 65536 + k1 * ((int64_t)(1 - SEG_N) * 65536 + rc->jx), k1 * 2 * 65536, SEG_N);
        for (int r = 0; r < SEG_ROWS; r++)
            for (int w = 0; w < 4; w++)
                mask[4 * r + w] |= (uint16_t)(bits >> (16 * w));
        return;
    }
    {
        /* sample (c, r) at light (a, b) = (X / 128 - 1, 1 - Y / 128), X, Y its
         * fine column and row plus (1 + j) / 2 (rev4, sample_range); times
         * 2^24, in half fine units Q16.16 */
        int64_t col[N], lo = INT64_MAX, hi = INT64_MIN;
        for (int c = 0; c < N; c++) {
            col[c] = k1 * ((int64_t)c << 21) - k2 * ((int64_t)(rev4[c] ^ rc->hy) << 17);
            lo = za_min64(lo, col[c]), hi = za_max64(hi, col[c]);
        }
        for (int r = 0; r < N; r++) {
            int64_t base = k0 * HALF_Q24 + k1 * (((int64_t)(rev4[r] ^ rc->hx) << 17) + 65536 + rc->jx - HALF_Q24) +
                           k2 * (HALF_Q24 - ((int64_t)r << 21) - 65536 - rc->jy);
            uint32_t bits = 0;
            if (base + lo > 0)
                continue; /* the row in front */
            if (base + hi <= 0) {
                mask[N - 1 - r] = 0xFFFFu; /* the row behind */
                continue;
            }
            for (int c = 0; c < N; c++)
                bits |= (uint32_t)(base + col[c] <= 0) << c;
            mask[N - 1 - r] |= (uint16_t)bits;
        }
    }
}

/* The code step per texel of the surface tagged `tag` (a full tag) at
 * texel (x, y) of `layer` along (ux, uy) (one texel): from the neighbour
 * ahead, else from the one behind, of the same tag; *ok cleared when
 * neither shows it. */
static int64_t layer_step(const uint32_t *layer, int x, int y, int ux, int uy, uint32_t tag, int *ok)
{
    int32_t c = za_layer_code(layer[y * ZA_LIGHT_SIZE + x]);
    for (int s = 1; s >= -1; s -= 2) {
        int u = x + s * ux, v = y + s * uy;
        uint32_t t;
        if (u < 0 || v < 0 || u >= ZA_LIGHT_SIZE || v >= ZA_LIGHT_SIZE)
            continue;
        t = layer[v * ZA_LIGHT_SIZE + u];
        if ((t & ZA_TAG_BITS) == tag && za_layer_code(t) != 0)
            return s * ((int64_t)za_layer_code(t) - c);
    }
    *ok = 0;
    return 0;
}

/* g codes a texel times the light's half-size in texels per code (f: fx
 * or fy, Q.8), Q16.16: the slope of a blocker's plane against the
 * light's image at its depth (signed). */
static int64_t slope_on_light(const za_soft_state *sl, int64_t g, int64_t f_q8)
{
    int64_t m = mul_shr((g < 0 ? -g : g) * sl->da_q16 >> 16, f_q8, 24);
    return g < 0 ? -m : m;
}

/* Whether code c at texel offset (dx, dy), Q.8, is in front of the
 * receiver's tangent plane itself (pq is 256 times its slope's divisor,
 * receiver_plane): a blocker wholly behind that plane hides only what the
 * plane hides already. */
static int in_front(const receiver *rc, int32_t c, int64_t dx, int64_t dy)
{
    if (rc->pq == 0)
        return 1;
    return c > rc->cr + plane_clamp((rc->pnx * dx - rc->pny * dy) * 256 / rc->pq);
}

/* Whether texel (u, v) shows the surface `tag` (either layer), or the
 * receiver's own surface nearer than code pl, that surface's plane there
 * (which the surface then meets on its way to the receiver); outside the
 * buffer, neither. */
static int meets(const receiver *rc, int u, int v, uint32_t tag, int64_t pl)
{
    uint32_t up, lo;
    if (u < 0 || v < 0 || u >= ZA_LIGHT_SIZE || v >= ZA_LIGHT_SIZE)
        return 0;
    up = rc->b->upper[v * ZA_LIGHT_SIZE + u], lo = rc->b->lower[v * ZA_LIGHT_SIZE + u];
    return (up & ZA_TAG_BITS) == tag || (lo & ZA_TAG_BITS) == tag ||
           ((up & ZA_TAG_PATCH) == rc->patch_tag && za_layer_code(up) > pl) ||
           ((lo & ZA_TAG_PATCH) == rc->patch_tag && za_layer_code(lo) > pl);
}

/* Whether texel (u, v) shows the surface `tag` (either layer). */
static int shows(const receiver *rc, int u, int v, uint32_t tag)
{
    return u >= 0 && v >= 0 && u < ZA_LIGHT_SIZE && v < ZA_LIGHT_SIZE &&
           ((rc->b->upper[v * ZA_LIGHT_SIZE + u] & ZA_TAG_BITS) == tag ||
            (rc->b->lower[v * ZA_LIGHT_SIZE + u] & ZA_TAG_BITS) == tag);
}

/* Whether the surface of texel (x, y) (tag, code c, steps gx, gy a texel)
 * reaches the receiver: each of the 2x2 texels whose centres surround the
 * receiver, from (x0, y0), meets it (a wall's foot on the floor); a free
 * rim between them (a plate's edge over the floor, a wall's end, a box's
 * corner) ends it short of the receiver. */
static int reaches(const receiver *rc, int x0, int y0, int x, int y, uint32_t tag, int32_t c, int64_t gx, int64_t gy)
{
    for (int k = 0; k < 4; k++) {
        int u = x0 + (k & 1), v = y0 + (k >> 1);
        if (!meets(rc, u, v, tag, c + gx * (u - x) + gy * (v - y)))
            return 0;
    }
    return 1;
}

/* The free rim that ends a contact plane short of the receiver (a wall's
 * end, standing on the floor), found sub-texel: within END_R texels of
 * the 2x2 texels around it, every pair of 4-neighbours of which one shows
 * the surface and the other does not meet it (meets; its code c at texel
 * (x, y), steps gx, gy) has the rim between their centres (the pairs of
 * the receiver's own surface along the plane's line past the rim are not
 * such); the line fitted through those midpoints (their principal axis,
 * the mean truncated) is the rim, straight over so few texels, and known
 * better than the half texel of any one pair where it steps across the
 * buffer's axes.  Returns 0 when it is not found so, else the line
 * n . (e - m) = 0 (n towards the surface, |n| about 2^12; e, m offsets
 * from the receiver, Q.8) as n and nm = n . m. */
#define END_R 3
#define END_STEPS 2
static int end_rim(const receiver *rc, int x0, int y0, int x, int y, uint32_t tag, int32_t c, int64_t gx, int64_t gy,
                   int64_t n[2], int64_t *nm)
{
    int64_t k = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, ox = 0, oy = 0, a, b, cc, lam, len;
    int64_t lo[2] = {INT64_MAX, INT64_MAX}, hi[2] = {INT64_MIN, INT64_MIN};
    for (int v = y0 - END_R; v <= y0 + 1 + END_R; v++)
        for (int u = x0 - END_R; u <= x0 + 1 + END_R; u++) {
            const int in = shows(rc, u, v, tag), out = !meets(rc, u, v, tag, c + gx * (u - x) + gy * (v - y));
            for (int j = 0; j < 2; j++) { /* the neighbours right and below */
                int u2 = u + (j == 0), v2 = v + (j == 1);
                int64_t hx = u + u2 - 2 * x0, hy = v + v2 - 2 * y0; /* midpoint, half texels from texel (x0, y0) */
                if (u2 > x0 + 1 + END_R || v2 > y0 + 1 + END_R ||
                    !(in ? !meets(rc, u2, v2, tag, c + gx * (u2 - x) + gy * (v2 - y)) : out && shows(rc, u2, v2, tag)))
                    continue;
                k++, sx += hx, sy += hy, sxx += hx * hx, sxy += hx * hy, syy += hy * hy;
                lo[0] = za_min64(lo[0], hx), hi[0] = za_max64(hi[0], hx);
                lo[1] = za_min64(lo[1], hy), hi[1] = za_max64(hi[1], hy);
                ox += in ? -(j == 0) : (j == 0), oy += in ? -(j == 1) : (j == 1); /* towards the surface */
            }
        }
    if (k == 0)
        return 0;
    a = k * sxx - sx * sx, b = k * sxy - sx * sy, cc = k * syy - sy * sy; /* k^2 times the covariance */
    lam = (a + cc) / 2 + (int64_t)za_isqrt64((uint64_t)(((a - cc) / 2) * ((a - cc) / 2) + b * b));
    if (a >= cc) /* the axis (lam - cc, b), its normal */
        n[0] = -b, n[1] = lam - cc;
    else
        n[0] = -(lam - a), n[1] = b;
    /* across the rim's steeper axis its midpoints sit on half texels: a
     * rim that steps over fewer than END_STEPS texels of it in the window
     * is known no better than the half texel of its squares (a box's
     * corner along the buffer's axes): left to them */
    if ((n[0] < 0 ? -n[0] : n[0]) >= (n[1] < 0 ? -n[1] : n[1]) ? hi[0] - lo[0] < 2 * END_STEPS
                                                               : hi[1] - lo[1] < 2 * END_STEPS)
        return 0;
    if (n[0] * ox + n[1] * oy < 0)
        n[0] = -n[0], n[1] = -n[1];
    len = (int64_t)za_isqrt64((uint64_t)(n[0] * n[0] + n[1] * n[1]));
    if (len == 0)
        return 0;
    n[0] = n[0] * 4096 / len, n[1] = n[1] * 4096 / len;
    /* the mean midpoint, Q.8 from the receiver */
    *nm = n[0] * (sx * HALF_TEXEL / k + (int64_t)x0 * TEXEL + HALF_TEXEL - rc->pos_x) +
          n[1] * (sy * HALF_TEXEL / k + (int64_t)y0 * TEXEL + HALF_TEXEL - rc->pos_y);
    return 1;
}

/* Reduce k (three coefficients of a half-plane of the light) by common
 * shifts to under 2^32, behind_plane's range: the same half-plane. */
static void half_plane_fit(int64_t kk[3])
{
    int64_t big = za_max64(za_max64(kk[0] < 0 ? -kk[0] : kk[0], kk[1] < 0 ? -kk[1] : kk[1]), kk[2] < 0 ? -kk[2] : kk[2]);
    while (big >= ((int64_t)1 << 32))
        big >>= 1, kk[0] = za_asr64(kk[0], 1), kk[1] = za_asr64(kk[1], 1), kk[2] = za_asr64(kk[2], 1);
}

/* A contact plane (kk: the samples whose rays meet it within reach,
 * contact_planes; dcp codes nearer than the receiver there, sg its sign,
 * its slopes on the light G_x, G_y as kk[1], kk[2] before sg) ended by a
 * free rim (end_rim: n . (e - m) >= 0 on the surface): of those samples,
 * the ones whose rays meet the plane on the surface's side of the rim.
 * The ray to light point (a, b) meets the plane at e = dc (a S_x, -b S_y),
 * dc = dcp / (1 - G . (a, b)), S the light's half-size per code; times
 * 1 - G . (a, b), of dcp's sign there, n . (e - m) >= 0 is linear in
 * (a, b): sg (n_x a S_x dcp - n_y b S_y dcp - nm (1 - G . (a, b))) >= 0. */
static void ended_plane(const receiver *rc, const int64_t kk[3], int64_t dcp, int64_t sg, const int64_t n[2],
                        int64_t nm, uint16_t *mask)
{
    const za_soft_state *sl = rc->sl;
    const int64_t gxl = sg * kk[1], gyl = sg * kk[2]; /* G_x, G_y, Q16.16 */
    const int64_t ad = dcp < 0 ? -dcp : dcp;
    uint16_t on[N] = {0}, side[N] = {0};
    int64_t ke[3], kc[3] = {kk[0], kk[1], kk[2]};
    /* hidden where -sg (...) <= 0 */
    ke[0] = sg * nm * 65536;
    ke[1] = -sg * (n[0] * scale_x(sl, ad) * (dcp < 0 ? -65536 : 65536) + nm * gxl);
    ke[2] = sl->kind == ZA_LIGHT_SEGMENT ? 0 : -sg * (-n[1] * scale_y(sl, ad) * (dcp < 0 ? -65536 : 65536) + nm * gyl);
    half_plane_fit(kc);
    half_plane_fit(ke);
    behind_plane(rc, kc[0], kc[1], kc[2], on);
    behind_plane(rc, ke[0], ke[1], ke[2], side);
    for (int i = 0; i < N; i++)
        mask[i] |= on[i] & side[i];
}

/* Blockers at contact judged by their own geometry (a wall's foot on the
 * floor): near the receiver a blocker's depth is close to its own, so
 * close that its texel squares (is_blocker, within the bias or off by half
 * a texel at a rim) leak light or miss it.  Instead, each of the 2x2
 * texels nearest the receiver, of either layer and of another patch, is
 * its surface's plane: 1/z is affine over the buffer on a plane, so its
 * codes are c_p + g . e at texel offset e from the receiver, the slopes g
 * from its neighbours of the same tag.  The ray from the receiver to light
 * point (a, b) passes the offsets e = (a s_x, -b s_y) at dc codes nearer,
 * s = dc * (half-size per code) (scale_x, scale_y); it meets the plane at
 * dc (1 - G_x a - G_y b) = dc_p, G_x = g_x s_x / dc, G_y = -g_y s_y / dc.
 * A sample is hidden where that dc is in (0, D]: nearer than the receiver,
 * within D, the codes at which the light's half-size is a texel (the
 * plane stands for its surface within the texel it was measured on;
 * farther blockers are the texels' own).  Both bounds are linear in
 * (a, b): one half-plane of the light (behind_plane). */
static void contact_planes(const receiver *rc, uint16_t *mask)
{
    const za_soft_state *sl = rc->sl;
    const uint32_t *layers[2] = {rc->b->upper, rc->b->lower};
    /* the light's smaller half-size at ZA_CODE_MAX codes (Q.8 texels), and D */
    const int64_t s1 = za_max64(sl->kind == ZA_LIGHT_SEGMENT ? scale_x(sl, ZA_CODE_MAX)
                                                             : za_min64(scale_x(sl, ZA_CODE_MAX), scale_y(sl, ZA_CODE_MAX)),
                                1);
    const int64_t d = za_max64((int64_t)ZA_CODE_MAX * TEXEL / s1, 1);
    const int x0 = (int)za_asr64(rc->pos_x - HALF_TEXEL, 8), y0 = (int)za_asr64(rc->pos_y - HALF_TEXEL, 8);
    for (int k = 0; k < 8; k++) {
        const int x = x0 + (k & 1), y = y0 + (k >> 1 & 1);
        const uint32_t *layer = layers[k >> 2];
        uint32_t t, tag;
        int ok = 1;
        int64_t gx, gy, dcp, sg, kk[3], n[2], nm;
        if (x < 0 || y < 0 || x >= ZA_LIGHT_SIZE || y >= ZA_LIGHT_SIZE)
            continue;
        t = layer[y * ZA_LIGHT_SIZE + x];
        tag = t & ZA_TAG_BITS;
        if (za_layer_code(t) == 0 || (t & ZA_TAG_PATCH) == rc->patch_tag)
            continue;
        if (!in_front(rc, za_layer_code(t), (int64_t)x * TEXEL + HALF_TEXEL - rc->pos_x,
                      (int64_t)y * TEXEL + HALF_TEXEL - rc->pos_y))
            continue;
        gx = layer_step(layer, x, y, 1, 0, tag, &ok);
        gy = layer_step(layer, x, y, 0, 1, tag, &ok);
        if (!ok)
            continue;
        /* the plane at the receiver, codes nearer than it */
        dcp = (int64_t)za_layer_code(t) - rc->cr +
              za_asr64(gx * (rc->pos_x - (int64_t)x * TEXEL - HALF_TEXEL) +
                           gy * (rc->pos_y - (int64_t)y * TEXEL - HALF_TEXEL),
                       8);
        sg = dcp > 0 ? 1 : -1;
        /* hidden where sg (dcp / D - 1 + G_x a + G_y b) <= 0 */
        kk[0] = sg * (dcp * 65536 / d - 65536);
        kk[1] = sg * slope_on_light(sl, gx, sl->fx_q8);
        kk[2] = sl->kind == ZA_LIGHT_SEGMENT ? 0 : -sg * slope_on_light(sl, gy, sl->fy_q8);
        if (reaches(rc, x0, y0, x, y, tag, za_layer_code(t), gx, gy)) {
            half_plane_fit(kk);
            behind_plane(rc, kk[0], kk[1], kk[2], mask);
        } else if (kk[0] <= (kk[1] < 0 ? -kk[1] : kk[1]) + (kk[2] < 0 ? -kk[2] : kk[2]) &&
                   end_rim(rc, x0, y0, x, y, tag, za_layer_code(t), gx, gy, n, &nm)) {
            ended_plane(rc, kk, dcp, sg, n, nm, mask); /* a sample it may hide, short of the receiver */
        }
    }
}

/* ---- the receiver's own surface as its horizon (a grazing light) ---- */

/* Near its terminator a curved surface shadows itself by rising a little
 * above its tangent plane some way towards the light, while the bias that
 * keeps it from shadowing itself hides its texels nearer than that (at
 * grazing a texel stands for a long strip of surface, its square a poor
 * blocker).  Each texel of the receiver's own patch is instead a point of
 * that surface (the layers sample it at texel centres) and the surface
 * rises to it from the receiver: it hides every ray from the receiver that
 * passes below it within its column of the buffer.  The ray to light point
 * (a, b) passes at dc codes nearer the offset (a s_x, b s_y) texels (light
 * frame, y up; s = scale_x, scale_y at dc).  With m the receiver's normal
 * across the buffer (Q.14) and t = (-m_y, m_x), a texel at offset l (light
 * frame) hides the points with a s_x m_x + b s_y m_y <= l . m whose ray
 * there lies in its column, t . (a s_x, b s_y) within the texel's extent w
 * along t about t . l.  Divided by s_x (s_y / s_x = r = fy / fx at every
 * depth): W(a, b) = a m_x + b r m_y <= (l . m) / s_x with K(a, b) = -a m_y
 * + b r m_x in [(t . l - w) / s_x, (t . l + w) / s_x], all Q.30.  The
 * light is cut into HORIZON_BINS strips across K, each hiding what lies
 * below the highest texel whose column holds the strip's centre line.
 * A segment is its line, b = 0. */
#define HORIZON_BINS 16
/* only texels at least this many texel depths nearer than the receiver:
 * nearer ones differ from it by the facets of the light's pieces and the
 * eye's (curvature times 3 texels squared over 8), over a short distance */
#define HORIZON_NEAR 4
/* only where the light's lowest point is less than this (Q16.16 radians)
 * above the tangent plane (its centre up to its angular radius more):
 * where the bias is at its cap (tan 16, N.L 1/16), which hides the rise
 * of the receiver's surface most */
#define HORIZON_ANGLE (ZA_Q16_ONE / 16)

typedef struct {
    int64_t mx, my, gy, ky;  /* m (Q.14); r m_y and r m_x (Q.14) */
    int64_t w;               /* a texel's half extent along t, Q.22 */
    int64_t kmax, wlo;       /* the light's half extent along K, its lowest W, Q.30 */
    int64_t inv, top;        /* horizon_strip's */
    int64_t h[HORIZON_BINS]; /* per strip the highest W hidden, Q.30 (INT64_MIN: none) */
} horizon;

/* One texel of the receiver's patch at centre offset (dx, dy), Q.8
 * (buffer, y down), dc codes nearer than the receiver: the strips whose
 * centre lines its column holds raised to its W.  The strip j's centre
 * line at K = kmax (2 j + 1 - BINS) / BINS. */
static void horizon_texel(const receiver *rc, horizon *hz, int64_t dx, int64_t dy, int64_t dc)
{
    const int64_t s = scale_x(rc->sl, dc), lm = dx * hz->mx - dy * hz->my, lt = -dx * hz->my - dy * hz->mx;
    const int64_t span = 2 * hz->kmax;
    int64_t wt;
    int j0, j1;
    if (s <= 0 || (wt = lm * 65536 / s) < hz->wlo)
        return; /* its W below the light's lowest */
    /* (clamped to [0, BINS] and [-1, BINS - 1]: a column beside the light
     * has j0 > j1, and its K may be far beyond an int's strips) */
    j0 = (int)za_min64(za_max64(-za_div_floor64(hz->kmax - ((lt - hz->w) * 65536 / s + hz->kmax) * HORIZON_BINS, span), 0),
                       HORIZON_BINS);
    j1 = (int)za_max64(za_min64(za_div_floor64(((lt + hz->w) * 65536 / s + hz->kmax) * HORIZON_BINS - hz->kmax, span),
                                HORIZON_BINS - 1),
                       -1);
    for (int j = j0; j <= j1; j++)
        hz->h[j] = za_max64(hz->h[j], wt);
}

/* The strip of a sample at K (Q.30) for horizon_area and horizon_segment
 * from t = (K + kmax) inv, inv = BINS 2^40 / (2 kmax) truncated (a strip's
 * edge may move by a unit of K): t >> 40 clamped to [0, top], top = (2 kmax
 * - 1) inv >> 40, the strip of K + kmax clamped to [0, 2 kmax - 1].  t is
 * linear in K, so a row's part plus a column's; |K| <= 2 kmax, |t| < 2^46. */
static int horizon_strip(int64_t t, int64_t top) { return t < 0 ? 0 : (int)za_min64(t >> 40, top); }

/* A disc's or a rectangle's open samples (the shape's, not hidden yet)
 * under their strips' horizons into the mask; hmax the highest.  Each
 * sample (c, r) at light (a, b), Q16.16, as behind_plane places it: a = 512
 * (16 c + (rev4[r] ^ hx)) + 256 + jx / 256 - 65536, b = 65536 - 512 (16 r +
 * (rev4[c] ^ hy)) - 256 - jy / 256, so W and K are a row's part plus a
 * column's. */
static void horizon_area(const receiver *rc, const horizon *hz, int64_t hmax, uint16_t *mask)
{
    int64_t col_w[N], col_t[N], w_least = INT64_MAX;
    for (int c = 0; c < N; c++) {
        const int64_t ca = (int64_t)c * 8192, cb = -(int64_t)(rev4[c] ^ rc->hy) * 512;
        col_w[c] = ca * hz->mx + cb * hz->gy, col_t[c] = (-ca * hz->my + cb * hz->ky) * hz->inv;
        w_least = za_min64(w_least, col_w[c]);
    }
    for (int rr = 0; rr < N; rr++) {
        const int64_t a = (int64_t)(rev4[rr] ^ rc->hx) * 512 + 256 + za_asr64(rc->jx, 8) - 65536;
        const int64_t bb = 65536 - (int64_t)rr * 8192 - 256 - za_asr64(rc->jy, 8);
        const int64_t row_w = a * hz->mx + bb * hz->gy, row_t = (-a * hz->my + bb * hz->ky + hz->kmax) * hz->inv;
        uint32_t bits = 0, open = rc->shape[N - 1 - rr] & ~(uint32_t)mask[N - 1 - rr];
        if (row_w + w_least > hmax)
            continue; /* above every strip's horizon */
        for (; open; open &= open - 1) {
            const int c = (int)za_bit_length64(open & (0u - open)) - 1; /* the lowest open sample */
            bits |= (uint32_t)(row_w + col_w[c] <= hz->h[horizon_strip(row_t + col_t[c], hz->top)]) << c;
        }
        mask[N - 1 - rr] |= (uint16_t)bits;
    }
}

/* A segment's samples under their strips' horizons into every row of its
 * mask (as behind_plane): sample c at a = ((2 c + 1 - SEG_N) 65536 + jx) /
 * SEG_N, b = 0. */
static void horizon_segment(const receiver *rc, const horizon *hz, uint16_t *mask)
{
    uint64_t bits = 0;
    for (int c = 0; c < SEG_N; c++) {
        const int64_t a = ((int64_t)(2 * c + 1 - SEG_N) * 65536 + rc->jx) / SEG_N;
        bits |= (uint64_t)(a * hz->mx <= hz->h[horizon_strip((-a * hz->my + hz->kmax) * hz->inv, hz->top)]) << c;
    }
    for (int r = 0; r < SEG_ROWS; r++)
        for (int w = 0; w < 4; w++)
            mask[4 * r + w] |= (uint16_t)(bits >> (16 * w));
}

/* Hide the light's samples below the receiver's own surface (above): the
 * receiver (light frame: normal nl, Q2.30, point e, Q16.16) and its
 * tangent plane's half-plane of the light (behind_plane's k). */
static void own_horizon(const receiver *rc, const int64_t nl[3], const za_q16 e[3], const int64_t plane[3],
                        uint16_t *mask)
{
    const za_soft_state *sl = rc->sl;
    const uint32_t *layers[2] = {rc->b->upper, rc->b->lower};
    const int64_t k12 = (plane[1] < 0 ? -plane[1] : plane[1]) + (plane[2] < 0 ? -plane[2] : plane[2]);
    horizon hz;
    int64_t ry, r, hmax = INT64_MIN;
    int32_t cmin;
    int x0, x1, y0, y1;
    if (sl->fx_q8 <= 0 || plane[0] + k12 <= 0 || plane[0] - k12 >= mul_shr(e[2], HORIZON_ANGLE, 16))
        return; /* the light wholly behind the plane, or high enough over it */
    cmin = za_shadow_code(rc->b, e[2] - HORIZON_NEAR * (((int64_t)e[2] << 16) / rc->b->view.focal_q16));
    if (sl->max_code <= cmin)
        return;
    ry = (sl->fy_q8 << 16) / sl->fx_q8; /* r, Q.16 */
    hz.mx = za_asr64(nl[0], 16), hz.my = za_asr64(nl[1], 16);
    hz.gy = za_asr64(hz.my * ry, 16), hz.ky = za_asr64(hz.mx * ry, 16);
    hz.w = ((hz.mx < 0 ? -hz.mx : hz.mx) + (hz.my < 0 ? -hz.my : hz.my)) * HALF_TEXEL;
    /* (at least 1: along a segment across m, K is 0 for every sample) */
    hz.kmax = za_max64(((hz.my < 0 ? -hz.my : hz.my) + (hz.ky < 0 ? -hz.ky : hz.ky)) * 65536, 1);
    hz.wlo = -((hz.mx < 0 ? -hz.mx : hz.mx) + (hz.gy < 0 ? -hz.gy : hz.gy)) * 65536;
    hz.inv = ((int64_t)HORIZON_BINS << 40) / (2 * hz.kmax), hz.top = (2 * hz.kmax - 1) * hz.inv >> 40;
    for (int j = 0; j < HORIZON_BINS; j++)
        hz.h[j] = INT64_MIN;
    /* the cells that may hold such a texel: the light's half-size at their
     * nearest code, and a texel, from the receiver (as may_block) */
    r = za_max64(scale_x(sl, sl->max_code - rc->cr), scale_y(sl, sl->max_code - rc->cr)) + TEXEL;
    x0 = texel_of(rc->pos_x - r, 0, ZA_LIGHT_SIZE), x1 = texel_of(rc->pos_x + r, -ZA_LIGHT_SIZE, ZA_LIGHT_SIZE - 1);
    y0 = texel_of(rc->pos_y - r, 0, ZA_LIGHT_SIZE), y1 = texel_of(rc->pos_y + r, -ZA_LIGHT_SIZE, ZA_LIGHT_SIZE - 1);
    if (x0 > x1 || y0 > y1)
        return;
    for (int cy = y0 / ZA_SOFT_CELL; cy <= y1 / ZA_SOFT_CELL; cy++)
        for (int cx = x0 / ZA_SOFT_CELL; cx <= x1 / ZA_SOFT_CELL; cx++) {
            const za_soft_bound *bd = &sl->cell[cy * ZA_SOFT_CELLS + cx];
            const int32_t cu = za_layer_code(bd->up);
            const uint32_t tu = bd->up & ZA_TAG_BITS, tl = bd->lo & ZA_TAG_BITS;
            int64_t gx0 = (int64_t)cx * ZA_SOFT_CELL * TEXEL, gy0 = (int64_t)cy * ZA_SOFT_CELL * TEXEL, dx, dy, sc, lm, lt;
            /* the layers that may hold a texel of the patch near enough the light */
            const int k0 = tu == rc->patch_tag || tu == 1u ? 0 : 1,
                      k1 = (tl == rc->patch_tag || tl == 1u) && za_layer_code(bd->lo) > cmin ? 1 : 0;
            if (cu <= cmin || k0 > k1)
                continue;
            /* horizon_texel's tests for the whole cell (its half extent along m
             * and t: ZA_SOFT_CELL texels'), at its nearest code's half-size,
             * which bounds its texels' */
            sc = scale_x(sl, cu - rc->cr);
            dx = gx0 + ZA_SOFT_CELL * HALF_TEXEL - rc->pos_x, dy = gy0 + ZA_SOFT_CELL * HALF_TEXEL - rc->pos_y;
            lm = dx * hz.mx - dy * hz.my, lt = -dx * hz.my - dy * hz.mx;
            if (sc <= 0 || ((lt < 0 ? -lt : lt) - ZA_SOFT_CELL * hz.w) * 65536 > mul_shr(hz.kmax, sc, 0) ||
                (lm + ZA_SOFT_CELL * hz.w) * 65536 < -mul_shr(-hz.wlo, sc, 0))
                continue;
            for (int k = k0; k <= k1; k++)
                for (int y = 0; y < ZA_SOFT_CELL; y++) {
                    const uint32_t *row = layers[k] + (cy * ZA_SOFT_CELL + y) * ZA_LIGHT_SIZE + cx * ZA_SOFT_CELL;
                    for (int x = 0; x < ZA_SOFT_CELL; x++)
                        if (za_layer_code(row[x]) > cmin && (row[x] & ZA_TAG_PATCH) == rc->patch_tag)
                            horizon_texel(rc, &hz, gx0 + (int64_t)x * TEXEL + HALF_TEXEL - rc->pos_x,
                                          gy0 + (int64_t)y * TEXEL + HALF_TEXEL - rc->pos_y,
                                          (int64_t)za_layer_code(row[x]) - rc->cr);
                }
        }
    for (int j = 0; j < HORIZON_BINS; j++)
        hmax = za_max64(hmax, hz.h[j]);
    if (hmax < hz.wlo)
        return; /* no strip hides a sample */
    if (sl->kind == ZA_LIGHT_SEGMENT)
        horizon_segment(rc, &hz, mask);
    else
        horizon_area(rc, &hz, hmax, mask);
}

/* ---- thin records (light_thin.h): blockers narrower than a texel ---- */

/* d reduced by one shift (both components) to under 2^24: the direction kept. */
static void thin_reduce(int64_t d[][2], int n)
{
    int64_t big = 0;
    for (int i = 0; i < n; i++)
        big = za_max64(big, za_max64(d[i][0] < 0 ? -d[i][0] : d[i][0], d[i][1] < 0 ? -d[i][1] : d[i][1]));
    while (big >= ((int64_t)1 << 24)) {
        big >>= 1;
        for (int i = 0; i < n; i++)
            d[i][0] = za_asr64(d[i][0], 1), d[i][1] = za_asr64(d[i][1], 1);
    }
}

static int64_t cross2(const int64_t a[2], const int64_t b[2]) { return a[0] * b[1] - a[1] * b[0]; }

/* A quadrilateral on the light: the samples s (as or_quad's p, 256 times
 * Q16.16 of the half extents) with cross(d1, s) >= 0, cross(s, d2) >= 0
 * (the cone from the light's centre between d1 and d2, counter-clockwise)
 * and lo <= n . s <= hi (between the near and the far end's lines). */
typedef struct {
    int64_t d1[2], d2[2], n[2], lo, hi;
} thin_quad;

/* OR into the mask the samples of q in fine columns [k0, k1] and rows
 * [l0, l1] (its box, widened as or_rect's). */
static void or_quad(const receiver *rc, uint16_t *mask, int k0, int k1, int l0, int l1, const thin_quad *q)
{
    if (k0 > k1 || l0 > l1)
        return;
    k0 = za_max32(k0 - 1, 0), k1 = za_min32(k1 + 1, FINE - 1), l0 = za_max32(l0 - 1, 0), l1 = za_min32(l1 + 1, FINE - 1);
    for (int r = l0 >> 4; r <= l1 >> 4; r++) {
        const int s = rev4[r] ^ rc->hx;
        uint32_t bits = row_bits(rc, r, k0, k1, l0, l1) & ~(uint32_t)mask[N - 1 - r], keep = 0;
        for (int c = 0; bits >> c; c++) {
            /* the sample at fine column 16 c + s, fine row 16 r + (rev4[c] ^ hy):
             * (2 X + 1 - FINE) + j, in 1 / FINE of the half extents, Q16.16 */
            int64_t p[2], m;
            if (!(bits >> c & 1))
                continue;
            p[0] = (int64_t)(2 * (16 * c + s) + 1 - FINE) * 65536 + rc->jx;
            p[1] = (int64_t)(2 * (16 * r + (rev4[c] ^ rc->hy)) + 1 - FINE) * 65536 + rc->jy;
            m = q->n[0] * p[0] + q->n[1] * p[1];
            if (cross2(q->d1, p) >= 0 && cross2(p, q->d2) >= 0 && m >= q->lo && m <= q->hi)
                keep |= 1u << c;
        }
        mask[N - 1 - r] |= (uint16_t)keep;
    }
}

/* The light's image (Q16.16 of the half extents) of texel offset e (Q.8)
 * at a blocker whose light half-sizes are sx, sy texels (Q.8, > 0). */
static void image_at(const int64_t e[2], int64_t sx, int64_t sy, int64_t out[2])
{
    out[0] = on_light(e[0], sx), out[1] = on_light(e[1], sy);
}

/* A segment light: the part of its samples the spine a -> b (offsets Q.8)
 * swept from scale s0 to s1 (the light's half-size at the near and the
 * far code, Q.8) hides, row by row across it (or_segment's rows): where
 * the spine crosses the row's offset, that point swept; a spine along the
 * row, all of it. */
static void thin_segment(const receiver *rc, uint16_t *mask, const int64_t a[2], const int64_t b[2], int64_t s0, int64_t s1)
{
    for (int r = 0; r < SEG_ROWS; r++) {
        int64_t o = (int64_t)(2 * r + 1 - SEG_ROWS) * SEG_BAND / SEG_ROWS, x0, x1, lo, hi;
        int c_lo, c_hi;
        if (o < za_min64(a[1], b[1]) || o > za_max64(a[1], b[1]))
            continue;
        if (a[1] == b[1]) {
            x0 = za_min64(a[0], b[0]), x1 = za_max64(a[0], b[0]);
        } else {
            x0 = x1 = a[0] + (b[0] - a[0]) * (o - a[1]) / (b[1] - a[1]);
        }
        lo = za_min64(on_light(x0, s0), on_light(x0, s1));
        hi = za_max64(on_light(x1, s0), on_light(x1, s1));
        if (lo > 65536 || hi < -65536 || (x0 <= 0 && x1 >= 0))
            continue; /* beside the light, or through the receiver */
        sample_range(lo, hi, SEG_N, rc->jx, &c_lo, &c_hi);
        or_segment(mask, c_lo, c_hi, o, o);
    }
}

/* One thin record r (light_thin.h) of another patch as a blocker: its
 * spine in its texel (x, y) swept from its nearest code to its farthest,
 * or to the farthest code that still blocks (is_blocker's threshold for
 * other patches, without the K0 rule's interior test: a thin surface has
 * none).  The spine's images at the depths of the sweep are the spine
 * scaled about the light's centre: their union is the quadrilateral of
 * its ends' images at the two ends of the sweep (the cone from the centre
 * the spine spans, between the lines of its near and far images).  A
 * spine through the receiver (radial, or of no length) hides nothing. */
static void thin_record(const receiver *rc, const za_thin *r, uint16_t *mask)
{
    const za_soft_state *sl = rc->sl;
    const uint32_t i = r->pos >> 8, tag = r->pos & ZA_TAG_PATCH;
    const int x = (int)(i % ZA_LIGHT_SIZE), y = (int)(i / ZA_LIGHT_SIZE);
    const uint32_t ends[2] = {r->near & ZA_TAG_BITS, r->far & ZA_TAG_BITS};
    const int32_t cn = za_layer_code(r->near);
    int64_t thr, sxn, sxf, syn, syf, e[2][2], im[4][2], box[4];
    int32_t cf;
    rc->sl->texels++;
    /* the receiver's own surface: a smooth one does not shadow itself, and
     * its own rim's texels decide (testbed_soft's saddle under its grazing
     * light: facing RMSE 0.24 with its own records) */
    if (tag == rc->patch_tag)
        return;
    thr = rc->pq == 0 ? rc->c0_own
                      : rc->c0 + za_max64(plane_at(rc, (int64_t)x * TEXEL + HALF_TEXEL - rc->pos_x,
                                                   (int64_t)y * TEXEL + HALF_TEXEL - rc->pos_y),
                                          0);
    if (cn <= thr)
        return;
    cf = (int32_t)za_max64(za_max64(za_layer_code(r->far), thr), rc->cr + 1);
    for (int k = 0; k < 2; k++) { /* the spine's ends, offsets from the receiver (Q.8) */
        e[k][0] = (int64_t)x * TEXEL + (za_thin_x(ends[k]) * TEXEL + ZA_THIN_SUB / 2) / ZA_THIN_SUB - rc->pos_x;
        e[k][1] = (int64_t)y * TEXEL + (za_thin_y(ends[k]) * TEXEL + ZA_THIN_SUB / 2) / ZA_THIN_SUB - rc->pos_y;
    }
    sxn = za_max64(scale_x(sl, cn - rc->cr), 1), sxf = za_max64(scale_x(sl, cf - rc->cr), 1);
    rc->sl->seen_code = za_min32(rc->sl->seen_code, cf);
    if (sl->kind == ZA_LIGHT_SEGMENT) {
        thin_segment(rc, mask, e[0], e[1], sxn, sxf);
        return;
    }
    syn = za_max64(scale_y(sl, cn - rc->cr), 1), syf = za_max64(scale_y(sl, cf - rc->cr), 1);
    image_at(e[0], sxn, syn, im[0]), image_at(e[1], sxn, syn, im[1]); /* near */
    image_at(e[0], sxf, syf, im[2]), image_at(e[1], sxf, syf, im[3]); /* far */
    box[0] = box[2] = INT64_MAX, box[1] = box[3] = INT64_MIN;
    for (int k = 0; k < 4; k++) {
        box[0] = za_min64(box[0], im[k][0]), box[1] = za_max64(box[1], im[k][0]);
        box[2] = za_min64(box[2], im[k][1]), box[3] = za_max64(box[3], im[k][1]);
    }
    if (box[0] > 65536 || box[1] < -65536 || box[2] > 65536 || box[3] < -65536)
        return;
    {
        /* directions on the light: x times fy, y times fx, in half extents */
        int64_t f[1][2] = {{sl->fy_q8, sl->fx_q8}}, d[2][2], nn[1][2], np, lo0, lo1, hi0, hi1;
        thin_quad q;
        int k0, k1, l0, l1;
        thin_reduce(f, 1);
        for (int k = 0; k < 2; k++)
            d[k][0] = e[k][0] * za_max64(f[0][0], 1), d[k][1] = e[k][1] * za_max64(f[0][1], 1);
        thin_reduce(d, 2);
        if (cross2(d[0], d[1]) == 0)
            return;
        k0 = cross2(d[0], d[1]) > 0 ? 0 : 1;
        q.d1[0] = d[k0][0], q.d1[1] = d[k0][1], q.d2[0] = d[1 - k0][0], q.d2[1] = d[1 - k0][1];
        /* the normal of the spine's line, away from the centre, to 2^16 */
        nn[0][0] = -(d[1][1] - d[0][1]), nn[0][1] = d[1][0] - d[0][0];
        np = nn[0][0] * d[0][0] + nn[0][1] * d[0][1];
        if (np < 0)
            nn[0][0] = -nn[0][0], nn[0][1] = -nn[0][1];
        while (za_max64(nn[0][0] < 0 ? -nn[0][0] : nn[0][0], nn[0][1] < 0 ? -nn[0][1] : nn[0][1]) >= ((int64_t)1 << 16))
            nn[0][0] = za_asr64(nn[0][0], 1), nn[0][1] = za_asr64(nn[0][1], 1);
        q.n[0] = nn[0][0], q.n[1] = nn[0][1];
        /* the near and far lines through the ends' images, 256 times (the samples' units) */
        lo0 = q.n[0] * im[0][0] + q.n[1] * im[0][1], lo1 = q.n[0] * im[1][0] + q.n[1] * im[1][1];
        hi0 = q.n[0] * im[2][0] + q.n[1] * im[2][1], hi1 = q.n[0] * im[3][0] + q.n[1] * im[3][1];
        q.lo = za_min64(lo0, lo1) * 256, q.hi = za_max64(hi0, hi1) * 256;
        sample_range(box[0], box[1], FINE, rc->jx, &k0, &k1);
        sample_range(box[2], box[3], FINE, rc->jy, &l0, &l1);
        or_quad(rc, mask, k0, k1, l0, l1, &q);
    }
}

/* Every thin record in reach of the receiver (the tiles that may hold a
 * blocker whose image reaches the light, as may_block's test) as a
 * blocker; stops when the mask is full. */
static void thin_blockers(const receiver *rc, uint16_t *mask)
{
    const za_thin_set *t = &rc->b->thin;
    const za_soft_state *sl = rc->sl;
    int64_t rx, ry;
    int x0, x1, y0, y1;
    if (t->max_near <= rc->c0)
        return;
    rx = scale_x(sl, t->max_near - rc->cr) + TEXEL;
    ry = (sl->kind == ZA_LIGHT_SEGMENT ? 0 : scale_y(sl, t->max_near - rc->cr)) + TEXEL;
    x0 = texel_of(rc->pos_x - rx, 0, ZA_LIGHT_SIZE) / ZA_THIN_TILE;
    x1 = texel_of(rc->pos_x + rx, -ZA_LIGHT_SIZE, ZA_LIGHT_SIZE - 1) / ZA_THIN_TILE;
    y0 = texel_of(rc->pos_y - ry, 0, ZA_LIGHT_SIZE) / ZA_THIN_TILE;
    y1 = texel_of(rc->pos_y + ry, -ZA_LIGHT_SIZE, ZA_LIGHT_SIZE - 1) / ZA_THIN_TILE;
    for (int ty = y0; ty <= y1; ty++)
        for (int tx = x0; tx <= x1; tx++) {
            const int k = ty * ZA_THIN_TILES + tx;
            int32_t cu = t->tile_near[k];
            int64_t gx = (int64_t)tx * ZA_THIN_TILE * TEXEL, gy = (int64_t)ty * ZA_THIN_TILE * TEXEL, dx, dy;
            if (cu <= rc->c0)
                continue;
            dx = za_max64(za_max64(gx - rc->pos_x, rc->pos_x - (gx + ZA_THIN_TILE * TEXEL)), 0);
            dy = za_max64(za_max64(gy - rc->pos_y, rc->pos_y - (gy + ZA_THIN_TILE * TEXEL)), 0);
            if (dx > scale_x(sl, cu - rc->cr) + TEXEL ||
                dy > (sl->kind == ZA_LIGHT_SEGMENT ? 0 : scale_y(sl, cu - rc->cr)) + TEXEL)
                continue;
            for (uint32_t j = t->start[k]; j < t->start[k + 1]; j++)
                thin_record(rc, &t->rec[j], mask);
            if (mask_full(rc, mask))
                return;
        }
}

static za_q1_15 soft_direct(const za_light_buf *b, za_soft_state *sl, int patch, int64_t pos_x, int64_t pos_y, const za_q16 e[3], int64_t bias,
                            int64_t slope, const int64_t nl[3], const int64_t plane[3], int64_t aim[2])
{
    receiver rc;
    uint16_t mask[N] = {0};
    int blocked;
    receiver_at(&rc, b, sl, patch, pos_x, pos_y, e[2], bias, slope);
    receiver_plane(&rc, nl, e);
    behind_plane(&rc, plane[0], plane[1], plane[2], mask);
    own_horizon(&rc, nl, e, plane, mask);
    contact_planes(&rc, mask);
    sl->seen_code = ZA_CODE_MAX + 1;
    thin_blockers(&rc, mask);
    scan(&rc, mask, NULL);
    sl->seen.pos_x = pos_x, sl->seen.pos_y = pos_y;
    /* a segment's reach across it is a fraction of a texel: none */
    sl->seen.reach_q8 = sl->seen_code > ZA_CODE_MAX ? INT64_MAX
                        : sl->kind == ZA_LIGHT_SEGMENT
                            ? 0
                            : za_min64(scale_x(sl, sl->seen_code - rc.cr), scale_y(sl, sl->seen_code - rc.cr));
    sl->seen.code = rc.cr, sl->seen.threshold = rc.c0;
    /* the centre of the part of the light that is seen, as fractions of the
     * half extents (Q16.16), for the shading's direction to the light: the
     * whole light's sums less those of the rows' hidden samples */
    {
        const int h = rc.hy * N + rc.hx, segment = sl->kind == ZA_LIGHT_SEGMENT;
        int64_t sa, sb, seen;
        for (int m = 0; m < N; m++)
            mask[m] &= rc.shape[m];
        blocked = mask_sums(segment, rc.hx, rc.hy, mask, &sa, &sb);
        seen = rc.n_shape - blocked;
        sa = sl->full_sa[segment ? 0 : h] - sa + seen * rc.jx;
        sb = sl->full_sb[segment ? 0 : h] - sb + seen * rc.jy;
        if (segment) {
            aim[0] = seen ? sa / (seen * SEG_N) : 0;
            aim[1] = 0;
        } else {
            aim[0] = seen ? (sa - seen * HALF_Q24) / (seen * 256) : 0;
            aim[1] = seen ? (seen * HALF_Q24 - sb) / (seen * 256) : 0;
        }
    }
    {
        int total = rc.n_shape;
        return (za_q1_15)(((int64_t)(total - blocked) * ZA_Q1_15_ONE + total / 2) / total);
    }
}

/* The report's n / m for a receiver. */
static int fossum_vis255(const za_light_buf *b, za_soft_state *sl, int patch, int64_t pos_x, int64_t pos_y, int64_t z, int64_t bias)
{
    receiver rc;
    fossum_sum f = {0, 0};
    int64_t dc, sx, sy, m_q16;
    receiver_at(&rc, b, sl, patch, pos_x, pos_y, z, bias, bias);
    scan(&rc, NULL, &f);
    if (f.n_q16 <= 0)
        return 255;
    dc = (f.cw_q16 << 8) / f.n_q16; /* the mean blocker's code, minus the receiver's */
    sx = scale_x(rc.sl, dc);
    sy = scale_y(rc.sl, dc);
    if (rc.sl->kind == ZA_LIGHT_SPHERE)
        m_q16 = 804 * sx * sx >> 8; /* pi s^2, Q.16 */
    else if (rc.sl->kind == ZA_LIGHT_SEGMENT)
        m_q16 = 2 * sx * TEXEL;
    else
        m_q16 = 4 * sx * sy;
    if (m_q16 <= f.n_q16)
        return 0;
    return (int)(255 - (f.n_q16 * 255 + m_q16 / 2) / m_q16);
}

/* Replace each layer's alpha by its n / m visibility (the fossum method). */
static void fossum_precompute(za_light_buf *b, za_soft_state *sl)
{
    uint32_t *layers[2] = {b->upper, b->lower};
    for (int y = 0; y < ZA_LIGHT_SIZE; y++)
        for (int x = 0; x < ZA_LIGHT_SIZE; x++)
            for (int k = 0; k < 2; k++) {
                uint32_t *t = &layers[k][y * ZA_LIGHT_SIZE + x];
                int32_t c = za_layer_code(*t);
                int64_t z, texel;
                if (c == 0)
                    continue;
                z = za_shadow_depth(b, c);
                texel = (z << 16) / b->view.focal_q16; /* one texel at this depth */
                *t = (uint32_t)c << 8 |
                     (uint32_t)fossum_vis255(b, sl, (int)(*t & ZA_TAG_BITS) >> 1, (int64_t)x * TEXEL + HALF_TEXEL,
                                             (int64_t)y * TEXEL + HALF_TEXEL, z, texel);
            }
}

/* fossum lookup: the alpha of the layer the receiver's depth matches in
 * each of the four nearest texels, interpolated bilinearly. */
static za_q1_15 fossum_lookup(const za_light_buf *b, int64_t pos_x, int64_t pos_y, int64_t z, int64_t bias)
{
    int32_t cb = za_shadow_code(b, z - bias);
    int64_t px = pos_x - HALF_TEXEL, py = pos_y - HALF_TEXEL, tx = za_asr64(px, 8), ty = za_asr64(py, 8);
    int64_t fx = px - tx * TEXEL, fy = py - ty * TEXEL, acc = 0;
    for (int k = 0; k < 4; k++) {
        int64_t x = tx + (k & 1), y = ty + (k >> 1), w, v;
        w = ((k & 1) ? fx : TEXEL - fx) * ((k >> 1) ? fy : TEXEL - fy);
        if (x < 0 || y < 0 || x >= ZA_LIGHT_SIZE || y >= ZA_LIGHT_SIZE) {
            v = 255;
        } else {
            uint32_t up = b->upper[y * ZA_LIGHT_SIZE + x], lo = b->lower[y * ZA_LIGHT_SIZE + x];
            if (cb >= za_layer_code(up))
                v = za_layer_code(up) ? (up & ZA_TAG_BITS) : 255;
            else if (cb >= za_layer_code(lo))
                v = za_layer_code(lo) ? (lo & ZA_TAG_BITS) : 255;
            else
                v = 0;
        }
        acc += w * v;
    }
    /* acc: weights (Q.16, summing to 1) times alphas (0..255) */
    return (za_q1_15)za_min64((acc + 255) / 510, ZA_Q1_15_ONE);
}

za_q1_15 za_soft_test(const za_light_buf *b, za_soft_state *sl, int patch, const za_vec3 *p,
                      const za_q2_30 normal[3], za_q2_30 cos_nl, za_bias_mode bias_mode, za_vec3 *aim)
{
    const za_view *v = &b->view;
    za_q16 e[3];
    int64_t pos_x, pos_y, bias, nl[3], plane[3];
    za_view_eye_q16(v, p, e);
    sl->seen.reach_q8 = 0, sl->seen.threshold = ZA_CODE_MAX; /* until soft_direct has seen it */
    if (e[2] <= 0)
        return ZA_Q1_15_ONE;
    pos_x = (v->cx_q16 + v->focal_q16 * e[0] / e[2]) >> 8;
    pos_y = (v->cy_q16 - v->focal_q16 * e[1] / e[2]) >> 8;
    bias = za_shadow_bias(b, e[2], cos_nl, bias_mode);
    if (sl->mode == ZA_SHADOW_FOSSUM)
        return fossum_lookup(b, pos_x, pos_y, e[2], bias);
    /* the tangent plane in the light's frame: n . (sample - p), with the
     * samples at (a hx, b hy, 0) */
    for (int i = 0; i < 3; i++)
        nl[i] = za_asr64((int64_t)v->axis[i][0] * normal[0] + (int64_t)v->axis[i][1] * normal[1] +
                             (int64_t)v->axis[i][2] * normal[2], 30);
    plane[0] = -za_asr64(nl[0] * e[0] + nl[1] * e[1] + nl[2] * e[2], 30);
    plane[1] = za_asr64(nl[0] * sl->hx_q16, 30);
    plane[2] = za_asr64(nl[1] * sl->hy_q16, 30);
    {
        int64_t off[2];
        /* the slope's bias is the tan one: found once when that is the bias */
        za_q1_15 vis = soft_direct(b, sl, patch, pos_x, pos_y, e, bias,
                                   bias_mode == ZA_BIAS_TAN ? bias : za_shadow_bias(b, e[2], cos_nl, ZA_BIAS_TAN), nl,
                                   plane, off);
        if (aim) { /* centre + a hx right + b hy up, world */
            int64_t ax = off[0] * sl->hx_q16 >> 16, by = off[1] * sl->hy_q16 >> 16;
            aim->x = (za_q16)(v->origin.x + za_asr64(ax * v->axis[0][0] + by * v->axis[1][0], 30));
            aim->y = (za_q16)(v->origin.y + za_asr64(ax * v->axis[0][1] + by * v->axis[1][1], 30));
            aim->z = (za_q16)(v->origin.z + za_asr64(ax * v->axis[0][2] + by * v->axis[1][2], 30));
        }
        return vis;
    }
}

int64_t za_soft_search(const za_soft_state *sl)
{
    /* the wider of scale_x and scale_y (fy = 0 along a segment) at the nearest code of all */
    if (sl->max_code <= sl->seen.threshold)
        return 0;
    return mul_shr(((int64_t)sl->max_code - sl->seen.code) * sl->da_q16 >> 16, za_max64(sl->fx_q8, sl->fy_q8), 32);
}

void za_soft_prepare(za_light_buf *b, za_soft_state *sl)
{
    if (sl->active && sl->mode == ZA_SHADOW_FOSSUM)
        fossum_precompute(b, sl);
}
