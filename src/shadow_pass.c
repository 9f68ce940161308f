/* shadow_pass.c - light buffers (two layers) and the biased hard test. */
#include "budget.h"
#include "coverage.h"
#include "shadow_pass.h"
#include "tri.h"

#define TEXELS ZA_LIGHT_TEXELS
#define SAME_SURFACE_TEXELS 2 /* depth slope over this many texels is one surface */

/* The depth codes of the corners last seen, by their w (a pure function
 * of it for one light): a piece's corners are its neighbours' (2 KiB on
 * the stack; w 0: an empty slot, the walk passing corners of w > w_near
 * >= 1 only). */
#define CODE_MEMO_BITS 8
typedef struct {
    int32_t w[1 << CODE_MEMO_BITS], code[1 << CODE_MEMO_BITS];
} code_memo;

typedef struct {
    za_light_buf *b;
    code_memo memo;
    uint32_t *upper, *lower;
    uint32_t leaves;
    int max_depth;
    int patch;
    const za_leaf *leaf; /* the piece being drawn, its corner codes */
    const int32_t *z;
    int32_t tol;         /* its tolerance (tolerance()) once found, else -1 */
} build_ctx;

/* za_shadow_code's body, inlined into the light raster's corner codes. */
static inline int32_t depth_code(const za_light_buf *b, int64_t z_q16)
{
    int64_t a, c;
    if (z_q16 <= 0)
        return ZA_CODE_MAX;
    a = ((int64_t)1 << 48) / z_q16;
    if (a <= b->inv_far)
        return 1;
    if (a >= b->inv_near)
        return ZA_CODE_MAX;
    c = za_div_round64((a - b->inv_far) * ZA_CODE_MAX, b->inv_near - b->inv_far);
    return c < 1 ? 1 : (int32_t)c;
}

int32_t za_shadow_code(const za_light_buf *b, int64_t z_q16) { return depth_code(b, z_q16); }

za_q16 za_shadow_depth(const za_light_buf *b, int32_t code)
{
    int64_t a = b->inv_far + za_div_round64((int64_t)code * (b->inv_near - b->inv_far), ZA_CODE_MAX);
    return (za_q16)za_div_round64((int64_t)1 << 48, a);
}

/* A light piece's same-surface tolerance (codes) from its corner codes. */
static int32_t tolerance(const za_leaf *l, const int32_t z[4])
{
    int64_t slope, lo = ZA_CODE_MAX, hi = 0, tol;
    for (int i = 0; i < 4; i++) {
        lo = za_min64(lo, z[i]);
        hi = za_max64(hi, z[i]);
    }
    slope = za_leaf_slope(l, z);
    tol = slope >= 0 ? slope * SAME_SURFACE_TEXELS : 2 * (hi - lo);
    return (int32_t)za_min64(tol + 16, ZA_CODE_MAX);
}

/* The piece's same-surface tolerance, found the first time a sample
 * lands on a texel already drawn (most land on empty ones). */
static int32_t piece_tolerance(build_ctx *c)
{
    if (c->tol < 0)
        c->tol = tolerance(c->leaf, c->z);
    return c->tol;
}

/* One depth sample into the two layers: the nearest surface on top, the
 * nearest different surface (beyond the piece's tolerance) below. */
static inline void deposit(build_ctx *c, uint32_t *up, uint32_t *lo, int32_t code, uint32_t tag)
{
    int32_t u = za_layer_code(*up), tol;
    uint32_t t = za_texel(code, tag);
    if (u == 0) {
        *up = t;
        return;
    }
    tol = piece_tolerance(c);
    if (code > u + tol) { /* a nearer surface: the upper moves down */
        *lo = *up;
        *up = t;
    } else if (code >= u - tol) { /* the same surface: keep the nearest */
        if (code > u)
            *up = t;
    } else if (code > za_layer_code(*lo)) {
        *lo = t;
    }
}

/* Triangles wider or taller than this (Q.7: 2048 texels, four times the
 * buffer) are not drawn: below it, the corners of the triangles drawn lie
 * within 2^19 of every centre of their box, each edge value (a cross
 * product) is under 2^39, and inside a triangle the depth numerator is
 * under its doubled area 2^36 times the codes' 2^24 (the other corners,
 * up to 2^28 away in Q24.7, keep theirs under 2^57). */
#define RASTER_EXTENT_MAX ((int32_t)1 << 18)

/* The texels whose centres (at + 1/2) lie in [lo, hi] (Q.7), clipped to
 * the buffer: only they can be inside a triangle of that box. */
static int32_t first_centre(int32_t lo)
{
    return za_max32(za_asr32(lo + ZA_SUBPX_ONE / 2 - 1, ZA_SUBPX_BITS), 0);
}
static int32_t last_centre(int32_t hi)
{
    return za_min32(za_asr32(hi - ZA_SUBPX_ONE / 2, ZA_SUBPX_BITS), ZA_LIGHT_SIZE - 1);
}

/* Top-left rule: a sample exactly on edge a->b belongs to the triangle when
 * the edge points down, or right along a row; the reversed edge of the
 * neighbouring triangle then does not, so no sample is taken twice or lost. */
static int owns_edge(const int32_t *x, const int32_t *y, int a, int b)
{
    return y[b] > y[a] || (y[b] == y[a] && x[b] > x[a]);
}

/* One triangle (a, b, c) of a piece: its doubled area (positive, Q.14),
 * s = +1 when a, b, c go round it positively, else -1, and its edges'
 * biases. */
typedef struct {
    int64_t area, s;
    int64_t b[3]; /* its edges' biases (bias()) */
} tri;

/* The texel centres' box (x0, x1, y0, y1) of the Q.7 box [x0, x1] x
 * [y0, y1] in c; 0 when it holds none. */
static inline int centre_box(int32_t x0, int32_t x1, int32_t y0, int32_t y1, int32_t c[4])
{
    c[0] = first_centre(x0), c[1] = last_centre(x1);
    c[2] = first_centre(y0), c[3] = last_centre(y1);
    return c[0] <= c[1] && c[2] <= c[3];
}

/* Whether triangle (0, i, j) of corners x, y (Q.7, within 2^27, so the
 * differences fit), of doubled signed area `area`, is drawn: it has an
 * area and is within RASTER_EXTENT_MAX (at once when the piece is,
 * `small`); t its sign and area then. */
static inline int tri_drawn(tri *t, const int32_t *x, const int32_t *y, int i, int j, int64_t area, int small)
{
    if (area == 0 ||
        (!small && (za_max32(x[0], za_max32(x[i], x[j])) - za_min32(x[0], za_min32(x[i], x[j])) > RASTER_EXTENT_MAX ||
                    za_max32(y[0], za_max32(y[i], y[j])) - za_min32(y[0], za_min32(y[i], y[j])) > RASTER_EXTENT_MAX)))
        return 0;
    t->s = area > 0 ? 1 : -1;
    t->area = area * t->s;
    return 1;
}

/* The bias of the edge a->b (owned as `own`) taken in direction s (+1:
 * a->b, -1: b->a), so that it has a sample of value e when s e - bias
 * >= 0: s e > 0, or 0 on an edge the rule gives this side (the reversed
 * edge is owned when a->b is not, the corners being apart). */
static int64_t bias(int64_t s, int own)
{
    return s > 0 ? !own : own;
}

/* The depth code of a sample inside t: round(num / area) of num =
 * s_sum (the sum of each edge's value times the code at the corner
 * opposite, taken in t's direction s) + area / 2 (1/z is affine on
 * screen, so barycentric interpolation is exact; inside, num >= 0 and
 * this is za_div_round64's rounding). */
static inline int32_t tri_code(const tri *t, int64_t s_sum)
{
    return za_max32((int32_t)((uint64_t)(s_sum + t->area / 2) / (uint64_t)t->area), 1);
}

/* The samples of a piece's triangles t (drawn: in) at the texel centres
 * of box, raster_piece's; `one` (a constant at each call): both drawn in
 * one orientation s, whose cross products are taken with v = s (y - py),
 * so that each is s e already and its tests need no product by s. */
static ZA_ALWAYS_INLINE int sample_box(build_ctx *c, const int32_t *x, const int32_t *y, const int32_t *z,
                                       const tri t[2], const int in[2], const int32_t box[4], uint32_t tag, int one)
{
    const int64_t sv = one ? t[0].s : 1, s0 = one ? 1 : t[0].s, s1 = one ? 1 : t[1].s;
    int n = 0;
    for (int32_t ty = box[2]; ty <= box[3]; ty++) {
        const int32_t py = ty * ZA_SUBPX_ONE + ZA_SUBPX_ONE / 2;
        const int64_t v0 = sv * (y[0] - py), v1 = sv * (y[1] - py), v2 = sv * (y[2] - py), v3 = sv * (y[3] - py);
        uint32_t *up = &c->upper[ty * ZA_LIGHT_SIZE], *lo = &c->lower[ty * ZA_LIGHT_SIZE];
        for (int32_t tx = box[0]; tx <= box[1]; tx++) {
            const int32_t px = tx * ZA_SUBPX_ONE + ZA_SUBPX_ONE / 2;
            const int64_t u0 = x[0] - px, u1 = x[1] - px, u2 = x[2] - px, u3 = x[3] - px;
            /* za_edge_fn(a, b, p) = (a - p) x (b - p) */
            const int64_t e20 = u2 * v0 - v2 * u0;
            /* both drawn in one orientation (a convex piece, most): the
             * diagonal's two tests (bias(s) + bias(-s) = 1) take each
             * centre for exactly one side, so only that triangle's edges
             * are found there */
            const int first = !one || s0 * e20 - t[0].b[1] >= 0;
            if (in[0] && first) {
                const int64_t e01 = u0 * v1 - v0 * u1, e12 = u1 * v2 - v1 * u2;
                if (((s0 * e12 - t[0].b[0]) | (s0 * e20 - t[0].b[1]) | (s0 * e01 - t[0].b[2])) >= 0) {
                    deposit(c, &up[tx], &lo[tx], tri_code(&t[0], s0 * (e12 * z[0] + e20 * z[1] + e01 * z[2])), tag);
                    n++;
                }
            }
            if (in[1] && (!one || !first)) {
                const int64_t e23 = u2 * v3 - v2 * u3, e30 = u3 * v0 - v3 * u0;
                if (((s1 * e23 - t[1].b[0]) | (s1 * e30 - t[1].b[1]) | (-s1 * e20 - t[1].b[2])) >= 0) {
                    deposit(c, &up[tx], &lo[tx], tri_code(&t[1], s1 * (e23 * z[0] + e30 * z[2] - e20 * z[3])), tag);
                    n++;
                }
            }
        }
    }
    return n;
}

/* A piece's two triangles (P00 P03 P33, P00 P33 P30) point-sampled at the
 * texel centres of their box: at each, the edges (the diagonal shared) as
 * cross products of the corners relative to it.  Pieces
 * within 3x3 texels hold a few centres (testbed_soft: 3.4 in the box, 2.5
 * inside), so evaluating each costs less than setting up stepped edges.
 * A texel inside both (a folded piece) takes the first triangle's sample
 * first, as two passes would.  The box is the piece's, cb (its texel
 * centres, build_leaf's) when both triangles are drawn: a triangle whose
 * own box holds no centre takes no sample there (a centre inside lies in
 * its box), so nothing is taken that its own box would not give; `small`:
 * the piece is within RASTER_EXTENT_MAX.  Returns the samples it took. */
static int raster_piece(build_ctx *c, const int32_t *x, const int32_t *y, const int32_t *z, int64_t area0,
                        uint32_t tag, const int32_t cb[4], int small)
{
    tri t[2] = {0}; /* (what a triangle not drawn keeps is never read) */
    int32_t box[4];
    int32_t *db = c->b->drawn_box;
    /* the canonical edges 0->1, 1->2, 2->0 (the diagonal), 2->3, 3->0 */
    int o20 = owns_edge(x, y, 2, 0), in[2], one;
    in[0] = tri_drawn(&t[0], x, y, 1, 2, area0, small);
    in[1] = tri_drawn(&t[1], x, y, 2, 3, za_edge_fn(x[0], y[0], x[2], y[2], x[3], y[3]), small);
    if (in[0] && in[1])
        box[0] = cb[0], box[1] = cb[1], box[2] = cb[2], box[3] = cb[3];
    else if (!in[0] && !in[1])
        return 0;
    else { /* one triangle (0, i, i + 1): its own box */
        const int i = in[0] ? 1 : 2;
        if (!centre_box(za_min32(x[0], za_min32(x[i], x[i + 1])), za_max32(x[0], za_max32(x[i], x[i + 1])),
                        za_min32(y[0], za_min32(y[i], y[i + 1])), za_max32(y[0], za_max32(y[i], y[i + 1])), box))
            return 0;
    }
    if (in[0]) /* its edges 1-2, 2-0, 0-1 */
        t[0].b[0] = bias(t[0].s, owns_edge(x, y, 1, 2)), t[0].b[1] = bias(t[0].s, o20),
        t[0].b[2] = bias(t[0].s, owns_edge(x, y, 0, 1));
    if (in[1]) /* 2-3, 3-0, 0-2 */
        t[1].b[0] = bias(t[1].s, owns_edge(x, y, 2, 3)), t[1].b[1] = bias(t[1].s, owns_edge(x, y, 3, 0)),
        t[1].b[2] = bias(-t[1].s, o20);
    db[0] = za_min32(db[0], box[0]), db[1] = za_max32(db[1], box[1]);
    db[2] = za_min32(db[2], box[2]), db[3] = za_max32(db[3], box[3]);
    one = in[0] && in[1] && t[0].s == t[1].s;
    return one ? sample_box(c, x, y, z, t, in, box, tag, 1) : sample_box(c, x, y, z, t, in, box, tag, 0);
}

void za_shadow_layers_used(za_light_buf *b)
{
    b->drawn_box[0] = b->drawn_box[2] = 0, b->drawn_box[1] = b->drawn_box[3] = ZA_LIGHT_SIZE - 1;
}

void za_shadow_corner_codes(const za_light_buf *b, const za_leaf *l, int32_t z[4])
{
    for (int i = 0; i < 4; i++)
        z[i] = za_shadow_code(b, za_view_h_to_q16(&b->view, l->hp->c[2][za_corner_index[i]]));
}

static int32_t corner_code(build_ctx *c, int32_t w)
{
    uint32_t i = ((uint32_t)w * 0x9E3779B1u) >> (32 - CODE_MEMO_BITS);
    if (c->memo.w[i] != w) {
        c->memo.w[i] = w;
        c->memo.code[i] = depth_code(c->b, za_view_h_to_q16(&c->b->view, w));
    }
    return c->memo.code[i];
}

/* The texel centres' box of a piece's corners (centre_box, 0 when it
 * holds none: then neither triangle samples one, raster_piece, and its
 * depth codes need not be found); *small: the corners lie within
 * RASTER_EXTENT_MAX. */
static int corner_centres(const za_leaf *l, int32_t cb[4], int *small)
{
    int32_t x0 = l->sx[0], x1 = l->sx[0], y0 = l->sy[0], y1 = l->sy[0];
    for (int i = 1; i < 4; i++) {
        x0 = za_min32(x0, l->sx[i]), x1 = za_max32(x1, l->sx[i]);
        y0 = za_min32(y0, l->sy[i]), y1 = za_max32(y1, l->sy[i]);
    }
    *small = x1 - x0 <= RASTER_EXTENT_MAX && y1 - y0 <= RASTER_EXTENT_MAX;
    return centre_box(x0, x1, y0, y1, cb);
}

/* A light piece into the layers, and into the thin records when it is
 * thin and takes no sample there (light_thin.h). */
static void build_leaf(void *ctx, const za_leaf *l)
{
    build_ctx *c = ctx;
    int32_t z[4];
    int64_t area0; /* doubled, of P00 P03 P33 */
    uint32_t tag;
    int32_t cb[4];
    int hold, small, n = 0;
    if (l->depth > c->max_depth)
        c->max_depth = l->depth;
    c->leaves++;
    hold = corner_centres(l, cb, &small);
    if (!hold && !za_thin_is(l->sx, l->sy))
        return;
    for (int i = 0; i < 4; i++) /* za_shadow_corner_codes through the memo */
        z[i] = corner_code(c, l->hp->c[2][za_corner_index[i]]);
    c->leaf = l, c->z = z, c->tol = -1;
    area0 = za_edge_fn(l->sx[0], l->sy[0], l->sx[1], l->sy[1], l->sx[2], l->sy[2]);
    tag = za_tag(c->patch, area0 > 0);
    if (hold)
        n = raster_piece(c, l->sx, l->sy, z, area0, tag, cb, small);
    /* the thin test only for a piece that took no sample (most take some) */
    if (n == 0 && (!hold || za_thin_is(l->sx, l->sy)))
        za_thin_piece(&c->b->thin, c->upper, c->lower, l->sx, l->sy, z, tag);
}

static void clear_layers(build_ctx *c, za_light_buf *b)
{
    c->b = b;
    c->upper = b->upper;
    c->lower = b->lower;
    c->leaves = 0;
    c->max_depth = 0;
    for (int i = 0; i < 1 << CODE_MEMO_BITS; i++)
        c->memo.w[i] = 0;
    /* only where the last drawing (or other use, za_shadow_layers_used)
     * left texels: a static buffer starts empty, its box at texel (0, 0) */
    for (int32_t y = b->drawn_box[2]; y <= b->drawn_box[3]; y++)
        for (int32_t x = b->drawn_box[0]; x <= b->drawn_box[1]; x++)
            c->upper[y * ZA_LIGHT_SIZE + x] = c->lower[y * ZA_LIGHT_SIZE + x] = 0;
    b->drawn_box[0] = b->drawn_box[2] = ZA_LIGHT_SIZE, b->drawn_box[1] = b->drawn_box[3] = -1;
    za_thin_clear(&b->thin);
}

/* The plan and the layers in one walk at budget.h's first level (the
 * deepest at which every patch fits whatever it asks), as za_plan_light
 * walks it: 0 (the layers to be drawn again) as soon as a patch is left
 * open there, when that plan would go on. */
static int plan_drawing(za_light_buf *b, const za_scene *s, uint64_t allowance, za_plan *plan)
{
    build_ctx c;
    uint64_t leaves = 0;
    uint32_t dropped = 0;
    int level = za_plan_first_level(s->n_patches, allowance);
    if ((uint64_t)s->n_patches > allowance) /* za_plan_light says why */
        return 0;
    clear_layers(&c, b);
    for (int p = 0; p < s->n_patches; p++) {
        za_hpatch hp;
        za_sizing z;
        za_view_patch(&b->view, &s->patches[p], &hp);
        c.patch = p;
        za_subdiv_walk_px(&b->view, &hp, level, b->piece_px, build_leaf, &c, &dropped, NULL, &z);
        if (z.open)
            return 0;
        b->cap[p] = (int8_t)(z.leaves ? level : -1);
        leaves += z.leaves;
    }
    plan->leaves = leaves;
    plan->coarser = 0;
    plan->first = -1;
    plan->depth = 0;
    b->drawn_leaves = c.leaves;
    b->drawn_dropped = dropped;
    b->drawn_depth = c.max_depth;
    za_thin_finish(&b->thin, b->upper, b->lower);
    return 1;
}

/* The alias-free test's depths before any sizing walk (see shadow_pass.h):
 * within `allowance` (half the light's), the first level for every patch
 * (budget.h), then level by level one deeper for each patch whose guess
 * (za_subdiv_depth_guess, one level of margin) asks for it, in patch order,
 * while the bound sum(4^cap) stays within; that bound is the plan.  0 when
 * some patch's cap falls short of its guess itself by more than the guess
 * may overstate (GUESS_SHORT levels: the hull's box is wider than the
 * pieces; teapot.scn's floor: guessed 11, sized 9 and 10): a walk would
 * likely meet an open piece, so the caller sizes the plan at once instead
 * of after a walk cut short (far_light.scn's floor, mostly outside the
 * light's view: guessed 13, capped 10, sized 13). */
#define GUESS_MARGIN 1
#define GUESS_SHORT 2
static int plan_first(za_light_buf *b, const za_scene *s, uint64_t allowance, za_plan *plan)
{
    int8_t want[ZA_MAX_PATCHES];
    int level = za_plan_first_level(s->n_patches, allowance), deeper = 1;
    uint64_t bound = (uint64_t)s->n_patches << (2 * level);
    for (int p = 0; p < s->n_patches; p++) {
        za_hpatch hp;
        za_view_patch(&b->view, &s->patches[p], &hp);
        want[p] = (int8_t)za_min32(za_subdiv_depth_guess(&b->view, &hp, b->piece_px) + GUESS_MARGIN,
                                   ZA_SUBDIV_MAX_DEPTH);
        b->cap[p] = (int8_t)level;
    }
    for (int c = level + 1; c <= ZA_SUBDIV_MAX_DEPTH && deeper; c++) {
        uint64_t more = (uint64_t)3 << (2 * (c - 1)); /* 4^c - 4^(c - 1) */
        deeper = 0;
        for (int p = 0; p < s->n_patches; p++)
            if (want[p] >= c && b->cap[p] == c - 1 && bound + more <= allowance) {
                b->cap[p] = (int8_t)c;
                bound += more;
                deeper = 1;
            }
    }
    for (int p = 0; p < s->n_patches; p++)
        if (want[p] < ZA_SUBDIV_MAX_DEPTH && b->cap[p] + GUESS_SHORT < want[p] - GUESS_MARGIN)
            return 0; /* (a patch across the near plane has no guess) */
    plan->leaves = bound;
    plan->coarser = 0;
    plan->first = -1;
    plan->depth = 0;
    b->lazy = 1;
    b->allowance = allowance;
    return 1;
}

void za_shadow_plan_exact(za_light_buf *b, const za_scene *s, za_stats *stats)
{
    za_plan pl;
    if (!b->lazy)
        return;
    b->lazy = 0;
    /* ZA_OK: plan_first took n_patches <= b->allowance */
    (void)za_plan_light(&b->view, s, b->piece_px, b->allowance, b->cap, &pl);
    b->planned = pl.leaves;
    za_plan_note(stats, &pl, b->index, 0);
}

za_status za_shadow_plan(za_light_buf *b, const za_scene *s, const za_vec3 *pos, const za_vec3 *fit, int n,
                         const int64_t *axis_u, const int64_t *normal, int size, uint64_t allowance, int draw,
                         int index, za_plan *plan)
{
    za_status st = za_view_light(&b->view, s, pos, size, fit, n, axis_u, normal);
    int64_t near, far;
    b->drawn = 0;
    b->lazy = 0;
    b->index = index;
    if (st != ZA_OK)
        return st;
    /* depth codes span the scene's depth range from the light, a little
     * wider so rounding never clamps a real depth */
    near = za_max64(za_view_h_to_q16(&b->view, b->view.w_lo) - ZA_Q16_ONE / 256, ZA_Q16_ONE / 64);
    far = za_view_h_to_q16(&b->view, b->view.w_hi);
    far = za_max64(far + far / 64, near + ZA_Q16_ONE / 64);
    b->inv_near = ((int64_t)1 << 48) / near;
    b->inv_far = ((int64_t)1 << 48) / far;
    b->has_cover = 0;
    b->piece_px = draw ? ZA_DRAWN_PIECE_TEXELS : ZA_LEAF_PX;
    b->drawn = draw && plan_drawing(b, s, allowance, plan);
    if (!draw && (uint64_t)s->n_patches <= allowance / 2 && plan_first(b, s, allowance / 2, plan))
        ;
    else if (!b->drawn) {
        st = za_plan_light(&b->view, s, b->piece_px, allowance, b->cap, plan);
        if (st != ZA_OK)
            return st;
    }
    b->planned = plan->leaves;
    return ZA_OK;
}

za_status za_shadow_draw(za_light_buf *b, const za_scene *s, za_stats *stats, za_progress_fn progress, void *pctx,
                         int *done, int total)
{
    build_ctx c;
    int walk = !b->drawn;
    za_shadow_plan_exact(b, s, stats);
    if (walk) {
        clear_layers(&c, b);
    } else { /* drawn by the plan: its figures; a second draw draws again */
        c.leaves = b->drawn_leaves;
        c.max_depth = b->drawn_depth;
        stats->dropped += b->drawn_dropped;
        b->drawn = 0;
    }
    for (int p = 0; p < s->n_patches; p++) {
        if (walk) {
            za_hpatch hp;
            za_sizing z;
            za_view_patch(&b->view, &s->patches[p], &hp);
            c.patch = p;
            za_subdiv_walk_px(&b->view, &hp, b->cap[p], b->piece_px, build_leaf, &c, &stats->dropped, NULL, &z);
        }
        if (progress && progress(pctx, ZA_PHASE_LIGHTS, ++*done, total))
            return ZA_ERR_STOPPED;
    }
    if (walk)
        za_thin_finish(&b->thin, b->upper, b->lower);
    stats->leaves_light += c.leaves;
    stats->leaves_walked += c.leaves;
    if (c.max_depth > stats->max_depth)
        stats->max_depth = c.max_depth;
    return ZA_OK;
}

typedef struct {
    const za_light_buf *b;
    uint8_t *cover[2];
    uint32_t leaves;
} cover_ctx;

static void cover_leaf(void *ctx, const za_leaf *l)
{
    cover_ctx *c = ctx;
    za_cover cv;
    int32_t z[4], tol, mid;
    za_shadow_corner_codes(c->b, l, z);
    tol = tolerance(l, z);
    mid = (int32_t)(((int64_t)z[0] + z[1] + z[2] + z[3]) / 4);
    c->leaves++;
    if (!za_cover_polygon(l->sx, l->sy, 4, &cv))
        return;
    for (int r = 0; r < cv.ny; r++)
        for (int k = 0; k < cv.nx; k++) {
            int32_t x = cv.x0 + k, y = cv.y0 + r, i;
            if (x < 0 || y < 0 || x >= ZA_LIGHT_SIZE || y >= ZA_LIGHT_SIZE || cv.c[r][k] == 0)
                continue;
            i = y * ZA_LIGHT_SIZE + x;
            /* the layer this piece belongs to: its depth within its tolerance
             * (plus its depth change across the piece) */
            for (int layer = 0; layer < 2; layer++) {
                int32_t code = za_layer_code(layer ? c->b->lower[i] : c->b->upper[i]);
                if (code && code >= mid - 2 * tol && code <= mid + 2 * tol) {
                    int32_t v = c->cover[layer][i] + ((cv.c[r][k] + 64) >> 7); /* Q1.15 -> /255 */
                    c->cover[layer][i] = (uint8_t)(v > 255 ? 255 : v);
                    break;
                }
            }
        }
}

void za_shadow_coverage(za_light_buf *b, const za_scene *s, za_stats *stats)
{
    cover_ctx c;
    c.b = b;
    c.cover[0] = b->cover[0];
    c.cover[1] = b->cover[1];
    c.leaves = 0;
    for (int i = 0; i < TEXELS; i++)
        c.cover[0][i] = c.cover[1][i] = 0;
    for (int p = 0; p < s->n_patches; p++) {
        za_hpatch hp;
        za_sizing z;
        za_view_patch(&b->view, &s->patches[p], &hp);
        za_subdiv_walk_px(&b->view, &hp, b->cap[p], b->piece_px, cover_leaf, &c, &stats->dropped, NULL, &z);
    }
    stats->leaves_walked += c.leaves;
    b->has_cover = 1;
}

/* tan(theta) from cos(theta) (Q2.30, > 0), Q16.16, capped. */
static int64_t tan_q16(za_q2_30 c)
{
    uint64_t cc = (uint64_t)((int64_t)c * c); /* Q4.60 */
    uint64_t one = (uint64_t)1 << 60;
    uint64_t sn = cc >= one ? 0 : za_isqrt64(one - cc); /* Q2.30 */
    int64_t t;
    if ((int64_t)sn >= ((int64_t)c * (ZA_BIAS_TAN_MAX_Q16 >> 16)))
        return ZA_BIAS_TAN_MAX_Q16;
    t = (int64_t)((sn << 16) / (uint64_t)c);
    return t < ZA_BIAS_TAN_MAX_Q16 ? t : ZA_BIAS_TAN_MAX_Q16;
}

int64_t za_shadow_bias(const za_light_buf *b, int64_t z_q16, za_q2_30 cos_nl, za_bias_mode mode)
{
    const za_view *v = &b->view;
    if (mode == ZA_BIAS_TAN) /* texel footprint at this depth, Q16.16 scene units */
        return ((z_q16 << 16) / v->focal_q16) * (ZA_BIAS_K0_Q16 + tan_q16(cos_nl)) >> 16;
    {
        int64_t mid = za_view_h_to_q16(v, ((int64_t)v->w_lo + v->w_hi) / 2);
        return ((mid << 16) / v->focal_q16) * ZA_BIAS_CONST_TEXELS_Q16 >> 16;
    }
}

/* Lit (1) or shadowed (0) against the upper layer at (tx, ty); outside the
 * buffer is lit. */
static int texel_lit(const uint32_t *up, int64_t tx, int64_t ty, int32_t code_biased)
{
    if (tx < 0 || ty < 0 || tx >= ZA_LIGHT_SIZE || ty >= ZA_LIGHT_SIZE)
        return 1;
    return code_biased >= za_layer_code(up[ty * ZA_LIGHT_SIZE + tx]);
}

za_q1_15 za_shadow_test(const za_light_buf *b, const za_vec3 *p, za_q2_30 cos_nl, za_bias_mode mode)
{
    const za_view *v = &b->view;
    za_q16 e[3];
    int64_t px, py, tx, ty, fx, fy;
    int32_t cb;
    int l00, l10, l01, l11;
    za_view_eye_q16(v, p, e);
    if (e[2] <= 0)
        return ZA_Q1_15_ONE;
    /* lit when z - bias <= z_texel, i.e. code(z - bias) >= code_texel */
    cb = za_shadow_code(b, (int64_t)e[2] - za_shadow_bias(b, e[2], cos_nl, mode));
    /* bilinear filtering of the four nearest tests (percentage-closer), so a
     * hard shadow's edge is smooth at the texel scale, not a staircase;
     * offsets from texel centres (at +0.5) */
    px = v->cx_q16 + v->focal_q16 * e[0] / e[2] - ZA_Q16_ONE / 2;
    py = v->cy_q16 - v->focal_q16 * e[1] / e[2] - ZA_Q16_ONE / 2;
    tx = za_asr64(px, 16);
    ty = za_asr64(py, 16);
    fx = (px - tx * ZA_Q16_ONE) >> 1; /* Q0.15 */
    fy = (py - ty * ZA_Q16_ONE) >> 1;
    l00 = texel_lit(b->upper, tx, ty, cb);
    l10 = texel_lit(b->upper, tx + 1, ty, cb);
    l01 = texel_lit(b->upper, tx, ty + 1, cb);
    l11 = texel_lit(b->upper, tx + 1, ty + 1, cb);
    {
        int64_t top = l00 * (32768 - fx) + l10 * fx, bot = l01 * (32768 - fx) + l11 * fx;
        return (za_q1_15)((top * (32768 - fy) + bot * fy + 16384) >> 15);
    }
}
